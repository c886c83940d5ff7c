#include <deal.II/base/utilities.h>

#include <hybeam/core/binary_io.h>
#include <hybeam/core/exceptions.h>
#include <hybeam/coupling/model.h>
#include <hybeam/fem/mesh.h>
#include <hybeam/io/log.h>

#include <algorithm>
#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>

namespace hybeam
{
  using namespace dealii;


  template <int dim>
  Model<dim>::Model(ParameterHandler &prm, MPI_Comm c)
    : comm(c)
    , timers(std::make_unique<PhaseTimer>())
  {
    settings.parse_parameters(prm);
    geometry.parse_parameters(prm);
    material.parse_parameters(prm);
    material.set_stress_state(settings.stress_state);
    jaw_material = material; // jaws: the same material as the beam
    striker.parse_parameters(prm, geometry.height());
    fe_params.parse_parameters(prm);
    sph_params.parse_parameters(prm);
    hybrid_params.parse_parameters(prm);
    initial_velocity.parse_parameters(prm);
  }

  template <int dim>
  void
  Model<dim>::setup(Log *log)
  {
    std::ostringstream info;
    const Mode         mode     = settings.mode;
    const bool         want_sph = mode != Mode::fem;
    if (want_sph)
      HYBEAM_CHECK_INPUT(Utilities::MPI::n_mpi_processes(comm) == 1, "mode = ", to_string(mode),
                         " runs on one MPI rank in this version (started on ",
                         Utilities::MPI::n_mpi_processes(comm),
                         "); mode = fem runs on several. The SPH side uses the cores "
                         "of one rank through threads (sph/threads).");
    const std::vector<Box2D> holes =
      mode == Mode::hybrid ? setup_hybrid_layout(info) : std::vector<Box2D>();
    create_bodies(holes, info);
    initial_forces_and_limits(info);
    log_bodies(info);
    log_time_steps(info);
    setup_text = info.str();
    if (log)
      *log << setup_text << std::endl;
    input0 = (striker.enabled ? striker.initial_kinetic_energy() : 0.) + fe_energies().kinetic +
             sph_energies().kinetic;
  }

  template <int dim>
  std::vector<Box2D>
  Model<dim>::setup_hybrid_layout(std::ostream &info)
  {
    const double       H = geometry.height();
    std::vector<Box2D> holes;
    overlap = hybrid_params.overlap_factor * sph_params.h_over_dx * sph_params.dx;
    windows = hybrid_windows(hybrid_params, geometry, striker, sph_params.dx, overlap);
    // The FE ends on the first column of slaves (half a lattice spacing
    // outside the window): the free-slave springs then carry the
    // material between the FE face and the free particles, and the
    // force on those slaves acts on the FE face itself. With the face
    // at the window edge the FE stress between the slaves and the face
    // is unloaded, the slaves take that low stress, and the first free
    // column localises strain (docs/theory_coupling.md).
    const double ext = geometry.x_max() - geometry.x_min();
    lattice_dx       = ext / std::max(1L, std::lround(ext / sph_params.dx));
    if (hybrid_params.one_point_far_field && dim == 2)
      {
        // One-point Q1 segments on the nodes of the fem section's
        // element (p elements for each element of degree p), at most
        // 2 dx apart. On fewer nodes the one-point element samples the
        // bending strain too far from the faces: a coarse flawless beam
        // that tears at its supports with Q2 (or one-point Q1 on the
        // same nodes) was punched instead (docs/user_guide.md).
        auto              &mesh      = fe_params.mesh;
        const unsigned int p         = fe_params.degree;
        fe_params.degree             = 1;
        fe_params.reduced_quadrature = true;
        mesh.elements_through_thickness =
          std::max<unsigned int>(p * mesh.elements_through_thickness,
                                 std::ceil(H / (2. * sph_params.dx) - 1e-9));
        if (mesh.fine_element_size > 0.)
          mesh.fine_element_size = std::min(mesh.fine_element_size / p, 2. * sph_params.dx);
        mesh.coarse_element_size = mesh.coarse_element_size / p;
        info << "hybrid: far field of one-point Q1 elements, " << mesh.elements_through_thickness
             << " through the thickness "
             << "(hybrid/far field element)\n";
      }
    for (const auto &w : windows)
      holes.push_back({w.x0 - 0.5 * lattice_dx, w.x1 + 0.5 * lattice_dx, -H, 2. * H});
    // Elements about 1-2 particle spacings in the overlap (docs/theory_coupling.md
    // §4): the node spacing (element size / degree) at most 2 dx.
    const double fine = fe_params.mesh.fine_element_size > 0 ?
                          fe_params.mesh.fine_element_size :
                          H / fe_params.mesh.elements_through_thickness;
    const double hy   = H / fe_params.mesh.elements_through_thickness;
    const double node = std::max(fine, hy) / fe_params.degree;
    HYBEAM_CHECK_INPUT(node <= 2. * sph_params.dx * (1. + 1e-9),
                       "mode = hybrid: the FE node spacing in the overlap is ", node,
                       " m (element size ", std::max(fine, hy), " m / degree ", fe_params.degree,
                       "), more than 2 sph/particle spacing = ", 2. * sph_params.dx,
                       " m; allowed: at most 2 dx (set fem/elements through thickness to "
                       "at least ",
                       std::ceil(H / (2. * sph_params.dx * fe_params.degree) - 1e-9),
                       " and fem/fine element size to at most ",
                       2. * sph_params.dx * fe_params.degree, " m).");
    return holes;
  }

