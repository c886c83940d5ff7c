#include <deal.II/base/parameter_handler.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>
#include <hybeam/core/version.h>
#include <hybeam/coupling/case.h>
#include <hybeam/io/hdf5_table.h>
#include <hybeam/io/json.h>
#include <hybeam/io/run_folder.h>
#include <hybeam/studies/plot_tools.h>

#include "study_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

namespace fs = std::filesystem;

namespace hybeam
{
  namespace studies
  {
    std::string
    RunSpec::folder() const
    {
      return (fs::path(output_root) / name).string();
    }

    std::string
    RunRecord::describe() const
    {
      if (completed())
        return cached ? "completed (earlier run)" : "completed";
      std::ostringstream s;
      if (term_signal != 0)
        s << "killed by signal " << term_signal;
      else if (exit_code != 0)
        s << "exit " << exit_code;
      else
        s << "exit 0 but summary status '" << status << "'";
      if (!message.empty())
        s << ": " << message;
      return s.str();
    }

    std::string
    num(const double x)
    {
      if (!std::isfinite(x))
        return "";
      std::ostringstream s;
      s << std::setprecision(10) << x;
      return s.str();
    }

    std::string
    short_num(const double x)
    {
      if (!std::isfinite(x))
        return "-";
      std::ostringstream s;
      s << std::setprecision(6) << x;
      return s.str();
    }

    std::string
    csv_line(const std::vector<std::string> &fields)
    {
      std::string line;
      for (unsigned int i = 0; i < fields.size(); ++i)
        {
          const std::string &f = fields[i];
          if (i)
            line += ',';
          if (f.find_first_of(",\"\n") != std::string::npos)
            {
              line += '"';
              for (const char c : f)
                line += (c == '"') ? std::string("\"\"") : std::string(1, c);
              line += '"';
            }
          else
            line += f;
        }
      return line + "\n";
    }

    std::string
    csv_table(const std::vector<TableColumn> &columns)
    {
      std::vector<std::string> header;
      for (const auto &c : columns)
        header.push_back(c.name + (c.unit.empty() ? "" : " [" + c.unit + "]"));
      std::string       text = csv_line(header);
      const std::size_t n    = columns.empty() ? 0 : columns[0].cells.size();
      for (std::size_t r = 0; r < n; ++r)
        {
          std::vector<std::string> row;
          for (const auto &c : columns)
            row.push_back(r < c.cells.size() ? c.cells[r] : "");
          text += csv_line(row);
        }
      return text;
    }

    namespace
    {
      bool
      parse_number(const std::string &text, double &x)
      {
        char *end = nullptr;
        x         = std::strtod(text.c_str(), &end);
        return !text.empty() && end && *end == '\0';
      }
    } // namespace

    TableColumn::Kind
    kind_of(const std::vector<std::string> &cells)
    {
      for (const auto &c : cells)
        {
          double x;
          if (!c.empty() && !parse_number(c, x))
            return TableColumn::Kind::text;
        }
      return TableColumn::Kind::number;
    }

    std::vector<TableColumn>
    summary_figure_columns()
    {
      using Kind = TableColumn::Kind;
      return {{"final_midspan_deflection", "m", "from summary.json", Kind::number, {}},
              {"peak_midspan_deflection", "m", "from summary.json", Kind::number, {}},
              {"peak_contact_force", "N", "from summary.json", Kind::number, {}},
              {"striker_final_velocity",
               "m/s",
               "summary.json striker_velocity (negative: downward)",
               Kind::number,
               {}},
              {"max_plastic_strain", "", "from summary.json", Kind::number, {}},
              {"eroded_cells", "", "from summary.json", Kind::integer, {}}};
    }

    std::vector<std::string>
    summary_figures(const Summary &s)
    {
      std::vector<std::string> cells;
      for (const char *key :
           {"final_midspan_deflection", "peak_midspan_deflection", "peak_contact_force",
            "striker_velocity", "max_plastic_strain", "eroded_cells"})
        cells.push_back(num(s.number(key)));
      return cells;
    }

    std::vector<TableColumn>
    impact_columns()
    {
      using Kind = TableColumn::Kind;
      return {{"impact_finished",
               "",
               "summary.json impact/finished: true/false (CSV), 1/0 (HDF5)",
               Kind::integer,
               {}},
              {"end_time", "s", "the time the run reached (summary.json time)", Kind::number, {}},
              {"continued",
               "",
               "how often the run was continued to finish its impact",
               Kind::integer,
               {}}};
    }

    std::vector<std::string>
    impact_cells(const RunRecord &r)
    {
      if (!r.summary)
        return {"", "", std::to_string(r.continued)};
      return {r.summary->text("impact/finished"), num(r.summary->number("time")),
              std::to_string(r.continued)};
    }

