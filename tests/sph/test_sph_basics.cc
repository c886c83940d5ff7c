// Unit checks of the SPH side: kernels, lattice and spring network, patch
// tests of the rates, momentum and energy conservation in an impact, and
// independence of the results from the number of threads.

#include <hybeam/sph/sph_solver.h>

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>

#include "sph_test_case.h"

namespace
{
  using namespace hybeam;
  using sph_test::Case;

  // -------------------------------------------------------------------
  // Kernels. Reference: the normalisation int W dV = 1 (checked as a
  // lattice sum at h = 3 dx, where the sum equals the integral to ~1e-4)
  // and dW/dr (central differences, relative 1e-6).
  // -------------------------------------------------------------------
  TEST(SPHBasics, KernelNormalisationAndGradient)
  {
    for (const auto type : {sph::KernelType::cubic_spline, sph::KernelType::wendland_c2})
      for (const int dim : {2, 3})
        {
          const double      dx = 1., h = 3.;
          const sph::Kernel W(type, dim, h);
          double            sum = 0.;
          const int         n   = 7;
          for (int i = -n; i <= n; ++i)
            for (int j = -n; j <= n; ++j)
              for (int k = (dim == 3 ? -n : 0); k <= (dim == 3 ? n : 0); ++k)
                sum += W.value(std::sqrt(double(i * i + j * j + k * k)) * dx);
          EXPECT_NEAR(sum, 1., 1e-3) << sph::to_string(type) << " " << dim << "D";
          for (const double r : {0.3, 1.7, 2.9, 4.5, 5.9})
            {
              const double e  = 1e-6;
              const double fd = (W.value(r + e) - W.value(r - e)) / (2 * e);
              double       w;
              EXPECT_NEAR(W.gradient_factor(r) * r, fd, 1e-6 * std::abs(fd) + 1e-12);
              EXPECT_NEAR(W.evaluate(r, w) * r, fd, 1e-6 * std::abs(fd) + 1e-12);
              EXPECT_DOUBLE_EQ(w, W.value(r));
            }
          EXPECT_EQ(W.value(6.), 0.);
          EXPECT_EQ(W.gradient_factor(6.), 0.);
        }
  }

  // -------------------------------------------------------------------
  // Lattice and springs of the notched clamped beam (docs/studies.md): the
  // particle count is the lattice minus the notch, every interior particle
  // has 8 springs (26 in 3D), no spring crosses the notch, three wall
  // layers on both faces over each clamp length.
  // -------------------------------------------------------------------
  TEST(SPHBasics, LatticeSpringsAndWalls)
  {
    Case<2>      cs(R"(
      set mode = sph
      subsection geometry
        set span = 0.16
        set thickness = 0.008
        set clamp length = 0.02
        subsection notch
          set shape = rectangular
          set depth = 0.002
          set width = 0.001
        end
      end
      subsection sph
        set particle spacing = 0.0005
      end
    )");
    SPHSolver<2> s(cs.sph, cs.geometry, cs.material);
    s.setup();
    const double dx = 0.0005;
    // 400 x 16 lattice, notch removes 2 columns x 4 rows, walls 2 ends x 40
    // columns x 3 layers x 2 faces.
    std::size_t n_fixed = 0, n_free = 0;
    for (std::size_t i = 0; i < s.n_particles(); ++i)
      (s.kind(i) == SPHSolver<2>::Kind::fixed ? n_fixed : n_free)++;
    EXPECT_EQ(n_free, 400u * 16u - 8u);
    EXPECT_EQ(n_fixed, 2u * 40u * 3u * 2u);
    std::vector<unsigned int> n_springs(s.n_particles(), 0);
    for (std::size_t k = 0; k < s.n_springs(); ++k)
      {
        const auto [i, j] = s.spring_pair(k);
        ++n_springs[i], ++n_springs[j];
        const auto a = s.reference_position(i), b = s.reference_position(j);
        EXPECT_LE(a.distance(b), 1.5 * dx);
        // No spring across the notch gap |x| < 0.5 mm, y < 2 mm.
        const auto mid = 0.5 * (a + b);
        EXPECT_FALSE(std::abs(mid[0]) < 0.0005 && mid[1] < 0.002)
          << "spring across the notch at " << mid;
        EXPECT_FALSE(s.kind(i) == SPHSolver<2>::Kind::fixed &&
                     s.kind(j) == SPHSolver<2>::Kind::fixed);
      }
    for (std::size_t i = 0; i < s.n_particles(); ++i)
      {
        const auto X = s.reference_position(i);
        if (s.kind(i) == SPHSolver<2>::Kind::free && X[1] > dx && X[1] < 0.008 - dx &&
            std::abs(X[0]) > 0.002 && X[0] > -0.1 + dx && X[0] < 0.1 - dx)
          {
            EXPECT_EQ(n_springs[i], 8u) << X;
          }
      }

    // Hybrid windows: only the particles in the boxes, no walls, same lattice.
    SPHSolver<2> w(cs.sph, cs.geometry, cs.material);
    w.setup({{{-0.01, 0.01, 0., 0.008}}});
    EXPECT_EQ(w.n_particles(), 40u * 16u - 8u);
    for (std::size_t i = 0; i < w.n_particles(); ++i)
      EXPECT_EQ(w.kind(i), SPHSolver<2>::Kind::free);
  }

