// The FE element loop: internal forces, material update, bulk viscosity,
// hourglass control, erosion and the element time-step length
// (docs/theory_fem.md, "The element loop (implementation)").
//
// FESolver::internal_forces() picks the element type (nodes and quadrature
// points, known at compile time) and runs FESolver::ElementLoop for it:
//
//   run()                       groups of cells on the threads, then assemble()
//     cell_group()              one group: (A), (B), (C) below
//       (A) cell_kinematics()   nodal values, current_length2(), gradients(),
//                               deformation(): F, F_m, J, adj F, L at all points
//       (B) update_group_materials()
//                               the material update of the group's points (2D)
//       (C) cell_forces()       linear_elastic_stress() or point_stresses() and
//                               first_piola(), hourglass_force(), nodal_forces()
//     assemble()                forces, energies and time step in cell order;
//                               describe_fault(), erode_cell()
//
// The per-cell functions are always inlined: the compiler optimises the
// loop over a group of cells as one body (the work arrays stay local, the
// loops over the points are vectorised across the calls).

#include <hybeam/core/exceptions.h>
#include <hybeam/fem/fe_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

namespace hybeam
{
  using namespace dealii;

  namespace
  {
    // Small dense helpers on dim x dim row-major arrays.
    template <int dim>
    inline double
    det(const double (&F)[dim][dim])
    {
      if constexpr (dim == 2)
        return F[0][0] * F[1][1] - F[0][1] * F[1][0];
      else
        return F[0][0] * (F[1][1] * F[2][2] - F[1][2] * F[2][1]) -
               F[0][1] * (F[1][0] * F[2][2] - F[1][2] * F[2][0]) +
               F[0][2] * (F[1][0] * F[2][1] - F[1][1] * F[2][0]);
    }

    template <int dim>
    inline void
    inverse(const double (&F)[dim][dim], const double J, double (&Fi)[dim][dim])
    {
      const double s = 1. / J;
      if constexpr (dim == 2)
        {
          Fi[0][0] = s * F[1][1];
          Fi[0][1] = -s * F[0][1];
          Fi[1][0] = -s * F[1][0];
          Fi[1][1] = s * F[0][0];
        }
      else
        {
          Fi[0][0] = s * (F[1][1] * F[2][2] - F[1][2] * F[2][1]);
          Fi[0][1] = s * (F[0][2] * F[2][1] - F[0][1] * F[2][2]);
          Fi[0][2] = s * (F[0][1] * F[1][2] - F[0][2] * F[1][1]);
          Fi[1][0] = s * (F[1][2] * F[2][0] - F[1][0] * F[2][2]);
          Fi[1][1] = s * (F[0][0] * F[2][2] - F[0][2] * F[2][0]);
          Fi[1][2] = s * (F[0][2] * F[1][0] - F[0][0] * F[1][2]);
          Fi[2][0] = s * (F[1][0] * F[2][1] - F[1][1] * F[2][0]);
          Fi[2][1] = s * (F[0][1] * F[2][0] - F[0][0] * F[2][1]);
          Fi[2][2] = s * (F[0][0] * F[1][1] - F[0][1] * F[1][0]);
        }
    }

    constexpr unsigned int
    power(const unsigned int base, const int exponent)
    {
      return exponent == 0 ? 1u : base * power(base, exponent - 1);
    }
  } // namespace

  template <int dim>
  template <unsigned int n_nodes, unsigned int n_qp>
  class FESolver<dim>::ElementLoop
  {
  public:
    static constexpr unsigned int n_dofs = n_nodes * dim;
    /// Padded stride of grad_N: n_qp rounded up to a multiple of 4 (SIMD
    /// lanes), not padded for one point.
    static constexpr unsigned int QS = n_qp == 1 ? 1 : (n_qp + 3) / 4 * 4;
    /// Cells go in groups of GC consecutive cells: (A) the kinematics of
    /// each cell of the group, (B) one material update for all their points
    /// (so that the SIMD lanes of update_points() are filled across cell
    /// boundaries), (C) the stresses and nodal forces of each cell. Threads
    /// take whole groups, so that the groups, and with them the results, do
    /// not depend on the number of threads. GC as measured in bench_fem (2D):
    /// 32 one-point cells (-13 to -20% per element-step against one), 4
    /// cells of 9 points (Q2 all plastic -6%); cells of 4 points measured
    /// faster alone.
    static constexpr unsigned int GC = dim != 2 ? 1u : n_qp == 1 ? 32u : n_qp == 9 ? 4u : 1u;
    static constexpr bool         one_point_q1 = dim == 2 && n_nodes == 4 && n_qp == 1;