    Hdf5Table
    hdf5_table(const std::vector<TableColumn> &columns, const StudyContext &context)
    {
      Hdf5Table h5;
      for (const auto &c : columns)
        {
          std::string name = c.name;
          std::replace(name.begin(), name.end(), '/', '.');
          if (c.kind == TableColumn::Kind::text)
            {
              h5.add_column(name, c.cells, c.unit, c.description);
              continue;
            }
          std::vector<double> numbers;
          std::vector<int>    integers;
          for (const auto &cell : c.cells)
            {
              double x = std::numeric_limits<double>::quiet_NaN();
              if (!parse_number(cell, x))
                x = std::numeric_limits<double>::quiet_NaN();
              numbers.push_back(x);
              integers.push_back(std::isfinite(x) ? static_cast<int>(std::lround(x)) : -1);
            }
          if (c.kind == TableColumn::Kind::number)
            h5.add_column(name, numbers, c.unit, c.description);
          else
            h5.add_column(name, integers, c.unit, c.description);
        }
      h5.set_attribute("case", context.options().case_file);
      h5.set_attribute("case_name", context.case_name());
      h5.set_attribute("version", std::string(project_version));
      h5.set_attribute("git", std::string(git_hash));
      return h5;
    }

    namespace
    {
      std::string
      read_text(const std::string &file)
      {
        std::ifstream in(file, std::ios::binary);
        if (!in.good())
          return "";
        std::ostringstream s;
        s << in.rdbuf();
        return s.str();
      }

      // Thread counts do not change results (sph/threads, fem/threads: the
      // thread pools are deterministic), so they do not invalidate a cached
      // run.
      std::string
      without_thread_entries(const std::string &text)
      {
        std::istringstream in(text);
        std::string        line, out;
        while (std::getline(in, line))
          {
            const auto first = line.find_first_not_of(" \t");
            if (first != std::string::npos && line.compare(first, 12, "set threads ") == 0)
              continue;
            out += line + '\n';
          }
        return out;
      }

      bool
      user_sets(const std::vector<std::string> &overrides, const std::string &path)
      {
        for (const auto &o : overrides)
          if (o.rfind(path + "=", 0) == 0)
            return true;
        return false;
      }
    } // namespace

    StudyContext::StudyContext(const StudyOptions &options, std::ostream &out)
      : opts(options)
      , stream(out)
      , exe(self_executable())
      , pool(options.jobs == 0 ? available_cores() : options.jobs,
             std::max(1u,
                      available_cores() / (options.jobs == 0 ? available_cores() : options.jobs)))
    {
      install_stop_handlers();
      // Checks the case and the --set overrides before anything runs.
      dealii::ParameterHandler prm;
      declare_case_parameters(prm);
      read_and_check_case(prm, opts.case_file, opts.overrides);
      // The overrides with their full entry paths (a key may be a unique
      // ending), so that the thread entries below are recognised.
      const auto paths = prm::entry_paths(prm);
      for (auto &o : opts.overrides)
        o = prm::resolve_override(paths, o);
      name = run_folder_name(opts.case_file, prm);
      prm.enter_subsection("run");
      const double end_time = prm.get_double("end time");
      prm.leave_subsection();
      HYBEAM_CHECK_INPUT(opts.max_end_time == 0. ||
                           (std::isfinite(opts.max_end_time) && opts.max_end_time >= end_time),
                         "--max-end-time = ", opts.max_end_time,
                         " s is not allowed: it must be at least run/end time = ", end_time,
                         " s of the case (default: ", default_max_end_time_factor,
                         " x run/end time).");
      // Each child may use cores / jobs threads, unless the user chose.
      const unsigned int threads = std::max(1u, available_cores() / pool.n_jobs());
      for (const std::string path : {"sph/threads", "fem/threads"})
        if (!user_sets(opts.overrides, path))
          thread_overrides.push_back(path + "=" + std::to_string(threads));
    }

    std::string
    StudyContext::study_folder(const std::string &suffix) const
    {
      return (fs::path(opts.output_root) / (name + suffix)).string();
    }

    std::string
    StudyContext::used_parameters(const std::vector<std::string> &overrides) const
    {
      dealii::ParameterHandler prm;
      declare_case_parameters(prm);
      read_and_check_case(prm, opts.case_file, overrides);
      std::ostringstream used;
      prm.print_parameters(used, dealii::ParameterHandler::OutputStyle::PRM);
      return used.str();
    }

