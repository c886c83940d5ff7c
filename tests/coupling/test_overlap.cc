// Checks of the master-slave overlap coupling (docs/theory_coupling.md)
// driven through Model, the same time step the hybeam command runs.
//  - Patch tests across the overlap: a uniform velocity field stays
//    uniform to machine precision (1e-10 relative after 300 steps); a linear velocity field is reproduced
//    exactly by the slaves (1e-12) and gives the exact velocity gradient at
//    every free particle, those next to the slaves included (1e-8 relative).
//  - Momentum across the layer: a striker hitting a free hybrid plate
//    conserves the total momentum of striker, FE nodes and free particles
//    (the same shape functions gather and scatter: exact up to round-off,
//    checked to 1e-9 of the striker's initial momentum). The default
//    multi-time-stepping (the FE step is two SPH substeps here) keeps that:
//    the FE's two half kicks give exactly the impulse of the window's
//    substeps. Its striker impulse and interface work follow the run with
//    every body at the SPH step (hybrid/maximum substeps = 1) within 1%
//    (the issue's tolerance for answers against fixed-step results; the
//    difference is of the order of the step: measured 6e-4 of the impulse
//    and 2e-3 of the work).

#include <deal.II/base/parameter_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/component_mask.h>
#include <deal.II/fe/mapping_q1.h>

#include <hybeam/coupling/case.h>
#include <hybeam/coupling/model.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <map>
#include <string>

namespace
{
  using namespace hybeam;
  using dealii::Point;
  using dealii::Tensor;

