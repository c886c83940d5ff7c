// The study commands: ballistic-limit, sweep and compare. Each
// runs the case as child processes of this executable (one per velocity,
// sweep point or mode), keeps every run in its own folder, reuses completed
// runs, and writes tables and plots. docs/studies.md is the user's view.
#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>
#include <hybeam/coupling/case.h>
#include <hybeam/io/json.h>
#include <hybeam/io/run_folder.h>

#include "study_runner.h"

#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace hybeam
{
  namespace studies
  {
    namespace
    {
      void
      check_single_process()
      {
        HYBEAM_CHECK_INPUT(dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) == 1,
                           "the study commands run their cases as separate processes; start "
                           "them without mpirun (found ",
                           dealii::Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD), " MPI ranks).");
      }

      std::string
      join(const std::vector<std::string> &v, const std::string &sep)
      {
        std::string s;
        for (std::size_t i = 0; i < v.size(); ++i)
          s += (i ? sep : "") + v[i];
        return s;
      }

      void
      check_striker_enabled(const StudyContext &c, const std::vector<std::string> &overrides)
      {
        dealii::ParameterHandler prm;
        declare_case_parameters(prm);
        read_and_check_case(prm, c.options().case_file, overrides);
        prm.enter_subsection("striker");
        const bool enabled = prm.get_bool("enabled");
        prm.leave_subsection();
        HYBEAM_CHECK_INPUT(enabled, "ballistic-limit: striker/enabled = false in '",
                           c.options().case_file,
                           "'; the search varies striker/velocity, so the case needs a striker.");
      }

      // A folder-name-safe version of a text: letters, digits, '.', '+', '-'.
      std::string
      safe(const std::string &t)
      {
        std::string s;
        for (const char ch : t)
          s +=
            (std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '+' || ch == '-') ?
              ch :
              '_';
        return s;
      }

      // Whether the user gave --set PATH=... (spaces around the path allowed).
      bool
      set_on_command_line(const std::vector<std::string> &overrides, const std::string &path)
      {
        for (const auto &o : overrides)
          {
            std::string key = o.substr(0, o.find('='));
            key.erase(0, key.find_first_not_of(" \t"));
            key.erase(key.find_last_not_of(" \t") + 1);
            if (key == path && o.find('=') != std::string::npos)
              return true;
          }
        return false;
      }

      // How a mode's run can fail (docs/studies.md, "Comparing modes"): FE
      // erosion where it has an FE part, spring breaking where it has an
      // SPH part.
      struct ModeFailure
      {
        std::string erosion  = "-"; ///< "on", "off"; "-": no FE part
        std::string springs  = "-"; ///< "on", "off"; "-": no SPH part
        bool        can_fail = false;
        std::string note; ///< what compare switched on, or why the mode cannot fail
      };

      ModeFailure
      mode_failure(const StudyContext             &c,
                   const std::string              &mode,
                   const std::vector<std::string> &overrides,
                   const std::string              &note)
      {
        dealii::ParameterHandler prm;
        declare_case_parameters(prm);
        read_and_check_case(prm, c.options().case_file, overrides);
        prm.enter_subsection("fem");
        const bool erosion = prm.get_bool("erosion");
        prm.leave_subsection();
        prm.enter_subsection("sph");
        const bool springs = prm.get("neighbours") == "pseudo-spring";
        prm.leave_subsection();
        ModeFailure f;
        f.note = note;
        if (mode != "sph")
          f.erosion = erosion ? "on" : "off";
        if (mode != "fem")
          f.springs = springs ? "on" : "off";
        f.can_fail = f.erosion == "on" || f.springs == "on";
        if (!f.can_fail)
          f.note += std::string(f.note.empty() ? "" : "; ") + "cannot fail: " +
                    (mode == "sph" ? "sph/neighbours = full support breaks no springs" :
                     mode == "fem" ? "fem/erosion = false" :
                                     "fem/erosion = false and sph/neighbours = full support");
        return f;
      }
    } // namespace

    std::vector<std::string>
    parameter_paths()
    {
      dealii::ParameterHandler prm;
      declare_case_parameters(prm);
      return prm::entry_paths(prm);
    }

    std::string
    resolve_parameter_path(const std::string &key, const std::string &option)
    {
      return prm::resolve_entry_path(parameter_paths(), key, option + " '" + key + "'");
    }

    std::string
    parameter_unit(const std::string &path)
    {
      dealii::ParameterHandler prm;
      declare_case_parameters(prm);
      std::ostringstream text;
      prm.print_parameters(text, dealii::ParameterHandler::OutputStyle::JSON);
      boost::property_tree::ptree tree;
      std::istringstream          in(text.str());
      boost::property_tree::read_json(in, tree);
      const boost::property_tree::ptree *node  = &tree;
      std::size_t                        begin = 0;
      while (node && begin <= path.size())
        {
          const std::size_t end = std::min(path.find('/', begin), path.size());
          const auto        it  = node->find(path.substr(begin, end - begin));
          node                  = it == node->not_found() ? nullptr : &it->second;
          begin                 = end + 1;
        }
      const std::string doc = node ? node->get("documentation", "") : "";
      // prm::declare_real and friends end the documentation with " [unit]".
      const auto open = doc.rfind(" [");
      if (doc.empty() || doc.back() != ']' || open == std::string::npos)
        return "";
      return doc.substr(open + 2, doc.size() - open - 3);
    }

    // ------------------------------------------------------------------
    int
    run_ballistic_limit(const StudyOptions &o, const BallisticLimitOptions &b, std::ostream &out)
    {
      check_single_process();
      StudyContext context(o, out);
      // The ends must be valid velocities of the case (and the search
      // options consistent) before anything runs.
      std::vector<SearchJob> searches;
      searches.emplace_back(context.study_folder("-ballistic-limit"), "", o.overrides, b);
      check_striker_enabled(context, o.overrides);
      for (const auto &[v, option] : {std::pair{b.v_min, "--min"}, std::pair{b.v_max, "--max"}})
        try
          {
            context.used_parameters(searches[0].spec(v).overrides);
          }
        catch (const InputError &e)
          {
            throw InputError(std::string(option) + " = " + num(v) +
                             " m/s is not a velocity the case allows: " + e.what());
          }

      out << "ballistic-limit search of " << o.case_file << " between " << b.v_min << " and "
          << b.v_max << " m/s, tolerance " << b.tol << " m/s, criterion " << to_string(b.criterion)
          << ", " << context.n_jobs() << " job(s); runs in " << searches[0].folder << std::endl;
      run_searches(searches, b, context);
      std::string message;
      const int   code = search_exit_code(searches[0], b, message);
      if (code == exit_bad_input)
        throw InputError(message);
      if (code == exit_numerical_fault)
        throw NumericalFault(message);
      out << message << std::endl;
      return code;
    }

    // ------------------------------------------------------------------
    int
    run_sweep(const StudyOptions                                                  &o,
              const std::vector<std::pair<std::string, std::vector<std::string>>> &vary_in,
              const BallisticLimitOptions                                         *ballistic,
              std::ostream                                                        &out)
    {
      check_single_process();
      HYBEAM_CHECK_INPUT(!vary_in.empty(),
                         "hybeam sweep: give at least one --vary section/entry=v1,v2,...");
      // Resolve the keys; no key twice; not the velocity in a velocity search.
      std::vector<std::pair<std::string, std::vector<std::string>>> vary;
      std::vector<std::string> given_keys, units; // as the user wrote them; SI units
      for (const auto &[key, values] : vary_in)
        {
          const std::string path = resolve_parameter_path(key, "--vary");
          for (const auto &v : vary)
            HYBEAM_CHECK_INPUT(v.first != path, "--vary '", key, "': ", path,
                               " is varied twice; give all its values in one --vary.");
          HYBEAM_CHECK_INPUT(!(ballistic && path == "striker/velocity"), "--vary '", key,
                             "': with --ballistic-limit the search itself varies "
                             "striker/velocity; vary something else.");
          HYBEAM_CHECK_INPUT(!values.empty(), "--vary '", key, "' gives no values.");
          vary.emplace_back(path, values);
          given_keys.push_back(key);
          units.push_back(parameter_unit(path));
        }
      StudyContext      context(o, out);
      const std::string root = context.study_folder("-sweep");

      // Short column names: the entry name unless two keys share it.
      std::vector<std::string> columns;
      for (const auto &[path, values] : vary)
        {
          const std::string entry = path.substr(path.rfind('/') + 1);
          bool              clash = false;
          for (const auto &[p2, v2] : vary)
            clash = clash || (p2 != path && p2.substr(p2.rfind('/') + 1) == entry);
          columns.push_back(clash ? path : entry);
        }

      // The cross product, first key slowest.
      struct SweepPoint
      {
        std::vector<std::string> values;
        std::vector<std::string> overrides;
        std::string              name;
        std::string              text; ///< "notch/depth = 0.002 m, ..." (progress lines)
      };
      std::vector<SweepPoint> points(1);
      for (const auto &[path, values] : vary)
        {
          std::vector<SweepPoint> next;
          for (const auto &p : points)
            for (const auto &v : values)
              {
                SweepPoint q = p;
                q.values.push_back(v);
                q.overrides.push_back(path + "=" + v);
                next.push_back(q);
              }
          points = next;
        }
      std::set<std::string> names;
      for (std::size_t i = 0; i < points.size(); ++i)
        {
          std::string n;
          for (std::size_t k = 0; k < vary.size(); ++k)
            {
              n += (k ? "_" : "") + safe(columns[k]) + "=" + safe(points[i].values[k]);
              points[i].text += (k ? ", " : "") + given_keys[k] + " = " + points[i].values[k] +
                                (units[k].empty() ? "" : " " + units[k]);
            }
          if (names.count(n))
            n += "_p" + std::to_string(i);
          names.insert(n);
          points[i].name               = n;
          std::vector<std::string> all = o.overrides;
          all.insert(all.end(), points[i].overrides.begin(), points[i].overrides.end());
          points[i].overrides = all;
          // Every point must be a valid case before anything runs.
          try
            {
              if (ballistic)
                for (const double v : {ballistic->v_min, ballistic->v_max})
                  {
                    SearchJob probe(root, "", all, *ballistic);
                    context.used_parameters(probe.spec(v).overrides);
                  }
              else
                context.used_parameters(all);
            }
          catch (const InputError &e)
            {
              throw InputError("sweep point " + n + ": " + e.what());
            }
        }
      out << "sweep of " << o.case_file << ": " << points.size() << " point(s)"
          << (ballistic ? ", a ballistic-limit search each" : "") << ", " << context.n_jobs()
          << " job(s); results in " << root << std::endl;

      // The table, one row per point: the varied values, then the search
      // result or the run's figures (sweep.csv and sweep.h5 alike).
      using Kind = TableColumn::Kind;
      std::vector<TableColumn> t;
      t.push_back({"point", "", "the point's folder name below the sweep folder", Kind::text, {}});
      for (const auto &p : points)
        t[0].cells.push_back(p.name);
      for (std::size_t k = 0; k < vary.size(); ++k)
        {
          std::vector<std::string> cells;
          for (const auto &p : points)
            cells.push_back(p.values[k]);
          // The CSV names the column by the path alone; its unit is in the HDF5 file.
          t.push_back(
            {vary[k].first, "", "case parameter " + vary[k].first, kind_of(cells), cells});
        }
      const std::size_t n_varied = t.size();
      const auto        add      = [&](const std::string &name, const std::string &unit,
                           const std::string &description, const Kind kind) {
        t.push_back({name, unit, description, kind, {}});
      };
      int         worst = exit_ok;
      std::string messages;
      if (ballistic)
        {
          std::vector<SearchJob> searches;
          for (const auto &p : points)
            searches.emplace_back((fs::path(root) / p.name).string(), p.name + "/", p.overrides,
                                  *ballistic, p.text);
          for (const auto &p : points)
            check_striker_enabled(context, p.overrides);
          run_searches(searches, *ballistic, context);
          add("state", "", "the search's end state", Kind::text);
          add("v_low", "m/s", "highest velocity at which the beam holds", Kind::number);
          add("v_high", "m/s", "lowest velocity at which the beam fails", Kind::number);
          add("critical_velocity", "m/s", "midpoint of the bracket", Kind::number);
          add("runs", "", "runs of the search", Kind::integer);
          add("message", "", "the search's result line", Kind::text);
          for (std::size_t i = 0; i < points.size(); ++i)
            {
              const auto &s = searches[i];
              std::string message;
              const int   code = search_exit_code(s, *ballistic, message);
              const bool  ok   = s.search.state() == BracketSearch::State::converged;
              const std::vector<std::string> row = {BracketSearch::to_string(s.search.state()),
                                                    ok ? num(s.search.low()) : "",
                                                    ok ? num(s.search.high()) : "",
                                                    ok ? num(s.search.critical()) : "",
                                                    std::to_string(s.runs.size()),
                                                    message};
              for (std::size_t c = 0; c < row.size(); ++c)
                t[n_varied + c].cells.push_back(row[c]);
              out << message << std::endl;
              if (code != exit_ok)
                messages += (messages.empty() ? "" : " ") + message;
              worst = std::max(worst, code);
            }
        }
      else
        {
          std::vector<RunSpec> specs;
          for (const auto &p : points)
            specs.push_back({root, p.name, p.overrides, p.text});
          // A point that fails (through crack or perforation) is decided; one
          // that does not is continued until its impact finishes.
          const auto records =
            context.continue_unfinished(context.run(specs), [](const RunRecord &r) {
              return outcome_of(*r.summary, Criterion::through_crack, r.spec.folder()).fails ||
                     outcome_of(*r.summary, Criterion::perforation, r.spec.folder()).fails;
            });
          add("run", "", "the run's status: completed, or its exit code and message", Kind::text);
          add("failure_mode", "", "summary.json failure_mode ([interim]: by the interim rule)",
              Kind::text);
          add("through_crack", "", "true/false (CSV), 1/0 (HDF5); empty/-1: unknown",
              Kind::integer);
          add("perforation", "", "true/false (CSV), 1/0 (HDF5); empty/-1: unknown", Kind::integer);
          add("crack_length", "m", "from summary.json", Kind::number);
          for (const auto &c : summary_figure_columns())
            t.push_back(c);
          add("energy_balance_error", "", "summary.json energy/balance_error", Kind::number);
          for (const auto &c : impact_columns())
            t.push_back(c);
          add("wall_time", "s", "wall time of the run", Kind::number);
          add("folder", "", "the run folder", Kind::text);
          for (std::size_t i = 0; i < points.size(); ++i)
            {
              const RunRecord &r     = records[i];
              const Summary    empty = Summary::parse("{}", "empty");
              const Summary   &sm    = r.summary ? *r.summary : empty;
              std::string      mode  = sm.text("failure_mode"), through, perf;
              double           crack = sm.number("crack_length");
              if (r.completed())
                {
                  const Outcome ot = outcome_of(sm, Criterion::through_crack, r.spec.folder());
                  const Outcome op = outcome_of(sm, Criterion::perforation, r.spec.folder());
                  mode             = ot.failure_mode + (ot.interim && ot.known ? " [interim]" : "");
                  through          = !ot.known ? "" : ot.fails ? "true" : "false";
                  perf             = !op.known ? "" : op.fails ? "true" : "false";
                  crack            = ot.crack_length;
                }
              std::vector<std::string> row = {r.describe(), mode, through, perf, num(crack)};
              for (const auto &x : summary_figures(sm))
                row.push_back(x);
              row.push_back(num(sm.number("energy/balance_error")));
              for (const auto &x : impact_cells(r))
                row.push_back(x);
              for (const auto &x : {num(r.wall_time), r.spec.folder()})
                row.push_back(x);
              for (std::size_t c = 0; c < row.size(); ++c)
                t[n_varied + c].cells.push_back(row[c]);
              if (r.unfinished)
                {
                  worst = std::max(worst, static_cast<int>(exit_bad_input));
                  messages += (messages.empty() ? "" : " ") + points[i].name +
                              ": did not fail, but its impact had not finished at t = " +
                              short_num(sm.number("time")) + " s, the maximum end time (" +
                              sm.text("impact/reason") + "); raise --max-end-time (default " +
                              short_num(default_max_end_time_factor) + " x run/end time).";
                }
              if (!r.completed())
                {
                  const int code =
                    (r.exit_code >= 1 && r.exit_code <= 4) ? r.exit_code : exit_internal_error;
                  worst = std::max(worst, code);
                  messages +=
                    (messages.empty() ? "" : " ") + points[i].name + ": " + r.describe() + ".";
                }
            }
        }
      for (auto &c : t)
        if (c.cells.size() < points.size())
          c.cells.resize(points.size());
      fs::create_directories(root);
      const std::string table = (fs::path(root) / "sweep.csv").string();
      write_file_atomically(table, csv_table(t));
      // HDF5: the varied parameters with their units, true/false as 1/0.
      for (std::size_t k = 1; k < n_varied; ++k)
        t[k].unit = units[k - 1];
      for (auto &c : t)
        if (c.name == "through_crack" || c.name == "perforation" || c.name == "impact_finished")
          for (auto &cell : c.cells)
            cell = cell == "true" ? "1" : cell == "false" ? "0" : "";
      Hdf5Table h5 = hdf5_table(t, context);
      h5.set_attribute("kind", std::string(ballistic ? "ballistic-limit sweep" : "sweep"));
      std::string varied;
      for (const auto &v : vary)
        varied += (varied.empty() ? "" : ", ") + v.first;
      h5.set_attribute("varied", varied);
      if (ballistic)
        {
          h5.set_attribute("criterion", to_string(ballistic->criterion));
          h5.set_attribute("tolerance", ballistic->tol);
          h5.set_attribute("tolerance_unit", std::string("m/s"));
        }
      const std::string h5_file = (fs::path(root) / "sweep.h5").string();
      h5.write(h5_file);
      out << "wrote " << table << " and " << h5_file << std::endl;
      std::vector<std::string> keys;
      for (const auto &v : vary)
        keys.push_back(v.first);
      const std::vector<std::string> plot_args = {"sweep",
                                                  table,
                                                  root,
                                                  "--params",
                                                  join(keys, ","),
                                                  "--quantity",
                                                  ballistic ? "critical_velocity" :
                                                              "final_midspan_deflection"};
      context.plot(plot_args, (fs::path(root) / "plots_output.txt").string());
      if (worst == exit_bad_input)
        throw InputError("sweep finished, but not every point has a result: " + messages);
      if (worst == exit_numerical_fault)
        throw NumericalFault("sweep finished, but not every point has a result: " + messages);
      if (worst != exit_ok)
        out << "hybeam sweep: not every point has a result: " << messages << std::endl;
      return worst;
    }

    // ------------------------------------------------------------------
    int
    run_compare(const StudyOptions &o, const std::vector<std::string> &modes, std::ostream &out)
    {
      check_single_process();
      HYBEAM_CHECK_INPUT(!modes.empty(), "--modes: give at least one of fem, sph, hybrid.");
      std::set<std::string> seen;
      for (const auto &m : modes)
        {
          HYBEAM_CHECK_INPUT(m == "fem" || m == "sph" || m == "hybrid", "--modes: '", m,
                             "' is not a mode; allowed: fem, sph, hybrid (comma separated).");
          HYBEAM_CHECK_INPUT(seen.insert(m).second, "--modes: '", m, "' is given twice.");
        }
      StudyContext             context(o, out);
      const std::string        root = context.study_folder("-compare");
      std::vector<RunSpec>     specs;
      std::vector<ModeFailure> failure;
      for (const auto &m : modes)
        {
          RunSpec s{root, m, o.overrides, "mode = " + m};
          s.overrides.push_back("mode=" + m);
          context.used_parameters(s.overrides); // each mode's case must be valid
          // Every mode runs so that it can fail: an FEM-only run fails only
          // by erosion, which a case may switch off for the hybrid's far
          // field. It is switched on unless --set fem/erosion=... says.
          std::string note;
          if (m == "fem" && !set_on_command_line(o.overrides, "fem/erosion") &&
              mode_failure(context, m, s.overrides, "").erosion == "off")
            {
              s.overrides.push_back("fem/erosion=true");
              note = "fem/erosion = true for this comparison (the case has false; --set "
                     "fem/erosion=false keeps it off)";
            }
          failure.push_back(mode_failure(context, m, s.overrides, note));
          specs.push_back(s);
        }
      out << "compare " << o.case_file << " in mode(s) " << join(modes, ", ") << ", "
          << context.n_jobs() << " job(s); runs in " << root << std::endl;
      for (std::size_t i = 0; i < modes.size(); ++i)
        out << modes[i] << ": " << (failure[i].can_fail ? "can fail" : "cannot fail")
            << " (FE erosion " << failure[i].erosion << ", spring breaking " << failure[i].springs
            << ")" << (failure[i].note.empty() ? "" : ": " + failure[i].note) << std::endl;
      const auto records = context.run(specs);

      std::ostringstream md;
      md << "# " << context.case_name() << ": comparison of modes\n\n"
         << "Case `" << o.case_file << "`"
         << (o.overrides.empty() ? std::string() :
                                   ", overrides `" + join(o.overrides, "`, `") + "`")
         << ". Each mode ran in `" << root << "/<mode>/`; the numbers are those of its "
         << "`summary.json` (SI units, 6 significant digits).\n\n"
         << "| mode | status | wall time [s] | steps | final midspan deflection [m] | "
            "peak contact force [N] | max plastic strain [-] | failure mode | "
            "energy balance error [-] | FE erosion | spring breaking | can fail | "
            "impact finished |\n"
         << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
      std::vector<std::string> plot_args = {"compare", root};
      int                      worst     = exit_ok;
      std::ostringstream       csv;
      Json                     json_modes = Json::array();
      csv << csv_line({"mode", "status", "exit_code", "can_fail", "fe_erosion", "spring_breaking",
                       "failure_switches", "failure_mode", "through_crack", "perforation",
                       "impact_finished", "final_midspan_deflection [m]", "peak_contact_force [N]",
                       "max_plastic_strain", "energy_balance_error", "wall_time [s]", "folder"});
      for (std::size_t i = 0; i < records.size(); ++i)
        {
          const RunRecord   &r      = records[i];
          const ModeFailure &f      = failure[i];
          const std::string  mode   = r.spec.name;
          std::string        status = r.describe();
          for (auto &c : status)
            if (c == '|' || c == '\n')
              c = ' ';
          const std::string switches =
            " | " + f.erosion + " | " + f.springs + " | " + (f.can_fail ? "yes" : "no") + " | ";
          const Summary  empty = Summary::parse("{}", "empty");
          const Summary &s     = r.summary ? *r.summary : empty;
          Outcome        ot;
          if (r.completed())
            ot = outcome_of(s, Criterion::through_crack, r.spec.folder());
          const Outcome op =
            r.completed() ? outcome_of(s, Criterion::perforation, r.spec.folder()) : Outcome();
          const bool known = r.completed() && ot.known;
          csv << csv_line(
            {mode, r.describe(), std::to_string(r.exit_code), f.can_fail ? "true" : "false",
             f.erosion, f.springs, f.note, r.completed() ? ot.failure_mode : "",
             known ? (ot.fails ? "true" : "false") : "", known ? (op.fails ? "true" : "false") : "",
             s.text("impact/finished"), num(s.number("final_midspan_deflection")),
             num(s.number("peak_contact_force")), num(s.number("max_plastic_strain")),
             num(s.number("energy/balance_error")), num(s.number("wall_time")), r.spec.folder()});
          json_modes.push_back(
            {{"mode", mode},
             {"status", r.describe()},
             {"exit_code", r.exit_code},
             {"can_fail", f.can_fail},
             {"fe_erosion", f.erosion},
             {"spring_breaking", f.springs},
             {"failure_switches", f.note},
             {"failure_mode", r.completed() ? Json(ot.failure_mode) : Json(nullptr)},
             {"through_crack", known ? Json(ot.fails) : Json(nullptr)},
             {"perforation", known ? Json(op.fails) : Json(nullptr)},
             {"impact_finished",
              s.boolean("impact/finished") ? Json(*s.boolean("impact/finished")) : Json(nullptr)},
             {"final_midspan_deflection", json_number(s.number("final_midspan_deflection"))},
             {"peak_contact_force", json_number(s.number("peak_contact_force"))},
             {"max_plastic_strain", json_number(s.number("max_plastic_strain"))},
             {"energy_balance_error", json_number(s.number("energy/balance_error"))},
             {"wall_time", json_number(s.number("wall_time"))},
             {"folder", r.spec.folder()}});
          if (!r.completed())
            {
              md << "| " << mode << " | failed: " << status << " | - | - | - | - | - | - | -"
                 << switches << "- |\n";
              worst = std::max(worst, (r.exit_code >= 1 && r.exit_code <= 4) ? r.exit_code :
                                                                               exit_internal_error);
              continue;
            }
          md << "| " << mode << " | " << status << " | " << short_num(s.number("wall_time"))
             << " | " << short_num(s.number("steps")) << " | "
             << short_num(s.number("final_midspan_deflection")) << " | "
             << short_num(s.number("peak_contact_force")) << " | "
             << short_num(s.number("max_plastic_strain")) << " | " << ot.failure_mode
             << (ot.interim && ot.known ? " (interim rule)" : "") << " | "
             << short_num(s.number("energy/balance_error")) << switches
             << (s.boolean("impact/finished") ? (*s.boolean("impact/finished") ? "yes" : "no") :
                                                "-")
             << " |\n";
          plot_args.push_back(mode + "=" + r.spec.folder());
        }
      md << "\nThe failure mode comes from the failure classifier (docs/studies.md); "
            "\"(interim rule)\" marks a summary without the classifier's keys, judged from "
            "the eroded region. \"can fail\" says whether the mode's run could fail at all: "
            "by FE erosion (fem/erosion) where it has an FE part, by spring breaking "
            "(sph/neighbours = pseudo-spring) where it has an SPH part. compare switches FE "
            "erosion on in the FEM-only run unless --set fem/erosion=... is given. \"impact "
            "finished\": summary.json impact/finished.\n";
      bool any_note = false;
      for (std::size_t i = 0; i < failure.size(); ++i)
        if (!failure[i].note.empty())
          {
            md << (any_note ? "" : "\n") << "- " << modes[i] << ": " << failure[i].note << "\n";
            any_note = true;
          }
      const bool any_completed = plot_args.size() > 2;
      bool       plotted       = false;
      if (any_completed)
        plotted = context.plot(plot_args, (fs::path(root) / "plots_output.txt").string());
      md << "\n## Histories\n\n";
      if (plotted)
        for (const auto &[file, what] : std::vector<std::pair<std::string, std::string>>{
               {"compare_deflection.png", "Midspan deflection"},
               {"compare_striker_velocity.png", "Striker velocity"},
               {"compare_contact_force.png", "Contact force"},
               {"compare_energies.png", "Energies"}})
          md << "### " << what << "\n\n![" << what << "](" << file << ")\n\n";
      else
        md << "Plots skipped (no completed run, no python3 with matplotlib, or no plot script "
              "beside the hybeam executable: the command's output says which); the histories "
              "are in each run's history.csv.\n";
      fs::create_directories(root);
      const std::string report = (fs::path(root) / "report.md").string();
      write_file_atomically(report, md.str());
      write_file_atomically((fs::path(root) / "compare.csv").string(), csv.str());
      write_json_atomically((fs::path(root) / "compare.json").string(),
                            Json{{"case", o.case_file}, {"modes", json_modes}});
      out << "wrote " << report << ", compare.csv, compare.json" << std::endl;
      if (worst != exit_ok)
        out << "hybeam compare: not every mode completed; the report shows which and why"
            << std::endl;
      return worst;
    }
  } // namespace studies
} // namespace hybeam