    ElementLoop(FESolver     &solver,
                const double  dt,
                const bool    update_state,
                const Vector &u_in,
                const Vector &v_in,
                Vector       &f_out,
                const bool    linear_elastic)
      : s(solver)
      , dt(dt)
      , update_state(update_state)
      , linear_elastic(linear_elastic)
      , u_in(u_in)
      , v_in(v_in)
      , f_out(f_out)
      , p(solver.params.degree)
      , c_wave(std::max(solver.material.wave_speed(), solver.jaw_material.wave_speed()))
      , c1(solver.params.linear_viscosity)
      , c2(solver.params.quadratic_viscosity)
      , G(solver.material.shear_modulus())
      , lam(lame_lambda(solver.material))
    {
      AssertDimension(n_dofs, s.dofs_per_cell);
      AssertDimension(n_qp, s.n_q);
      AssertDimension(QS, s.q_stride);
      AssertDimension(s.cell_force.size(), s.cells.size() * n_dofs);
    }

    /// The per-thread driver: the groups of cells in parallel (fem/threads),
    /// then the assembly in cell order. Each cell writes only its own
    /// state, its slot of cell_force and cell_result.
    void
    run()
    {
      f_out                      = 0.;
      const std::size_t n_cells  = s.cells.size();
      const std::size_t n_groups = (n_cells + GC - 1) / GC;
      s.team.parallel_for(n_groups, [&](const std::size_t g_begin, const std::size_t g_end) {
        alignas(64) double ue[GC][n_dofs], ve[GC][n_dofs];
        alignas(64) double Gu[GC][dim][dim][QS], Gv[GC][dim][dim][QS];
        alignas(64) double Fi[GC][dim][dim][QS], Lq[GC][dim][dim][QS];
        alignas(64) double Jq[GC][QS] = {}, Jmq[GC][QS] = {}; // {}: set in (A) before use
        bool               batched[GC] = {};
        const Scratch      scratch{ue, ve, Gu, Gv, Fi, Lq, Jq, Jmq, batched};
        for (std::size_t g = g_begin; g < g_end; ++g)
          cell_group(g * GC, std::min<std::size_t>(g * GC + GC, n_cells), scratch);
      });
      assemble();
    }

  private:
    /// The work arrays of one group of cells (one set per thread), by
    /// reference: nodal values, then per point (q innermost: SIMD lanes) the
    /// displacement and velocity gradients Gu, Gv, adj F, L, J and J of the
    /// midpoint F_m. The arrays themselves are separate locals of the
    /// thread's loop in run(): held in one struct instead, BM_Q2_impact of
    /// bench_fem ran 3 to 5% slower.
    struct Scratch
    {
      double (&ue)[GC][n_dofs];
      double (&ve)[GC][n_dofs];
      double (&Gu)[GC][dim][dim][QS];
      double (&Gv)[GC][dim][dim][QS];
      double (&Fi)[GC][dim][dim][QS];
      double (&Lq)[GC][dim][dim][QS];
      double (&Jq)[GC][QS];
      double (&Jmq)[GC][QS];
      bool (&batched)[GC]; ///< material updated in (B)
    };

    /// Sums over the points of a cell, from point_stresses().
    struct PointSums
    {
      bool   erode         = false;
      bool   by_damage     = false; ///< erode because of damage (not J <= 0)
      double internal      = 0.;
      double plastic       = 0.;
      double viscous_power = 0.;
    };

    /// Lame's lambda of the linear elasticity of the power iteration
    /// (reference configuration), for plane stress in 2D where it applies.
    static double
    lame_lambda(const Material &material)
    {
      const double G   = material.shear_modulus();
      const double K   = material.bulk_modulus();
      double       lam = K - 2. * G / 3.;
      if (dim == 2 && material.stress_state() == StressState::plane_stress)
        lam = 2. * G * lam / (lam + 2. * G);
      return lam;
    }

    /// The cells [c_first, c_last) of one group: (A) the kinematics of each,
    /// (B) the material update of all their points, (C) the stresses and
    /// nodal forces of each.
    [[gnu::always_inline]] void
    cell_group(const std::size_t c_first, const std::size_t c_last, const Scratch &sc)
    {
      for (std::size_t c = c_first; c < c_last; ++c)
        cell_kinematics(c, slot_of(c, c_first), sc);
      if constexpr (dim == 2)
        if (update_state && !linear_elastic)
          update_group_materials(c_first, c_last, sc);
      for (std::size_t c = c_first; c < c_last; ++c)
        cell_forces(c, slot_of(c, c_first), sc);
    }

    /// The slot of cell c in the work arrays of its group: 0 at compile
    /// time for groups of one cell (which keeps the arrays of a cell of
    /// four points in registers: full Q1 in bench_fem 9% faster).
    static unsigned int
    slot_of(const std::size_t c, const std::size_t c_first)
    {
      return GC == 1 ? 0u : static_cast<unsigned int>(c - c_first);
    }

