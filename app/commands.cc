#include <deal.II/base/revision.h>

#include <deal.II/base/config.h>
#include <deal.II/base/parameter_handler.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/material_driver.h>
#include <hybeam/core/parameters.h>
#include <hybeam/core/version.h>
#include <hybeam/coupling/case.h>
#include <hybeam/studies/studies.h>

#include "arguments.h"
#include "commands.h"

#include <cmath>
#include <iostream>
#include <sstream>

namespace hybeam
{
  namespace app
  {
    namespace
    {
      const std::vector<Arguments::OptionSpec> run_options = {
        {"--output", true},  {"--set", true, true}, {"--overwrite", false},
        {"--restart", true}, {"--quiet", false},    {"--timings", false}};

      int
      command_run(const std::vector<std::string> &args)
      {
        const Arguments a(args, run_options, "hybeam run");
        HYBEAM_CHECK_INPUT(a.positional().size() == 1,
                           "hybeam run: give exactly one case file (found ", a.positional().size(),
                           "). Usage: hybeam CASE.prm [--output DIR] [--set "
                           "KEY=VALUE ...]; hybeam run --help says more.");
        RunOptions o;
        o.output_root    = a.value("--output", "output");
        o.overrides      = a.values("--set");
        o.overwrite      = a.has("--overwrite");
        o.quiet          = a.has("--quiet");
        o.timings        = a.has("--timings");
        o.restart_folder = a.value("--restart");
        return run_case(a.positional()[0], o);
      }

      int
      command_check(const std::vector<std::string> &args)
      {
        const Arguments a(args, {{"--set", true, true}}, "hybeam check");
        HYBEAM_CHECK_INPUT(a.positional().size() == 1, "hybeam check: give exactly one case file.");
        dealii::ParameterHandler prm;
        declare_case_parameters(prm);
        read_and_check_case(prm, a.positional()[0], a.values("--set"));
        const std::string built = check_case_setup(prm, a.positional()[0]);
        std::cout << built << a.positional()[0] << ": ok" << std::endl;
        return exit_ok;
      }

      int
      command_material(const std::vector<std::string> &args)
      {
        return run_material_command(args, &declare_case_parameters, std::cout);
      }

      int
      command_print_parameters(const std::vector<std::string> &args)
      {
        HYBEAM_CHECK_INPUT(args.size() == 1, "--print-parameters: give one output file name "
                                             "ending in .prm or .json.");
        const std::string &file = args[0];
        const bool ok_ext = (file.size() > 4 && file.compare(file.size() - 4, 4, ".prm") == 0) ||
                            (file.size() > 5 && file.compare(file.size() - 5, 5, ".json") == 0);
        HYBEAM_CHECK_INPUT(ok_ext, "--print-parameters '", file,
                           "': the file name must end in .prm or .json.");
        dealii::ParameterHandler prm;
        declare_case_parameters(prm);
        prm::print_parameters(prm, file);
        std::cout << "wrote every parameter with its default and documentation to " << file
                  << std::endl;
        return exit_ok;
      }

      // ---- studies -------------------------------------------------------
      const std::vector<Arguments::OptionSpec> study_options = {{"--jobs", true},
                                                                {"--output", true},
                                                                {"--set", true, true},
                                                                {"--rerun", false}};

      std::vector<Arguments::OptionSpec>
      with_study_options(std::vector<Arguments::OptionSpec> specs)
      {
        specs.insert(specs.end(), study_options.begin(), study_options.end());
        return specs;
      }

      studies::StudyOptions
      study_options_from(const Arguments &a, const std::string &command)
      {
        HYBEAM_CHECK_INPUT(a.positional().size() == 1, command,
                           ": give exactly one case file (found ", a.positional().size(), "). See ",
                           command, " --help.");
        studies::StudyOptions o;
        o.case_file   = a.positional()[0];
        o.overrides   = a.values("--set");
        o.output_root = a.value("--output", "output");
        o.rerun       = a.has("--rerun");
        if (a.has("--jobs"))
          {
            const double j = a.number("--jobs", 0.);
            HYBEAM_CHECK_INPUT(j >= 1 && j <= 1024 && j == std::floor(j), command, ": --jobs = '",
                               a.value("--jobs"),
                               "' is not allowed; give a whole number from 1 to 1024.");
            o.jobs = static_cast<unsigned int>(j);
          }
        return o;
      }

