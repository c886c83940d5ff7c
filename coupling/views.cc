#include <deal.II/base/utilities.h>
#include <deal.II/fe/fe_tools.h>

#include <hybeam/coupling/views.h>
#include <hybeam/fem/fe_solver.h>

#include <cmath>

namespace hybeam
{
  template <int dim>
  GridView
  make_fe_view(const FESolver<dim> &fe)
  {
    GridView           g;
    const unsigned int p       = fe.get_parameters().degree;
    const unsigned int n_nodes = fe.n_dofs_per_cell() / dim;
    const auto         l2h     = dealii::FETools::lexicographic_to_hierarchic_numbering<dim>(p);
    const auto        &u       = fe.displacement();
    const auto        &v       = fe.velocity();
    const auto        &cells   = fe.cell_data();
    const unsigned int rank =
      dealii::Utilities::MPI::this_mpi_process(fe.get_dof_handler().get_communicator());

    std::vector<long long> point_of(fe.n_local_dofs(), -1);
    FieldArray             disp{"displacement", 3, {}}, vel{"velocity", 3, {}};
    FieldArray             stress{"stress", 9, {}}, vm{"von_mises", 1, {}}, pr{"pressure", 1, {}},
      ep{"plastic_strain", 1, {}}, dmg{"damage", 1, {}}, wp{"plastic_work", 1, {}},
      temp{"temperature", 1, {}}, rho{"density", 1, {}}, mid{"material_id", 1, {}},
      rk{"rank", 1, {}};

    auto node_point = [&](const unsigned int *dofs, unsigned int node) {
      const unsigned int d0 = dofs[node * dim];
      if (point_of[d0] < 0)
        {
          point_of[d0]            = static_cast<long long>(g.points.size());
          const auto           &X = fe.node_position(d0);
          std::array<double, 3> x = {{0., 0., 0.}};
          for (unsigned int d = 0; d < dim; ++d)
            {
              const double ud = u.local_element(dofs[node * dim + d]);
              x[d]            = X[d] + ud;
              disp.values.push_back(ud);
              vel.values.push_back(v.local_element(dofs[node * dim + d]));
            }
          for (unsigned int d = dim; d < 3; ++d)
            {
              disp.values.push_back(0.);
              vel.values.push_back(0.);
            }
          g.points.push_back(x);
        }
      return point_of[d0];
    };

    for (std::size_t c = 0; c < cells.size(); ++c)
      {
        if (cells[c].eroded)
          continue;
        const unsigned int *dofs = fe.cell_dof_indices(c);
        // Quadrature averages for the cell data.
        double s[9] = {}, a_vm = 0., a_p = 0., a_ep = 0., a_d = 0., a_wp = 0., a_T = 0., a_rho = 0.;
        const double nq = cells[c].states.size();
        for (unsigned int q = 0; q < cells[c].states.size(); ++q)
          {
            const MaterialPointState &st  = cells[c].states[q];
            const auto                sig = st.stress();
            for (unsigned int i = 0; i < 3; ++i)
              for (unsigned int j = 0; j < 3; ++j)
                s[3 * i + j] += sig[i][j] / nq;
            a_vm += von_mises(st.S) / nq;
            a_p += st.p / nq;
            a_ep += st.eps_p / nq;
            a_d += fe.point_damage(c, q) / nq;
            a_wp += st.w_p / nq;
            a_T += st.temperature / nq;
          }
        (void)a_rho;
        // Sub-cells of the Q_p cell in lexicographic order.
        const unsigned int n_sub = dim == 2 ? p * p : p * p * p;
        for (unsigned int sc = 0; sc < n_sub; ++sc)
          {
            const unsigned int i = sc % p, j = (sc / p) % p, k = dim == 3 ? sc / (p * p) : 0;
            auto               lex = [&](unsigned int a, unsigned int b, unsigned int cc) {
              return l2h[a + (p + 1) * b + (dim == 3 ? (p + 1) * (p + 1) * cc : 0)];
            };
            std::vector<unsigned int> corners;
            if (dim == 2)
              corners = {lex(i, j, 0), lex(i + 1, j, 0), lex(i + 1, j + 1, 0), lex(i, j + 1, 0)};
            else
              corners = {lex(i, j, k),
                         lex(i + 1, j, k),
                         lex(i + 1, j + 1, k),
                         lex(i, j + 1, k),
                         lex(i, j, k + 1),
                         lex(i + 1, j, k + 1),
                         lex(i + 1, j + 1, k + 1),
                         lex(i, j + 1, k + 1)};
            for (const auto n : corners)
              {
                (void)n_nodes;
                g.connectivity.push_back(node_point(dofs, n));
              }
            g.offsets.push_back(static_cast<long long>(g.connectivity.size()));
            g.types.push_back(dim == 2 ? 9 /*VTK_QUAD*/ : 12 /*VTK_HEXAHEDRON*/);
            for (unsigned int q = 0; q < 9; ++q)
              stress.values.push_back(s[q]);
            vm.values.push_back(a_vm);
            pr.values.push_back(a_p);
            ep.values.push_back(a_ep);
            dmg.values.push_back(a_d);
            wp.values.push_back(a_wp);
            temp.values.push_back(a_T);
            mid.values.push_back(0.);
            rk.values.push_back(rank);
          }
      }
    g.point_data = {disp, vel};
    g.cell_data  = {stress, vm, pr, ep, dmg, wp, temp, rk};
    return g;
  }

  PolyView
  make_striker_view(const Striker &striker, const double z)
  {
    PolyView pv;
    pv.vertices                = false;
    const double           a   = striker.half_width;
    const double           r   = striker.corner_radius;
    const double           cx  = striker.position[0];
    const double           y0  = striker.position[1];
    const double           top = y0 + std::min(striker.height_extent, 6. * a);
    std::vector<long long> poly;
    auto                   add = [&](double x, double y) {
      poly.push_back(static_cast<long long>(pv.points.size()));
      pv.points.push_back({{x, y, z}});
    };
    add(cx - a, top);
    const unsigned int n_arc = 16;
    // left corner arc, from the left side down to the bottom
    for (unsigned int k = 0; k <= n_arc; ++k)
      {
        const double t = M_PI + 0.5 * M_PI * k / n_arc;
        add(cx - a + r + r * std::cos(t), y0 + r + r * std::sin(t));
      }
    for (unsigned int k = 0; k <= n_arc; ++k)
      {
        const double t = 1.5 * M_PI + 0.5 * M_PI * k / n_arc;
        add(cx + a - r + r * std::cos(t), y0 + r + r * std::sin(t));
      }
    add(cx + a, top);
    pv.polygons.push_back(poly);
    FieldArray vel{"velocity", 3, {}}, frc{"force", 3, {}};
    for (std::size_t i = 0; i < pv.points.size(); ++i)
      for (unsigned int d = 0; d < 3; ++d)
        {
          vel.values.push_back(striker.velocity[d]);
          frc.values.push_back(striker.force[d]);
        }
    pv.point_data = {vel, frc};
    return pv;
  }

  template GridView
  make_fe_view<2>(const FESolver<2> &);
  template GridView
  make_fe_view<3>(const FESolver<3> &);
} // namespace hybeam