    /// (A) Nodal values, the current element length (for the time step),
    /// the gradients of u and v and the point kinematics of cell c.
    [[gnu::always_inline]] void
    cell_kinematics(const std::size_t c, const unsigned int slot, const Scratch &sc)
    {
      sc.batched[slot] = false;
      CellData   &cd   = s.cells[c];
      CellResult &res  = s.cell_result[c];
      res              = CellResult();
      if (cd.eroded)
        return;
      res.computed             = 1;
      double(&ue)[n_dofs]      = sc.ue[slot];
      double(&ve)[n_dofs]      = sc.ve[slot];
      const unsigned int *dofs = &s.cell_dofs[c * n_dofs];
      for (unsigned int i = 0; i < n_dofs; ++i)
        {
          ue[i] = u_in.local_element(dofs[i]);
          ve[i] = v_in.local_element(dofs[i]);
        }
      if (update_state)
        res.length2 = current_length2(dofs, ue);
      gradients(&s.grad_N[c * n_dofs * QS], ue, ve, sc.Gu[slot], sc.Gv[slot]);
      if (!linear_elastic)
        deformation(sc.Gu[slot], sc.Gv[slot], sc.Fi[slot], sc.Lq[slot], sc.Jq[slot], sc.Jmq[slot]);
    }

    /// Squared element length of the current configuration for the time
    /// step: over the p^dim sub-cells spanned by the nodes (lexicographic
    /// order), area / longest diagonal in 2D, the shortest edge in 3D.
    [[gnu::always_inline]] double
    current_length2(const unsigned int *dofs, const double (&ue)[n_dofs]) const
    {
      const unsigned int np   = p + 1;
      auto               x_of = [&](unsigned int lex, unsigned int d) {
        const unsigned int n = s.lex_to_node[lex];
        return s.node_X[dofs[n * dim + d]][d] + ue[n * dim + d];
      };
      double l2 = std::numeric_limits<double>::max();
      if constexpr (dim == 2)
        {
          // min over the sub-cells of area^2 / dmax^2, with one
          // division: the smallest fraction found by cross products.
          double num = 1., den = 0.;
          for (unsigned int j = 0; j < p; ++j)
            for (unsigned int i = 0; i < p; ++i)
              {
                const unsigned int a = i + np * j, b = a + 1, c = a + np, d4 = c + 1;
                const double       d1x = x_of(d4, 0) - x_of(a, 0), d1y = x_of(d4, 1) - x_of(a, 1);
                const double       d2x = x_of(c, 0) - x_of(b, 0), d2y = x_of(c, 1) - x_of(b, 1);
                const double       area  = 0.5 * (d1x * d2y - d1y * d2x);
                const double       dmax2 = std::max(d1x * d1x + d1y * d1y, d2x * d2x + d2y * d2y);
                if (den == 0. || area * area * den < num * dmax2)
                  {
                    num = area * area;
                    den = dmax2;
                  }
              }
          l2 = num / den;
        }
      else
        {
          for (unsigned int k = 0; k < np; ++k)
            for (unsigned int j = 0; j < np; ++j)
              for (unsigned int i = 0; i < np; ++i)
                {
                  const unsigned int a     = i + np * (j + np * k);
                  const unsigned int nb[3] = {i + 1 < np ? a + 1 : a, j + 1 < np ? a + np : a,
                                              k + 1 < np ? a + np * np : a};
                  for (const unsigned int b : nb)
                    if (b != a)
                      {
                        double s2 = 0.;
                        for (unsigned int d = 0; d < 3; ++d)
                          s2 += (x_of(a, d) - x_of(b, d)) * (x_of(a, d) - x_of(b, d));
                        l2 = std::min(l2, s2);
                      }
                }
        }
      return l2;
    }

    /// Gradients at all points: G[i][j][q] = sum_n u_n,i dN_n/dX_j (q),
    /// of the displacement (Gu) and of the velocity (Gv).
    [[gnu::always_inline]] static void
    gradients(const double *gN,
              const double (&ue)[n_dofs],
              const double (&ve)[n_dofs],
              double (&Gu)[dim][dim][QS],
              double (&Gv)[dim][dim][QS])
    {
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = 0; j < dim; ++j)
          for (unsigned int q = 0; q < QS; ++q)
            {
              Gu[i][j][q] = 0.;
              Gv[i][j][q] = 0.;
            }
      for (unsigned int n = 0; n < n_nodes; ++n)
        for (unsigned int j = 0; j < dim; ++j)
          {
            const double *g = gN + (n * dim + j) * QS;
            for (unsigned int i = 0; i < dim; ++i)
              {
                const double un = ue[n * dim + i], vn = ve[n * dim + i];
                for (unsigned int q = 0; q < QS; ++q)
                  {
                    Gu[i][j][q] += un * g[q];
                    Gv[i][j][q] += vn * g[q];
                  }
              }
          }
    }