      // --max-end-time T [s]: 0 (absent) means the default, 4 x run/end time.
      double
      max_end_time_from(const Arguments &a, const std::string &command)
      {
        if (!a.has("--max-end-time"))
          return 0.;
        const double t = a.number("--max-end-time", 0.);
        HYBEAM_CHECK_INPUT(t > 0 && std::isfinite(t), command, ": --max-end-time = '",
                           a.value("--max-end-time"),
                           "' is not allowed; give a time in seconds > 0 (at least run/end "
                           "time).");
        return t;
      }

      studies::BallisticLimitOptions
      ballistic_options_from(const Arguments &a, const std::string &command)
      {
        for (const char *opt : {"--min", "--max", "--tol"})
          HYBEAM_CHECK_INPUT(a.has(opt), command, ": ", opt,
                             " V is required (m/s). Usage: --min V --max V --tol V");
        studies::BallisticLimitOptions b;
        b.v_min = a.number("--min", 0.);
        b.v_max = a.number("--max", 0.);
        b.tol   = a.number("--tol", 0.);
        HYBEAM_CHECK_INPUT(b.v_min >= 0, command, ": --min = ", a.value("--min"),
                           " m/s is not allowed; the velocity is a speed, >= 0.");
        HYBEAM_CHECK_INPUT(b.v_min < b.v_max, command, ": --min = ", a.value("--min"),
                           " m/s is not below --max = ", a.value("--max"),
                           " m/s; allowed: --min < --max.");
        HYBEAM_CHECK_INPUT(b.tol > 0, command, ": --tol = ", a.value("--tol"),
                           " m/s is not allowed; it must be > 0.");
        b.criterion = studies::criterion_from_string(a.value("--criterion", "through-crack"));
        return b;
      }

      int
      command_ballistic_limit(const std::vector<std::string> &args)
      {
        const std::string name = "hybeam ballistic-limit";
        const Arguments   a(args,
                            with_study_options({{"--min", true},
                                                {"--max", true},
                                                {"--tol", true},
                                                {"--criterion", true},
                                                {"--max-end-time", true}}),
                            name);
        auto              o = study_options_from(a, name);
        o.max_end_time      = max_end_time_from(a, name);
        const auto b        = ballistic_options_from(a, name);
        return studies::run_ballistic_limit(o, b, std::cout);
      }

      int
      command_sweep(const std::vector<std::string> &args)
      {
        const std::string name = "hybeam sweep";
        const Arguments   a(args,
                            with_study_options({{"--vary", true, true},
                                                {"--ballistic-limit", false},
                                                {"--min", true},
                                                {"--max", true},
                                                {"--tol", true},
                                                {"--criterion", true},
                                                {"--max-end-time", true}}),
                            name);
        auto              o = study_options_from(a, name);
        o.max_end_time      = max_end_time_from(a, name);
        std::vector<std::pair<std::string, std::vector<std::string>>> vary;
        for (const auto &text : a.values("--vary"))
          {
            const auto eq = text.find('=');
            HYBEAM_CHECK_INPUT(eq != std::string::npos && eq > 0, name, ": --vary '", text,
                               "' is not of the form section/entry=v1,v2,...");
            std::vector<std::string> values;
            std::string              rest = text.substr(eq + 1) + ",";
            for (std::size_t start = 0, comma; (comma = rest.find(',', start)) != std::string::npos;
                 start             = comma + 1)
              {
                            std::string v = rest.substr(start, comma - start);
                            v.erase(0, v.find_first_not_of(" \t"));
                            v.erase(v.find_last_not_of(" \t") + 1);
                            HYBEAM_CHECK_INPUT(!v.empty(), name, ": --vary '", text,
                                               "' has an empty value; give v1,v2,... without gaps.");
                            values.push_back(v);
              }
            vary.emplace_back(text.substr(0, eq), values);
          }
        HYBEAM_CHECK_INPUT(!vary.empty(), name,
                           ": give at least one --vary section/entry=v1,v2,...");
        if (!a.has("--ballistic-limit"))
          {
            for (const char *opt : {"--min", "--max", "--tol", "--criterion"})
              HYBEAM_CHECK_INPUT(!a.has(opt), name, ": ", opt,
                                 " belongs to a ballistic-limit search; add --ballistic-limit.");
            return studies::run_sweep(o, vary, nullptr, std::cout);
          }
        const auto b = ballistic_options_from(a, name);
        return studies::run_sweep(o, vary, &b, std::cout);
      }

