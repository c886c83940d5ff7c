#include <hybeam/coupling/sph_views.h>
#include <hybeam/sph/sph_solver.h>

namespace hybeam
{
  namespace
  {
    /// Current positions of all particles, z = 0 in 2D.
    template <int dim>
    std::vector<std::array<double, 3>>
    particle_points(const SPHSolver<dim> &sph)
    {
      std::vector<std::array<double, 3>> points(sph.n_particles(), {{0., 0., 0.}});
      for (std::size_t i = 0; i < sph.n_particles(); ++i)
        {
          const auto x = sph.position(i);
          for (unsigned int d = 0; d < dim; ++d)
            points[i][d] = x[d];
        }
      return points;
    }

    /// Append a dim-vector as 3 components (zeros beyond dim).
    template <int dim>
    void
    push_vector(FieldArray &f, const dealii::Tensor<1, dim> &t)
    {
      for (unsigned int d = 0; d < 3; ++d)
        f.values.push_back(d < dim ? t[d] : 0.);
    }
  } // namespace

  template <int dim>
  PolyView
  make_particle_view(const SPHSolver<dim> &sph)
  {
    using Kind = typename SPHSolver<dim>::Kind;
    PolyView pv;
    pv.points = particle_points(sph);
    FieldArray disp{"displacement", 3, {}}, vel{"velocity", 3, {}}, stress{"stress", 9, {}},
      vm{"von_mises", 1, {}}, pr{"pressure", 1, {}}, rho{"density", 1, {}},
      ep{"plastic_strain", 1, {}}, dmg{"damage", 1, {}}, wp{"plastic_work", 1, {}},
      nb{"broken_springs", 1, {}}, kd{"kind", 1, {}};
    const std::size_t N = sph.n_particles();
    for (FieldArray *f : {&disp, &vel, &stress, &vm, &pr, &rho, &ep, &dmg, &wp, &nb, &kd})
      f->values.reserve(N * f->n_components);
    for (std::size_t i = 0; i < N; ++i)
      {
        push_vector<dim>(disp, sph.displacement(i));
        push_vector<dim>(vel, sph.velocity(i));
        const MaterialPointState &st  = sph.state(i);
        const auto                sig = st.stress();
        for (unsigned int a = 0; a < 3; ++a)
          for (unsigned int b = 0; b < 3; ++b)
            stress.values.push_back(sig[a][b]);
        vm.values.push_back(von_mises(st.S));
        pr.values.push_back(st.p);
        rho.values.push_back(sph.density(i));
        ep.values.push_back(st.eps_p);
        dmg.values.push_back(sph.particle_damage(i));
        wp.values.push_back(st.w_p);
        nb.values.push_back(sph.n_broken_springs_of(i));
        switch (sph.kind(i))
          {
            case Kind::free:
              kd.values.push_back(0.);
              break;
            case Kind::fixed:
              kd.values.push_back(1.);
              break;
            case Kind::slave:
              kd.values.push_back(2.);
              break;
          }
      }
    pv.point_data = {disp, vel, stress, vm, pr, rho, ep, dmg, wp, nb, kd};
    return pv;
  }

  template <int dim>
  PolyView
  make_spring_view(const SPHSolver<dim> &sph)
  {
    PolyView pv;
    pv.vertices = false; // cells are the springs only: one cell-data tuple per line
    pv.points   = particle_points(sph);
    FieldArray        factor{"factor", 1, {}}, dmg{"damage", 1, {}}, broken{"broken", 1, {}};
    const std::size_t P = sph.n_springs();
    pv.lines.reserve(P);
    for (FieldArray *f : {&factor, &dmg, &broken})
      f->values.reserve(P);
    for (std::size_t k = 0; k < P; ++k)
      {
        const auto [i, j] = sph.spring_pair(k);
        pv.lines.push_back({{static_cast<long long>(i), static_cast<long long>(j)}});
        const double f = sph.spring_factor(k);
        factor.values.push_back(f);
        dmg.values.push_back(sph.spring_damage(k));
        broken.values.push_back(f == 0. ? 1. : 0.);
      }
    pv.cell_data = {factor, dmg, broken};
    return pv;
  }

  template PolyView
  make_particle_view<2>(const SPHSolver<2> &);
  template PolyView
  make_particle_view<3>(const SPHSolver<3> &);
  template PolyView
  make_spring_view<2>(const SPHSolver<2> &);
  template PolyView
  make_spring_view<3>(const SPHSolver<3> &);
} // namespace hybeam