    /// (a) At all points at once (q innermost: SIMD lanes; the padded lanes
    /// have F = I): F, the midpoint F_m = F - dt/2 Fdot, their determinants
    /// J (Jq) and J_m (Jmq), adj(F) = J F^-1 (Fi), F_m^-1 and L = Fdot F_m^-1.
    [[gnu::always_inline]] void
    deformation(const double (&Gu)[dim][dim][QS],
                const double (&Gv)[dim][dim][QS],
                double (&Fi)[dim][dim][QS],
                double (&Lq)[dim][dim][QS],
                double (&Jq)[QS],
                double (&Jmq)[QS]) const
    {
      if constexpr (dim == 2)
        {
          // The same arithmetic written out per lane, so that the
          // compiler vectorises over q (with the nested arrays of
          // the general loop below it ran lane by lane, one scalar
          // division per point).
          const double hdt = 0.5 * dt;
          for (unsigned int q = 0; q < QS; ++q)
            {
              const double g00 = Gv[0][0][q], g01 = Gv[0][1][q], g10 = Gv[1][0][q],
                           g11 = Gv[1][1][q];
              const double f00 = 1. + Gu[0][0][q], f01 = 0. + Gu[0][1][q], f10 = 0. + Gu[1][0][q],
                           f11 = 1. + Gu[1][1][q];
              const double m00 = f00 - hdt * g00, m01 = f01 - hdt * g01, m10 = f10 - hdt * g10,
                           m11 = f11 - hdt * g11;
              const double Jm  = m00 * m11 - m01 * m10;
              Jq[q]            = f00 * f11 - f01 * f10;
              Jmq[q]           = Jm;
              const double r   = 1. / Jm;
              const double i00 = r * m11, i01 = -r * m01, i10 = -r * m10, i11 = r * m00;
              // L = Fdot F_m^-1, summed as in the general loop
              const auto dot2 = [](const double a, const double b, const double c, const double d) {
                double l = a * b;
                l += c * d;
                return l;
              };
              Lq[0][0][q] = dot2(g00, i00, g01, i10);
              Lq[0][1][q] = dot2(g00, i01, g01, i11);
              Lq[1][0][q] = dot2(g10, i00, g11, i10);
              Lq[1][1][q] = dot2(g10, i01, g11, i11);
              Fi[0][0][q] = f11;
              Fi[0][1][q] = -f01;
              Fi[1][0][q] = -f10;
              Fi[1][1][q] = f00;
            }
        }
      else
        for (unsigned int q = 0; q < QS; ++q)
          {
            double F[dim][dim], Fm[dim][dim], Fmi[dim][dim], Fiq[dim][dim];
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                {
                  F[i][j]  = (i == j ? 1. : 0.) + Gu[i][j][q];
                  Fm[i][j] = F[i][j] - 0.5 * dt * Gv[i][j][q];
                }
            const double J  = det<dim>(F);
            const double Jm = det<dim>(Fm);
            Jq[q]           = J;
            Jmq[q]          = Jm;
            inverse<dim>(F, 1., Fiq); // adj(F) = J F^-1: no division
            inverse<dim>(Fm, Jm, Fmi);
            for (unsigned int i = 0; i < dim; ++i)
              for (unsigned int j = 0; j < dim; ++j)
                {
                  double l = 0.;
                  for (unsigned int k = 0; k < dim; ++k)
                    l += Gv[i][k][q] * Fmi[k][j];
                  Lq[i][j][q] = l;
                  Fi[i][j][q] = Fiq[i][j];
                }
          }
    }

    /// (B) The material update in 2D: all points of the group's cells in
    /// one call per material (the elastic-first and continued-flow updates
    /// run in SIMD lanes), for each cell whose points all have J > 0; the
    /// other cells go point by point in point_stresses().
    [[gnu::always_inline]] void
    update_group_materials(const std::size_t c_first, const std::size_t c_last, const Scratch &sc)
    {
      constexpr unsigned int NB = GC * n_qp;
      alignas(64) double     b00[NB], b01[NB], b10[NB], b11[NB], brr[NB];
      MaterialPointState    *bst[NB];
      for (unsigned int jaw = 0; jaw < 2; ++jaw)
        {
          unsigned int nb = 0;
          for (std::size_t c = c_first; c < c_last; ++c)
            {
              const unsigned int slot = slot_of(c, c_first);
              if (s.cells[c].eroded || (s.cell_is_jaw[c] ? 1u : 0u) != jaw)
                continue;
              bool valid = true;
              for (unsigned int q = 0; q < n_qp; ++q)
                valid = valid && sc.Jq[slot][q] > 0. && sc.Jmq[slot][q] > 0.;
              if (!valid)
                continue;
              sc.batched[slot] = true;
              for (unsigned int q = 0; q < n_qp; ++q, ++nb)
                {
                  b00[nb] = sc.Lq[slot][0][0][q];
                  b01[nb] = sc.Lq[slot][0][1][q];
                  b10[nb] = sc.Lq[slot][1][0][q];
                  b11[nb] = sc.Lq[slot][1][1][q];
                  brr[nb] = 1. / sc.Jq[slot][q];
                  bst[nb] = &s.cells[c].states[q];
                }
            }
          if (nb == 0)
            continue;
          try
            {
              (jaw ? s.jaw_material : s.material)
                .update_points(nb, b00, b01, b10, b11, dt, brr, bst);
            }
          catch (const NumericalFault &e)
            {
              // The update gives up at one of the points; the run stops
              // after this step (FESolver::fault()). The message goes to
              // the cell with the largest strain rate of the group.
              unsigned int worst      = 0;
              double       worst_rate = -1.;
              for (unsigned int b = 0; b < nb; ++b)
                {
                  const double rate =
                    std::abs(b00[b]) + std::abs(b01[b]) + std::abs(b10[b]) + std::abs(b11[b]);
                  if (rate > worst_rate)
                    worst = b, worst_rate = rate;
                }
              const std::size_t c = cell_of_point(c_first, c_last, bst[worst]);
              material_fault(c, e);
            }
        }
    }