      int
      command_compare(const std::vector<std::string> &args)
      {
        const std::string        name = "hybeam compare";
        const Arguments          a(args, with_study_options({{"--modes", true}}), name);
        const auto               o = study_options_from(a, name);
        std::vector<std::string> modes;
        std::string              list = a.value("--modes", "fem,sph,hybrid") + ",";
        for (std::size_t start = 0, comma; (comma = list.find(',', start)) != std::string::npos;
             start             = comma + 1)
          {
                        std::string m = list.substr(start, comma - start);
                        m.erase(0, m.find_first_not_of(" \t"));
                        m.erase(m.find_last_not_of(" \t") + 1);
                        HYBEAM_CHECK_INPUT(!m.empty(), name, ": --modes '", a.value("--modes"),
                                           "' has an empty entry; allowed: fem, sph, hybrid, comma separated.");
                        modes.push_back(m);
          }
        return studies::run_compare(o, modes, std::cout);
      }
    } // namespace

    namespace
    {
      // Option lines shared by several help pages.
      const std::pair<std::string, std::string> set_option = {
        "--set KEY=VALUE",
        "override a case entry (repeatable). KEY is the entry's full path "
        "section/subsection/entry (geometry/notch/depth, \"run/end time\"), or a unique ending "
        "of it in whole components (notch/depth); an unknown key is refused naming the closest "
        "entries. hybeam --print-parameters FILE.prm lists every entry"};
      const std::pair<std::string, std::string> output_option = {
        "--output DIR", "folder below which the results go (default: output)"};
      const std::pair<std::string, std::string> jobs_option = {
        "--jobs N",
        "runs at a time, 1 to 1024 (default: the number of cores); each run gets cores / N "
        "threads"};
      const std::pair<std::string, std::string> rerun_option = {
        "--rerun", "run every case again, ignoring completed runs in the folders"};
      const std::pair<std::string, std::string> help_option = {"--help, -h", "this page"};
      const std::vector<std::pair<std::string, std::string>> search_options = {
        {"--min V", "lowest striker velocity [m/s], where the beam must hold (required)"},
        {"--max V", "highest striker velocity [m/s], where the beam must fail (required)"},
        {"--tol V", "the search stops when the bracket is at most V wide [m/s] (required)"},
        {"--criterion C",
         "through-crack (default: a crack through the thickness) or perforation (the striker "
         "passes the beam)"},
        {"--max-end-time T",
         "a run that holds with its impact not finished is continued up to this end time [s] "
         "(default: 4 x run/end time); docs/studies.md, \"When an impact is finished\""}};

      std::vector<std::pair<std::string, std::string>>
      join_options(std::vector<std::pair<std::string, std::string>>        a,
                   const std::vector<std::pair<std::string, std::string>> &b)
      {
        a.insert(a.end(), b.begin(), b.end());
        return a;
      }
    } // namespace