    std::vector<std::string>
    StudyContext::child_overrides(const RunSpec &spec) const
    {
      std::vector<std::string> all = spec.overrides;
      all.insert(all.end(), thread_overrides.begin(), thread_overrides.end());
      all.push_back("run/name=" + spec.name);
      return all;
    }

    std::optional<RunRecord>
    StudyContext::cached(const RunSpec &spec, const bool quiet) const
    {
      if (opts.rerun)
        return {};
      const fs::path  folder = spec.folder();
      std::error_code ec;
      if (!fs::exists(folder / "summary.json", ec))
        return {};
      std::optional<Summary> s;
      try
        {
          s = Summary::read((folder / "summary.json").string());
        }
      catch (const InputError &)
        {
          return {}; // half-written or damaged: run again
        }
      if (s->text("status") != "completed")
        return {};
      const std::string have = read_text((folder / "used_parameters.prm").string());
      if (without_thread_entries(have) !=
          without_thread_entries(used_parameters(child_overrides(spec))))
        {
          if (!quiet)
            stream << spec.name << ": the completed run in " << folder.string()
                   << " has other parameters (the case or --set changed); running it again"
                   << std::endl;
          return {};
        }
      RunRecord r;
      r.spec      = spec;
      r.cached    = true;
      r.exit_code = 0;
      r.status    = "completed";
      r.wall_time = s->number("wall_time");
      r.summary   = s;
      // Continued earlier (continue_unfinished()): each part after the first
      // is a restart, which log.txt marks.
      const std::string log = read_text((folder / "log.txt").string());
      for (std::size_t at = log.find("--- restart ---"); at != std::string::npos;
           at             = log.find("--- restart ---", at + 1))
        ++r.continued;
      return r;
    }

    std::string
    duration_text(const double seconds)
    {
      std::ostringstream s;
      if (seconds < 90.)
        s << std::llround(std::max(0., seconds)) << " s";
      else if (seconds < 5400.)
        s << std::setprecision(2) << seconds / 60. << " min";
      else
        s << std::setprecision(2) << seconds / 3600. << " h";
      return s.str();
    }

    std::vector<RunRecord>
    StudyContext::run(const std::vector<RunSpec> &specs, const double later_runs)
    {
      std::vector<RunRecord>   records(specs.size());
      std::vector<ChildJob>    jobs;
      std::vector<std::size_t> job_of;
      for (std::size_t i = 0; i < specs.size(); ++i)
        {
          const RunSpec &spec = specs[i];
          if (auto c = spec.continue_to > 0. ? std::nullopt : cached(spec))
            {
              records[i] = *c;
              stream << spec.label() << ": completed earlier in " << spec.folder() << ", not rerun"
                     << std::endl;
              continue;
            }
          records[i].spec = spec;
          ChildJob job;
          job.args = {exe, opts.case_file, "--output", spec.output_root, "--quiet", "--overwrite"};
          if (spec.continue_to > 0.)
            job.args = {exe, opts.case_file, "--restart", spec.folder(), "--quiet"};
          for (const auto &o : child_overrides(spec))
            {
              job.args.push_back("--set");
              job.args.push_back(o);
            }
          if (spec.continue_to > 0.)
            {
              job.args.push_back("--set");
              job.args.push_back("run/end time=" + num(spec.continue_to));
            }
          job.output_file =
            (fs::path(spec.folder()) /
             (spec.continue_to > 0. ? "study_output_continued.txt" : "study_output.txt"))
              .string();
          jobs.push_back(job);
          job_of.push_back(i);
        }
      if (jobs.empty())
        return records;

      // Progress: runs of the study so far, this batch, the later ones.
      using clock = std::chrono::steady_clock;
      std::map<std::size_t, clock::time_point> running;
      std::size_t                              done_here = 0;
      const std::size_t                        first     = runs_finished;
      const double total  = double(first) + double(jobs.size()) + std::max(0., later_runs);
      const auto   of_all = [&]() {
        std::ostringstream t;
        t << (later_runs > 0. ? "about " : "") << std::llround(total);
        return t.str();
      };
      const auto time_left = [&]() -> std::string {
        if (runs_finished == 0)
          return "time left known after the first run";
        const double mean   = finished_wall / double(runs_finished);
        const double queued = double(jobs.size() - done_here - running.size());
        if (queued == 0. && running.empty() && !(later_runs > 0.))
          return "no run left";
        double work = mean * (queued + std::max(0., later_runs)), longest = 0.;
        for (const auto &[j, t0] : running)
          {
            const double left =
              std::max(0., mean - std::chrono::duration<double>(clock::now() - t0).count());
            work += left;
            longest = std::max(longest, left);
          }
        return "about " + duration_text(std::max(work / double(n_jobs()), longest)) + " left";
      };
      pool.run(
        jobs,
        [&](const std::size_t j) {
          running[j] = clock::now();
          stream << specs[job_of[j]].label() << ": started (run "
                 << first + done_here + running.size() << " of " << of_all() << " of the study; "
                 << time_left() << ")" << std::endl;
        },
        [&](const std::size_t j, const ChildResult &c) {
          running.erase(j);
          ++done_here;
          ++runs_finished;
          finished_wall += c.wall_time;
          RunRecord &r           = records[job_of[j]];
          r.exit_code            = c.exit_code;
          r.term_signal          = c.term_signal;
          r.message              = c.message;
          r.wall_time            = c.wall_time;
          const std::string file = (fs::path(r.spec.folder()) / "summary.json").string();
          std::error_code   ec;
          r.status = "no summary";
          if (fs::exists(file, ec))
            try
              {
                r.summary = Summary::read(file);
                r.status  = r.summary->text("status", "no status");
              }
            catch (const InputError &e)
              {
                r.status = "unreadable summary";
              }
          stream << r.spec.label() << ": " << r.describe() << " (" << short_num(c.wall_time)
                 << " s); study: " << runs_finished << " of " << of_all() << " runs done, "
                 << time_left() << std::endl;
        });
      return records;
    }

