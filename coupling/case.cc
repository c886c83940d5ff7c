#include <deal.II/base/mpi.h>

#include <hybeam/core/case_settings.h>
#include <hybeam/core/exceptions.h>
#include <hybeam/core/geometry.h>
#include <hybeam/core/initial_velocity.h>
#include <hybeam/core/material.h>
#include <hybeam/core/parameters.h>
#include <hybeam/core/striker.h>
#include <hybeam/coupling/case.h>
#include <hybeam/coupling/model.h>
#include <hybeam/coupling/overlap.h>
#include <hybeam/coupling/simulation.h>
#include <hybeam/fem/fe_solver.h>
#include <hybeam/io/log.h>
#include <hybeam/io/run_folder.h>
#include <hybeam/sph/sph_solver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <sstream>

#include <sys/resource.h>
#include <unistd.h>

namespace hybeam
{
  void
  declare_case_parameters(dealii::ParameterHandler &prm)
  {
    CaseSettings::declare_parameters(prm);
    Geometry::declare_parameters(prm);
    Material::declare_parameters(prm);
    Striker::declare_parameters(prm);
    FESolver<2>::Parameters::declare_parameters(prm);
    SPHSolver<2>::Parameters::declare_parameters(prm);
    HybridParameters::declare_parameters(prm);
    InitialVelocity::declare_parameters(prm);
    OutputParameters::declare_parameters(prm);
    CheckParameters::declare_parameters(prm);
  }

  namespace
  {
    // Counts a run may reach, so that no input can make one that never
    // ends or writes without end (docs/user_guide.md, "Case files").
    constexpr double max_steps        = 1e8;
    constexpr double max_outputs      = 1e5;
    constexpr double max_history_rows = 1e7;

    void
    check_run_length(const CaseSettings &settings, const OutputParameters &output)
    {
      const double T = settings.end_time;
      HYBEAM_CHECK_INPUT(T / settings.output_interval <= max_outputs,
                         "run/output interval = ", settings.output_interval, " s gives ",
                         T / settings.output_interval, " outputs to run/end time = ", T,
                         " s; allowed: at most ", max_outputs, " (an interval of at least ",
                         T / max_outputs, " s).");
      HYBEAM_CHECK_INPUT(output.history_interval == 0. ||
                           T / output.history_interval <= max_history_rows,
                         "output/history interval = ", output.history_interval, " s gives ",
                         T / output.history_interval, " rows to run/end time = ", T,
                         " s; allowed: 0 (end time / 2000) or at most ", max_history_rows,
                         " rows (an interval of at least ", T / max_history_rows, " s).");
      HYBEAM_CHECK_INPUT(T / settings.maximum_time_step <= max_steps,
                         "run/maximum time step = ", settings.maximum_time_step,
                         " s would take at least ", T / settings.maximum_time_step,
                         " steps to run/end time = ", T, " s; allowed: at most ", max_steps,
                         " steps (a maximum step of at least ", T / max_steps, " s).");
    }

    // The memory this process may use, and what sets it: the smallest of
    // the memory available now (MemAvailable in /proc/meminfo), the
    // cgroup's limit (memory.max less memory.current) and the address-space
    // limit (ulimit -v, less the address space of the libraries, threads and
    // MPI: 0.76 GB measured for the smallest case, taken as 1 GB). Falls
    // back to 90% of the physical memory.
    struct MemoryLimit
    {
      double      bytes = 0.;
      std::string source;
    };

    double
    number_in_file(const std::string &file, const std::string &key)
    {
      std::ifstream in(file);
      std::string   line;
      while (std::getline(in, line))
        if (key.empty() || line.rfind(key, 0) == 0)
          {
            const std::string rest = line.substr(key.size());
            char             *end  = nullptr;
            const double      x    = std::strtod(rest.c_str(), &end);
            return end != rest.c_str() ? x : -1.;
          }
      return -1.;
    }