    /// The cell of the group [c_first, c_last) that holds the point state
    /// @p st.
    std::size_t
    cell_of_point(const std::size_t         c_first,
                  const std::size_t         c_last,
                  const MaterialPointState *st) const
    {
      for (std::size_t c = c_first; c < c_last; ++c)
        {
          const auto &states = s.cells[c].states;
          if (!states.empty() && st >= &states.front() && st <= &states.back())
            return c;
        }
      return c_first;
    }

    /// Cell c's material update gave up (a NumericalFault of the point
    /// update): its message is kept for the fault message of the step.
    void
    material_fault(const std::size_t c, const NumericalFault &e)
    {
      CellResult &res = s.cell_result[c];
      if (!res.fault)
        {
          res.fault        = 2;
          std::string text = e.what();
          if (!text.empty() && text.back() == '.')
            text.pop_back();
          s.cell_fault_text[c] = text;
        }
    }

    /// (C) The stresses and nodal forces of cell c (into its slot of
    /// cell_force), its energies, erosion and fault flags.
    [[gnu::always_inline]] void
    cell_forces(const std::size_t c, const unsigned int slot, const Scratch &sc)
    {
      CellResult &res = s.cell_result[c];
      if (s.cells[c].eroded)
        return;
      double       *fe_loc = &s.cell_force[c * n_dofs];
      const double *gN     = &s.grad_N[c * n_dofs * QS];
      // The weighted Kirchhoff-like stress Sw and first Piola stress Pw at
      // the points (q innermost: SIMD lanes).
      alignas(64) double Pw[dim][dim][QS], Sw[dim][dim][QS];
      PointSums          sums;
      if (linear_elastic)
        linear_elastic_stress(sc.Gu[slot], &s.JxW[c * n_qp], Pw);
      else
        {
          sums = point_stresses(c, slot, sc, res, Sw);
          first_piola(Sw, sc.Fi[slot], Pw);
        }
      double Q_hg[2] = {0., 0.};
      if constexpr (one_point_q1)
        if (s.one_point_hourglass)
          hourglass_force(c, sc.ue[slot], sc.Gu[slot], res, Q_hg);

      res.erode           = sums.erode;
      res.erode_by_damage = sums.erode && sums.by_damage;
      res.internal        = sums.internal;
      res.plastic         = sums.plastic;
      res.viscous_power   = sums.viscous_power;
      if (sums.erode && update_state)
        return; // no forces; the assembly erodes it

      nodal_forces(Pw, gN, fe_loc);
      if constexpr (one_point_q1)
        if (s.one_point_hourglass)
          for (unsigned int n = 0; n < 4; ++n)
            for (unsigned int i = 0; i < 2; ++i)
              fe_loc[n * 2 + i] += s.hourglass_geometry[c].gamma[n] * Q_hg[i];
    }

    /// The first Piola stress of linear elasticity times the weight (the
    /// power iteration: reference configuration, small strain).
    [[gnu::always_inline]] void
    linear_elastic_stress(const double (&Gu)[dim][dim][QS],
                          const double *wq,
                          double (&Pw)[dim][dim][QS]) const
    {
      for (unsigned int q = n_qp; q < QS; ++q) // padded lanes
        for (unsigned int i = 0; i < dim; ++i)
          for (unsigned int j = 0; j < dim; ++j)
            Pw[i][j][q] = 0.;
      for (unsigned int q = 0; q < n_qp; ++q)
        {
          double tr = 0.;
          for (unsigned int i = 0; i < dim; ++i)
            tr += Gu[i][i][q];
          for (unsigned int i = 0; i < dim; ++i)
            for (unsigned int j = 0; j < dim; ++j)
              Pw[i][j][q] = (G * (Gu[i][j][q] + Gu[j][i][q]) + (i == j ? lam * tr : 0.)) * wq[q];
        }
    }