    double
    StudyContext::max_end_time(const RunSpec &spec) const
    {
      if (opts.max_end_time > 0.)
        return opts.max_end_time;
      dealii::ParameterHandler prm;
      declare_case_parameters(prm);
      read_and_check_case(prm, opts.case_file, child_overrides(spec));
      prm.enter_subsection("run");
      const double end_time = prm.get_double("end time");
      prm.leave_subsection();
      return default_max_end_time_factor * end_time;
    }

    std::vector<RunRecord>
    StudyContext::continue_unfinished(std::vector<RunRecord>                        records,
                                      const std::function<bool(const RunRecord &)> &failed)
    {
      while (true)
        {
          std::vector<std::size_t> which;
          std::vector<RunSpec>     next;
          for (std::size_t i = 0; i < records.size(); ++i)
            {
              RunRecord &r = records[i];
              r.unfinished = false;
              if (!r.completed() || failed(r) || r.summary->boolean("impact/finished") == true)
                continue;
              const double      t     = r.summary->number("time", 0.);
              const double      t_max = max_end_time(r.spec);
              const std::string why =
                r.summary->text("impact/reason", "summary.json has no impact/finished");
              if (!(t < t_max * (1. - 1e-9)))
                {
                  r.unfinished = true;
                  stream << r.spec.name << ": did not fail, and its impact has not finished at t = "
                         << short_num(t) << " s, the maximum end time (" << why << ")" << std::endl;
                  continue;
                }
              RunSpec c     = r.spec;
              c.continue_to = std::min(2. * t, t_max);
              stream << r.spec.name
                     << ": did not fail, but its impact has not finished at t = " << short_num(t)
                     << " s (" << why << "); continuing it to t = " << short_num(c.continue_to)
                     << " s (at most " << short_num(t_max) << " s: --max-end-time)" << std::endl;
              which.push_back(i);
              next.push_back(c);
            }
          if (next.empty())
            return records;
          throw_if_stop_requested();
          auto more = run(next);
          for (std::size_t k = 0; k < which.size(); ++k)
            {
              RunRecord &r      = records[which[k]];
              more[k].continued = r.continued + 1;
              more[k].wall_time += r.wall_time;
              more[k].spec.continue_to = 0.; // the spec of the run, as the study names it
              r                        = more[k];
            }
        }
    }

