// The SPH case folders (cases/sph_*): each case file reads with the
// components the case reader declares plus subsection "sph", sets up and
// runs a few steps without a fault. DISABLED_RunNotchedBeam runs the whole
// notched-beam case with a small velocity-Verlet driver and prints the
// crack (used to choose the striker; run with --gtest_also_run_disabled_tests).

#include <hybeam/sph/sph_solver.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <iostream>
#include <string>

#include "sph_test_case.h"

namespace
{
  using namespace hybeam;
  using Solver = SPHSolver<2>;
  using Case   = sph_test::Case<2>;

  /// The driver's loop with the case's striker (if enabled) and step rule
  /// (run/time step safety factor x sph/time step factor); stops at a fault
  /// (checked by the caller). Returns the time reached.
  double
  run(Solver                            &s,
      Case                              &cs,
      const double                       t_end,
      const unsigned int                 max_steps,
      const std::function<bool(double)> &monitor = {})
  {
    return sph_test::run(s, cs.striker.enabled ? &cs.striker : nullptr, t_end,
                         {cs.settings.time_step_safety_factor * cs.sph.time_step_factor, max_steps,
                          false},
                         monitor);
  }

  // Reference: the case files must stay readable and runnable (they are
  // user documentation); 50 steps without a numerical fault.
  TEST(SPHCases, CaseFilesReadSetUpAndRun)
  {
    for (const std::string file : {"cases/sph_notched_beam/notched_beam.prm",
                                   "cases/sph_oscillating_plate/oscillating_plate.prm"})
      {
        Case cs(file, sph_test::Source::case_file);
        EXPECT_EQ(cs.settings.mode, Mode::sph) << file;
        Solver s(cs.sph, cs.geometry, cs.material);
        s.setup();
        s.set_initial_velocity([&](const dealii::Point<3> &X) {
          return cs.initial_velocity.velocity(X, cs.geometry, cs.material);
        });
        run(s, cs, 1., 50);
        EXPECT_EQ(s.fault(), "") << file;
        std::cout << "[case] " << file << ": " << s.n_particles() << " particles, " << s.n_springs()
                  << " springs, dt = "
                  << cs.settings.time_step_safety_factor * cs.sph.time_step_factor *
                       s.critical_time_step()
                  << " s" << std::endl;
      }
  }

  TEST(SPHCases, DISABLED_RunNotchedBeam)
  {
    Case   cs("cases/sph_notched_beam/notched_beam.prm", sph_test::Source::case_file);
    Solver s(cs.sph, cs.geometry, cs.material);
    s.setup();
    const auto  wall0   = std::chrono::steady_clock::now();
    double      next    = 0.;
    std::size_t n_steps = 0;
    std::size_t mid     = 0;
    double      best    = 1e9;
    for (std::size_t i = 0; i < s.n_particles(); ++i)
      {
        const auto   X = s.reference_position(i);
        const double d = std::abs(X[0] - 0.00025) + std::abs(X[1] - 0.00775);
        if (d < best)
          best = d, mid = i;
      }
    const double t = run(s, cs, cs.settings.end_time, 1u << 30, [&](double t) {
      ++n_steps;
      if (t >= next)
        {
          next += cs.settings.output_interval;
          const auto   e     = s.energies();
          const double total = cs.striker.kinetic_energy() + cs.striker.contact_energy + e.kinetic +
                               e.internal + e.viscous + e.eroded + s.contact_energy() - e.external;
          std::cout << "balance " << 100. * (total / cs.striker.initial_kinetic_energy() - 1.)
                    << "% (particle contact " << s.contact_energy() << " J) ";
          std::cout << "t = " << t * 1e6 << " us: striker v = " << cs.striker.velocity[1]
                    << " m/s, top midspan u_y = " << s.displacement(mid)[1] * 1e3
                    << " mm, broken springs " << s.n_broken_springs() << ", max D "
                    << s.max_damage() << ", max eps_p " << s.max_plastic_strain() << ", energy: KE "
                    << e.kinetic << " IE " << e.internal << " plastic " << e.plastic
                    << " numerical " << e.viscous << " (hourglass " << s.hourglass_work() << ") J"
                    << std::endl;
        }
      return true;
    });
    const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::cout << "removed debris particles " << s.n_removed_particles() << ", eroded energy "
              << s.energies().eroded << " J" << std::endl;
    std::cout << "end t = " << t * 1e6 << " us after " << n_steps << " steps, wall " << wall
              << " s (" << wall / (double(n_steps) * s.n_particles()) * 1e9
              << " ns per particle-step), fault '" << s.fault() << "'" << std::endl;
    std::cout << "first break at t = " << s.first_break_time() * 1e6 << " us";
    if (s.n_broken_springs() > 0)
      {
        const auto ref = s.broken_spring_reference_positions();
        std::cout << " at " << ref.front();
        double ymax = 0., xlo = 1e9, xhi = -1e9;
        for (const auto &p : ref)
          ymax = std::max(ymax, p[1]), xlo = std::min(xlo, p[0]), xhi = std::max(xhi, p[0]);
        std::cout << "; broken springs reach y = " << ymax * 1e3 << " mm of 8 mm, x in ["
                  << xlo * 1e3 << ", " << xhi * 1e3 << "] mm";
      }
    std::cout << std::endl;
  }
} // namespace