  template <int dim>
  void
  Model<dim>::create_bodies(const std::vector<Box2D> &holes, std::ostream &info)
  {
    const Mode   mode    = settings.mode;
    const bool   want_fe = mode != Mode::sph, want_sph = mode != Mode::fem;
    const double H = geometry.height();
    if (want_fe)
      {
        fe = std::make_unique<FESolver<dim>>(comm, fe_params, geometry, material, jaw_material);
        fe->setup(striker.x0, striker.half_width, holes);
        if (mode == Mode::hybrid)
          {
            // The strip between the FE face and the window edge has no
            // particle mass of its own (the slaves have none): the FE takes it.
            const double m = fe->add_boundary_layer_mass(boundary_id::window, 0.5 * lattice_dx);
            info << "hybrid: " << m << " kg of the strips between the FE faces and the "
                 << "windows lumped at the FE face nodes\n";
          }
      }
    if (want_sph)
      {
        sph = std::make_unique<SPHSolver<dim>>(sph_params, geometry, material);
        std::vector<std::array<double, 4>> regions;
        for (const auto &w : windows)
          regions.push_back({{w.x0 - overlap, w.x1 + overlap, -H, 2. * H}});
        sph->setup(regions);
      }
    if (mode == Mode::hybrid)
      {
        coupling = std::make_unique<OverlapCoupling<dim>>(*fe, *sph);
        coupling->setup(windows);
        info << "hybrid: SPH windows";
        for (const auto &x : windows)
          info << " [" << x.x0 << ", " << x.x1 << "]";
        info << " m, overlap " << overlap << " m (" << hybrid_params.overlap_factor
             << " h) on each side, " << coupling->n_slaves() << " slave particles\n";
      }
    if (fe)
      body_list.push_back(fe.get());
    if (sph)
      body_list.push_back(sph.get());
    if (striker.enabled)
      {
        striker_body = std::make_unique<StrikerBody>(striker, comm);
        body_list.push_back(striker_body.get());
      }
    if (initial_velocity.profile != InitialVelocity::Profile::none)
      {
        auto field = [&](const Point<3> &X) {
          return initial_velocity.velocity(X, geometry, material);
        };
        if (fe)
          fe->set_initial_velocity(field);
        if (sph)
          sph->set_initial_velocity(field);
      }
  }