    bool
    StudyContext::plot(const std::vector<std::string> &args, const std::string &log_file) const
    {
      auto env = [](const char *name) {
        const char *v = std::getenv(name);
        return std::string(v ? v : "");
      };
      const char  *path_env = std::getenv("PATH");
      const Lookup py_lookup =
        find_python(env("HYBEAM_PYTHON"), path_env ? path_env : "/usr/bin:/bin");
      if (py_lookup.found.empty())
        {
          if (env("HYBEAM_PYTHON").empty())
            stream << "plots skipped: no python3 on PATH (looked for " << py_lookup.searched_text()
                   << "); install Debian's python3-matplotlib, or name an interpreter with "
                      "HYBEAM_PYTHON; the tables are written"
                   << std::endl;
          else
            stream << "plots skipped: HYBEAM_PYTHON = " << env("HYBEAM_PYTHON")
                   << " is not an executable file (looked for " << py_lookup.searched_text()
                   << "); the tables are written" << std::endl;
          return false;
        }
      const Lookup script_lookup = find_plot_script(exe, env("HYBEAM_PLOTS_SCRIPT"));
      if (script_lookup.found.empty())
        {
          stream << "plots skipped: the plot script " << script_lookup.searched_text()
                 << " is missing ("
                 << (env("HYBEAM_PLOTS_SCRIPT").empty() ?
                       "the place beside the executable " + exe +
                         "; HYBEAM_PLOTS_SCRIPT names another" :
                       std::string("named by HYBEAM_PLOTS_SCRIPT"))
                 << "); the tables are written" << std::endl;
          return false;
        }
      const std::string &python = py_lookup.found;
      const std::string &script = script_lookup.found;
      ChildJob           job;
      job.args = {python, script};
      job.args.insert(job.args.end(), args.begin(), args.end());
      job.output_file = log_file;
      ProcessPool one(1, 1);
      const auto  r = one.run({job});
      if (r[0].exit_code != 0)
        {
          stream << "plots skipped: " << python << " " << script << " failed"
                 << (r[0].message.empty() ? std::string() : ": " + r[0].message) << " (see "
                 << log_file << "; HYBEAM_PYTHON names another interpreter); the tables are written"
                 << std::endl;
          return false;
        }
      std::ifstream in(log_file);
      std::string   line;
      while (std::getline(in, line))
        if (line.rfind("wrote ", 0) == 0)
          stream << "plot: " << line.substr(6) << std::endl;
      return true;
    }

    // ------------------------------------------------------------------
    SearchJob::SearchJob(const std::string              &folder_,
                         const std::string              &label_,
                         const std::vector<std::string> &overrides_,
                         const BallisticLimitOptions    &b,
                         const std::string              &point_)
      : folder(folder_)
      , label(label_)
      , point(point_)
      , overrides(overrides_)
      , search(b.v_min, b.v_max, b.tol)
    {}

    RunSpec
    SearchJob::spec(const double v) const
    {
      RunSpec s;
      s.output_root = folder;
      s.name        = "v_" + search.grid().format(v);
      s.overrides   = overrides;
      s.overrides.push_back("striker/velocity=" + search.grid().format(v));
      s.point = (point.empty() ? "" : point + ", ") + "v = " + search.grid().format(v) + " m/s";
      return s;
    }

    namespace
    {
      BracketSearch::Result
      result_of(const RunRecord &r, const BallisticLimitOptions &b, Outcome *outcome = nullptr)
      {
        if (!r.completed())
          return BracketSearch::Result::error;
        const Outcome o = outcome_of(*r.summary, b.criterion, r.spec.folder());
        HYBEAM_CHECK_INPUT(o.known, "the run in ", r.spec.folder(), " (mode ",
                           r.summary->text("mode"), ") has no '", summary_key(b.criterion),
                           "' in its summary.json, and the interim rule judges FE erosion "
                           "only; this search needs a build whose summary.json carries the "
                           "failure classifier's keys, or mode = fem.");
        if (outcome)
          *outcome = o;
        if (o.fails)
          return BracketSearch::Result::fails;
        return o.impact_finished ? BracketSearch::Result::holds : BracketSearch::Result::unfinished;
      }

      // Whether a completed run fails by the search's criterion (decided at
      // once: it is not continued).
      std::function<bool(const RunRecord &)>
      fails_by(const BallisticLimitOptions &b)
      {
        return [c = b.criterion](const RunRecord &r) {
          return outcome_of(*r.summary, c, r.spec.folder()).fails;
        };
      }

      // A run folder that an interrupted search left behind (the run was
      // stopped: summary.json says "interrupted", or the run was killed
      // before it wrote one) holds no result. The resumed search plans its
      // rounds from the bracket it has, so it may never come back to that
      // velocity, and the folder would sit beside the table without a row.
      // It is removed; a folder with any other status (completed with other
      // parameters, numerical fault) is kept for the user.
      void
      remove_if_interrupted(const fs::path &folder, const std::string &label, StudyContext &context)
      {
        std::error_code ec;
        const fs::path  file = folder / "summary.json";
        std::string     status;
        if (fs::exists(file, ec))
          try
            {
              status = Summary::read(file.string()).text("status", "");
            }
          catch (const InputError &)
            {
              status = ""; // half-written when the run was stopped
            }
        if (!status.empty() && status != "interrupted")
          return;
        fs::remove_all(folder, ec);
        context.out() << label << ": interrupted earlier, no result; its folder is removed"
                      << (ec ? " (failed: " + ec.message() + ")" : std::string()) << std::endl;
      }