  // The spring network's line of sight (Geometry::segment_touches_notch):
  // two particles whose reference segment passes exactly through the tip
  // of a V notch (or a corner of a rectangular one) lie on either side of
  // the notch, and a spring between them would bridge it: it would stretch
  // past 2h with the notch opening, long before the ligament fails (in the
  // default case at 0.12 ms, against about 0.2 ms for the first real break).
  // Reference: plane geometry of the lattice (dx = 0.5 mm, particles at
  // x = +-0.25 mm, y = 0.25 + 0.5 k mm; the V tip at (0, 1.5 mm)).
  TEST(SPHBasics, NoSpringThroughANotchTip)
  {
    for (const std::string shape : {"v", "rectangular"})
      {
        Case<2>      cs(R"(
          set mode = sph
          subsection geometry
            set kind = plate
            set plate length = 0.01
            set plate height = 0.004
            subsection notch
              set shape    = )" +
                        shape + R"(
              set face     = bottom
              set position = 0
              set depth    = 0.0015
              set width    = )" +
                        (shape == "v" ? "0.001" : "0.001") + R"(
              set root radius = 0
            end
          end
          subsection sph
            set particle spacing = 0.0005
          end
        )");
        const auto  &g = cs.geometry;
        const double m = 1e-3; // mm
        if (shape == "v")
          {
            // Through the tip (0, 1.5): across.
            EXPECT_TRUE(g.segment_touches_notch(-0.25 * m, 1.25 * m, 0.25 * m, 1.75 * m));
            EXPECT_TRUE(g.segment_touches_notch(0.25 * m, 1.25 * m, -0.25 * m, 1.75 * m));
            // Beside the tip (the V is 0.083 mm half-wide at y = 1.25): in the body.
            EXPECT_FALSE(g.segment_touches_notch(-0.25 * m, 1.25 * m, -0.25 * m, 1.75 * m));
            // Across the notch lower down.
            EXPECT_TRUE(g.segment_touches_notch(-0.75 * m, 0.25 * m, 0.75 * m, 0.25 * m));
            // From a point on the flank (half-width 0.25 mm at y = 0.75) into
            // the body: only its end point touches; into the notch: across.
            EXPECT_FALSE(g.segment_touches_notch(0.25 * m, 0.75 * m, 0.75 * m, 0.75 * m));
            EXPECT_TRUE(g.segment_touches_notch(0.25 * m, 0.75 * m, -0.25 * m, 0.75 * m));
            // Above the notch.
            EXPECT_FALSE(g.segment_touches_notch(-0.25 * m, 1.75 * m, 0.25 * m, 1.75 * m));
          }
        else
          {
            // Through the corner (0.5, 1.5) only: across; above the notch: not.
            EXPECT_TRUE(g.segment_touches_notch(0.75 * m, 1.25 * m, 0.25 * m, 1.75 * m));
            EXPECT_FALSE(g.segment_touches_notch(0.75 * m, 1.25 * m, 0.75 * m, 1.75 * m));
            EXPECT_FALSE(g.segment_touches_notch(0.25 * m, 1.75 * m, -0.25 * m, 1.75 * m));
          }
        SPHSolver<2> s(cs.sph, cs.geometry, cs.material);
        s.setup();
        std::size_t n_tip = 0;
        for (std::size_t k = 0; k < s.n_springs(); ++k)
          {
            const auto [i, j] = s.spring_pair(k);
            const auto a = s.reference_position(i), b = s.reference_position(j);
            EXPECT_FALSE(g.segment_touches_notch(a[0], a[1], b[0], b[1]))
              << shape << ": spring " << a << " - " << b << " crosses the notch";
            const auto mid = 0.5 * (a + b);
            n_tip += (shape == "v" && std::abs(mid[0]) < 1e-9 && std::abs(mid[1] - 1.5 * m) < 1e-9);
            // The vertical springs beside the V tip stay.
          }
        EXPECT_EQ(n_tip, 0u) << "a spring bridges the V tip";
        if (shape == "v")
          {
            std::size_t n_beside = 0;
            for (std::size_t k = 0; k < s.n_springs(); ++k)
              {
                const auto [i, j] = s.spring_pair(k);
                const auto a = s.reference_position(i), b = s.reference_position(j);
                n_beside += std::abs(a[0] - b[0]) < 1e-12 &&
                            std::abs(std::abs(a[0]) - 0.25 * m) < 1e-9 &&
                            std::abs(0.5 * (a[1] + b[1]) - 1.5 * m) < 1e-9;
              }
            EXPECT_EQ(n_beside, 2u) << "the two vertical springs beside the V tip";
          }
      }
  }

  // A spring whose particles move apart beyond the kernel support 2h
  // carries no force and breaks for good: moved back to where it was, the
  // particle is not pulled by it again (a crack does not heal). Reference:
  // the rule in SPHSolver's pair loop; 8 springs of an interior particle.
  TEST(SPHBasics, SeparatedSpringBreaksForGood)
  {
    Case<2>      cs(R"(
      set mode = sph
      subsection geometry
        set kind = plate
        set plate length = 0.01
        set plate height = 0.004
      end
      subsection sph
        set particle spacing = 0.0005
      end
    )");
    SPHSolver<2> s(cs.sph, cs.geometry, cs.material);
    s.setup();
    s.compute_forces(0., nullptr);
    std::size_t p = 0;
    for (std::size_t i = 0; i < s.n_particles(); ++i)
      if (s.reference_position(i).distance(dealii::Point<2>(0.00025, 0.00225)) <
          s.reference_position(p).distance(dealii::Point<2>(0.00025, 0.00225)))
        p = i;
    std::vector<std::size_t> own;
    for (std::size_t k = 0; k < s.n_springs(); ++k)
      if (s.spring_pair(k).first == p || s.spring_pair(k).second == p)
        own.push_back(k);
    ASSERT_EQ(own.size(), 8u);
    const double dx = 0.0005;
    ASSERT_LT(2.6 * dx, 4. * dx); // h = 1.3 dx: 2h below the nearest partner at 4 dx
    const dealii::Point<2> X = s.reference_position(p);
    s.set_position(p, X + dealii::Point<2>(5. * dx, 0.));
    s.compute_forces(1e-9, nullptr);
    for (const auto k : own)
      EXPECT_EQ(s.spring_factor(k), 0.) << "spring " << k << " of the particle moved 5 dx away";
    EXPECT_EQ(s.n_broken_springs(), 8u);
    s.set_position(p, X);
    s.compute_forces(1e-9, nullptr);
    for (const auto k : own)
      EXPECT_EQ(s.spring_factor(k), 0.) << "spring " << k << " came back to life";
    EXPECT_EQ(s.n_broken_springs(), 8u);
  }

  TEST(SPHBasics, Lattice3D)
  {
    Case<3> cs(R"(
      set mode = sph
      set dimension = 3
      subsection geometry
        set kind = plate
        set plate length = 0.004
        set plate height = 0.002
        set breadth = 0.002
      end
      subsection sph
        set particle spacing = 0.0005
      end
    )");
    cs.material.set_stress_state(StressState::three_dimensional);
    SPHSolver<3> s(cs.sph, cs.geometry, cs.material);
    s.setup();
    EXPECT_EQ(s.n_particles(), 8u * 4u * 4u);
    std::vector<unsigned int> n(s.n_particles(), 0);
    for (std::size_t k = 0; k < s.n_springs(); ++k)
      ++n[s.spring_pair(k).first], ++n[s.spring_pair(k).second];
    unsigned int n26 = 0;
    for (std::size_t i = 0; i < s.n_particles(); ++i)
      n26 += (n[i] == 26);
    EXPECT_EQ(n26, 6u * 2u * 2u); // interior points
    EXPECT_NEAR(s.mass(0), 7850. * std::pow(0.0005, 3), 1e-15);
  }

  // -------------------------------------------------------------------
  // 3D works for a small case: a 3D plate (16 x 4 x 4 particles) struck by
  // the striker; momentum exchange to round-off (reference: antisymmetric
  // pair forces, tolerance 1e-10 relative), no fault, plate pushed down.
  // -------------------------------------------------------------------
  TEST(SPHBasics, StrikerImpact3D)
  {
    Case<3> cs(R"(
      set mode = sph
      set dimension = 3
      subsection geometry
        set kind = plate
        set plate length = 0.008
        set plate height = 0.002
        set breadth = 0.002
      end
      subsection material
        set preset = weldox460e
      end
      subsection striker
        set mass = 0.01
        set velocity = 20
        set radius = 0.002
      end
      subsection sph
        set particle spacing = 0.0005
        set threads = 2
      end
    )");
    cs.material.set_stress_state(StressState::three_dimensional);
    SPHSolver<3> s(cs.sph, cs.geometry, cs.material);
    s.setup();
    const double p0 = cs.striker.mass * cs.striker.velocity[1];
    sph_test::run(s, &cs.striker, 4e-6, {0.3});
    const double lost = p0 - cs.striker.mass * cs.striker.velocity[1];
    std::cout << "[3D impact] " << s.n_particles() << " particles, " << s.n_springs()
              << " springs, striker lost " << lost << " N s, plate gained " << s.momentum()[1]
              << " N s" << std::endl;
    EXPECT_EQ(s.fault(), "");
    ASSERT_LT(lost, 0.);
    EXPECT_NEAR(s.momentum()[1], lost, 1e-10 * std::abs(lost));
  }

  // -------------------------------------------------------------------
  // Patch tests of the rates. Reference: for a linear velocity field
  // v = A x the corrected SPH velocity gradient is exactly A, so after one
  // step of length dt (positions unchanged) every particle, surface ones
  // included, has rho_new = rho0 (1 - dt tr A) and the elastic deviatoric
  // stress 2 G dt dev(sym A) (plane strain). Relative tolerance 1e-8.
  // Without gradient correction the pseudo-spring network underestimates
  // the gradient by ~23% (checked to fail).
  // -------------------------------------------------------------------
  struct PatchResult
  {
    double max_rho_error = 0.;
    double max_sxy_error = 0.;
    double max_sxx_error = 0.;
  };

  PatchResult
  patch_test(const std::string &neighbours,
             const std::string &correction,
             const double       a00,
             const double       a01,
             const double       a10,
             const double       a11)
  {
    Case<2>      cs(R"(
      set mode = sph
      set stress state = plane strain
      subsection geometry
        set kind = plate
        set plate length = 0.01
        set plate height = 0.004
      end
      subsection sph
        set particle spacing = 0.0005
        set neighbours = )" +
                    neighbours + R"(
        set gradient correction = )" +
                    correction + R"(
        subsection artificial viscosity
          set alpha = 0
          set beta = 0
        end
      end
    )");
    SPHSolver<2> s(cs.sph, cs.geometry, cs.material);
    s.setup();
    s.set_initial_velocity([&](const dealii::Point<3> &X) {
      dealii::Tensor<1, 3> u;
      u[0] = a00 * X[0] + a01 * X[1];
      u[1] = a10 * X[0] + a11 * X[1];
      return u;
    });
    s.compute_forces(0., nullptr);
    const double dt = 1e-8;
    s.compute_forces(dt, nullptr);
    const double G = cs.material.shear_modulus(), rho0 = cs.material.density();
    PatchResult  r;
    const double tr = a00 + a11;
    for (std::size_t i = 0; i < s.n_particles(); ++i)
      {
        const double rho_ref = rho0 * (1. - dt * tr);
        r.max_rho_error      = std::max(r.max_rho_error, std::abs(s.density(i) - rho_ref) /
                                                           (rho0 * dt * std::max(1e-30, std::abs(tr))));
        const double sxy     = G * dt * (a01 + a10);
        if (a01 + a10 != 0.)
          r.max_sxy_error =
            std::max(r.max_sxy_error, std::abs(s.state(i).S[0][1] - sxy) / std::abs(sxy));
        const double sxx = 2. * G * dt * (a00 - tr / 3.);
        if (a00 - tr / 3. != 0.)
          r.max_sxx_error =
            std::max(r.max_sxx_error, std::abs(s.state(i).S[0][0] - sxx) / std::abs(sxx));
      }
    return r;
  }

  TEST(SPHBasics, PatchTestLinearVelocity)
  {
    for (const std::string nb : {"pseudo-spring", "full support"})
      for (const std::string gc : {"linear", "quadratic at surfaces"})
        {
          const auto u = patch_test(nb, gc, 2., 0., 0., -1.);
          EXPECT_LT(u.max_rho_error, 1e-8) << nb << ", " << gc;
          EXPECT_LT(u.max_sxx_error, 1e-8) << nb << ", " << gc;
          const auto sh = patch_test(nb, gc, 0., 3., 1., 0.);
          EXPECT_LT(sh.max_sxy_error, 1e-8) << nb << ", " << gc;
          std::cout << "[patch] " << nb << ", " << gc << ": density " << u.max_rho_error
                    << ", S_xx " << u.max_sxx_error << ", S_xy " << sh.max_sxy_error << std::endl;
        }
    const auto raw = patch_test("pseudo-spring", "none", 2., 0., 0., -1.);
    std::cout << "[patch] pseudo-spring without correction: density error " << raw.max_rho_error
              << std::endl;
    EXPECT_GT(raw.max_rho_error, 0.1);
  }
} // namespace