  template <int dim>
  void
  Model<dim>::initial_forces_and_limits(std::ostream &info)
  {
    Striker *s = striker.enabled ? &striker : nullptr;
    // Both FE estimates are rounded to 6 digits: the power iteration sums
    // in a partition-dependent order, and the time step must not depend on
    // the number of MPI ranks.
    auto round6 = [](const double x) {
      if (!std::isfinite(x) || x <= 0.)
        return x;
      const double scale = std::pow(10., 5 - std::floor(std::log10(x)));
      return std::round(x * scale) / scale;
    };
    if (fe)
      dt_power = round6(fe->power_iteration_time_step());
    // Initial accelerations (and the element estimate of the time step).
    if (s)
      striker.begin_contact(std::min({fe ? dt_power : 1e30, fe ? fe->critical_time_step() : 1e30,
                                      sph ? sph->critical_time_step() : 1e30}));
    for (Body *b : body_list)
      {
        b->compute_forces(0., s);
        couple_after_forces(*b, 0.);
      }
    double dt_contact = sph ? sph->critical_time_step() : 1e30;
    if (fe)
      {
        const double dt_nodal = fe->critical_time_step();
        // The FE stability limit at the start: the power-iteration step
        // where it was measured, else the element estimate.
        const bool measured = std::isfinite(dt_power);
        if (!measured)
          dt_power = round6(dt_nodal);
        fe_calibration = round6(dt_power / dt_nodal);
        fe->set_flank_contact_time_step(dt_power);
        dt_contact = std::min(dt_contact, dt_power);
        info << "FE mesh: " << fe->get_triangulation().n_global_active_cells() << " cells, "
             << fe->get_dof_handler().n_dofs() << " dofs, Q" << fe_params.degree
             << (!fe_params.reduced_quadrature ? "" :
                 fe_params.degree == 1         ? " (one point, hourglass stiffness " +
                                           std::to_string(fe_params.hourglass_stiffness) + ")" :
                                         " (reduced quadrature)")
             << ", " << Utilities::MPI::n_mpi_processes(comm) << " rank(s), " << fe->n_threads()
             << " element-loop thread(s); mass " << fe->total_mass() << " kg"
             << (fe->n_flank_nodes() > 0 ?
                   "; notch flank contact on " + std::to_string(fe->n_flank_nodes()) + " nodes" :
                   std::string())
             << "\n"
             << "FE time step: element estimate min(l_sub/c) = " << dt_nodal << " s, ";
        if (measured)
          info << "power iteration 2/sqrt(lambda_max(M^-1 K)) = " << dt_power << " s\n";
        else
          info << "no power iteration (fem/power iterations = 0)\n";
      }
    if (striker_body)
      striker_body->set_contact_time_step(dt_contact);
  }

  template <int dim>
  void
  Model<dim>::log_bodies(std::ostream &info) const
  {
    if (sph)
      info << "SPH: " << sph->n_particles() << " particles ("
           << (coupling ? coupling->n_slaves() : 0) << " slaves), " << sph->n_springs()
           << (sph_params.neighbours == SPHSolver<dim>::Neighbours::pseudo_spring ?
                 " springs" :
                 " pairs (full support)")
           << ", dx = " << sph_params.dx << " m, h = " << sph->smoothing_length() << " m, "
           << sph->n_threads() << " thread(s); mass " << sph->total_mass()
           << " kg; time step min h/(c+|v|) = " << sph->critical_time_step() << " s\n";
  }

  template <int dim>
  void
  Model<dim>::log_time_steps(std::ostream &info)
  {
    set_time_step_scales();
    // The step rules, each body's own, and the global step, their minimum.
    const double C = settings.time_step_safety_factor;
    info << "time step:";
    if (fe)
      info << " FE " << fe->stable_time_step() << " s = " << C * fe_params.time_step_factor
           << " x the FE limit " << dt_power << " s;";
    if (sph)
      info << " SPH " << sph->stable_time_step() << " s = " << C * sph_params.time_step_factor
           << " x min h/(c+|v|);";
    std::string  limiter;
    const double dt0 = time_step(&limiter);
    info << " global " << dt0 << " s (set by " << limiter << ")";
    if (const unsigned int n = substeps(dt0); n > 1)
      info << "; multi-time-stepping: the FE step is " << n << " SPH substeps "
           << "(hybrid/maximum substeps = " << hybrid_params.maximum_substeps << ")";
  }

  template <int dim>
  void
  Model<dim>::set_time_step_scales()
  {
    const double C = settings.time_step_safety_factor;
    if (fe)
      fe->set_time_step_rule(C * fe_params.time_step_factor, fe_calibration, dt_power);
    if (sph)
      sph->set_time_step_scale(C * sph_params.time_step_factor);
  }