      // Completed runs already in the search folder, at grid velocities
      // inside [min, max]: their results are known without running.
      void
      absorb_earlier_runs(SearchJob &s, const BallisticLimitOptions &b, StudyContext &context)
      {
        std::error_code ec;
        if (!fs::is_directory(s.folder, ec))
          return;
        std::vector<std::string> names;
        for (const auto &e : fs::directory_iterator(s.folder, ec))
          if (e.is_directory() && e.path().filename().string().rfind("v_", 0) == 0)
            names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        std::vector<RunRecord> earlier;
        std::vector<double>    velocities;
        for (const auto &n : names)
          {
            char        *end = nullptr;
            const double v   = std::strtod(n.c_str() + 2, &end);
            if (!end || *end != '\0' || v < b.v_min || v > b.v_max ||
                "v_" + s.search.grid().format(v) != n)
              continue;
            const auto c = context.cached(s.spec(v), /*quiet=*/true);
            if (!c)
              {
                remove_if_interrupted(fs::path(s.folder) / n, s.label + n, context);
                continue;
              }
            context.out() << s.label << n << ": completed earlier, not rerun" << std::endl;
            earlier.push_back(*c);
            velocities.push_back(v);
          }
        // An earlier run whose impact had not finished (a search with a
        // lower --max-end-time) goes on now.
        earlier = context.continue_unfinished(earlier, fails_by(b));
        for (std::size_t i = 0; i < earlier.size(); ++i)
          {
            s.runs[s.search.grid().round(velocities[i])] = earlier[i];
            s.search.add_result(velocities[i], result_of(earlier[i], b));
          }
      }

      // The rounds a search will need after the one it is about to run
      // (an estimate for the progress lines): k-section narrows the bracket
      // [low, high] by k + 1 a round until it is at most the tolerance; the
      // first round of a new search runs the two ends.
      double
      rounds_after_this_one(const BracketSearch &s, const unsigned int k)
      {
        const double w = s.high() - s.low();
        const double rounds =
          w > s.tolerance() ? std::ceil(std::log(w / s.tolerance()) / std::log(k + 1.) - 1e-9) : 0.;
        return s.state() == BracketSearch::State::ends ? rounds : std::max(0., rounds - 1.);
      }
    } // namespace

    void
    run_searches(std::vector<SearchJob>      &searches,
                 const BallisticLimitOptions &b,
                 StudyContext                &context)
    {
      for (auto &s : searches)
        absorb_earlier_runs(s, b, context);
      try
        {
          while (true)
            {
              unsigned int n_active = 0;
              for (const auto &s : searches)
                n_active += s.search.finished() ? 0 : 1;
              if (n_active == 0)
                break;
              throw_if_stop_requested();
              const unsigned int   k = std::max(1u, context.n_jobs() / n_active);
              std::vector<RunSpec> specs;
              std::vector<std::pair<std::size_t, double>> owner;
              double                                      later = 0.;
              for (std::size_t i = 0; i < searches.size(); ++i)
                {
                  auto &s = searches[i];
                  if (s.search.finished())
                    continue;
                  later += k * rounds_after_this_one(s.search, k);
                  for (const double v : s.search.next(k))
                    {
                      specs.push_back(s.spec(v));
                      owner.emplace_back(i, v);
                    }
                }
              if (specs.empty())
                continue; // next() finished a search (grid too coarse to split)
              const auto records =
                context.continue_unfinished(context.run(specs, later), fails_by(b));
              for (std::size_t j = 0; j < records.size(); ++j)
                {
                  auto &s                 = searches[owner[j].first];
                  s.runs[owner[j].second] = records[j];
                  s.search.add_result(owner[j].second, result_of(records[j], b));
                }
              for (auto &s : searches)
                if (!s.search.finished())
                  context.out() << s.label << "bracket [" << s.search.grid().format(s.search.low())
                                << ", " << s.search.grid().format(s.search.high()) << "] m/s"
                                << std::endl;
            }
        }
      catch (const Interrupted &)
        {
          for (const auto &s : searches)
            write_search_tables(s, b, context, false);
          throw;
        }
      for (const auto &s : searches)
        write_search_tables(s, b, context, true);
    }