    MemoryLimit
    memory_limit()
    {
      MemoryLimit m;
      m.bytes  = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE)) * 0.9;
      m.source = "90% of this machine's memory";
      if (const double kb = number_in_file("/proc/meminfo", "MemAvailable:"); kb > 0.)
        {
          m.bytes  = kb * 1024.;
          m.source = "the memory available now, MemAvailable in /proc/meminfo";
        }
      const double max = number_in_file("/sys/fs/cgroup/memory.max", "");
      const double now = number_in_file("/sys/fs/cgroup/memory.current", "");
      if (max > 0. && now >= 0. && max - now < m.bytes)
        {
          m.bytes  = max - now;
          m.source = "the memory left below the cgroup's limit, /sys/fs/cgroup/memory.max";
        }
      rlimit limit{};
      if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
          double(limit.rlim_cur) - 1e9 < m.bytes)
        {
          m.bytes  = std::max(0., double(limit.rlim_cur) - 1e9);
          m.source = "the address-space limit, ulimit -v, less 1 GB for the libraries";
        }
      return m;
    }

    // Memory a run needs, estimated before anything is built: particles
    // and FE cells counted from the geometry, times the bytes each takes
    // (measured with the Release build: 5 kB a particle in 2D, 16 kB a Q2
    // cell in 2D; 3D and other degrees scaled by their points and springs).
    struct MemoryEstimate
    {
      double bytes     = 0.;
      double particles = 0.;
      double cells     = 0.;
    };

    MemoryEstimate
    estimate_memory(const CaseSettings             &settings,
                    const Geometry                 &geometry,
                    const FESolver<2>::Parameters  &fe,
                    const SPHSolver<2>::Parameters &sph,
                    const std::vector<Window>      &windows)
    {
      const unsigned int dim    = settings.dimension;
      const double       length = geometry.x_max() - geometry.x_min();
      const double       H      = geometry.height();
      const double       depth  = dim == 3 ? geometry.breadth : 1.;
      const auto         count  = [&](const double l, const double size) {
        return (l / size) * (H / size) * (dim == 3 ? depth / size : 1.);
      };
      MemoryEstimate e;
      if (settings.mode == Mode::sph)
        e.particles = count(length, sph.dx) * 1.1; // walls of the clamps
      else if (settings.mode == Mode::hybrid)
        for (const auto &w : windows)
          e.particles += count(w.x1 - w.x0, sph.dx);
      if (settings.mode != Mode::sph)
        {
          const double hy    = H / fe.mesh.elements_through_thickness;
          const double fine  = fe.mesh.fine_element_size > 0. ? fe.mesh.fine_element_size : hy;
          const double along = length / std::min(fine, hy);
          // The mesh builder's own limit (fem/mesh.cc), said before the
          // memory it would take.
          HYBEAM_CHECK_INPUT(along < 1e6, "the FE mesh would need about ", along,
                             " elements along the beam (length ", length, " m, element size ",
                             std::min(fine, hy),
                             " m); at most 1e6 along the beam are allowed. Check the geometry "
                             "sizes and fem/fine element size, fem/elements through thickness.");
          e.cells = along * fe.mesh.elements_through_thickness * (dim == 3 ? depth / hy : 1.);
        }
      const double per_particle = dim == 3 ? 15e3 : 5e3;
      const double points       = std::pow(fe.degree + 1., double(dim));
      const double per_cell     = 16e3 * points / 9. * (dim == 3 ? 2. : 1.);
      e.bytes                   = 2e8 + e.particles * per_particle + e.cells * per_cell;
      return e;
    }

    void
    check_memory(const FESolver<2>::Parameters  &fe,
                 const SPHSolver<2>::Parameters &sph,
                 const MemoryEstimate           &e)
    {
      const MemoryLimit machine = memory_limit();
      HYBEAM_CHECK_INPUT(
        machine.bytes <= 0. || e.bytes <= machine.bytes, "the case needs about ", e.bytes / 1e9,
        " GB (about ", e.particles, " SPH particles at sph/particle spacing = ", sph.dx, " m and ",
        e.cells,
        " FE cells at fem/elements through thickness = ", fe.mesh.elements_through_thickness,
        ", fem/fine element size = ", fe.mesh.fine_element_size, " m), more than the ",
        machine.bytes / 1e9, " GB this run may use (", machine.source,
        "); allowed: a case that fits (a larger particle spacing or fewer elements, or more "
        "MPI ranks for mode = fem).");
    }

    // Every component of a case, parsed (each runs its own checks).
    struct CaseParts
    {
      CaseSettings             settings;
      Geometry                 geometry;
      Material                 material;
      Striker                  striker;
      FESolver<2>::Parameters  fe;
      SPHSolver<2>::Parameters sph;
      HybridParameters         hybrid;
      std::vector<Window>      windows;
      OutputParameters         output;
      CheckParameters          checks;
      InitialVelocity          iv;
    };

    // Parse every component once, which runs its own checks, then the
    // checks that involve several components.
    void
    parse_parts(dealii::ParameterHandler &prm, CaseParts &c)
    {
      c.settings.parse_parameters(prm);
      c.geometry.parse_parameters(prm);
      if (c.geometry.kind == Geometry::Kind::rod)
        {
          HYBEAM_CHECK_INPUT(c.settings.dimension == 3,
                             "geometry/kind = rod needs dimension = 3 "
                             "(found dimension = ",
                             c.settings.dimension, "); an axisymmetric 2D mode is not available.");
          HYBEAM_CHECK_INPUT(c.settings.mode != Mode::hybrid,
                             "geometry/kind = rod runs with mode = fem or mode = sph "
                             "(found mode = hybrid).");
        }
      c.material.parse_parameters(prm);
      c.striker.parse_parameters(prm, c.geometry.height());
      c.fe.parse_parameters(prm);
      c.sph.parse_parameters(prm);
      c.hybrid.parse_parameters(prm);
      if (c.settings.mode == Mode::hybrid)
        c.windows = hybrid_windows(c.hybrid, c.geometry, c.striker, c.sph.dx,
                                   c.hybrid.overlap_factor * c.sph.h_over_dx * c.sph.dx);
      c.output.parse_parameters(prm);
      c.checks.parse_parameters(prm);
      c.iv.parse_parameters(prm);
    }

    void
    check_case(dealii::ParameterHandler &prm)
    {
      CaseParts c;
      parse_parts(prm, c);
      const auto &geometry = c.geometry;
      const auto &striker  = c.striker;
      const auto &fe       = c.fe;
      if (striker.enabled)
        {
          HYBEAM_CHECK_INPUT(striker.x0 - striker.half_width < geometry.x_max() &&
                               striker.x0 + striker.half_width > geometry.x_min(),
                             "striker/position = ", striker.x0,
                             " m puts the striker beside the body (x from ", geometry.x_min(),
                             " to ", geometry.x_max(), " m).");
        }
      HYBEAM_CHECK_INPUT(fe.mesh.fine_element_size <= geometry.height() ||
                           fe.mesh.fine_element_size == 0.,
                         "fem/fine element size = ", fe.mesh.fine_element_size,
                         " m is larger than the thickness (", geometry.height(),
                         " m); allowed: 0 (automatic) or at most the thickness.");
      check_run_length(c.settings, c.output);
      check_memory(c.fe, c.sph, estimate_memory(c.settings, c.geometry, c.fe, c.sph, c.windows));
    }
  } // namespace

  void
  read_and_check_case(dealii::ParameterHandler       &prm,
                      const std::string              &case_file,
                      const std::vector<std::string> &overrides)
  {
    prm::read_case_file(prm, case_file);
    prm::apply_overrides(prm, overrides);
    try
      {
        prm::check_numbers(prm);
        check_case(prm);
      }
    catch (const InputError &e)
      {
        throw InputError("in case file '" + case_file + "': " + e.what());
      }
  }

  namespace
  {
    template <int dim>
    std::string
    describe_setup(dealii::ParameterHandler &prm, const CaseSettings &settings)
    {
      Model<dim> model(prm);
      model.setup();
      // The probes must lie in the body (the run checks the same before it
      // writes anything).
      OutputParameters output;
      output.parse_parameters(prm);
      for (const auto &p : output.probes)
        HYBEAM_CHECK_INPUT(model.probe(p).found, "output/probes: the point (", p,
                           ") is not inside the body.");
      std::string  limiter;
      const double dt_model = model.time_step(&limiter);
      const double dt       = std::min(dt_model, settings.maximum_time_step);
      if (settings.maximum_time_step < dt_model)
        limiter = "run/maximum time step";
      const double steps = settings.end_time / dt;
      HYBEAM_CHECK_INPUT(steps <= max_steps, "run/end time = ", settings.end_time,
                         " s takes about ", steps, " steps of the time step ", dt, " s (set by ",
                         limiter, "); allowed: at most ", max_steps,
                         " steps (an end time of at most ", max_steps * dt,
                         " s with this model, or a coarser model).");
      // Cost of one step on one core, from the benchmark figures
      // (bench/README.md): FE per element-step (Q2 with 9 points 0.6 us,
      // scaled by the points of other elements; 3D 5 times the 2D cost),
      // SPH per particle-step 0.4 us (3D 3 times).
      double per_step = 0.;
      if (model.fe)
        {
          const double points = model.fe->n_quadrature_points();
          per_step += model.fe->get_triangulation().n_global_active_cells() * 0.6e-6 *
                      (points / 9.) * (dim == 3 ? 5. / 3. : 1.);
        }
      if (model.sph)
        per_step += model.sph->n_particles() * 0.4e-6 * (dim == 3 ? 3. : 1.);
      CaseParts parts;
      parse_parts(prm, parts);
      const MemoryEstimate memory =
        estimate_memory(parts.settings, parts.geometry, parts.fe, parts.sph, parts.windows);
      const MemoryLimit  limit = memory_limit();
      std::ostringstream out;
      out << model.description() << "\n"
          << "memory estimate: about " << std::setprecision(3) << memory.bytes / 1e9
          << " GB; this run may use " << limit.bytes / 1e9 << " GB (" << limit.source << ")\n"
          << std::setprecision(6) << "time step " << dt << " s; about " << std::llround(steps)
          << " steps to run/end time = " << settings.end_time << " s\n"
          << "wall time estimate: about " << std::setprecision(2) << steps * per_step
          << " s on one core (from the benchmark costs per element-step and particle-step; "
             "within a factor of 2)\n";
      return out.str();
    }
  } // namespace

  std::string
  check_case_setup(dealii::ParameterHandler &prm, const std::string &case_file)
  {
    try
      {
        CaseSettings settings;
        settings.parse_parameters(prm);
        if (!settings.name.empty())
          check_run_name(settings.name);
        const std::string note = output_interval_note(prm);
        return (note.empty() ? "" : note + "\n") + (settings.dimension == 2 ?
                                                      describe_setup<2>(prm, settings) :
                                                      describe_setup<3>(prm, settings));
      }
    catch (const InputError &e)
      {
        const std::string what = e.what();
        if (what.rfind("in case file '", 0) == 0)
          throw;
        throw InputError("in case file '" + case_file + "': " + what);
      }
  }

  std::string
  output_interval_note(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("run");
    const double asked = prm.get_double("output interval");
    const double end   = prm.get_double("end time");
    prm.leave_subsection();
    if (!(asked > end))
      return "";
    std::ostringstream s;
    s << "note: run/output interval = " << asked << " s is longer than run/end time = " << end
      << " s; the output interval is the end time (outputs at the start and at the end)";
    return s.str();
  }

  std::string
  run_folder_name(const std::string &case_file, dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("run");
    std::string name = prm.get("name");
    prm.leave_subsection();
    if (!name.empty())
      return name;
    name = RunFolder::case_name_from_file(case_file);
    // The case file's own mode (without the overrides).
    dealii::ParameterHandler own;
    declare_case_parameters(own);
    prm::read_case_file(own, case_file);
    const std::string mode = prm.get("mode");
    return own.get("mode") == mode ? name : name + "-" + mode;
  }

  namespace
  {
    // Every entry of @p prm as "section/entry" -> value.
    std::map<std::string, std::string>
    flatten(const dealii::ParameterHandler &prm)
    {
      std::ostringstream text;
      prm.print_parameters(text, dealii::ParameterHandler::OutputStyle::ShortPRM);
      std::map<std::string, std::string> entries;
      std::vector<std::string>           path;
      std::istringstream                 in(text.str());
      for (std::string line; std::getline(in, line);)
        {
          line.erase(0, line.find_first_not_of(" \t"));
          if (line.rfind("subsection ", 0) == 0)
            path.push_back(line.substr(11));
          else if (line == "end" && !path.empty())
            path.pop_back();
          else if (line.rfind("set ", 0) == 0)
            {
              const auto  eq = line.find('=');
              std::string name =
                line.substr(4, eq == std::string::npos ? std::string::npos : eq - 4);
              name.erase(name.find_last_not_of(" \t") + 1);
              std::string value = eq == std::string::npos ? "" : line.substr(eq + 1);
              value.erase(0, value.find_first_not_of(" \t"));
              value.erase(value.find_last_not_of(" \t") + 1);
              std::string key;
              for (const auto &p : path)
                key += p + "/";
              entries[key + name] = value;
            }
        }
      return entries;
    }

    // "7850" and "7850.0", "4e-5" and "0.00004": the same value.
    bool
    same_number(const std::string &a, const std::string &b)
    {
      char        *end_a = nullptr, *end_b = nullptr;
      const double x = std::strtod(a.c_str(), &end_a);
      const double y = std::strtod(b.c_str(), &end_b);
      return !a.empty() && !b.empty() && *end_a == '\0' && *end_b == '\0' && x == y;
    }
  } // namespace

  const std::vector<std::string> &
  restart_may_change()
  {
    static const std::vector<std::string> entries = {"run/end time",
                                                     "run/output interval",
                                                     "run/checkpoint interval",
                                                     "run/progress interval",
                                                     "output/history interval",
                                                     "run/name",
                                                     "fem/threads",
                                                     "sph/threads"};
    return entries;
  }

  std::string
  check_restart_case(const std::string &folder, dealii::ParameterHandler &prm)
  {
    const std::string used = folder + "/used_parameters.prm";
    HYBEAM_CHECK_INPUT(std::filesystem::is_regular_file(used), "--restart '", folder,
                       "': the run folder has no used_parameters.prm, the record of the case "
                       "that was run; rerun the case from the start.");
    dealii::ParameterHandler before;
    declare_case_parameters(before);
    try
      {
        before.parse_input(used, "", true);
      }
    catch (const std::exception &e)
      {
        throw InputError("--restart '" + folder +
                         "': cannot read its used_parameters.prm: " + prm::exception_text(e));
      }
    const auto         old_entries = flatten(before);
    const auto         new_entries = flatten(prm);
    const auto        &may         = restart_may_change();
    std::ostringstream refused, changed;
    unsigned int       n_refused = 0;
    for (const auto &[key, value] : new_entries)
      {
        const auto it  = old_entries.find(key);
        const auto old = it == old_entries.end() ? std::string("(absent)") : it->second;
        if (old == value || same_number(old, value))
          continue;
        const bool allowed = std::find(may.begin(), may.end(), key) != may.end();
        (allowed ? changed : refused) << (allowed ? "; " : "\n  ") << key << " = " << value
                                      << " (the checkpoint's run: " << old << ")";
        n_refused += allowed ? 0 : 1;
      }
    std::string allowed_list;
    for (const auto &m : may)
      allowed_list += (allowed_list.empty() ? "" : ", ") + m;
    HYBEAM_CHECK_INPUT(n_refused == 0, "--restart '", folder,
                       "': the case differs from the run of the checkpoint in ", n_refused,
                       n_refused == 1 ? " entry" : " entries", ":", refused.str(),
                       "\nA restart continues the same physics; it may change only ", allowed_list,
                       ". Rerun the case from the start (another --output, or --overwrite).");
    const std::string c = changed.str();
    return c.empty() ? "" : c.substr(2);
  }

  int
  run_case(const std::string &case_file, const RunOptions &options)
  {
    dealii::ParameterHandler prm;
    declare_case_parameters(prm);
    read_and_check_case(prm, case_file, options.overrides);

    CaseSettings settings;
    settings.parse_parameters(prm);

    const bool is_root = dealii::Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0;
    // What setup refuses is refused before the run folder is touched.
    if (options.restart_folder.empty())
      check_case_setup(prm, case_file);

    RunFolder::Options folder_options;
    folder_options.output_root = options.output_root;
    folder_options.overwrite   = options.overwrite;
    folder_options.restart     = !options.restart_folder.empty();
    const std::string name     = run_folder_name(case_file, prm);
    RunFolder         folder   = folder_options.restart ?
                                   RunFolder::at_path(options.restart_folder, folder_options, is_root) :
                                   RunFolder(name, folder_options, is_root);
    // A restart continues the same physics: what the case may change is
    // checked before the run folder is touched. original.prm and
    // used_parameters.prm stay the record of the case as it was started
    // (the studies recognise their runs by it); log.txt gets the changes.
    const std::string restart_changes =
      folder_options.restart ?
        (check_checkpoint(folder.path()), check_restart_case(folder.path(), prm)) :
        "";
    if (is_root && !folder_options.restart)
      folder.write_provenance(case_file, prm);
    MPI_Barrier(MPI_COMM_WORLD);

    Log log;
    log.set_active(is_root);
    log.set_quiet(options.quiet);
    log.open_file(folder.file("log.txt"), folder_options.restart);
    if (folder_options.restart)
      log << "--- restart ---" << std::endl
          << (restart_changes.empty() ? "" : "restart changes: " + restart_changes + "\n");
    log << "HyBeam: case '" << case_file << "', mode " << to_string(settings.mode) << ", "
        << settings.dimension << "D"
        << (settings.dimension == 2 ? " " + to_string(settings.stress_state) : "")
        << "\nrun folder: " << folder.path() << std::endl;
    if (const std::string note = output_interval_note(prm); !note.empty())
      log << note << std::endl;

    const auto start = std::chrono::steady_clock::now();
    install_signal_handlers(); // a SIGTERM during setup stops at the first step
    std::string result;
    bool        stepping = false; // setup passed: the run has begun its steps
    auto        go       = [&](auto &sim) {
      sim.show_timings(options.timings);
      sim.set_case_file(case_file);
      try
        {
          sim.run();
        }
      catch (...)
        {
          stepping = sim.stepping();
          throw;
        }
      result = sim.result_line();
    };
    try
      {
        if (settings.dimension == 2)
          {
            Simulation<2> sim(prm, settings, folder, log, folder_options.restart);
            go(sim);
          }
        else
          {
            Simulation<3> sim(prm, settings, folder, log, folder_options.restart);
            go(sim);
          }
      }
    catch (const NumericalFault &e)
      {
        log << "stopped: numerical fault: " << e.what() << std::endl;
        throw;
      }
    catch (const InputError &e)
      {
        log << "stopped: " << e.what() << std::endl;
        // Refused during setup: a new run leaves the folder as it found it.
        if (!stepping && !folder_options.restart && is_root)
          {
            log.close_file();
            folder.roll_back();
          }
        throw;
      }
    const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    log << "wall time " << wall << " s\n"
        << "output: " << folder.path() << " (open solution.pvd in ParaView)" << std::endl;
    // The last line: what became of the beam.
    log << result << std::endl;
    return exit_ok;
  }
} // namespace hybeam