  template <int dim>
  double
  Model<dim>::time_step(std::string *limiter) const
  {
    // The first body with the smallest step names it (FE before SPH on a tie).
    double dt = std::numeric_limits<double>::infinity();
    for (const Body *b : body_list)
      {
        const double dt_b = b->stable_time_step();
        if (dt_b < dt)
          {
            dt = dt_b;
            if (limiter)
              *limiter = b->name();
          }
      }
    // Multi-time-stepping: the FE step is a power-of-two multiple n of the
    // window's (SPH and striker) step, cut to the FE's own stable step.
    if (fe && coupling)
      if (const unsigned int n = substeps_within(fe->stable_time_step()); n > 1)
        {
          const double dt_window = window_time_step();
          dt                     = std::min(fe->stable_time_step(), n * dt_window);
          if (limiter)
            *limiter = (dt < n * dt_window ? "fem / " : "sph x ") + std::to_string(n);
        }
    return dt;
  }

  template <int dim>
  double
  Model<dim>::window_time_step() const
  {
    double dt = std::numeric_limits<double>::infinity();
    for (const Body *b : body_list)
      if (b != fe.get())
        dt = std::min(dt, b->stable_time_step());
    return dt;
  }

  template <int dim>
  unsigned int
  Model<dim>::substeps_within(const double dt_fe) const
  {
    if (!coupling || hybrid_params.maximum_substeps < 2)
      return 1;
    // n the power of two nearest to dt_fe / dt_window (on a log scale): a
    // ratio just below 2 still gives two substeps, each within the window's
    // step, rather than one FE step per window step.
    const double ratio = dt_fe / window_time_step();
    unsigned int n     = 1;
    while (2 * n <= hybrid_params.maximum_substeps && 2 * n <= std::sqrt(2.) * ratio)
      n *= 2;
    return n;
  }

  template <int dim>
  unsigned int
  Model<dim>::substeps(const double dt) const
  {
    if (!coupling || hybrid_params.maximum_substeps < 2)
      return 1;
    // The fewest substeps (a power of two) that keep each within the window's
    // stable step; dt = time_step() gives the n it was built from.
    const double dt_window = window_time_step() * (1. + 1e-12);
    unsigned int n         = 1;
    while (n < hybrid_params.maximum_substeps && dt > n * dt_window)
      n *= 2;
    return n;
  }

  template <int dim>
  void
  Model<dim>::couple_after_forces(const Body &body, const double dt)
  {
    if (!coupling || (&body != fe.get() && &body != sph.get()))
      return;
    PhaseTimer::Scope t(*timers, "coupling");
    if (&body == fe.get())
      {
        coupling->gather();
        coupling->set_slave_state();
      }
    else
      coupling->scatter(dt);
  }

  template <int dim>
  void
  Model<dim>::step(const double dt, const double time)
  {
    const unsigned int n = substeps(dt);
    if (n > 1)
      {
        step_with_substeps(dt, time, n);
        return;
      }
    // Velocity Verlet over the bodies (docs/architecture.md, "One time
    // step"): half-step velocities at t + dt/2, positions, forces (the
    // coupling between the FE and the SPH forces), end-of-step velocities.
    Striker *s = striker.enabled ? &striker : nullptr;
    {
      PhaseTimer::Scope t(*timers, "kick and drift");
      for (Body *b : body_list)
        b->kick(0.5 * dt, time + 0.5 * dt);
      for (Body *b : body_list)
        b->drift(dt);
    }
    for (Body *b : body_list)
      {
        {
          PhaseTimer::Scope t(*timers, b->name() + " forces");
          b->compute_forces(dt, s);
        }
        couple_after_forces(*b, dt);
      }
    PhaseTimer::Scope t(*timers, "kick and drift");
    for (Body *b : body_list)
      b->kick(0.5 * dt, time + dt);
  }