    void
    write_search_tables(const SearchJob             &s,
                        const BallisticLimitOptions &b,
                        const StudyContext          &context,
                        const bool                   plots)
    {
      std::error_code ec;
      fs::create_directories(s.folder, ec);
      const BracketSearch &bs  = s.search;
      const std::string    key = summary_key(b.criterion);

      // The table: one row per evaluated velocity, in the CSV and the HDF5
      // file alike.
      using Kind                 = TableColumn::Kind;
      std::vector<TableColumn> t = {
        {"velocity", "m/s", "striker velocity of the run", Kind::number, {}},
        {"outcome",
         "",
         "holds, fails (by the criterion), unfinished (held, its impact not finished at the "
         "maximum end time) or error (the run did not complete)",
         Kind::text,
         {}},
        {"run", "", "the run's status: completed, or its exit code and message", Kind::text, {}},
        {key,
         "",
         "summary.json " + key + ": 1 true, 0 false, -1 unknown (the run did not complete)",
         Kind::integer,
         {}},
        {"failure_mode",
         "",
         "summary.json failure_mode ([interim]: judged by the interim rule)",
         Kind::text,
         {}},
        {"crack_length",
         "m",
         "ligament height the crack covers (summary.json crack_length; its crack_path_length is "
         "the path)",
         Kind::number,
         {}},
        {"impact",
         "",
         "why the impact is (not) finished (summary.json impact/reason)",
         Kind::text,
         {}},
        {"wall_time", "s", "wall time of the run", Kind::number, {}},
        {"cached", "", "1: an earlier run, not rerun; 0: run by this search", Kind::integer, {}},
        {"folder", "", "the run folder", Kind::text, {}}};
      {
        const auto figures = summary_figure_columns(); // after crack_length
        t.insert(t.begin() + 6, figures.begin(), figures.end());
        const auto impact = impact_columns(); // before the impact's reason
        t.insert(t.end() - 4, impact.begin(), impact.end());
      }
      std::vector<int> fails, exit_codes;
      for (const auto &[vel, r] : s.runs)
        {
          Outcome                     o;
          const BracketSearch::Result res       = result_of(r, b, &o);
          const bool                  no_result = res == BracketSearch::Result::error;
          const std::string           outcome   = no_result ? "error" :
                                                  res == BracketSearch::Result::unfinished ? "unfinished" :
                                                  res == BracketSearch::Result::fails ? "fails" :
                                                                                        "holds";
          const Summary               empty     = Summary::parse("{}", "empty");
          const Summary              &sm        = r.summary ? *r.summary : empty;
          std::vector<std::string>    row       = {bs.grid().format(vel),
                                                   outcome,
                                                   r.describe(),
                                          no_result ? "" : (o.fails ? "true" : "false"),
                                                   o.failure_mode +
                                                     (o.interim && !no_result ? " [interim]" : ""),
                                                   num(o.crack_length),
                                          no_result ? "" : o.impact_reason,
                                                   num(r.wall_time),
                                          r.cached ? "1" : "0",
                                                   r.spec.folder()};
          const auto                  figures   = summary_figures(sm);
          row.insert(row.begin() + 6, figures.begin(), figures.end());
          const auto impact = impact_cells(r);
          row.insert(row.end() - 4, impact.begin(), impact.end());
          for (std::size_t c = 0; c < t.size(); ++c)
            t[c].cells.push_back(row[c]);
          fails.push_back(no_result                                ? -1 :
                          res == BracketSearch::Result::unfinished ? -2 :
                          o.fails                                  ? 1 :
                                                                     0);
          exit_codes.push_back(r.exit_code);
        }
      const std::string base = (fs::path(s.folder) / "ballistic_limit").string();
      write_file_atomically(base + ".csv", csv_table(t));
      // The HDF5 file has the criterion column and impact_finished as
      // integers: true/false of the CSV as 1/0.
      for (auto &c : t)
        if (&c == &t[3] || c.name == "impact_finished")
          for (auto &cell : c.cells)
            cell = cell == "true" ? "1" : cell == "false" ? "0" : "";

      // JSON: the result of the search.
      const bool bracket = bs.state() == BracketSearch::State::converged ||
                           bs.state() == BracketSearch::State::searching;
      const bool converged = bs.state() == BracketSearch::State::converged;
      Json       j;
      j["state"]             = BracketSearch::to_string(bs.state());
      j["criterion"]         = to_string(b.criterion);
      j["min"]               = json_number(b.v_min);
      j["max"]               = json_number(b.v_max);
      j["tolerance"]         = json_number(b.tol);
      j["v_low"]             = json_number(bracket ? bs.low() : NAN);
      j["v_high"]            = json_number(bracket ? bs.high() : NAN);
      j["critical_velocity"] = json_number(bs.critical());
      j["runs"]              = s.runs.size();
      j["rounds"]            = bs.n_rounds();
      j["low_folder"]        = converged ? s.spec(bs.low()).folder() : "";
      j["high_folder"]       = converged ? s.spec(bs.high()).folder() : "";
      write_json_atomically(base + ".json", j);

      // HDF5: the same table as datasets with units, two more columns
      // (fails, exit_code), the result as attributes (with "<name>_unit").
      Hdf5Table h5 = hdf5_table(t, context);
      h5.add_column("fails", fails, "",
                    "1: the run fails by the criterion, 0: it holds, -1: it did not complete, "
                    "-2: it did not fail and its impact did not finish by the maximum end time");
      h5.add_column("exit_code", exit_codes, "", "exit code of the run");
      h5.set_attribute("state", BracketSearch::to_string(bs.state()));
      h5.set_attribute("criterion", to_string(b.criterion));
      for (const auto &[name, value] :
           {std::pair{"min", b.v_min}, std::pair{"max", b.v_max}, std::pair{"tolerance", b.tol},
            std::pair{"v_low", bs.low()}, std::pair{"v_high", bs.high()},
            std::pair{"critical_velocity", bs.critical()}})
        {
          h5.set_attribute(name, value);
          h5.set_attribute(std::string(name) + "_unit", std::string("m/s"));
        }
      h5.set_attribute("runs", static_cast<long long>(s.runs.size()));
      h5.set_attribute("rounds", static_cast<long long>(bs.n_rounds()));
      h5.write(base + ".h5");

      context.out() << s.label << "wrote " << base << ".{csv,json,h5}" << std::endl;
      if (plots && !s.runs.empty())
        context.plot({"ballistic-limit", base + ".csv", base + ".json", base + ".png"},
                     (fs::path(s.folder) / "plots_output.txt").string());
    }

