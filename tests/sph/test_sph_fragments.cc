// Fragments (docs/studies.md, "Fragments and perforation"): a piece of the body that no intact
// spring ties to an anchor (a clamp's wall particles or, in a hybrid run,
// the slaves on the FE body) is retired when it leaves the domain bounds;
// a piece that is still tied to an anchor is a fault. References: the
// conservation laws. An isolated piece flies at its initial velocity (no
// force acts on it), so the momentum and energy booked at its retirement
// are m v0 and (1/2) m |v0|^2 to round-off, and the model's momentum and
// energy lose exactly those.

#include <hybeam/sph/sph_solver.h>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sph_test_case.h"

namespace
{
  using namespace hybeam;
  using Solver = SPHSolver<2>;
  using Case   = sph_test::Case<2>;

  const std::string plate = R"(
    set mode = sph
    set stress state = plane stress
    subsection geometry
      set kind = plate
      set plate length = 0.01
      set plate height = 0.004
      set breadth = 0.005
    end
    subsection material
      set strength model = elastic
    end
    subsection striker
      set enabled = false
    end
    subsection sph
      set particle spacing = 0.0005
    end
  )";

  /// The plate's left part (anchored at its left column by slaves) and,
  /// two lattice cells apart, a separate piece on the right moving at v0.
  struct TwoPieces
  {
    Case                 cs{plate};
    Solver               s{cs.sph, cs.geometry, cs.material};
    dealii::Tensor<1, 2> v0;
    double               piece_mass = 0.;
    TwoPieces(const bool tie_piece)
    {
      const double x0 = cs.geometry.x_min();
      // regions {x_min, x_max, y_min, y_max}; tie_piece: one region, so the
      // piece is the right end of the body
      if (tie_piece)
        s.setup({{{x0, x0 + 0.01, 0., 0.004}}});
      else
        s.setup({{{x0, x0 + 0.004, 0., 0.004}}, {{x0 + 0.0055, x0 + 0.01, 0., 0.004}}});
      v0[0] = 1500.;
      v0[1] = 400.;
      for (std::size_t i = 0; i < s.n_particles(); ++i)
        {
          const double X = s.reference_position(i)[0];
          if (X < x0 + 0.0005)
            s.set_kind(i, Solver::Kind::slave);
          else if (X > x0 + 0.0055)
            {
              s.set_velocity(i, v0);
              piece_mass += s.mass(i);
            }
        }
    }
  };
} // namespace

TEST(SPHFragments, DetachedPieceIsRetiredWithItsMomentumAndEnergy)
{
  TwoPieces  t(false);
  Solver    &s       = t.s;
  const auto p_start = s.momentum();
  EXPECT_NEAR(p_start[0], t.piece_mass * t.v0[0], 1e-12 * t.piece_mass * t.v0[0]);
  // Before it leaves the box the piece is listed as detached, with its books.
  const auto detached = s.detached_pieces();
  ASSERT_EQ(detached.size(), 1u);
  EXPECT_NEAR(detached[0].mass, t.piece_mass, 1e-12 * t.piece_mass);
  for (unsigned int d = 0; d < 2; ++d)
    EXPECT_NEAR(detached[0].momentum[d], t.piece_mass * t.v0[d],
                1e-12 * t.piece_mass * t.v0.norm());
  double               before_kinetic = 0., before_eroded = 0.;
  dealii::Tensor<1, 2> before_p;
  bool                 retired = false;
  sph_test::run(s, nullptr, 1e-4, {}, [&](double) {
    if (!s.retired_fragments().empty())
      {
        retired = true;
        return false;
      }
    const auto e   = s.energies();
    before_kinetic = e.kinetic;
    before_eroded  = e.eroded;
    before_p       = s.momentum();
    return true;
  });
  ASSERT_TRUE(retired) << "the piece never left the domain bounds";
  EXPECT_EQ(s.fault(), "");
  ASSERT_EQ(s.retired_fragments().size(), 1u);
  const Fragment &f = s.retired_fragments()[0];
  // The piece kept its velocity until it left (no force acts on it).
  EXPECT_NEAR(f.mass, t.piece_mass, 1e-12 * t.piece_mass);
  for (unsigned int d = 0; d < 2; ++d)
    EXPECT_NEAR(f.momentum[d], t.piece_mass * t.v0[d], 1e-9 * t.piece_mass * t.v0.norm());
  const double ke = 0.5 * t.piece_mass * t.v0.norm_square();
  EXPECT_NEAR(f.kinetic, ke, 1e-9 * ke);
  // The model lost exactly that momentum and booked that energy as eroded.
  const auto p_after = s.momentum();
  for (unsigned int d = 0; d < 2; ++d)
    EXPECT_NEAR(p_after[d] + f.momentum[d], before_p[d], 1e-9 * t.piece_mass * t.v0.norm());
  const auto e = s.energies();
  EXPECT_NEAR(e.kinetic + f.kinetic, before_kinetic, 1e-9 * ke);
  EXPECT_NEAR(e.eroded - before_eroded, f.kinetic + f.internal, 1e-9 * ke);
  EXPECT_EQ(s.n_removed_particles(), f.points);
  EXPECT_TRUE(s.detached_pieces().empty()) << "a retired piece is no longer detached";
}

TEST(SPHFragments, BodyThatRunsAwayWithItsAnchorIsAFault)
{
  // One piece, every particle at v0 and the anchors (slaves) carried along
  // as an FE body that went unstable would carry them: the body leaves the
  // bounds still tied to its anchors. That is a fault, not a fragment.
  TwoPieces t(true);
  Solver   &s = t.s;
  EXPECT_TRUE(s.detached_pieces().empty()) << "the one piece is tied to its anchors";
  for (std::size_t i = 0; i < s.n_particles(); ++i)
    s.set_velocity(i, t.v0);
  sph_test::RunControl control;
  control.expect_no_fault = false;
  double t_prev           = 0.;
  sph_test::run(s, nullptr, 1e-4, control, [&](const double time) {
    for (std::size_t i = 0; i < s.n_particles(); ++i)
      if (s.kind(i) == Solver::Kind::slave)
        s.set_position(i, dealii::Point<2>(s.position(i) + (time - t_prev) * t.v0));
    t_prev = time;
    return s.fault().empty();
  });
  EXPECT_TRUE(s.retired_fragments().empty());
  EXPECT_NE(s.fault().find("left the domain bounds"), std::string::npos) << s.fault();
  EXPECT_NE(s.fault().find("still tie it to an anchor"), std::string::npos) << s.fault();
}