  template <int dim>
  void
  Model<dim>::step_with_substeps(const double dt, const double time, const unsigned int n)
  {
    // One FE step of dt and n window substeps of dt/n (docs/architecture.md,
    // "Multi-time-stepping"). The FE kicks and drifts over dt; its forces at
    // t + dt are computed before the window's substeps, in which the slaves
    // move linearly from their start to their end positions at the FE
    // mid-step velocity; the FE's two half kicks give the slaves' impulse
    // over the substeps (OverlapCoupling::scatter_substeps()). The
    // striker acts on the window only (the window holds the striker's whole
    // footprint and one thickness more), so the FE gets no striker.
    // Few timer sections: each costs two clock reads (getrusage among them).
    Striker     *s = striker.enabled ? &striker : nullptr;
    const double h = dt / n;
    {
      PhaseTimer::Scope t(*timers, "kick and drift");
      coupling->begin_substeps();
      fe->kick(0.5 * dt, time + 0.5 * dt);
      fe->drift(dt);
    }
    {
      PhaseTimer::Scope t(*timers, "fem forces");
      fe->compute_forces(dt, nullptr);
    }
    {
      PhaseTimer::Scope t(*timers, "coupling");
      coupling->gather_end_of_substeps();
      coupling->set_slave_state();
    }
    for (unsigned int j = 1; j <= n; ++j)
      {
        const double t0 = time + (j - 1) * h;
        {
          PhaseTimer::Scope t(*timers, "kick and drift");
          for (Body *b : body_list)
            if (b != fe.get())
              b->kick(0.5 * h, t0 + 0.5 * h);
          for (Body *b : body_list)
            if (b != fe.get())
              b->drift(h);
          coupling->place_slaves(j, n);
        }
        for (Body *b : body_list)
          if (b != fe.get())
            {
              PhaseTimer::Scope t(*timers, b->name() + " forces");
              b->compute_forces(h, s);
            }
        {
          PhaseTimer::Scope t(*timers, "kick and drift");
          coupling->accumulate_substep(h);
          for (Body *b : body_list)
            if (b != fe.get())
              b->kick(0.5 * h, t0 + h);
        }
        if (!sph->fault().empty())
          break;
      }
    PhaseTimer::Scope t(*timers, "kick and drift");
    coupling->scatter_substeps();
    fe->kick(0.5 * dt, time + dt);
    coupling->end_substeps();
  }

  template <int dim>
  typename Model<dim>::Probe
  Model<dim>::probe(const Point<3> &X)
  {
    Probe r;
    if (fe)
      {
        const auto pv = fe->probe(X);
        if (pv.found)
          {
            r.u      = pv.u;
            r.v      = pv.v;
            r.stress = pv.stress;
            r.found  = true;
            return r;
          }
      }
    if (!sph)
      return r;
    constexpr std::size_t none   = std::numeric_limits<std::size_t>::max();
    std::size_t           idx    = none;
    bool                  cached = false;
    for (const auto &c : sph_probe_cache)
      if (c.first.distance(X) == 0.)
        idx = c.second, cached = true;
    if (!cached)
      {
        double best = 1e30;
        for (std::size_t i = 0; i < sph->n_particles(); ++i)
          {
            if (sph->kind(i) == SPHSolver<dim>::Kind::fixed)
              continue;
            const Point<dim> P  = sph->reference_position(i);
            double           d2 = 0.;
            for (unsigned int d = 0; d < dim; ++d)
              d2 += (P[d] - X[d]) * (P[d] - X[d]);
            if (d2 < best)
              best = d2, idx = i;
          }
        if (std::sqrt(best) > 1.5 * sph_params.dx)
          idx = none;
        sph_probe_cache.emplace_back(X, idx);
      }
    if (idx == none)
      return r;
    const auto u = sph->displacement(idx);
    const auto v = sph->velocity(idx);
    for (unsigned int d = 0; d < dim; ++d)
      r.u[d] = u[d], r.v[d] = v[d];
    const auto st = sph->state(idx).stress();
    for (unsigned int a = 0; a < 3; ++a)
      for (unsigned int b = 0; b < 3; ++b)
        r.stress[a][b] = st[a][b];
    r.found = true;
    return r;
  }

  template <int dim>
  EnergyReport
  Model<dim>::fe_energies() const
  {
    return fe ? fe->energies() : EnergyReport();
  }

  template <int dim>
  EnergyReport
  Model<dim>::sph_energies() const
  {
    return sph ? sph->energies() : EnergyReport();
  }