    const std::vector<Command> &
    commands()
    {
      static const std::vector<Command> table = {
        {"run",
         "hybeam [run] CASE.prm [--output DIR] [--set KEY=VALUE ...] [--overwrite] "
         "[--restart RUN_FOLDER] [--quiet] [--timings]",
         "run a case (the default when the first argument is a file)",
         &command_run,
         "Runs the case from t = 0 to run/end time in DIR/<name>/, where <name> is run/name, or "
         "the case file's name followed by -<mode> when --set mode=... gives another mode than "
         "the case file's (notched_beam-fem). The folder gets original.prm, "
         "used_parameters.prm, log.txt, solution.pvd (ParaView), history.csv and history.h5, "
         "summary.json and a checkpoint. A progress line every run/progress interval seconds; "
         "the last line names the failure mode and the broken springs or eroded cells. A "
         "run/end time shorter than run/output interval makes the interval the end time (a "
         "note in the log).",
         {output_option,
          set_option,
          {"--overwrite", "replace the results of an earlier run in the folder (only the files "
                          "HyBeam wrote there, listed in its .hybeam-files, are removed)"},
          {"--restart RUN_FOLDER",
           "continue the run in RUN_FOLDER from its checkpoint (same MPI ranks, same physics: "
           "only the end time, the output, history, checkpoint and progress intervals, run/name "
           "and the thread counts may change)"},
          {"--quiet", "nothing on the screen (log.txt gets everything)"},
          {"--timings", "print the wall time of each phase at the end (always in log.txt)"},
          help_option},
         {"hybeam cases/notched_beam/notched_beam.prm",
          "hybeam cases/notched_beam/notched_beam.prm --set mode=fem --set \"run/end "
          "time=2e-4\"",
          "hybeam CASE.prm --restart output/CASE"}},
        {"check",
         "hybeam check CASE.prm [--set KEY=VALUE ...]",
         "read and check a case file without running it",
         &command_check,
         "Reads the case and the overrides, runs every check a run makes and builds the model "
         "(mesh, particles, windows, coupling) without stepping it; prints what was built, the "
         "time step, the number of steps and a wall-time estimate. Writes nothing. Exit 0 when "
         "the case can run, 2 with a message naming the entry and what is allowed otherwise.",
         {set_option, help_option},
         {"hybeam check cases/notched_beam/notched_beam.prm",
          "hybeam check cases/notched_beam/notched_beam.prm --set \"sph/particle "
          "spacing=0.0005\""}},
        {"material",
         "hybeam material CASE.prm --path uniaxial-stress|uniaxial-strain|simple-shear|"
         "triaxiality=X --rate R --to STRAIN [--output FILE.csv] [--stress-state "
         "plane-stress|plane-strain|3d] [--set ...]",
         "drive one material point of the case's material along a strain path (CSV)",
         &command_material,
         "",
         {},
         {}},
        {"ballistic-limit",
         "hybeam ballistic-limit CASE.prm --min V --max V --tol V [--criterion "
         "through-crack|perforation] [--max-end-time T] [--jobs N] [--output DIR] [--set "
         "KEY=VALUE ...] [--rerun]",
         "search the critical striker velocity (m/s) between --min (holds) and --max "
         "(fails) to within --tol, running --jobs cases at once (default: all cores) in "
         "DIR/<case>-ballistic-limit/v_<V>/; completed velocities are not rerun; writes "
         "ballistic_limit.csv/.h5/.json/.png",
         &command_ballistic_limit,
         "Searches the critical striker velocity (striker/velocity): the ends first, then "
         "--jobs velocities a round that split the bracket evenly, until it is at most --tol "
         "wide. Each velocity runs in DIR/<case>-ballistic-limit/v_<V>/; a completed run with "
         "the same parameters is not run again, so a stopped search resumes where it was. A "
         "line per run names its velocity, the runs done and the time left for the search. "
         "Writes ballistic_limit.csv, .h5 (every column with its unit), .json (the result) and "
         ".png. Exit 0 with a bracket, 2 without one (the message says which end to move), 3 "
         "when a run stopped with a numerical fault, 4 when interrupted.",
         join_options(search_options,
                      {jobs_option, output_option, set_option, rerun_option, help_option}),
         {"hybeam ballistic-limit cases/fem_notched_beam/notched_beam.prm --min 10 --max 60 "
          "--tol 2",
          "hybeam ballistic-limit CASE.prm --min 10 --max 60 --tol 2 --criterion perforation "
          "--jobs 4"}},
        {"sweep",
         "hybeam sweep CASE.prm --vary KEY=v1,v2,... [--vary ...] "
         "[--ballistic-limit --min V --max V --tol V [--criterion ...]] [--max-end-time T] "
         "[--jobs N] [--output DIR] [--set KEY=VALUE ...] [--rerun]",
         "run the cross product of the --vary values (KEY as for --set: a full entry path or "
         "a unique ending, e.g. notch/depth), each point in DIR/<case>-sweep/<point>/, "
         "optionally a ballistic-limit search per point; writes sweep.csv, sweep.h5 and plots",
         &command_sweep,
         "Runs the case at every combination of the --vary values (the first key varies "
         "slowest), each point in DIR/<case>-sweep/<point>/ named from its values "
         "(depth=0.002_position=0.04). With --ballistic-limit every point is a ballistic-limit "
         "search. Every point is checked as a case before anything runs. A line per run names "
         "its point (notch/depth = 0.002 m, v = 19.1 m/s), the runs done and the time left for "
         "the sweep. Writes sweep.csv and sweep.h5 (one row per point; in the HDF5 file each "
         "column with its unit) and a plot per varied entry.",
         join_options({{"--vary KEY=v1,v2,...",
                        "values of one entry, comma separated (repeatable, one key each); KEY "
                        "follows the rule of --set"},
                       {"--ballistic-limit", "a ballistic-limit search at each point (needs "
                                             "--min, --max, --tol)"}},
                      join_options(search_options, {jobs_option, output_option, set_option,
                                                    rerun_option, help_option})),
         {"hybeam sweep CASE.prm --vary notch/depth=0.001,0.002,0.003",
          "hybeam sweep CASE.prm --vary notch/depth=0.001,0.002 --vary notch/position=0,0.04 "
          "--ballistic-limit --min 10 --max 60 --tol 2"}},
        {"compare",
         "hybeam compare CASE.prm [--modes fem,sph,hybrid] [--jobs N] [--output DIR] "
         "[--set KEY=VALUE ...] [--rerun]",
         "run the case in each mode and write DIR/<case>-compare/report.md (table from "
         "each summary.json) with plots of deflection, striker velocity, contact force "
         "and energies",
         &command_compare,
         "Runs the case once per mode in DIR/<case>-compare/<mode>/ and writes report.md: each "
         "mode's status, wall time, steps, final midspan deflection, peak contact force, max "
         "plastic strain, failure mode and energy balance error (from its summary.json), and "
         "plots of the histories, one curve a mode. A line per run names its mode, the runs "
         "done and the time left. A mode that fails is in the report with its exit code.",
         {{"--modes LIST", "the modes, comma separated, from fem, sph, hybrid (default: all "
                           "three)"},
          jobs_option,
          output_option,
          set_option,
          rerun_option,
          help_option},
         {"hybeam compare cases/notched_beam/notched_beam.prm --modes fem,hybrid",
          "hybeam compare CASE.prm --set \"run/end time=2e-4\" --jobs 2"}},
      };
      return table;
    }