  // A free plate 60 mm x 4 mm, one SPH window in the middle; elastic steel.
  std::string
  plate_case(const std::string &extra)
  {
    return R"(
set mode = hybrid
set dimension = 2
set stress state = plane stress
subsection geometry
  set kind         = plate
  set plate length = 0.06
  set plate height = 0.004
  set breadth      = 0.01
end
subsection material
  set preset          = none
  set Young's modulus = 210e9
  set Poisson's ratio = 0.3
  set density         = 7850
  set strength model  = elastic
  set damage model    = none
end
subsection sph
  set particle spacing = 0.0005
end
subsection fem
  set degree                     = 2
  set elements through thickness = 4
end
subsection hybrid
  set windows = -0.01, 0.01
end
)" + extra;
  }

  struct Hybrid
  {
    dealii::ParameterHandler  prm;
    std::unique_ptr<Model<2>> model;
    explicit Hybrid(const std::string &text)
    {
      declare_case_parameters(prm);
      prm.parse_input_from_string(text);
      model = std::make_unique<Model<2>>(prm);
      model->setup();
    }
  };

  TEST(Overlap, SlavesAreTheOverlapParticles)
  {
    Hybrid      h(plate_case("subsection striker\n set enabled = false\nend\n"));
    const auto &m = *h.model;
    ASSERT_EQ(m.windows.size(), 1u);
    // overlap = 2 h = 2 * 1.3 * 0.5 mm = 1.3 mm: three lattice columns
    // (x centres 0.25, 0.75, 1.25 mm beyond the window edge) on each side,
    // 8 particles through the thickness.
    EXPECT_NEAR(m.overlap, 1.3e-3, 1e-12);
    EXPECT_EQ(m.coupling->n_slaves(), 2u * 3u * 8u);
    EXPECT_EQ(m.sph->n_particles(), 40u * 8u + 2u * 3u * 8u);
  }

  TEST(Overlap, UniformVelocityStaysUniform)
  {
    Hybrid h(plate_case(R"(
subsection striker
  set enabled = false
end
subsection initial velocity
  set profile  = uniform
  set velocity = 3, -2, 0
end
)"));
    auto  &m = *h.model;
    double t = 0.;
    for (unsigned int n = 0; n < 300; ++n)
      {
        const double dt = m.time_step();
        m.step(dt, t);
        t += dt;
      }
    const Tensor<1, 2> v0({3., -2.});
    double             err = 0.;
    for (std::size_t i = 0; i < m.sph->n_particles(); ++i)
      err = std::max(err, (m.sph->velocity(i) - v0).norm());
    const auto &v = m.fe->velocity();
    const auto  xd =
      dealii::DoFTools::extract_dofs(m.fe->get_dof_handler(),
                                     dealii::ComponentMask(std::vector<bool>{true, false}));
    for (unsigned int k = 0; k < v.locally_owned_size(); ++k)
      err = std::max(err, std::abs(v[k] - (xd.is_element(k) ? 3. : -2.)));
    std::cout << "[uniform] after 300 steps (t = " << t << " s): largest velocity change " << err
              << " m/s" << std::endl;
    // Machine precision: positions carry a round-off of ~1e-16 of the body
    // size, which gives spurious strains of ~1e-14 and a velocity noise
    // that grows with the number of steps (about 1e-11 m/s here); a
    // coupling error (a wrong weight or a missing slave) changes the
    // velocities at the layer by O(v0) within a few steps.
    EXPECT_LT(err, 1e-10 * v0.norm());
  }

  TEST(Overlap, LinearVelocityIsReproduced)
  {
    Hybrid h(plate_case("subsection striker\n set enabled = false\nend\n"));
    auto  &m = *h.model;
    // v = A X with a general (stretch + shear + spin) A [1/s].
    const double A[2][2] = {{120., -40.}, {75., -60.}};
    auto         field   = [&](const Point<2> &X) {
      Tensor<1, 2> v;
      for (unsigned int a = 0; a < 2; ++a)
        v[a] = A[a][0] * X[0] + A[a][1] * X[1];
      return v;
    };
    // FE nodes: the support points of the dofs (Q2 nodal values).
    const dealii::MappingQ1<2>                          mapping;
    std::map<dealii::types::global_dof_index, Point<2>> support;
    dealii::DoFTools::map_dofs_to_support_points(mapping, m.fe->get_dof_handler(), support);
    auto      &v = m.fe->velocity();
    const auto xd =
      dealii::DoFTools::extract_dofs(m.fe->get_dof_handler(),
                                     dealii::ComponentMask(std::vector<bool>{true, false}));
    for (const auto &[dof, X] : support)
      v[dof] = field(X)[xd.is_element(dof) ? 0 : 1];
    for (std::size_t i = 0; i < m.sph->n_particles(); ++i)
      m.sph->set_velocity(i, field(m.sph->reference_position(i)));
    m.coupling->gather();
    double err_v = 0., vmax = 0.;
    for (std::size_t i = 0; i < m.sph->n_particles(); ++i)
      if (m.sph->kind(i) == SPHSolver<2>::Kind::slave)
        {
          const auto ve = field(m.sph->reference_position(i));
          err_v         = std::max(err_v, (m.sph->velocity(i) - ve).norm());
          vmax          = std::max(vmax, ve.norm());
        }
    EXPECT_LT(err_v, 1e-12 * vmax) << "slave velocities";

    // One SPH update over a small dt: the rate of deformation at every free
    // particle is sym(A), so the integrated strain is dt sym(A).
    const double dt = 1e-9;
    m.sph->compute_forces(dt, nullptr);
    double       err              = 0.;
    const double D[3]             = {A[0][0], A[1][1], 0.5 * (A[0][1] + A[1][0])};
    const double Dmax             = std::max({std::abs(D[0]), std::abs(D[1]), std::abs(D[2])});
    unsigned int n_next_to_slaves = 0;
    for (std::size_t i = 0; i < m.sph->n_particles(); ++i)
      if (m.sph->kind(i) == SPHSolver<2>::Kind::free)
        {
          const auto &e = m.sph->state(i).strain;
          err = std::max({err, std::abs(e[0][0] - dt * D[0]), std::abs(e[1][1] - dt * D[1]),
                          std::abs(e[0][1] - dt * D[2])});
          n_next_to_slaves += std::abs(std::abs(m.sph->reference_position(i)[0]) - 0.00975) < 1e-6;
        }
    std::cout << "[linear] largest slave velocity error " << err_v << " m/s (of " << vmax
              << "); largest strain-rate error at free particles " << err / dt << " 1/s (of "
              << Dmax << "), " << n_next_to_slaves << " free particles next to slaves" << std::endl;
    EXPECT_EQ(n_next_to_slaves, 16u);
    EXPECT_LT(err, 1e-8 * dt * Dmax);
  }

  struct StrikeResult
  {
    double impulse, work, t;
  };

  // The striker hits the plate; the total momentum is checked after every
  // step. Returns the striker's momentum change and the interface work at t_end.
  StrikeResult
  strike(const unsigned int max_substeps, const double t_end, const unsigned int expected_n)
  {
    Hybrid       h(plate_case(R"(
subsection striker
  set mass     = 0.05
  set velocity = 20
  set nose     = round
  set radius   = 0.003
  set position = 0
  set gap      = 0
end
subsection hybrid
  set maximum substeps = )" +
                              std::to_string(max_substeps) + "\nend\n"));
    auto        &m  = *h.model;
    const double p0 = m.momentum()[1];
    double       t = 0., err = 0.;
    EXPECT_EQ(m.substeps(m.time_step()), expected_n);
    while (t < t_end * (1. - 1e-12))
      {
        const double dt = std::min(m.time_step(), t_end - t);
        m.step(dt, t);
        t += dt;
        err = std::max(err, std::abs(m.momentum()[1] - p0));
      }
    const double p_striker = m.striker.mass * m.striker.velocity[1];
    std::cout << "[momentum] maximum substeps " << max_substeps << ": initial " << p0
              << " kg m/s, striker now " << p_striker << " kg m/s, largest drift of the total "
              << err << " kg m/s after t = " << t << " s; interface force on the FE "
              << m.coupling->interface_force() << " N; interface work "
              << m.coupling->interface_work() << " J" << std::endl;
    EXPECT_GT(std::abs(p_striker - p0), 0.05 * std::abs(p0)) << "the striker did not hit";
    EXPECT_GT(std::abs(m.coupling->interface_work()), 0.) << "nothing crossed the layer";
    EXPECT_LT(err, 1e-9 * std::abs(p0));
    return {p_striker - p0, m.coupling->interface_work(), t};
  }

  TEST(Overlap, MomentumIsConservedAcrossTheLayer)
  {
    const double t_end = 5e-5;
    const auto   one   = strike(1, t_end, 1);
    const auto   sub   = strike(64, t_end, 2);
    EXPECT_NEAR(sub.impulse, one.impulse, 0.01 * std::abs(one.impulse));
    EXPECT_NEAR(sub.work, one.work, 0.01 * std::abs(one.work));
  }
} // namespace