  template <int dim>
  double
  Model<dim>::contact_energy() const
  {
    return (striker.enabled ? striker.contact_energy : 0.) + (sph ? sph->contact_energy() : 0.) +
           (fe ? fe->contact_energy() : 0.);
  }

  template <int dim>
  std::pair<double, double>
  Model<dim>::max_damage_and_plastic_strain() const
  {
    std::pair<double, double> dp = {0., 0.};
    if (fe)
      dp = fe->max_damage_and_plastic_strain();
    if (sph)
      {
        dp.first  = std::max(dp.first, sph->max_damage());
        dp.second = std::max(dp.second, sph->max_plastic_strain());
      }
    return dp;
  }

  template <int dim>
  std::vector<Fragment>
  Model<dim>::fragments() const
  {
    std::vector<Fragment> all;
    if (fe)
      all = fe->retired_fragments();
    if (sph)
      all.insert(all.end(), sph->retired_fragments().begin(), sph->retired_fragments().end());
    return all;
  }

  template <int dim>
  std::vector<Fragment>
  Model<dim>::detached_pieces() const
  {
    std::vector<Fragment> all;
    if (fe)
      all = fe->detached_pieces();
    if (sph)
      {
        const auto pieces = sph->detached_pieces();
        all.insert(all.end(), pieces.begin(), pieces.end());
      }
    return all;
  }

  template <int dim>
  double
  Model<dim>::ejected_energy() const
  {
    // SPH fragments leave with their kinetic and internal energy; the nodes
    // of an FE fragment fly on with their kinetic energy, only the internal
    // energy of its cells leaves.
    double e = 0.;
    if (fe)
      for (const Fragment &f : fe->retired_fragments())
        e += f.internal;
    if (sph)
      for (const Fragment &f : sph->retired_fragments())
        e += f.kinetic + f.internal;
    return e;
  }

  template <int dim>
  Tensor<1, dim>
  Model<dim>::momentum() const
  {
    Tensor<1, dim> p;
    if (fe)
      {
        const auto                          &dh   = fe->get_dof_handler();
        const auto                          &fes  = dh.get_fe();
        const auto                          &m    = fe->lumped_mass();
        const auto                          &v    = fe->velocity();
        const auto                          &part = *fe->velocity().get_partitioner();
        std::vector<types::global_dof_index> dofs(fes.n_dofs_per_cell());
        std::vector<bool>                    seen(fe->n_local_dofs(), false);
        for (const auto &cell : dh.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell->get_dof_indices(dofs);
              for (unsigned int k = 0; k < dofs.size(); ++k)
                if (part.in_local_range(dofs[k]))
                  {
                    const auto l = part.global_to_local(dofs[k]);
                    if (seen[l])
                      continue;
                    seen[l] = true;
                    p[fes.system_to_component_index(k).first] +=
                      m.local_element(l) * v.local_element(l);
                  }
            }
        p = Utilities::MPI::sum(p, comm);
      }
    if (sph)
      p += sph->momentum();
    if (striker.enabled)
      for (unsigned int d = 0; d < dim; ++d)
        p[d] += striker.mass * striker.velocity[d];
    return p;
  }

  using binary::put;

  template <int dim>
  void
  Model<dim>::save(std::ostream &out) const
  {
    for (const double x : {dt_power, fe_calibration, input0})
      put(out, x);
    for (const Body *b : body_list)
      b->save(out);
    if (coupling)
      coupling->save(out);
  }

  template <int dim>
  void
  Model<dim>::load(std::istream &in)
  {
    binary::Reader r(in, "model checkpoint");
    for (double *x : {&dt_power, &fe_calibration, &input0})
      r.value(*x);
    for (Body *b : body_list)
      b->load(in);
    if (coupling)
      coupling->load(in);
    set_time_step_scales();
  }

  template <int dim>
  void
  Model<dim>::inject_nan()
  {
    if (!body_list.empty())
      body_list.front()->inject_nan();
  }

  template <int dim>
  std::string
  Model<dim>::non_finite_location() const
  {
    for (const Body *b : body_list)
      {
        const std::string w = b->non_finite_location();
        if (!w.empty())
          return w;
      }
    return {};
  }

  template class Model<2>;
  template class Model<3>;
} // namespace hybeam