    /// Point by point: the erosion and fault checks (J <= 0), the material
    /// update of the points not updated in (B), the erosion by damage, and
    /// w J3 sigma with the bulk viscosity in compression into the lanes of
    /// Sw. Stops at the first point that erodes the cell.
    [[gnu::always_inline]] PointSums
    point_stresses(const std::size_t  c,
                   const unsigned int slot,
                   const Scratch     &sc,
                   CellResult        &res,
                   double (&Sw)[dim][dim][QS])
    {
      PointSums       sums;
      CellData       &cd        = s.cells[c];
      const double   *wq        = &s.JxW[c * n_qp];
      const Material &mat       = s.cell_is_jaw[c] ? s.jaw_material : s.material;
      double(&Lq)[dim][dim][QS] = sc.Lq[slot];
      double(&Jq)[QS]           = sc.Jq[slot];
      double(&Jmq)[QS]          = sc.Jmq[slot];
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = 0; j < dim; ++j)
          for (unsigned int q = 0; q < QS; ++q)
            Sw[i][j][q] = 0.;
      for (unsigned int q = 0; q < n_qp; ++q)
        {
          const double        w  = wq[q];
          const double        J  = Jq[q];
          MaterialPointState &st = cd.states[q];
          if (!(J > 0.) || !(Jmq[q] > 0.))
            {
              if (s.params.erosion && std::isfinite(J))
                {
                  sums.erode = true;
                  break;
                }
              if (!res.fault)
                {
                  res.fault   = 1; // the message is written in the assembly
                  res.fault_J = J;
                }
              continue; // no force from this point
            }
          if (update_state && !sc.batched[slot])
            {
              Tensor<2, 3> L;
              for (unsigned int i = 0; i < dim; ++i)
                for (unsigned int j = 0; j < dim; ++j)
                  L[i][j] = Lq[i][j][q];
              try
                {
                  mat.update(L, dt, 1. / J, st);
                }
              catch (const NumericalFault &e)
                {
                  material_fault(c, e);
                  continue; // no force from this point; the run stops after this step
                }
            }
          if (update_state && s.params.erosion && s.point_damage(c, q) >= s.params.erosion_damage)
            sums.erode = sums.by_damage = true;
          const double J3 = J * st.thickness_stretch;
          double       sigma[dim][dim];
          for (unsigned int i = 0; i < dim; ++i)
            for (unsigned int j = 0; j < dim; ++j)
              sigma[i][j] = st.S[i][j] - (i == j ? st.p : 0.);
          // Bulk viscosity in compression.
          double trD = 0.;
          for (unsigned int i = 0; i < dim; ++i)
            trD += Lq[i][i][q];
          if (trD < 0. && (c1 > 0. || c2 > 0.))
            {
              const double l   = s.cell_length0[c] * std::sqrt(std::abs(J)) / p;
              const double rho = mat.density() / J3;
              const double qv  = rho * l * (c2 * l * trD * trD - c1 * c_wave * trD);
              res.q_speed      = std::max(res.q_speed, c1 * c_wave - c2 * l * trD);
              sums.viscous_power += qv * (-trD) * J3 * w;
              for (unsigned int i = 0; i < dim; ++i)
                sigma[i][i] -= qv;
            }
          // w J3 sigma F^-T = (w lambda_z sigma) adj(F)^T: first_piola()
          // has adj(F).
          const double J3w = st.thickness_stretch * w;
          for (unsigned int i = 0; i < dim; ++i)
            for (unsigned int j = 0; j < dim; ++j)
              Sw[i][j][q] = J3w * sigma[i][j];
          sums.internal += st.w_int * w;
          sums.plastic += st.w_p * w;
        }
      return sums;
    }

    /// (c) First Piola stress times the weight, P w = w J3 sigma F^-T
    /// = (w lambda_z sigma) adj(F)^T, at all points at once.
    [[gnu::always_inline]] static void
    first_piola(const double (&Sw)[dim][dim][QS],
                const double (&Fi)[dim][dim][QS],
                double (&Pw)[dim][dim][QS])
    {
      for (unsigned int i = 0; i < dim; ++i)
        for (unsigned int j = 0; j < dim; ++j)
          for (unsigned int q = 0; q < QS; ++q)
            {
              double t = 0.;
              for (unsigned int k = 0; k < dim; ++k)
                t += Sw[i][k][q] * Fi[j][k][q];
              Pw[i][j][q] = t;
            }
    }

    /// One-point Q1: the hourglass force Q (the nodal forces are
    /// f_a = gamma_a Q, docs/theory_fem.md, "One-point Q1") and its work;
    /// updates the cell's hourglass state in a step that updates the state.
    [[gnu::always_inline]] void
    hourglass_force(const std::size_t c,
                    const double (&ue)[n_dofs],
                    const double (&Gu)[dim][dim][QS],
                    CellResult &res,
                    double (&Q_hg)[2])
    {
      const HourglassGeometry &hg   = s.hourglass_geometry[c];
      HourglassState          &hs   = s.hourglass[c];
      double                   q[2] = {0., 0.};
      for (unsigned int n = 0; n < 4; ++n)
        for (unsigned int i = 0; i < 2; ++i)
          q[i] += hg.gamma[n] * ue[n * 2 + i];
      // The element's axes now: e1 turned by the rotation of the
      // polar decomposition of F at the centre.
      double cr = 1., sr = 0.;
      if (!linear_elastic)
        {
          const double sF = Gu[1][0][0] - Gu[0][1][0];
          const double cF = 2. + Gu[0][0][0] + Gu[1][1][0];
          const double r  = std::sqrt(sF * sF + cF * cF);
          if (r > 0.)
            {
              cr = cF / r;
              sr = sF / r;
            }
        }
      const double a1[2] = {cr * hg.e1[0] - sr * hg.e1[1], sr * hg.e1[0] + cr * hg.e1[1]};
      const double a2[2] = {-a1[1], a1[0]};
      double       sig[2];
      if (linear_elastic)
        {
          sig[0] = hg.rate[0] * (a1[0] * q[0] + a1[1] * q[1]);
          sig[1] = hg.rate[1] * (a2[0] * q[0] + a2[1] * q[1]);
        }
      else
        {
          // Bending stress amplitudes in rate form, at most the
          // yield stress of the cell's point.
          const double dq[2]           = {q[0] - hs.q[0], q[1] - hs.q[1]};
          sig[0]                       = hs.sigma[0] + hg.rate[0] * (a1[0] * dq[0] + a1[1] * dq[1]);
          sig[1]                       = hs.sigma[1] + hg.rate[1] * (a2[0] * dq[0] + a2[1] * dq[1]);
          const MaterialPointState &st = s.cells[c].states[0];
          double                    cap;
          if (st.eps_p_rate > 0.) // plastic in this step: on the yield surface
            cap = std::sqrt(1.5 * (st.S * st.S));
          else
            {
              if (hs.cap_eps != st.eps_p)
                {
                  const Material &mat = s.cell_is_jaw[c] ? s.jaw_material : s.material;
                  hs.cap              = mat.yield_stress(st);
                  hs.cap_eps          = st.eps_p;
                }
              cap = hs.cap;
            }
          for (double &x : sig)
            x = std::max(-cap, std::min(cap, x));
        }
      const double Qx = sig[0] * hg.force[0];
      const double Qy = sig[1] * hg.force[1];
      Q_hg[0]         = Qx * a1[0] + Qy * a2[0];
      Q_hg[1]         = Qx * a1[1] + Qy * a2[1];
      if (update_state && !linear_elastic)
        {
          hs.work +=
            0.5 * ((Q_hg[0] + hs.Q[0]) * (q[0] - hs.q[0]) + (Q_hg[1] + hs.Q[1]) * (q[1] - hs.q[1]));
          for (unsigned int i = 0; i < 2; ++i)
            {
              hs.q[i]     = q[i];
              hs.Q[i]     = Q_hg[i];
              hs.sigma[i] = sig[i];
            }
        }
      res.hourglass = hs.work; // numerical work, reported with the viscous work
    }

    /// Nodal forces f_n,i = sum_q sum_j Pw[i][j][q] dN_n/dX_j (q): four
    /// partial sums over the lanes q mod 4, added in a fixed order.
    [[gnu::always_inline]] static void
    nodal_forces(const double (&Pw)[dim][dim][QS], const double *gN, double *fe_loc)
    {
      for (unsigned int n = 0; n < n_nodes; ++n)
        for (unsigned int i = 0; i < dim; ++i)
          {
            if constexpr (QS == 1)
              {
                double t = 0.;
                for (unsigned int j = 0; j < dim; ++j)
                  t += Pw[i][j][0] * gN[n * dim + j];
                fe_loc[n * dim + i] = t;
              }
            else
              {
                double t[4] = {0., 0., 0., 0.};
                for (unsigned int j = 0; j < dim; ++j)
                  {
                    const double *g = gN + (n * dim + j) * QS;
                    for (unsigned int q = 0; q < QS; q += 4)
                      for (unsigned int k = 0; k < 4; ++k)
                        t[k] += Pw[i][j][q + k] * g[q + k];
                  }
                fe_loc[n * dim + i] = (t[0] + t[1]) + (t[2] + t[3]);
              }
          }
    }

    /// The assembly in cell order (the same sums for any number of
    /// threads): nodal forces, energies, the stable step, erosion and the
    /// fault message of the first faulty cell.
    void
    assemble()
    {
      double sum_internal = 0., sum_plastic = 0., sum_hourglass = 0., visc_power = 0.;
      // Stable step of the element: l / (Q + sqrt(Q^2 + c^2)) with the bulk
      // viscosity speed Q (Belytschko, Liu and Moran 2000, sec. 6.4.4).
      double min_dt = std::numeric_limits<double>::max();
      for (std::size_t c = 0; c < s.cells.size(); ++c)
        {
          const CellResult &res = s.cell_result[c];
          if (!res.computed)
            continue;
          const unsigned int *dofs = &s.cell_dofs[c * n_dofs];
          if (update_state)
            min_dt = std::min(min_dt, std::sqrt(res.length2) /
                                        (res.q_speed +
                                         std::sqrt(res.q_speed * res.q_speed + c_wave * c_wave)));
          visc_power += res.viscous_power;
          if (res.fault && s.fault_message.empty())
            s.fault_message = describe_fault(c, dofs, res);
          if (res.erode && update_state)
            {
              erode_cell(c, dofs, res);
              continue;
            }
          sum_internal += res.internal;
          sum_plastic += res.plastic;
          sum_hourglass += res.hourglass;
          const double *fe_loc = &s.cell_force[c * n_dofs];
          for (unsigned int i = 0; i < n_dofs; ++i)
            f_out.local_element(dofs[i]) += fe_loc[i];
        }
      f_out.compress(VectorOperation::add);
      if (update_state)
        {
          s.internal_energy_local  = sum_internal;
          s.plastic_energy_local   = sum_plastic;
          s.hourglass_energy_local = sum_hourglass;
          s.viscous_work += visc_power * dt;
          s.dt_critical = Utilities::MPI::min(min_dt, s.comm);
        }
    }

    /// The fault message of cell c: a point at J <= 0 or not finite, or a
    /// material update that gave up.
    std::string
    describe_fault(const std::size_t c, const unsigned int *dofs, const CellResult &res) const
    {
      std::ostringstream out;
      Point<dim>         xc;
      for (unsigned int n = 0; n < n_nodes; ++n)
        for (unsigned int d = 0; d < dim; ++d)
          xc[d] +=
            (s.node_X[dofs[n * dim + d]][d] + u_in.local_element(dofs[n * dim + d])) / n_nodes;
      if (res.fault == 2)
        out << s.cell_fault_text[c] << " in the element at x = " << xc;
      else if (std::isfinite(res.fault_J))
        out << "inverted element (J = " << res.fault_J << ") at x = " << xc
            << " (fem/erosion = false)";
      else
        out << "NaN or Inf in the FE displacement field (J = " << res.fault_J
            << ") in the element at reference x = " << s.node_X[dofs[0]];
      return out.str();
    }

    /// Erode cell c: book the internal and plastic energy of all its points
    /// at the moment of erosion and its hourglass work, mark it eroded and
    /// record its reference centre.
    void
    erode_cell(const std::size_t c, const unsigned int *dofs, const CellResult &res)
    {
      CellData &cd    = s.cells[c];
      double    e_int = 0., e_pl = 0.;
      for (unsigned int q = 0; q < n_qp; ++q)
        {
          e_int += cd.states[q].w_int * s.JxW[c * n_qp + q];
          e_pl += cd.states[q].w_p * s.JxW[c * n_qp + q];
        }
      cd.eroded = true;
      ++s.n_eroded;
      s.n_eroded_by_damage += res.erode_by_damage;
      Point<dim> centre;
      for (unsigned int n = 0; n < n_nodes; ++n)
        for (unsigned int d = 0; d < dim; ++d)
          centre[d] += s.node_X[dofs[n * dim + d]][d] / n_nodes;
      s.eroded_centres.push_back(centre);
      s.first_erosion = std::min(s.first_erosion, s.current_time);
      s.eroded_energy += e_int;
      s.viscous_work += res.hourglass; // stays in the numerical work
      s.eroded_plastic += e_pl;
    }

    FESolver          &s;
    const double       dt;
    const bool         update_state, linear_elastic;
    const Vector      &u_in, &v_in;
    Vector            &f_out;
    const unsigned int p; ///< polynomial degree
    /// Largest wave speed of the materials, bulk viscosity coefficients.
    const double c_wave, c1, c2;
    /// Shear modulus and Lame's lambda of the linear elasticity.
    const double G, lam;
  };

  template <int dim>
  void
  FESolver<dim>::internal_forces(const double  dt,
                                 const bool    update_state,
                                 const Vector &u_in,
                                 const Vector &v_in,
                                 Vector       &f_out,
                                 const bool    linear_elastic)
  {
    // The element loop with the number of nodes and of quadrature points
    // known at compile time (fixed-size local arrays the compiler unrolls
    // and vectorises over quadrature points). Full Gauss quadrature has
    // (p+1)^dim points, the reduced one p^dim.
    const auto loop_of_degree = [&](const auto degree) {
      constexpr unsigned int p            = decltype(degree)::value;
      constexpr unsigned int n_nodes      = power(p + 1, dim);
      constexpr unsigned int n_qp_reduced = power(p, dim);
      if (params.reduced_quadrature)
        ElementLoop<n_nodes, n_qp_reduced>(*this, dt, update_state, u_in, v_in, f_out,
                                           linear_elastic)
          .run();
      else
        ElementLoop<n_nodes, n_nodes>(*this, dt, update_state, u_in, v_in, f_out, linear_elastic)
          .run();
    };
    switch (params.degree)
      {
        case 1:
          loop_of_degree(std::integral_constant<unsigned int, 1>());
          break;
        case 2:
          loop_of_degree(std::integral_constant<unsigned int, 2>());
          break;
        case 3:
          loop_of_degree(std::integral_constant<unsigned int, 3>());
          break;
        default:
          loop_of_degree(std::integral_constant<unsigned int, 4>());
      }
  }

  template void
  FESolver<2>::internal_forces(double, bool, const Vector &, const Vector &, Vector &, bool);
  template void
  FESolver<3>::internal_forces(double, bool, const Vector &, const Vector &, Vector &, bool);
} // namespace hybeam