    namespace
    {
      // @p text as lines of at most @p width characters, each after @p indent.
      std::string
      wrapped(const std::string &text, const std::string &indent, const std::size_t width)
      {
        std::istringstream words(text);
        std::string        word, line, out;
        while (words >> word)
          {
            if (!line.empty() && line.size() + 1 + word.size() > width)
              {
                out += indent + line + "\n";
                line.clear();
              }
            line += (line.empty() ? "" : " ") + word;
          }
        return line.empty() ? out : out + indent + line + "\n";
      }
    } // namespace

    std::string
    command_help(const Command &c)
    {
      std::ostringstream s;
      s << "Usage: " << c.usage << "\n\n"
        << wrapped(c.summary + ".", "", 78) << "\n"
        << wrapped(c.description, "", 78) << "\nOptions:\n";
      for (const auto &[option, text] : c.options)
        s << "  " << option << "\n" << wrapped(text, "      ", 72);
      s << "\nExample" << (c.examples.size() > 1 ? "s" : "") << ":\n";
      for (const auto &e : c.examples)
        s << "  " << e << "\n";
      s << "\nUnits are SI (m, s, kg, Pa). Exit codes: 0 ok, 1 internal error, 2 bad input, 3 "
           "numerical fault, 4 interrupted.\n";
      return s.str();
    }