    int
    search_exit_code(const SearchJob &s, const BallisticLimitOptions &b, std::string &message)
    {
      const BracketSearch &bs  = s.search;
      const auto          &g   = bs.grid();
      const std::string    key = summary_key(b.criterion);
      switch (bs.state())
        {
          case BracketSearch::State::converged:
            message = s.label + "critical velocity " + short_num(bs.critical()) +
                      " m/s: holds at " + g.format(bs.low()) + " m/s, fails (" + key + ") at " +
                      g.format(bs.high()) + " m/s (bracket width " +
                      short_num(bs.high() - bs.low()) + " m/s <= --tol " + short_num(b.tol) + ")";
            return exit_ok;
          case BracketSearch::State::fails_at_min:
            message = s.label + "no bracket: the run at --min = " + g.format(b.v_min) +
                      " m/s already fails (" + key + " = true in " + s.spec(b.v_min).folder() +
                      "/summary.json); choose a lower --min.";
            return exit_bad_input;
          case BracketSearch::State::holds_at_max:
            message = s.label + "no bracket: the run at --max = " + g.format(b.v_max) +
                      " m/s does not fail (" + key + " = false in " + s.spec(b.v_max).folder() +
                      "/summary.json); choose a higher --max.";
            return exit_bad_input;
          case BracketSearch::State::unfinished:
            {
              const double     v     = bs.error_velocity();
              const auto       it    = s.runs.find(v);
              const RunRecord *r     = it == s.runs.end() ? nullptr : &it->second;
              const Summary    empty = Summary::parse("{}", "empty");
              const Summary   &sm    = r && r->summary ? *r->summary : empty;
              message = s.label + "search stopped: the run at " + g.format(v) + " m/s (" +
                        (r ? r->spec.folder() : std::string("?")) + ") did not fail (" + key +
                        " = false), but its impact had not finished when it reached t = " +
                        short_num(sm.number("time")) + " s, the maximum end time: " +
                        sm.text("impact/reason", "summary.json has no impact/finished") +
                        ". Its outcome is not known; raise --max-end-time (default " +
                        short_num(default_max_end_time_factor) +
                        " x run/end time) or run/end time. The bracket so far is [" +
                        g.format(bs.low()) + ", " + g.format(bs.high()) + "] m/s.";
              return exit_bad_input;
            }
          case BracketSearch::State::error:
            {
              const double     v  = bs.error_velocity();
              const auto       it = s.runs.find(v);
              const RunRecord *r  = it == s.runs.end() ? nullptr : &it->second;
              message = s.label + "search stopped: the run at " + g.format(v) + " m/s (" +
                        (r ? r->spec.folder() : std::string("?")) +
                        ") did not complete: " + (r ? r->describe() : std::string("?")) +
                        ". The bracket so far is [" + g.format(bs.low()) + ", " +
                        g.format(bs.high()) + "] m/s.";
              if (r && (r->exit_code == exit_bad_input || r->exit_code == exit_numerical_fault ||
                        r->exit_code == exit_interrupted))
                return r->exit_code;
              return exit_internal_error;
            }
          default:
            message = s.label + "search not finished";
            return exit_interrupted;
        }
    }
  } // namespace studies
} // namespace hybeam
