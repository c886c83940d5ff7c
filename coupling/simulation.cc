#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <hybeam/core/binary_io.h>
#include <hybeam/core/exceptions.h>
#include <hybeam/core/initial_velocity.h>
#include <hybeam/core/parameters.h>
#include <hybeam/core/version.h>
#include <hybeam/coupling/failure.h>
#include <hybeam/coupling/impact.h>
#include <hybeam/coupling/model.h>
#include <hybeam/coupling/rod.h>
#include <hybeam/coupling/simulation.h>
#include <hybeam/coupling/sph_views.h>
#include <hybeam/coupling/views.h>
#include <hybeam/fem/fe_solver.h>
#include <hybeam/io/history.h>
#include <hybeam/io/json.h>
#include <hybeam/io/log.h>
#include <hybeam/io/run_folder.h>
#include <hybeam/io/safe_file.h>
#include <hybeam/io/vtk_writer.h>
#include <hybeam/sph/sph_solver.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace hybeam
{
  using namespace dealii;

  // ---------------------------------------------------------------------
  void
  OutputParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("output");
    {
      prm::declare_real(prm, "history interval", 0., 0., 1e30, "s",
                        "Physical time between two rows of history.csv. 0: the end "
                        "time / 2000.");
      prm.declare_entry("probes", "", Patterns::Anything(),
                        "Extra probe points in the reference configuration, "
                        "separated by ';', each 'x, y' (or 'x, y, z' in 3D) [m]. "
                        "Each records displacement and velocity. The midspan point "
                        "is always probed.");
    }
    prm.leave_subsection();
  }

  void
  OutputParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("output");
    {
      history_interval = prm.get_double("history interval");
      probes.clear();
      for (const auto &v : prm::parse_number_tuples(prm.get("probes"), "output/probes", 2, 3,
                                                    "a point 'x, y' or 'x, y, z'"))
        {
          Point<3> p;
          for (unsigned int d = 0; d < v.size(); ++d)
            p[d] = v[d];
          probes.push_back(p);
        }
    }
    prm.leave_subsection();
  }

  void
  CheckParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("checks");
    {
      prm::declare_real(prm, "energy error warning", 0.05, 0., 1e3, "",
                        "Warn once when the energy balance error exceeds this "
                        "fraction of the input energy.");
      prm::declare_real(prm, "energy error stop", 0.5, 0., 1e3, "",
                        "Stop the run (numerical fault) when the energy balance "
                        "error exceeds this fraction of the input energy.");
      prm::declare_real(prm, "domain margin", 1., 0., 1e3, "",
                        "A node or particle farther than this many body sizes "
                        "from the body's bounding box is a numerical fault.");
      prm.declare_entry("good state interval", "500", Patterns::Integer(0, 1000000000),
                        "Steps between in-memory copies of the state (and at every "
                        "output): a numerical fault writes the last copy, the last good "
                        "state, to the ParaView series and the checkpoint. 0: copies at "
                        "the outputs only. A copy costs about as much as a step.");
      prm::declare_real(prm, "impact end kinetic fraction", 0.1, 0., 1., "",
                        "The impact counts as finished (summary.json impact/finished; "
                        "the studies count a run that did not fail as holding only then) "
                        "when the striker has rebounded and the beam's kinetic energy has "
                        "decayed to at most this fraction of its peak, or the striker moves "
                        "with the beam and the kinetic energy of beam and striker is at most "
                        "this fraction of the beam's peak (docs/studies.md).");
      prm.declare_entry("inject nan at step", "0", Patterns::Integer(0),
                        "Test only: put a NaN into the velocity field at this step "
                        "(0 = never).");
      prm.declare_entry("collapse time step at step", "0", Patterns::Integer(0),
                        "Test only: force the time step to collapse from this step "
                        "on (0 = never).");
    }
    prm.leave_subsection();
  }

  void
  CheckParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("checks");
    {
      energy_error_warning        = prm.get_double("energy error warning");
      energy_error_stop           = prm.get_double("energy error stop");
      domain_margin               = prm.get_double("domain margin");
      inject_nan_at_step          = prm.get_integer("inject nan at step");
      collapse_dt_at_step         = prm.get_integer("collapse time step at step");
      good_state_interval         = prm.get_integer("good state interval");
      impact_end_kinetic_fraction = prm.get_double("impact end kinetic fraction");
    }
    prm.leave_subsection();
    HYBEAM_CHECK_INPUT(energy_error_stop >= energy_error_warning,
                       "checks/energy error stop = ", energy_error_stop,
                       " is below checks/energy error warning = ", energy_error_warning,
                       "; allowed: stop >= warning.");
  }

  namespace
  {
    volatile std::sig_atomic_t interrupt_flag = 0;
    extern "C" void
    on_signal(int)
    {
      interrupt_flag = 1;
    }

    using binary::get;
    using binary::put;

    // A checkpoint's files carry its step, so a kill while one is written
    // leaves the previous one whole: checkpoint/<stem>-step-<step><ext>;
    // meta.txt, written last, says which step is the checkpoint.
    std::string
    checkpoint_file(const std::string  &stem,
                    const std::uint64_t step,
                    const std::string  &ext = ".bin")
    {
      return "checkpoint/" + stem + "-step-" + std::to_string(step) + ext;
    }
  } // namespace

  void
  install_signal_handlers()
  {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
  }

  bool
  interrupt_requested()
  {
    return interrupt_flag != 0;
  }

  // ---------------------------------------------------------------------
  template <int dim>
  struct Simulation<dim>::Impl
  {
    Impl(ParameterHandler &prm, const CaseSettings &s, const RunFolder &f, Log &l)
      : settings(s)
      , folder(f)
      , log(l)
      , comm(MPI_COMM_WORLD)
      , model(prm, comm)
      , pvd(f.file("solution.pvd"))
    {
      output.parse_parameters(prm);
      checks.parse_parameters(prm);
      is_root = Utilities::MPI::this_mpi_process(comm) == 0;
    }

    void
    setup();
    void
    write_output();
    void
    write_history_row();
    StepReport
    make_report();
    /// The numerical work of @p r split by term (collective).
    NumericalWork
    numerical_work(const StepReport &r) const;
    void
    check_faults(const StepReport &r, double dt);
    void
    write_summary(const std::string &status, const std::string &message);
    /// The stages of one pass of the time loop in run(): a checkpoint when
    /// SIGINT/SIGTERM arrived (then Interrupted is thrown) or the wall-clock
    /// interval is over; the history row and output due at this time; the
    /// progress bar and the progress line.
    void
    checkpoint_if_due();
    void
    write_due_outputs();
    void
    show_progress(double dt, const StepReport &report);
    /// The peak of the beam's kinetic energy (the impact rule's reference).
    void
    track_impact(const StepReport &r);
    /// What impact_state() judges (collective: probes the beam).
    ImpactEvidence
    impact_evidence(const StepReport &r);
    Json
    run_json() const;
    void
    write_checkpoint(const std::string *state = nullptr);
    void
    read_checkpoint();
    /// The time-dependent state (counters, accumulators, model) in binary:
    /// the checkpoint's content after its header.
    void
    save_state(std::ostream &out) const;
    void
    load_state(std::istream &in);
    /// Keep an in-memory copy of the current (checked) state; @p in_series:
    /// it is in the ParaView series already.
    void
    keep_good_state(bool in_series);
    /// The wall time of every timer section (model.timer()), largest first.
    std::string
                timing_table() const;
    bool        restart        = false;
    bool        stepping       = false; ///< setup passed
    bool        timings_screen = false;
    std::string case_file;   ///< for the record in history.h5 and summary.json
    std::string result_line; ///< "result: <failure mode>, ..." of the last summary
    // The last good state (keep_good_state): its bytes, step and whether it
    // is in the ParaView series already.
    std::string                           good_state;
    unsigned int                          good_step    = 0;
    double                                good_time    = 0.;
    bool                                  good_written = false;
    std::chrono::steady_clock::time_point last_checkpoint;
    // The history's length at the last good state, and the one a restart
    // read from the checkpoint (absent in a checkpoint of an older HyBeam).
    History::Length good_history_length;
    History::Length history_length;
    bool            have_history_length = false;

    CaseSettings     settings;
    const RunFolder &folder;
    Log             &log;
    MPI_Comm         comm;
    bool             is_root = true;

    Model<dim>               model;
    OutputParameters         output;
    CheckParameters          checks;
    std::string              dt_limiter = "fem";
    std::unique_ptr<History> history;
    PvdSeries                pvd;

    double       time = 0., dt_last = 0., dt_initial = 0.;
    unsigned int step_number = 0;
    double       next_output = 0., next_history = 0.;
    double       max_input     = 0.;
    bool         warned_energy = false;
    double       peak_force = 0., peak_deflection = 0.;
    double       beam_kinetic_peak = 0.; ///< [J] track_impact()
    Point<dim>   domain_lo, domain_hi;   ///< bounds of the FE nodes (checks/domain margin)
    std::chrono::steady_clock::time_point start_wall, last_progress, last_bar;
  };

  template <int dim>
  void
  Simulation<dim>::Impl::setup()
  {
    model.sph_params.domain_margin_factor = checks.domain_margin;
    model.setup(&log);
    {
      // Domain bounds of the FE nodes (the SPH solver has its own, with the
      // same margin unless sph/domain margin is given).
      const auto  &g    = model.geometry;
      const double size = std::max({g.x_max() - g.x_min(), g.height(), dim == 3 ? g.breadth : 0.});
      const double m    = checks.domain_margin * size;
      domain_lo[0] = g.x_min() - m, domain_hi[0] = g.x_max() + m;
      domain_lo[1] = -m, domain_hi[1] = g.height() + m;
      if (dim == 3)
        domain_lo[dim - 1] = -m, domain_hi[dim - 1] = g.breadth + m;
    }
    for (const auto &p : output.probes)
      HYBEAM_CHECK_INPUT(model.probe(p).found, "output/probes: the point (", p,
                         ") is not inside the body.");
    std::vector<History::Column> cols = {{"time", "s"},
                                         {"step", "", true},
                                         {"dt", "s"},
                                         {"kinetic", "J"},
                                         {"internal", "J"},
                                         {"plastic", "J"},
                                         {"elastic", "J"},
                                         {"viscous", "J"},
                                         {"eroded", "J"},
                                         {"external", "J"},
                                         {"contact", "J"},
                                         {"striker_kinetic", "J"},
                                         {"input", "J"},
                                         {"balance_error", ""},
                                         {"striker_y", "m"},
                                         {"striker_vy", "m/s"},
                                         {"contact_force_y", "N"},
                                         {"midspan_ux", "m"},
                                         {"midspan_uy", "m"},
                                         {"midspan_vy", "m/s"},
                                         {"reaction_left_x", "N"},
                                         {"reaction_left_y", "N"},
                                         {"reaction_right_x", "N"},
                                         {"reaction_right_y", "N"},
                                         {"max_damage", ""},
                                         {"max_plastic_strain", ""},
                                         {"eroded_cells", "", true},
                                         {"broken_springs", "", true},
                                         {"interface_work", "J"},
                                         {"fe_kinetic", "J"},
                                         {"fe_internal", "J"},
                                         {"sph_kinetic", "J"},
                                         {"sph_internal", "J"},
                                         {"momentum_x", "kg m/s"},
                                         {"momentum_y", "kg m/s"},
                                         {"coupling", "J"},
                                         {"fe_bulk_viscosity", "J"},
                                         {"fe_hourglass", "J"},
                                         {"sph_viscosity", "J"},
                                         {"sph_hourglass", "J"},
                                         {"ejected", "J"},
                                         {"fragments", "", true}};
    for (unsigned int k = 0; k < output.probes.size(); ++k)
      for (const std::string q : {"ux", "uy", "vx", "vy", "sxx", "syy", "sxy"})
        cols.push_back({"probe" + std::to_string(k) + "_" + q,
                        q[0] == 'u' ? "m" : (q[0] == 'v' ? "m/s" : "Pa")});
    History::Resume resume;
    if (restart)
      {
        read_checkpoint();
        resume.active      = true;
        resume.time        = time;
        resume.have_length = have_history_length;
        resume.length      = history_length;
        resume.h5_copy     = folder.file(checkpoint_file("history", step_number, ".h5"));
      }
    if (is_root)
      {
        // What the run is, as history.h5's file attributes.
        const History::Attributes attributes = {{"case", case_file},
                                                {"run_folder", folder.path()},
                                                {"mode", to_string(settings.mode)},
                                                {"dimension", std::to_string(dim)},
                                                {"stress_state", to_string(settings.stress_state)},
                                                {"version", project_version},
                                                {"git", git_hash}};
        history = std::make_unique<History>(folder.file("history.csv"), folder.file("history.h5"),
                                            cols, resume, attributes);
      }
    if (restart && is_root)
      pvd.load_until(time);
    if (output.history_interval <= 0.)
      output.history_interval = settings.end_time / 2000.;
    last_checkpoint = std::chrono::steady_clock::now();
    if (is_root)
      safe_file::ensure_folder(folder.file("steps"));
    start_wall = last_progress = std::chrono::steady_clock::now();
  }

  template <int dim>
  StepReport
  Simulation<dim>::Impl::make_report()
  {
    StepReport r;
    r.time = time;
    r.step = step_number;
    r.dt   = dt_last;
    if (model.fe)
      r.fe = model.fe->energies();
    if (model.sph)
      r.sph = model.sph->energies();
    r.striker_kinetic = model.striker.enabled ? model.striker.kinetic_energy() : 0.;
    r.contact         = model.contact_energy();
    r.coupling        = model.coupling ? model.sph->slave_stress_work() : 0.;
    r.input           = model.initial_energy() + r.fe.external + r.sph.external;
    const double now  = r.fe.kinetic + r.fe.internal + r.fe.viscous + r.fe.eroded + r.sph.kinetic +
                       r.sph.internal + r.sph.viscous + r.sph.eroded + r.striker_kinetic +
                       r.contact + r.coupling;
    // Relative to the largest input energy so far (the input of a
    // velocity patch starts at zero).
    max_input       = std::max(max_input, std::abs(r.input));
    r.balance_error = max_input > 0 ? (now - r.input) / max_input : 0.;
    const auto pr   = model.probe(model.geometry.midspan_point());
    r.midspan_u     = pr.u;
    r.midspan_v     = pr.v;
    return r;
  }

  template <int dim>
  void
  Simulation<dim>::Impl::write_history_row()
  {
    const StepReport            r = make_report();
    std::array<Tensor<1, 3>, 2> re;
    if (model.fe)
      re = model.fe->clamp_reactions();
    else if (model.sph)
      {
        const auto rs = model.sph->clamp_reactions();
        for (unsigned int k = 0; k < 2; ++k)
          for (unsigned int d = 0; d < dim; ++d)
            re[k][d] = rs[k][d];
      }
    const auto                              dp = model.max_damage_and_plastic_strain();
    std::vector<typename Model<dim>::Probe> probe_values;
    for (const auto &p : output.probes)
      probe_values.push_back(model.probe(p));
    const unsigned int n_eroded = model.fe ? model.fe->n_eroded_cells() : 0;
    const auto         momentum = model.momentum();
    const auto         nw       = numerical_work(r); // collective
    if (!is_root)
      return;
    std::vector<double> row = {r.time,
                               double(r.step),
                               r.dt,
                               r.fe.kinetic + r.sph.kinetic,
                               r.fe.internal + r.sph.internal,
                               r.fe.plastic + r.sph.plastic,
                               r.fe.elastic() + r.sph.elastic(),
                               r.fe.viscous + r.sph.viscous,
                               r.fe.eroded + r.sph.eroded,
                               r.fe.external + r.sph.external,
                               r.contact,
                               r.striker_kinetic,
                               r.input,
                               r.balance_error,
                               model.striker.position[1],
                               model.striker.velocity[1],
                               model.striker.force[1],
                               r.midspan_u[0],
                               r.midspan_u[1],
                               r.midspan_v[1],
                               re[0][0],
                               re[0][1],
                               re[1][0],
                               re[1][1],
                               dp.first,
                               dp.second,
                               double(n_eroded),
                               model.sph ? double(model.sph->n_broken_springs()) : 0.,
                               model.coupling ? model.coupling->interface_work() : 0.,
                               r.fe.kinetic,
                               r.fe.internal,
                               r.sph.kinetic,
                               r.sph.internal,
                               momentum[0],
                               momentum[1],
                               r.coupling,
                               nw.fe_bulk_viscosity,
                               nw.fe_hourglass,
                               nw.sph_viscosity,
                               nw.sph_hourglass,
                               model.ejected_energy(),
                               double(model.fragments().size())};
    for (const auto &pv : probe_values)
      for (const double x :
           {pv.u[0], pv.u[1], pv.v[0], pv.v[1], pv.stress[0][0], pv.stress[1][1], pv.stress[0][1]})
        row.push_back(x);
    history->add_row(row);
  }

  template <int dim>
  NumericalWork
  Simulation<dim>::Impl::numerical_work(const StepReport &r) const
  {
    // EnergyReport::viscous of each solver holds all of its numerical work;
    // the hourglass parts are kept apart by the solvers.
    NumericalWork w;
    w.fe_hourglass      = model.fe ? model.fe->hourglass_energy() : 0.; // collective
    w.fe_bulk_viscosity = r.fe.viscous - w.fe_hourglass;
    w.sph_hourglass     = model.sph ? model.sph->hourglass_work() : 0.;
    w.sph_viscosity     = r.sph.viscous - w.sph_hourglass;
    return w;
  }

  template <int dim>
  void
  Simulation<dim>::Impl::write_output()
  {
    std::ostringstream name;
    name << "step-" << std::setw(6) << std::setfill('0') << step_number;
    const std::string  stem  = name.str();
    const unsigned int rank  = Utilities::MPI::this_mpi_process(comm);
    const unsigned int nproc = Utilities::MPI::n_mpi_processes(comm);
    if (is_root)
      safe_file::ensure_folder(folder.file("steps/" + stem));
    MPI_Barrier(comm);
    if (model.fe)
      {
        const std::string fe_file = stem + "/fem_" + std::to_string(rank) + ".vtu";
        write_vtu(folder.file("steps/" + fe_file), make_fe_view(*model.fe), time);
      }
    MPI_Barrier(comm);
    if (!is_root)
      return;
    std::vector<Block> blocks;
    if (model.fe)
      {
        Block fem_block{"fem", {}};
        for (unsigned int r = 0; r < nproc; ++r)
          fem_block.files.push_back(stem + "/fem_" + std::to_string(r) + ".vtu");
        blocks.push_back(fem_block);
      }
    if (model.sph)
      {
        write_vtp(folder.file("steps/" + stem + "/sph.vtp"), make_particle_view(*model.sph), time);
        write_vtp(folder.file("steps/" + stem + "/springs.vtp"), make_spring_view(*model.sph),
                  time);
        blocks.push_back({"sph", {stem + "/sph.vtp"}});
        blocks.push_back({"springs", {stem + "/springs.vtp"}});
      }
    if (model.striker.enabled)
      {
        write_vtp(folder.file("steps/" + stem + "/striker.vtp"),
                  make_striker_view(model.striker, dim == 3 ? 0.5 * model.geometry.breadth : 0.),
                  time);
        blocks.push_back({"striker", {stem + "/striker.vtp"}});
      }
    write_vtm(folder.file("steps/" + stem + ".vtm"), blocks, time);
    pvd.add(time, "steps/" + stem + ".vtm");
  }

  template <int dim>
  void
  Simulation<dim>::Impl::check_faults(const StepReport &r, const double dt)
  {
    std::ostringstream where;
    where << " at step " << step_number << ", t = " << time << " s";
    // An FE node outside the box on any rank: a piece cut off from the
    // clamps is a fragment and retired (collective), anything else a fault.
    std::string fe_outside;
    if (model.fe)
      {
        fe_outside = model.fe->node_outside(domain_lo, domain_hi);
        if (Utilities::MPI::max(fe_outside.empty() ? 0u : 1u, comm) > 0 &&
            model.fe->retire_fragments(domain_lo, domain_hi) > 0)
          fe_outside = model.fe->node_outside(domain_lo, domain_hi);
      }
    std::string problem;
    if (model.fe && !model.fe->fault().empty())
      problem = model.fe->fault();
    else if (model.sph && !model.sph->fault().empty())
      problem = model.sph->fault();
    else if (!std::isfinite(r.fe.kinetic) || !std::isfinite(r.fe.internal) ||
             !std::isfinite(r.sph.kinetic) || !std::isfinite(r.sph.internal) ||
             !std::isfinite(model.striker.position[1]) || !std::isfinite(r.midspan_u[1]))
      problem = std::string("NaN or Inf in the ") +
                (model.fe ? (model.sph ? "FE or SPH" : "FE") : "SPH") + " fields (kinetic energy " +
                std::to_string(r.fe.kinetic + r.sph.kinetic) + ", internal energy " +
                std::to_string(r.fe.internal + r.sph.internal) + ")";
    else if (!fe_outside.empty())
      problem = fe_outside + " (the body's bounding box enlarged by checks/domain margin = " +
                internal::concat(checks.domain_margin) +
                " times its size); the intact elements around it still tie it to a clamp, so "
                "it is not a fragment";
    else if (dt < settings.minimum_time_step_fraction * dt_initial)
      {
        std::ostringstream s;
        s << "the time step collapsed to " << dt << " s, below run/minimum time step "
          << "fraction = " << settings.minimum_time_step_fraction << " of the initial "
          << dt_initial << " s";
        problem = s.str();
      }
    else if (std::abs(r.balance_error) > checks.energy_error_stop)
      {
        std::ostringstream s;
        s << "the energy balance error " << r.balance_error
          << " exceeds checks/energy error stop = " << checks.energy_error_stop;
        problem = s.str();
      }
    // A fault found on one rank (an FE cell, a particle) stops every rank:
    // writing the state below is collective.
    if (Utilities::MPI::max(problem.empty() ? 0u : 1u, comm) > 0)
      {
        const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
        const auto         first   = [&](const std::vector<std::string> &texts) {
          for (unsigned int r = 0; r < texts.size(); ++r)
            if (!texts[r].empty())
              return texts[r] + (n_ranks > 1 ? " (rank " + std::to_string(r) + ")" : "");
          return std::string();
        };
        problem = first(Utilities::MPI::all_gather(comm, problem));
        // Where the first NaN or Inf is (field, node or particle, position).
        const std::string at = first(Utilities::MPI::all_gather(comm, model.non_finite_location()));
        if (!at.empty())
          problem += "; first NaN/Inf: " + at;
        log << "numerical fault: " << problem << where.str()
            << ". Writing the last good state (step " << good_step << ", t = " << good_time
            << " s) to the ParaView series and the "
            << "checkpoint, and stopping." << std::endl;
        try
          {
            // (There is always a copy: the time loop takes one before its first step.)
            if (!good_written)
              {
                std::istringstream in(good_state, std::ios::binary);
                load_state(in);
                step_number = good_step;
                write_output();
              }
            write_checkpoint(&good_state);
            if (history)
              history->flush();
            write_summary("numerical fault", problem + where.str());
          }
        catch (const std::exception &e)
          {
            log << "(writing the last state failed: " << e.what() << ")" << std::endl;
          }
        throw NumericalFault(problem + where.str() + "; the last good state (t = " +
                             internal::concat(good_time) + " s) is in " + folder.path());
      }
    if (!warned_energy && std::abs(r.balance_error) > checks.energy_error_warning)
      {
        warned_energy = true;
        log << "warning: energy balance error " << r.balance_error << where.str()
            << " exceeds checks/energy error warning = " << checks.energy_error_warning
            << std::endl;
      }
  }

  namespace
  {
    // summary.json "energy_partition": where the input energy went, the
    // plastic work split by zone (FailureZones) and "fracture", the plastic
    // work of the material that failed (@p zone_work: one entry per zone,
    // then fracture).
    Json
    energy_partition_json(const StepReport          &r,
                          const FailureZones        &zones,
                          const std::vector<double> &zone_work)
    {
      const unsigned int nz    = zones.zones().size();
      double             notch = 0., left = 0., right = 0., under = 0., elsewhere = 0.;
      for (unsigned int k = 0; k < nz; ++k)
        switch (zones.zones()[k].kind)
          {
            case FailureZones::Kind::notch:
              notch += zone_work[k];
              break;
            case FailureZones::Kind::left_support:
              left += zone_work[k];
              break;
            case FailureZones::Kind::right_support:
              right += zone_work[k];
              break;
            case FailureZones::Kind::under_striker:
              under += zone_work[k];
              break;
            default:
              elsewhere += zone_work[k];
          }
      const double kin = r.fe.kinetic + r.sph.kinetic, el = r.fe.elastic() + r.sph.elastic();
      const double er        = r.fe.eroded + r.sph.eroded;
      const double numerical = r.fe.viscous + r.sph.viscous + r.contact + r.coupling;
      const double sum       = notch + left + right + under + elsewhere + zone_work[nz] + er + kin +
                         r.striker_kinetic + el + numerical;
      return Json{{"plastic_notch", json_number(notch)},
                  {"plastic_left_support", json_number(left)},
                  {"plastic_right_support", json_number(right)},
                  {"plastic_under_striker", json_number(under)},
                  {"plastic_elsewhere", json_number(elsewhere)},
                  {"fracture", json_number(zone_work[nz])},
                  {"eroded", json_number(er)},
                  {"kinetic", json_number(kin)},
                  {"striker_kinetic", json_number(r.striker_kinetic)},
                  {"elastic", json_number(el)},
                  {"numerical", json_number(numerical)},
                  {"sum", json_number(sum)},
                  {"input", json_number(r.input)},
                  {"balance_error", json_number(r.balance_error)}};
    }

    // summary.json "energy": the energy report of the last step.
    Json
    energy_json(const StepReport &r, const double hourglass, const double interface_work)
    {
      return Json{{"input", json_number(r.input)},
                  {"kinetic", json_number(r.fe.kinetic + r.sph.kinetic)},
                  {"striker_kinetic", json_number(r.striker_kinetic)},
                  {"elastic", json_number(r.fe.elastic() + r.sph.elastic())},
                  {"plastic", json_number(r.fe.plastic + r.sph.plastic)},
                  {"eroded", json_number(r.fe.eroded + r.sph.eroded)},
                  {"viscous", json_number(r.fe.viscous + r.sph.viscous)},
                  {"hourglass", json_number(hourglass)},
                  {"contact", json_number(r.contact)},
                  {"external", json_number(r.fe.external + r.sph.external)},
                  {"interface_work", json_number(interface_work)},
                  {"coupling", json_number(r.coupling)},
                  {"balance_error", json_number(r.balance_error)}};
    }

    // [x, y] of the first of @p points, [null, null] if there is none.
    template <int dim>
    Json
    first_point_json(const std::vector<Point<dim>> &points)
    {
      if (points.empty())
        return Json{nullptr, nullptr};
      return Json{json_number(points[0][0]), json_number(points[0][1])};
    }

    // Fragments: each with its time, mass, mean velocity and energies; the
    // count and the total mass and kinetic energy.
    template <int dim>
    Json
    fragment_list_json(const std::vector<Fragment> &all)
    {
      Json   list = Json::array();
      double mass = 0., kinetic = 0.;
      for (const Fragment &f : all)
        {
          mass += f.mass;
          kinetic += f.kinetic;
          Json v = Json::array();
          for (unsigned int d = 0; d < dim; ++d)
            v.push_back(json_number(f.mass > 0. ? f.momentum[d] / f.mass : 0.));
          list.push_back({{"time", json_number(f.time)},
                          {"mass", json_number(f.mass)},
                          {"velocity", v},
                          {"kinetic_energy", json_number(f.kinetic)},
                          {"internal_energy", json_number(f.internal)},
                          {"points", f.points}});
        }
      return Json{{"count", all.size()},
                  {"mass", json_number(mass)},
                  {"kinetic_energy", json_number(kinetic)},
                  {"list", list}};
    }

    // The retired fragments of the model, the energy that left with them,
    // and the pieces that are detached but have not left the box
    // ("detached", as they are at the end). Collective.
    template <int dim>
    Json
    fragments_json(const Model<dim> &model)
    {
      Json j              = fragment_list_json<dim>(model.fragments());
      j["ejected_energy"] = json_number(model.ejected_energy());
      j["detached"]       = fragment_list_json<dim>(model.detached_pieces());
      return j;
    }

    // The bounding box of @p points in x and y (zeros if there is none).
    template <int dim>
    Json
    region_json(const std::vector<Point<dim>> &points)
    {
      double xmin = 0., xmax = 0., ymin = 0., ymax = 0.;
      for (unsigned int k = 0; k < points.size(); ++k)
        {
          const auto &p = points[k];
          xmin          = k ? std::min(xmin, p[0]) : p[0];
          xmax          = k ? std::max(xmax, p[0]) : p[0];
          ymin          = k ? std::min(ymin, p[1]) : p[1];
          ymax          = k ? std::max(ymax, p[1]) : p[1];
        }
      return Json{{"x_min", json_number(xmin)},
                  {"x_max", json_number(xmax)},
                  {"y_min", json_number(ymin)},
                  {"y_max", json_number(ymax)}};
    }
  } // namespace

  // summary.json "run": what defines the run (docs/user_guide.md, "The run
  // folder").
  template <int dim>
  Json
  Simulation<dim>::Impl::run_json() const
  {
    Json notches = Json::array();
    for (const auto &n : model.geometry.notches)
      notches.push_back(Json{{"shape", Notch::to_string(n.shape)},
                             {"face", Notch::to_string(n.face)},
                             {"position", json_number(n.position)},
                             {"depth", json_number(n.depth)},
                             {"width", json_number(n.width)},
                             {"root_radius", json_number(n.radius())}});
    const auto &fp      = model.fe_params;
    const auto  element = [&]() {
      std::string e = "Q" + std::to_string(fp.degree);
      if (fp.reduced_quadrature)
        e += fp.degree == 1 && dim == 2 ? " one-point (hourglass control)" : " reduced";
      return e;
    };
    Json fe = nullptr;
    if (model.fe)
      fe = Json{{"element", element()},
                {"degree", fp.degree},
                {"quadrature", fp.reduced_quadrature ? "reduced" : "full"},
                {"cells", model.fe->get_triangulation().n_global_active_cells()},
                {"elements_through_thickness", fp.mesh.elements_through_thickness}};
    Json sph = nullptr;
    if (model.sph)
      sph = Json{{"particle_spacing", json_number(model.sph_params.dx)},
                 {"smoothing_length", json_number(model.sph->smoothing_length())},
                 {"particles", model.sph->n_particles()}};
    Json hybrid = nullptr;
    if (settings.mode == Mode::hybrid)
      {
        Json windows = Json::array();
        for (const auto &w : model.windows)
          windows.push_back(Json{json_number(w.x0), json_number(w.x1)});
        hybrid = Json{{"far_field_element", element()},
                      {"windows", windows},
                      {"overlap_thickness", json_number(model.overlap)}};
      }
    return Json{{"case", case_file},
                {"mode", to_string(settings.mode)},
                {"dimension", dim},
                {"stress_state", to_string(settings.stress_state)},
                {"end_time", json_number(settings.end_time)},
                {"striker", model.striker.enabled ?
                              Json{{"mass", json_number(model.striker.mass)},
                                   {"velocity", json_number(model.striker.initial_speed)},
                                   {"nose", model.striker.nose},
                                   {"position", json_number(model.striker.x0)}} :
                              Json(nullptr)},
                {"notches", notches},
                {"particle_spacing", model.sph ? json_number(model.sph_params.dx) : Json(nullptr)},
                {"fe", fe},
                {"sph", sph},
                {"hybrid", hybrid},
                {"version", project_version},
                {"git", git_hash}};
  }

  template <int dim>
  void
  Simulation<dim>::Impl::write_summary(const std::string &status, const std::string &message)
  {
    const StepReport r  = make_report();
    const auto       dp = model.max_damage_and_plastic_strain();
    const auto   eroded = model.fe ? model.fe->eroded_cell_centres() : std::vector<Point<dim>>();
    const double t_erode =
      model.fe ? model.fe->first_erosion_time() : std::numeric_limits<double>::infinity();
    const std::vector<Point<dim>> broken =
      model.sph ? model.sph->broken_spring_reference_positions() : std::vector<Point<dim>>();
    const double t_break = model.sph ? model.sph->first_break_time() : -1.;
    // Pseudo-spring SPH separates material without breaking a spring when
    // the two particles of an intact spring move apart beyond the kernel
    // support 2h: the pair then carries no force (its kernel weight and
    // gradient are zero). A crack opened that way is failed material as
    // much as one of broken springs (a notch crack at dx = 1 mm ran through
    // the ligament with springs of damage 0.6 stretched to 8 dx), so the
    // classifier takes both; reference midpoints, as for broken springs.
    std::vector<Point<dim>> separated;
    if (model.sph && model.sph_params.neighbours == SPHSolver<dim>::Neighbours::pseudo_spring)
      {
        const auto  &sp    = *model.sph;
        const double reach = 2. * sp.smoothing_length();
        for (std::size_t k = 0; k < sp.n_springs(); ++k)
          if (sp.spring_factor(k) > 0.)
            {
              const auto [i, j] = sp.spring_pair(k);
              if ((sp.position(i) - sp.position(j)).norm() >= reach)
                separated.push_back(
                  Point<dim>(0.5 * (sp.reference_position(i) + sp.reference_position(j))));
            }
      }

    // Energy partition: plastic work by zone (FailureZones: notch,
    // supports, under the striker, elsewhere), and "fracture", the plastic
    // work of the particles that lost a spring (the failed material).
    const FailureZones  zones(model.geometry, model.striker);
    const unsigned int  nz = zones.zones().size();
    std::vector<double> zw(nz + 1, 0.);
    if (model.fe)
      {
        for (const auto &cw : model.fe->cell_plastic_work())
          zw[zones.zone_of(Point<2>(cw.first[0], cw.first[1]))] += cw.second;
        Utilities::MPI::sum(zw, comm, zw);
      }
    if (model.sph)
      {
        const auto  &sp   = *model.sph;
        const double rho0 = model.material.density();
        for (std::size_t i = 0; i < sp.n_particles(); ++i)
          {
            const auto k = sp.kind(i);
            if (!(k == SPHSolver<dim>::Kind::free ||
                  (k == SPHSolver<dim>::Kind::fixed && sp.wall(i) && model.sph_params.wall_stress)))
              continue;
            const double w = sp.mass(i) / rho0 * sp.state(i).w_p;
            const auto   X = sp.reference_position(i);
            zw[sp.n_broken_springs_of(i) > 0 ? nz : zones.zone_of(Point<2>(X[0], X[1]))] += w;
          }
      }
    // The failed points of each side with their own size: an eroded cell
    // stands for an element height, a broken spring for a particle spacing
    // (a hybrid run has both; the bins are the finer of the two).
    FailureEvidence evidence = make_failure_evidence(std::vector<Point<dim>>(), 0., model.striker);
    if (model.fe)
      add_failed_points(evidence, eroded,
                        model.geometry.height() / model.fe_params.mesh.elements_through_thickness);
    if (model.sph)
      {
        add_failed_points(evidence, broken, model.sph_params.dx);
        add_failed_points(evidence, separated, model.sph_params.dx);
      }
    evidence.beam_bottom_y        = r.midspan_u[1];
    const FailureReport failure   = classify_failure(model.geometry, model.striker, evidence);
    const double        hourglass = model.fe ? model.fe->hourglass_energy() : 0.; // collective
    const NumericalWork nw        = numerical_work(r);                            // collective
    const unsigned int  n_eroded_by_damage =
      model.fe ? model.fe->n_cells_eroded_by_damage() : 0; // collective
    const ImpactEvidence impact    = impact_evidence(r);    // collective
    const Json           fragments = fragments_json(model); // collective
    const double         wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_wall).count();
    if (!is_root)
      return;
    {
      // The last screen line: the failure mode and the failed material the
      // mode has (broken springs in SPH, eroded cells in FE).
      std::ostringstream line;
      line << "result: " << failure.mode << (failure.perforation ? ", perforation" : "");
      if (model.sph)
        line << ", " << broken.size() << " broken spring" << (broken.size() == 1 ? "" : "s");
      if (model.fe)
        line << ", " << eroded.size() << " eroded cell" << (eroded.size() == 1 ? "" : "s");
      result_line = line.str();
    }
    Json j;
    j["status"]                    = status;
    j["message"]                   = message;
    j["run"]                       = run_json();
    j["mode"]                      = to_string(settings.mode);
    j["output"]                    = folder.path();
    j["dimension"]                 = dim;
    j["time"]                      = json_number(time);
    j["steps"]                     = step_number;
    j["wall_time"]                 = json_number(wall);
    j["final_midspan_deflection"]  = json_number(-r.midspan_u[1]);
    j["peak_midspan_deflection"]   = json_number(peak_deflection);
    j["striker_velocity"]          = json_number(model.striker.velocity[1]);
    j["peak_contact_force"]        = json_number(peak_force);
    j["max_damage"]                = json_number(dp.first);
    j["max_plastic_strain"]        = json_number(dp.second);
    j["eroded_cells"]              = eroded.size();
    j["cells_eroded_by_damage"]    = n_eroded_by_damage;
    j["cells_eroded_by_inversion"] = eroded.size() - n_eroded_by_damage;
    j["first_erosion_time"]        = json_number(t_erode);
    j["first_eroded_cell"]         = first_point_json(eroded);
    j["broken_springs"]            = broken.size();
    j["separated_springs"]         = separated.size();
    // How the springs broke: by damage, or by the separation safety net.
    const std::size_t by_damage       = model.sph ? model.sph->n_springs_broken_by_damage() : 0;
    j["springs_broken_by_damage"]     = by_damage;
    j["springs_broken_by_separation"] = broken.size() - by_damage;
    j["nonlocal_length"]              = json_number(model.material.nonlocal_length());
    j["first_break_time"]             = t_break >= 0 ? json_number(t_break) : Json(nullptr);
    j["first_broken_spring"]          = first_point_json(broken);
    j["particles"]                    = model.sph ? model.sph->n_particles() : 0;
    j["slave_particles"]              = model.coupling ? model.coupling->n_slaves() : 0;
    j["fe_cells"]      = model.fe ? model.fe->get_triangulation().n_global_active_cells() : 0;
    j["eroded_region"] = region_json(eroded);
    add_failure_summary(j, failure);
    j["fragments"] = fragments;
    if (j["fragments"]["count"].get<std::size_t>() > 0)
      j["perforation"] = true; // a piece of the beam left it
    j["impact"] = impact_summary_json(impact, impact_state(impact));
    if (model.geometry.kind == Geometry::Kind::rod)
      j["rod"] = rod_json(measure_rod(model));
    j["energy_partition"] = energy_partition_json(r, zones, zw);
    j["energy"] = energy_json(r, hourglass, model.coupling ? model.coupling->interface_work() : 0.);
    j["energy"]["ejected"] = json_number(model.ejected_energy()); // part of "eroded"
    // The work of the numerical terms, each apart, and their sum against
    // the input energy.
    const double nw_sum =
      nw.fe_bulk_viscosity + nw.fe_hourglass + nw.sph_viscosity + nw.sph_hourglass;
    j["numerical_work"] =
      Json{{"fe_bulk_viscosity", json_number(nw.fe_bulk_viscosity)},
           {"fe_hourglass", json_number(nw.fe_hourglass)},
           {"sph_viscosity", json_number(nw.sph_viscosity)},
           {"sph_hourglass", json_number(nw.sph_hourglass)},
           {"sum", json_number(nw_sum)},
           {"fraction_of_input", json_number(r.input != 0. ? nw_sum / std::abs(r.input) : 0.)}};
    write_json_atomically(folder.file("summary.json"), j);
  }

  template <int dim>
  void
  Simulation<dim>::Impl::track_impact(const StepReport &r)
  {
    beam_kinetic_peak = std::max(beam_kinetic_peak, r.fe.kinetic + r.sph.kinetic);
  }

  template <int dim>
  ImpactEvidence
  Simulation<dim>::Impl::impact_evidence(const StepReport &r)
  {
    ImpactEvidence e;
    e.striker              = model.striker.enabled;
    e.beam_kinetic         = r.fe.kinetic + r.sph.kinetic;
    e.beam_kinetic_peak    = beam_kinetic_peak;
    e.striker_kinetic      = r.striker_kinetic;
    e.kinetic_fraction_max = checks.impact_end_kinetic_fraction;
    if (!e.striker)
      return e;
    e.striker_initial_speed = model.striker.initial_speed;
    e.striker_vy            = model.striker.velocity[1];
    // The struck face under the nose (a lower point if a notch takes it away).
    const auto  &g = model.geometry;
    const double x = model.striker.x0;
    for (const double y : {g.height(), 0.5 * g.height(), 0.})
      if (g.inside(x, y))
        {
          const auto p = model.probe(Point<3>(x, y, 0.5 * g.breadth));
          if (p.found)
            e.beam_vy = p.v[1];
          break;
        }
    return e;
  }

  // "HyBeam0" and the format digit: 2 when MaterialPointState gained the
  // yield-function cache, 3 when the FE part gained the hourglass states of
  // one-point Q1, 4 since the model writes its bodies in turn (FE, SPH,
  // striker) and then the coupling, 5 with the beam's peak kinetic energy
  // (the impact rule).
  constexpr std::uint64_t checkpoint_magic = 0x48794265616d3036ULL; // "HyBeam06"

  // Checkpoint: one binary file per rank, written to a temporary name and
  // renamed, then meta.txt (step, time, ranks) written the same way by rank
  // 0. A crash while writing leaves the previous checkpoint usable.
  template <int dim>
  void
  Simulation<dim>::Impl::save_state(std::ostream &out) const
  {
    for (const double x : {time, dt_last, dt_initial, next_output, next_history, max_input,
                           peak_force, peak_deflection, beam_kinetic_peak})
      put(out, x);
    put(out, warned_energy);
    model.save(out);
  }

  template <int dim>
  void
  Simulation<dim>::Impl::load_state(std::istream &in)
  {
    for (double *x : {&time, &dt_last, &dt_initial, &next_output, &next_history, &max_input,
                      &peak_force, &peak_deflection, &beam_kinetic_peak})
      get(in, *x);
    get(in, warned_energy);
    model.load(in);
  }

  template <int dim>
  void
  Simulation<dim>::Impl::keep_good_state(const bool in_series)
  {
    std::ostringstream s(std::ios::binary);
    save_state(s);
    good_state = std::move(s).str();
    good_step  = step_number;
    if (history)
      good_history_length = history->length();
    good_time    = time;
    good_written = in_series;
  }

  // @p state: the bytes of save_state() of step good_step (the last good
  // state of a numerical fault) instead of the current state.
  template <int dim>
  void
  Simulation<dim>::Impl::write_checkpoint(const std::string *state)
  {
    const unsigned int rank  = Utilities::MPI::this_mpi_process(comm);
    const unsigned int nproc = Utilities::MPI::n_mpi_processes(comm);
    const unsigned int step  = state ? good_step : step_number;
    if (is_root)
      {
        safe_file::ensure_folder(folder.file("checkpoint"));
        // The histories up to now on disk, and history.h5 as it is then.
        if (history)
          history->copy_h5(folder.file(checkpoint_file("history", step, ".h5")));
      }
    MPI_Barrier(comm);
    const std::string name = folder.file(checkpoint_file("rank-" + std::to_string(rank), step));
    {
      std::ostringstream out(std::ios::binary);
      put(out, checkpoint_magic);
      put(out, static_cast<std::uint64_t>(step));
      if (state)
        out.write(state->data(), static_cast<std::streamsize>(state->size()));
      else
        save_state(out);
      HYBEAM_CHECK_INPUT(out.good(), "writing the checkpoint '", name, "' failed.");
      write_file_atomically(name, std::move(out).str());
    }
    MPI_Barrier(comm);
    if (is_root)
      {
        const History::Length length =
          state ? good_history_length : (history ? history->length() : History::Length());
        std::ostringstream meta;
        meta << std::setprecision(17) << "step " << step << "\ntime " << (state ? good_time : time)
             << "\nranks " << nproc << "\nhistory_rows " << length.rows << "\nhistory_csv_bytes "
             << length.csv_bytes << "\n";
        write_file_atomically(folder.file("checkpoint/meta.txt"), meta.str());
        // meta.txt names the checkpoint: the files of other steps (and
        // temporary files a kill left behind) go.
        std::error_code   ec;
        const std::string keep_suffix = "-step-" + std::to_string(step) + ".";
        for (const auto &entry : std::filesystem::directory_iterator(folder.file("checkpoint"), ec))
          {
            const std::string n = entry.path().filename().string();
            if (n == "meta.txt" || n == safe_file::manifest_name)
              continue;
            const bool ours = n.rfind("rank-", 0) == 0 || n.rfind("history-", 0) == 0 ||
                              n.rfind("meta.txt.tmp.", 0) == 0;
            if (ours &&
                (n.find(keep_suffix) == std::string::npos || n.find(".tmp.") != std::string::npos))
              std::filesystem::remove(entry.path(), ec);
          }
      }
    last_checkpoint = std::chrono::steady_clock::now();
  }

  namespace
  {
    struct CheckpointHeader
    {
      std::uint64_t   step                = 0;
      bool            have_history_length = false;
      History::Length history_length;
    };

    // Read checkpoint/meta.txt of @p folder and open this rank's file in
    // @p in after its header (magic and step), checking both.
    CheckpointHeader
    open_checkpoint(const std::string &folder, const MPI_Comm comm, std::ifstream &in)
    {
      const unsigned int rank  = Utilities::MPI::this_mpi_process(comm);
      const unsigned int nproc = Utilities::MPI::n_mpi_processes(comm);
      const auto         file  = [&](const std::string &n) {
        return (std::filesystem::path(folder) / n).string();
      };
      std::ifstream meta(file("checkpoint/meta.txt"));
      HYBEAM_CHECK_INPUT(meta.good(), "--restart: no checkpoint in '", folder,
                         "' (checkpoint/meta.txt is missing).");
      CheckpointHeader h;
      std::string      word;
      double           meta_time  = 0.;
      unsigned int     meta_ranks = 0;
      meta >> word >> h.step >> word >> meta_time >> word >> meta_ranks;
      // The histories' length (recorded since the checkpoint files carry
      // their step).
      if (meta >> word && word == "history_rows" && meta >> h.history_length.rows >> word &&
          word == "history_csv_bytes" && meta >> h.history_length.csv_bytes)
        h.have_history_length = true;
      HYBEAM_CHECK_INPUT(meta_ranks == nproc, "--restart: the checkpoint was written by ",
                         meta_ranks, " MPI ranks; restart with the same number (now ", nproc, ").");
      std::string name = file(checkpoint_file("rank-" + std::to_string(rank), h.step));
      if (!std::filesystem::exists(name))
        name = file("checkpoint/rank-" + std::to_string(rank) + ".bin"); // older HyBeam
      in.open(name, std::ios::binary);
      std::uint64_t magic = 0, step = 0;
      get(in, magic);
      get(in, step);
      HYBEAM_CHECK_INPUT(
        !(in.good() && (magic >> 8) == (checkpoint_magic >> 8) && magic != checkpoint_magic),
        "--restart: '", name, "' was written by another version of HyBeam (checkpoint format ",
        static_cast<char>(magic & 0xff), "; this one reads format ",
        static_cast<char>(checkpoint_magic & 0xff), "). Rerun the case from the start.");
      HYBEAM_CHECK_INPUT(in.good() && magic == checkpoint_magic && step == h.step, "--restart: '",
                         name, "' is not a checkpoint of step ", h.step, " of this run.");
      return h;
    }
  } // namespace

  void
  check_checkpoint(const std::string &folder)
  {
    std::ifstream in;
    open_checkpoint(folder, MPI_COMM_WORLD, in);
  }

  template <int dim>
  void
  Simulation<dim>::Impl::read_checkpoint()
  {
    std::ifstream          in;
    const CheckpointHeader h = open_checkpoint(folder.path(), comm, in);
    have_history_length      = h.have_history_length;
    history_length           = h.history_length;
    const std::uint64_t step = h.step;
    step_number              = step;
    try
      {
        load_state(in);
      }
    catch (const std::exception &e)
      {
        throw InputError("--restart: " + prm::exception_text(e));
      }
    log << "restarted from the checkpoint at step " << step_number << ", t = " << time << " s"
        << std::endl;
  }

  // ---------------------------------------------------------------------
  template <int dim>
  Simulation<dim>::Simulation(ParameterHandler   &prm,
                              const CaseSettings &settings,
                              const RunFolder    &folder,
                              Log                &log,
                              const bool          restart)
    : impl(std::make_unique<Impl>(prm, settings, folder, log))
  {
    impl->restart = restart;
  }

  template <int dim>
  Simulation<dim>::~Simulation() = default;

  template <int dim>
  void
  Simulation<dim>::Impl::checkpoint_if_due()
  {
    // SIGINT/SIGTERM on any rank: checkpoint and stop. A checkpoint is
    // also due every run/checkpoint interval of wall time (rank 0's clock
    // decides for all).
    const double since_checkpoint =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count();
    const unsigned int local_flags[2] = {
      interrupt_requested() ? 1u : 0u,
      (is_root && since_checkpoint > settings.checkpoint_interval) ? 1u : 0u};
    unsigned int flags[2];
    Utilities::MPI::max(ArrayView<const unsigned int>(local_flags, 2), comm,
                        ArrayView<unsigned int>(flags, 2));
    if (flags[1] > 0)
      {
        PhaseTimer::Scope t(model.timer(), "checkpoint");
        write_checkpoint();
      }
    if (flags[0] > 0)
      {
        write_checkpoint();
        if (history)
          history->flush();
        write_summary("interrupted", "");
        log << "interrupted at step " << step_number << ", t = " << time
            << " s; checkpoint written. Continue with --restart " << folder.path() << std::endl;
        throw Interrupted("interrupted at t = " + std::to_string(time) +
                          " s; checkpoint written, continue with --restart " + folder.path());
      }
  }

  template <int dim>
  void
  Simulation<dim>::Impl::write_due_outputs()
  {
    const double T   = settings.end_time;
    const double eps = 1e-9 * T;
    if (time >= next_history - eps || time >= T - eps)
      {
        PhaseTimer::Scope t(model.timer(), "history");
        write_history_row();
        while (next_history <= time + eps)
          next_history += output.history_interval;
      }
    if (time >= next_output - eps || time >= T - eps)
      {
        PhaseTimer::Scope t(model.timer(), "output");
        write_output();
        while (next_output <= time + eps)
          next_output += settings.output_interval;
        keep_good_state(true);
      }
    else if (checks.good_state_interval > 0 && step_number % checks.good_state_interval == 0)
      {
        PhaseTimer::Scope t(model.timer(), "good state copies");
        keep_good_state(false);
      }
  }

  template <int dim>
  void
  Simulation<dim>::Impl::show_progress(const double dt, const StepReport &report)
  {
    const double T       = settings.end_time;
    const double eps     = 1e-9 * T;
    const auto   now     = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_wall).count();

    if (log.screen_is_terminal() && std::chrono::duration<double>(now - last_bar).count() > 0.25)
      {
        // one-line progress bar, redrawn in place
        last_bar                = now;
        const double       frac = time / T;
        const int          w    = 30;
        std::ostringstream bar;
        bar << "\r[" << std::string(int(frac * w), '#') << std::string(w - int(frac * w), ' ')
            << "] " << std::fixed << std::setprecision(1) << 100. * frac
            << "%  t = " << std::scientific << std::setprecision(3) << time << " s  step "
            << step_number << "  left ~" << std::fixed << std::setprecision(0)
            << (frac > 0 ? elapsed * (1 - frac) / frac : 0.) << " s \033[K";
        log.screen_only(bar.str());
      }
    if (std::chrono::duration<double>(now - last_progress).count() > settings.progress_interval ||
        time >= T - eps)
      {
        if (log.screen_is_terminal())
          log.screen_only("\r\033[K");
        last_progress     = now;
        const double frac = time / T;
        log << "step " << step_number << "  t = " << std::setprecision(4) << time
            << " s  dt = " << dt << " s (" << dt_limiter << ")  " << std::setprecision(3)
            << 100. * frac << "%  wall " << elapsed << " s  left ~"
            << (frac > 0 ? elapsed * (1 - frac) / frac : 0.) << " s  energy error "
            << report.balance_error << std::setprecision(6) << std::endl;
      }
  }

  template <int dim>
  void
  Simulation<dim>::run()
  {
    Impl &s = *impl;
    s.setup();
    s.stepping           = true;
    PhaseTimer  &timer   = s.model.timer();
    const double T       = s.settings.end_time;
    auto         dt_rule = [&]() {
      double dt = s.model.time_step(&s.dt_limiter);
      if (s.settings.maximum_time_step < dt)
        s.dt_limiter = "maximum";
      dt = std::min(dt, s.settings.maximum_time_step);
      if (s.checks.collapse_dt_at_step > 0 && s.step_number + 1 >= s.checks.collapse_dt_at_step)
        dt *= std::pow(0.5, s.step_number + 2 - s.checks.collapse_dt_at_step);
      return dt;
    };
    if (!s.restart)
      {
        s.dt_initial         = dt_rule();
        const double n_steps = T / s.dt_initial;
        s.log << "initial time step " << s.dt_initial << " s; about "
              << (n_steps < 1e15 ? std::to_string(std::llround(n_steps)) : std::to_string(n_steps))
              << " steps to t = " << T << " s" << std::endl;
        s.write_output();
        s.write_history_row();
        s.track_impact(s.make_report());
        s.next_output  = s.settings.output_interval;
        s.next_history = s.output.history_interval;
      }
    // The state at the start is the first good state (in the series unless
    // this is a restart).
    s.keep_good_state(!s.restart);
    // A checkpoint of the start: a run killed at any later moment can be
    // continued.
    if (!s.restart)
      {
        PhaseTimer::Scope t(timer, "checkpoint");
        s.write_checkpoint();
      }
    install_signal_handlers();
    const double eps = 1e-9 * T;
    while (s.time < T - eps)
      {
        s.checkpoint_if_due();
        // The stable step (what the collapse check looks at: the last step,
        // cut to end at T, can be far shorter without any trouble).
        const double dt_stable = dt_rule();
        double       dt        = dt_stable;
        if (s.time + dt > T - eps)
          dt = T - s.time;
        if (s.checks.inject_nan_at_step > 0 && s.step_number + 1 == s.checks.inject_nan_at_step)
          s.model.inject_nan();
        s.model.step(dt, s.time);
        s.time += dt;
        ++s.step_number;
        s.dt_last = dt;
        {
          PhaseTimer::Scope t(timer, "energies and checks");
          report = s.make_report();
          s.check_faults(report, dt_stable);
          s.track_impact(report);
        }
        s.peak_force      = std::max(s.peak_force, std::abs(s.model.striker.force[1]));
        s.peak_deflection = std::max(s.peak_deflection, -report.midspan_u[1]);
        s.write_due_outputs();
        s.show_progress(dt, report);
      }
    if (s.history)
      s.history->flush();
    {
      PhaseTimer::Scope t(timer, "checkpoint");
      s.write_checkpoint();
    }
    s.write_summary("completed", "");
    const std::string table = s.timing_table();
    if (s.timings_screen)
      s.log << table;
    else
      s.log.file_only(table);
    s.log << "done: " << s.step_number << " steps, t = " << s.time << " s, midspan deflection "
          << -report.midspan_u[1] << " m, energy balance error " << report.balance_error
          << std::endl;
  }

  template <int dim>
  void
  Simulation<dim>::show_timings(const bool on_screen)
  {
    impl->timings_screen = on_screen;
  }

  template <int dim>
  void
  Simulation<dim>::set_case_file(const std::string &case_file)
  {
    impl->case_file = case_file;
  }

  template <int dim>
  const std::string &
  Simulation<dim>::result_line() const
  {
    return impl->result_line;
  }

  template <int dim>
  bool
  Simulation<dim>::stepping() const
  {
    return impl->stepping;
  }

  template <int dim>
  std::string
  Simulation<dim>::Impl::timing_table() const
  {
    const auto                                 &sections = model.timer().summary();
    std::vector<std::pair<double, std::string>> rows;
    double                                      total = 0.;
    for (const auto &[name, section] : sections)
      {
        rows.emplace_back(section.wall, name);
        total += section.wall;
      }
    std::sort(rows.rbegin(), rows.rend());
    std::ostringstream out;
    out << "wall time by phase (rank 0, " << step_number << " steps):\n";
    for (const auto &[t, name] : rows)
      out << "  " << std::left << std::setw(22) << name << std::right << std::fixed
          << std::setprecision(2) << std::setw(9) << t << " s " << std::setprecision(1)
          << std::setw(6) << (total > 0. ? 100. * t / total : 0.) << "%  "
          << sections.at(name).calls << " calls\n";
    out << "  " << std::left << std::setw(22) << "sum" << std::right << std::fixed
        << std::setprecision(2) << std::setw(9) << total << " s\n";
    return out.str();
  }

  template class Simulation<2>;
  template class Simulation<3>;
} // namespace hybeam