    namespace
    {
      const Command print_parameters_command = {
        "--print-parameters",
        "hybeam --print-parameters FILE.prm|FILE.json",
        "write every parameter with its default and documentation",
        nullptr,
        "Writes every case entry, with its default value, its allowed values and its "
        "documentation (the unit in brackets), to FILE in the format its extension names. A "
        "case file needs only the entries that differ from the defaults.",
        {help_option},
        {"hybeam --print-parameters all.prm", "hybeam --print-parameters all.json"}};
    } // namespace

    std::string
    version_text()
    {
      std::ostringstream s;
      s << "hybeam " << project_version << " (git " << git_hash << ")\n"
        << "deal.II " << DEAL_II_PACKAGE_VERSION;
      if (std::string(DEAL_II_GIT_SHORTREV).size() > 0)
        s << " (git " << DEAL_II_GIT_SHORTREV << ")";
      s << "\n";
      return s.str();
    }

    std::string
    help_text()
    {
      std::ostringstream s;
      s << "hybeam: impact on metallic beams with pseudo-spring SPH, explicit "
           "finite elements, or both.\n\n"
        << "Usage:\n";
      for (const auto &c : commands())
        s << "  " << c.usage << "\n      " << c.summary << "\n";
      s << "  hybeam --print-parameters FILE.prm|FILE.json\n"
        << "      write every parameter with its default and documentation\n"
        << "  hybeam --help | --version\n\n"
        << "Exit codes: 0 ok, 1 internal error, 2 bad input, 3 numerical fault "
           "(run stopped, last good state written), 4 interrupted (checkpoint "
           "written).\n"
        << "Units are SI throughout (m, s, kg, Pa, K).\n"
        << "Studies (ballistic-limit, sweep, compare): docs/studies.md; a study's exit "
           "code is the worst of its runs' (2 also when a search finds no bracket).\n"
        << "hybeam COMMAND --help (or hybeam help COMMAND) prints the command's options and "
           "examples.\n";
      return s.str();
    }

    int
    dispatch(const std::vector<std::string> &args)
    {
      if (args.empty())
        {
          std::cerr << help_text();
          throw InputError("no arguments given.");
        }
      const std::string &first = args[0];
      if (first == "--help" || first == "-h" || first == "help")
        {
          // `hybeam help COMMAND`: that command's page.
          if (args.size() == 2 && first == "help")
            {
              if (args[1] == "material")
                return command_material({"--help"});
              if (args[1] == "--print-parameters" || args[1] == "print-parameters")
                {
                  std::cout << command_help(print_parameters_command);
                  return exit_ok;
                }
              for (const auto &c : commands())
                if (c.name == args[1])
                  {
                    std::cout << command_help(c);
                    return exit_ok;
                  }
              std::string names;
              for (const auto &c : commands())
                names += c.name + ", ";
              throw InputError("help: there is no command '" + args[1] + "'; allowed: " + names +
                               "--print-parameters.");
            }
          std::cout << help_text();
          return exit_ok;
        }
      if (first == "--version")
        {
          std::cout << version_text();
          return exit_ok;
        }
      const std::vector<std::string> rest(args.begin() + 1, args.end());
      const auto                     asks_help = [&]() {
        for (const auto &a : rest)
          if (a == "--help" || a == "-h")
            return true;
        return false;
      };
      if (first == "--print-parameters")
        {
          if (asks_help())
            {
              std::cout << command_help(print_parameters_command);
              return exit_ok;
            }
          return command_print_parameters(rest);
        }
      for (const auto &c : commands())
        if (c.name == first)
          {
            // `hybeam COMMAND --help`: that command's page; `hybeam
            // material` prints its own.
            if (asks_help() && c.name != "material")
              {
                std::cout << command_help(c);
                return exit_ok;
              }
            return c.run(rest);
          }
      HYBEAM_CHECK_INPUT(first.empty() || first[0] != '-', "unknown option '", first,
                         "'. See hybeam --help.");
      // `hybeam CASE.prm ...` is `hybeam run CASE.prm ...`.
      return command_run(args);
    }
  } // namespace app
} // namespace hybeam
