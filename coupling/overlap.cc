#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/utilities.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/grid_tools_cache.h>

#include <hybeam/core/binary_io.h>
#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>
#include <hybeam/coupling/overlap.h>
#include <hybeam/fem/fe_solver.h>
#include <hybeam/sph/sph_solver.h>

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>

namespace hybeam
{
  using namespace dealii;

  void
  HybridParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("hybrid");
    {
      prm.declare_entry("windows", "", Patterns::Anything(),
                        "SPH windows of mode = hybrid, each 'x0, x1' [m] (through the "
                        "whole thickness), separated by ';'. Empty: automatic, one "
                        "window around the striker axis and one around every notch on "
                        "the top or bottom face (merged where they overlap). The FE "
                        "mesh covers the rest of the beam and the clamps plus an "
                        "overlap layer on each side of every window.");
      prm::declare_real(prm, "impact half length", 0., 0., 1e3, "m",
                        "Automatic impact window: |x - striker position| below this. "
                        "0: the striker half-width plus one thickness.");
      prm.declare_entry("notch windows", "true", Patterns::Bool(),
                        "Automatic windows also around the notches.");
      prm::declare_real(prm, "notch margin", 0., 0., 1e3, "m",
                        "Automatic notch window: the notch half-width plus this. "
                        "0: one thickness.");
      prm::declare_real(prm, "overlap thickness", 2., 0., 100., "smoothing lengths h",
                        "Thickness of the overlap layer of slave particles on each side "
                        "of a window, in smoothing lengths; at least 2 (the pair reach "
                        "of the full-support mode).");
      prm::declare_selection(prm, "far field element", "one-point Q1",
                             {"one-point Q1", "fem section"},
                             "Element of the FE segments in mode = hybrid. one-point Q1: "
                             "the one-point Q1 element with hourglass control (2D; the "
                             "fastest element that gives the hybrid's answers), on the "
                             "nodes of the fem section's element (p elements along each "
                             "edge of an element of degree p, the sizes divided by p), at "
                             "most 2 particle spacings apart in the overlap; in 3D the "
                             "fem section's element. fem section: the element the fem "
                             "section sets, as in mode = fem.");
      prm.declare_entry("maximum substeps", "64", Patterns::Integer(1, 1024),
                        "Multi-time-stepping: the FE segments advance with a step n "
                        "times the SPH step (and the striker's), n the largest power of "
                        "two with n times the SPH step within the FE's own stable step, "
                        "at most this; the SPH window takes n substeps per FE step, its "
                        "slaves moving linearly between the FE positions at the two ends "
                        "(docs/theory_coupling.md). 1: every body at the smallest step. "
                        "Rounded down to a power of two.");
    }
    prm.leave_subsection();
  }

  void
  HybridParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("hybrid");
    {
      windows             = prm.get("windows");
      impact_half_length  = prm.get_double("impact half length");
      notch_windows       = prm.get_bool("notch windows");
      notch_margin        = prm.get_double("notch margin");
      overlap_factor      = prm.get_double("overlap thickness");
      one_point_far_field = prm.get("far field element") == "one-point Q1";
      maximum_substeps    = 1;
      while (2 * maximum_substeps <= static_cast<unsigned int>(prm.get_integer("maximum substeps")))
        maximum_substeps *= 2;
    }
    prm.leave_subsection();
    HYBEAM_CHECK_INPUT(overlap_factor >= 2., "hybrid/overlap thickness = ", overlap_factor,
                       " smoothing lengths is thinner than the pair reach; allowed: at "
                       "least 2 (the overlap must be at least 2h thick, docs/theory_coupling.md).");
  }

  std::vector<Window>
  hybrid_windows(const HybridParameters &p,
                 const Geometry         &g,
                 const Striker          &striker,
                 const double            dx,
                 const double            overlap)
  {
    const double        H = g.height();
    std::vector<Window> w;
    if (!p.windows.empty())
      {
        for (const auto &v :
             prm::parse_number_tuples(p.windows, "hybrid/windows", 2, 2, "a window 'x0, x1' [m]"))
          {
            HYBEAM_CHECK_INPUT(v[1] > v[0], "hybrid/windows: the window '", v[0], ", ", v[1],
                               "' has x1 <= x0; allowed: x0 < x1.");
            w.push_back({v[0], v[1]});
          }
        HYBEAM_CHECK_INPUT(!w.empty(), "hybrid/windows = '", p.windows, "' gives no window.");
      }
    else
      {
        const double a = p.impact_half_length > 0 ? p.impact_half_length : striker.half_width + H;
        w.push_back({striker.x0 - a, striker.x0 + a});
        if (p.notch_windows)
          for (const auto &n : g.notches)
            if (n.face == Notch::Face::bottom || n.face == Notch::Face::top)
              {
                const double m = p.notch_margin > 0 ? p.notch_margin : H;
                w.push_back({n.position - 0.5 * n.width - m, n.position + 0.5 * n.width + m});
              }
        // Keep automatic windows inside the span with room for the overlap.
        const bool   beam = g.kind == Geometry::Kind::beam;
        const double lo =
          (beam && g.left_clamped() ? -0.5 * g.span : g.x_min()) + overlap + 2. * dx;
        const double hi =
          (beam && g.right_clamped() ? 0.5 * g.span : g.x_max()) - overlap - 2. * dx;
        HYBEAM_CHECK_INPUT(striker.x0 > lo && striker.x0 < hi, "striker/position = ", striker.x0,
                           " m puts the impact zone outside the part of the free span where the "
                           "hybrid mode can place its SPH window ([",
                           lo, ", ", hi,
                           "] m: the span less the overlap layer); allowed: a striker over the "
                           "free span, or explicit hybrid/windows.");
        for (auto &x : w)
          x = {std::max(x.x0, lo), std::min(x.x1, hi)};
      }

    // Snap to the faces of the global SPH lattice (as SPHSolver::setup
    // builds it: cells of size extent/round(extent/dx) from x_min).
    const double ext = g.x_max() - g.x_min();
    const double s   = ext / std::max(1L, std::lround(ext / dx));
    for (auto &x : w)
      {
        x.x0 = g.x_min() + std::round((x.x0 - g.x_min()) / s) * s;
        x.x1 = g.x_min() + std::round((x.x1 - g.x_min()) / s) * s;
      }
    std::sort(w.begin(), w.end(), [](const Window &a, const Window &b) { return a.x0 < b.x0; });
    // Merge windows whose overlap layers would touch.
    std::vector<Window> merged;
    for (const auto &x : w)
      if (!merged.empty() && x.x0 <= merged.back().x1 + 2. * overlap + 1e-9 * s)
        merged.back().x1 = std::max(merged.back().x1, x.x1);
      else
        merged.push_back(x);

    const bool   beam    = g.kind == Geometry::Kind::beam;
    const double span_lo = beam && g.left_clamped() ? -0.5 * g.span : g.x_min();
    const double span_hi = beam && g.right_clamped() ? 0.5 * g.span : g.x_max();
    for (const auto &x : merged)
      {
        HYBEAM_CHECK_INPUT(x.x1 - x.x0 >= 2. * s, "hybrid: the window [", x.x0, ", ", x.x1,
                           "] m is narrower than two particle spacings (", 2. * s,
                           " m); make it wider or sph/particle spacing smaller.");
        HYBEAM_CHECK_INPUT(x.x0 - overlap > span_lo + 1e-9 * s &&
                             x.x1 + overlap < span_hi - 1e-9 * s,
                           "hybrid: the window [", x.x0, ", ", x.x1,
                           "] m with its overlap layer of ", overlap,
                           " m on each side reaches beyond the free span [", span_lo, ", ", span_hi,
                           "] m (into a clamp or past an end); allowed: windows with their "
                           "overlap inside the span.");
      }
    return merged;
  }

  // ---------------------------------------------------------------------
  template <int dim>
  OverlapCoupling<dim>::OverlapCoupling(FESolver<dim> &f, SPHSolver<dim> &s)
    : fe(f)
    , sph(s)
  {}

  template <int dim>
  void
  OverlapCoupling<dim>::setup(const std::vector<Window> &windows)
  {
    const auto               &dh  = fe.get_dof_handler();
    const FiniteElement<dim> &fes = dh.get_fe();
    dofs_per_cell                 = fes.n_dofs_per_cell();
    const MappingQ1<dim> mapping;
    const unsigned int   p = fe.get_parameters().degree;
    const QGauss<dim>    quadrature(fe.get_parameters().reduced_quadrature ? p : p + 1);
    const auto          &partitioner = fe.displacement().get_partitioner();

    // Index of each locally owned cell among the solver's cells.
    std::map<typename DoFHandler<dim>::active_cell_iterator, std::uint32_t> cell_index;
    {
      std::uint32_t k = 0;
      for (const auto &cell : dh.active_cell_iterators())
        if (cell->is_locally_owned())
          cell_index[cell] = k++;
    }
    GridTools::Cache<dim> cache(fe.get_triangulation(), mapping);

    slaves.clear();
    dof.clear();
    component.clear();
    N.clear();
    dN.clear();
    const double                                      tol = 1e-9 * sph.particle_spacing();
    std::vector<types::global_dof_index>              dofs(dofs_per_cell);
    typename Triangulation<dim>::active_cell_iterator hint;
    for (std::size_t i = 0; i < sph.n_particles(); ++i)
      {
        const Point<dim> X    = sph.reference_position(i);
        bool             free = false;
        for (const auto &w : windows)
          free = free || (X[0] > w.x0 + tol && X[0] < w.x1 - tol);
        if (free)
          continue;
        sph.set_kind(i, SPHSolver<dim>::Kind::slave);
        const auto found = GridTools::find_active_cell_around_point(cache, X, hint);
        HYBEAM_CHECK_INPUT(found.first.state() == IteratorState::valid,
                           "hybrid: the overlap particle at (", X,
                           ") m is not inside the FE mesh.");
        hint = found.first;
        const typename DoFHandler<dim>::active_cell_iterator cell(&fe.get_triangulation(),
                                                                  found.first->level(),
                                                                  found.first->index(), &dh);
        const Point<dim> xi = GeometryInfo<dim>::project_to_unit_cell(found.second);
        FEValues<dim>    fev(mapping, fes, Quadrature<dim>(xi), update_values | update_gradients);
        fev.reinit(cell);
        cell->get_dof_indices(dofs);
        Slave s;
        s.particle = std::uint32_t(i);
        s.cell     = cell_index.at(cell);
        s.first    = std::uint32_t(N.size());
        // nearest quadrature point (in the unit cell)
        double best = 1e30;
        for (unsigned int q = 0; q < quadrature.size(); ++q)
          if (quadrature.point(q).distance(xi) < best)
            {
              best = quadrature.point(q).distance(xi);
              s.q  = q;
            }
        for (unsigned int k = 0; k < dofs_per_cell; ++k)
          {
            const unsigned int c = fes.system_to_component_index(k).first;
            dof.push_back(std::uint32_t(partitioner->global_to_local(dofs[k])));
            component.push_back(static_cast<unsigned char>(c));
            N.push_back(fev.shape_value_component(k, 0, c));
            dN.push_back(fev.shape_grad_component(k, 0, c));
          }
        slaves.push_back(s);
      }
    work = 0.;
    f_prev.assign(slaves.size(), Tensor<1, dim>());
    last_force = Tensor<1, dim>();
  }

  template <int dim>
  void
  OverlapCoupling<dim>::gather()
  {
    const auto &u = fe.displacement();
    const auto &v = fe.velocity();
    for (const auto &s : slaves)
      {
        Tensor<1, dim> us, vs;
        for (unsigned int k = 0; k < dofs_per_cell; ++k)
          {
            const std::uint32_t e = s.first + k;
            us[component[e]] += N[e] * u.local_element(dof[e]);
            vs[component[e]] += N[e] * v.local_element(dof[e]);
          }
        Point<dim> x = sph.reference_position(s.particle);
        x += us;
        sph.set_position(s.particle, x);
        sph.set_velocity(s.particle, vs);
      }
  }

  template <int dim>
  void
  OverlapCoupling<dim>::set_slave_state()
  {
    const auto &u     = fe.displacement();
    const auto &cells = fe.cell_data();
    // m = rho0 sx sy sz (sz = breadth in 2D)
    const double rho_ref =
      sph.n_particles() > 0 ?
        sph.mass(0) / (sph.lattice_spacing(0) * sph.lattice_spacing(1) * sph.lattice_spacing(2)) :
        0.;
    for (const auto &s : slaves)
      {
        Tensor<2, dim> F = unit_symmetric_tensor<dim>();
        for (unsigned int k = 0; k < dofs_per_cell; ++k)
          {
            const std::uint32_t e = s.first + k;
            for (unsigned int d = 0; d < dim; ++d)
              F[component[e]][d] += u.local_element(dof[e]) * dN[e][d];
          }
        const double J        = determinant(F);
        sph.state(s.particle) = cells[s.cell].states[s.q];
        // In-plane (areal) density in 2D, as the SPH side keeps it.
        sph.set_density(s.particle, J > 0 ? rho_ref / J : rho_ref);
      }
  }

  template <int dim>
  void
  OverlapCoupling<dim>::add_to_fe(const std::size_t k, const Tensor<1, dim> &f)
  {
    if (f.norm_square() == 0.)
      return;
    for (unsigned int i = 0; i < dofs_per_cell; ++i)
      {
        const std::uint32_t e = slaves[k].first + i;
        if (N[e] != 0.)
          fe.add_force_to_acceleration(dof[e], N[e] * f[component[e]]);
      }
  }

  template <int dim>
  void
  OverlapCoupling<dim>::scatter(const double dt)
  {
    // Work of the interface forces over the step as velocity Verlet
    // integrates it: (f^n + f^{n+1})/2 . (x^{n+1} - x^n), with x^{n+1} - x^n
    // = dt v^{n+1/2} (the velocities gathered this step).
    double         dw = 0.;
    Tensor<1, dim> total;
    for (std::size_t k = 0; k < slaves.size(); ++k)
      {
        const Tensor<1, dim> f = sph.force(slaves[k].particle);
        dw += 0.5 * dt * ((f + f_prev[k]) * sph.velocity(slaves[k].particle));
        f_prev[k] = f;
        total += f;
        add_to_fe(k, f);
      }
    work += dw;
    last_force = total;
  }

  template <int dim>
  void
  OverlapCoupling<dim>::begin_substeps()
  {
    x_start.resize(slaves.size());
    for (std::size_t k = 0; k < slaves.size(); ++k)
      x_start[k] = sph.position(slaves[k].particle);
  }

  template <int dim>
  void
  OverlapCoupling<dim>::gather_end_of_substeps()
  {
    gather();
    x_end.resize(slaves.size());
    v_step.resize(slaves.size());
    for (std::size_t k = 0; k < slaves.size(); ++k)
      {
        x_end[k]  = sph.position(slaves[k].particle);
        v_step[k] = sph.velocity(slaves[k].particle);
      }
    // The impulse the window's first half kick gives with the slave forces
    // at the start of the step.
    f_start = f_prev;
    impulse.resize(slaves.size());
    substep_time = 0.;
    for (std::size_t k = 0; k < slaves.size(); ++k)
      impulse[k] = Tensor<1, dim>();
  }

  template <int dim>
  void
  OverlapCoupling<dim>::place_slaves(const unsigned int j, const unsigned int n)
  {
    // x_start + theta (x_end - x_start): the FE drift moved the nodes by
    // dt_FE v^{n+1/2}, so the slaves move at the FE mid-step velocity.
    const double theta = double(j) / double(n);
    for (std::size_t k = 0; k < slaves.size(); ++k)
      {
        const std::uint32_t i = slaves[k].particle;
        sph.set_position(i, j == n ? x_end[k] : x_start[k] + theta * (x_end[k] - x_start[k]));
        sph.set_velocity(i, v_step[k]);
      }
  }

  template <int dim>
  void
  OverlapCoupling<dim>::accumulate_substep(const double dt)
  {
    // The impulse of the slave forces over the substep as the window's two
    // half kicks apply it, dt (f_j + f_{j+1}) / 2, and its work at the
    // slaves' (constant) velocity.
    double dw = 0.;
    for (std::size_t k = 0; k < slaves.size(); ++k)
      {
        const Tensor<1, dim> f = sph.force(slaves[k].particle);
        const Tensor<1, dim> I = 0.5 * dt * (f + f_prev[k]);
        dw += I * v_step[k];
        impulse[k] += I;
        f_prev[k] = f;
      }
    substep_time += dt;
    work += dw;
  }

  template <int dim>
  void
  OverlapCoupling<dim>::scatter_substeps()
  {
    // The FE's two half kicks over its step dt = sum of the substeps give
    // dt/2 (f_start + f_end) = the impulse the window gave the slaves, so
    // momentum is exchanged exactly and, the slaves moving at the FE
    // mid-step velocity, so is the work (docs/theory_coupling.md):
    // f_end = 2 impulse / dt - f_start.
    Tensor<1, dim> total;
    f_end.resize(slaves.size());
    for (std::size_t k = 0; k < slaves.size(); ++k)
      {
        f_end[k] = (2. / substep_time) * impulse[k] - f_start[k];
        total += f_end[k];
        add_to_fe(k, f_end[k]);
      }
    last_force = total;
  }

  template <int dim>
  void
  OverlapCoupling<dim>::end_substeps()
  {
    // After the FE's end kick: its accelerations carry the slave forces at
    // the end of the step, f_prev, into the next step's first half kick.
    for (std::size_t k = 0; k < slaves.size(); ++k)
      add_to_fe(k, f_prev[k] - f_end[k]);
  }

  using binary::put;

  template <int dim>
  void
  OverlapCoupling<dim>::save(std::ostream &out) const
  {
    put(out, static_cast<std::uint64_t>(slaves.size()));
    put(out, work);
    put(out, last_force);
    binary::put_raw(out, f_prev.data(), f_prev.size());
  }

  template <int dim>
  void
  OverlapCoupling<dim>::load(std::istream &in)
  {
    binary::Reader r(in, "coupling checkpoint");
    const auto     n = r.value<std::uint64_t>();
    HYBEAM_CHECK_INPUT(n == slaves.size(), "the checkpoint has ", n,
                       " slave particles, this case has ", slaves.size());
    r.value(work);
    r.value(last_force);
    r.raw(f_prev.data(), f_prev.size());
  }

  template class OverlapCoupling<2>;
  template class OverlapCoupling<3>;
} // namespace hybeam
