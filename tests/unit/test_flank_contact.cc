// Notch flank contact (fem/flank_contact.cc) on the two flanks of a V
// notch, 1 mm wide and 1 mm deep, its root at the origin: open flanks feel
// nothing; a node pushed through the other flank is pushed back by
// k delta n, the flank's two nodes take the reaction in the ratio of the
// closest point (so the momentum is kept to round-off), the stored energy
// is k delta^2 / 2 and its derivative is the force (central difference to
// 1e-6); the forces follow the reference positions, not the node keys.
#include <hybeam/fem/flank_contact.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace hybeam;

namespace
{
  // Left flank: keys 10, 11, 12 from the mouth to the root; right flank:
  // the root 12, then 13, 14 to the mouth.
  FlankContact
  v_notch(const std::uint64_t key_offset = 0)
  {
    const double X[5][2] = {
      {-0.5e-3, 1e-3}, {-0.25e-3, 0.5e-3}, {0., 0.}, {0.25e-3, 0.5e-3}, {0.5e-3, 1e-3}};
    std::vector<FlankContact::Node> nodes;
    for (unsigned int i = 0; i < 5; ++i)
      {
        FlankContact::Node n;
        n.key   = 10 + i + key_offset;
        n.X     = {{X[i][0], X[i][1]}};
        n.sides = i < 2 ? 1u : (i == 2 ? 3u : 2u);
        nodes.push_back(n);
      }
    const auto k = [&](const unsigned int i) { return 10 + i + key_offset; };
    // Outward normals point into the gap: +90 degrees from the segment
    // direction on both flanks as numbered here.
    std::vector<FlankContact::Segment> segments = {{k(0), k(1), 0, 0, 1.},
                                                   {k(1), k(2), 0, 0, 1.},
                                                   {k(2), k(3), 0, 1, 1.},
                                                   {k(3), k(4), 0, 1, 1.}};
    FlankContact                       c;
    c.set(nodes, segments);
    return c;
  }

  std::vector<std::array<double, 2>>
  reference(const FlankContact &c)
  {
    std::vector<std::array<double, 2>> x;
    for (std::size_t i = 0; i < c.n_nodes(); ++i)
      x.push_back(c.node(i).X);
    return x;
  }
} // namespace

TEST(FlankContact, OpenFlanksFeelNothing)
{
  const FlankContact                 c = v_notch();
  std::vector<std::array<double, 2>> f;
  const std::vector<double>          m(c.n_nodes(), 1e-4);
  EXPECT_EQ(c.forces(reference(c), m, 1e16, f), 0.);
  for (const auto &fi : f)
    EXPECT_EQ(fi[0] * fi[0] + fi[1] * fi[1], 0.);
}

TEST(FlankContact, PenetrationIsPushedBackWithTheReactionOnTheFlank)
{
  const FlankContact c = v_notch();
  auto               x = reference(c);
  // Move the left flank's middle node (key 11) across the right flank: to
  // the point of the segment (12, 13) at t = 0.4, then delta beyond it.
  const std::size_t i = c.index_of(11), a = c.index_of(12), b = c.index_of(13);
  const double      t = 0.4, delta = 2e-6;
  const double      len  = std::hypot(0.25e-3, 0.5e-3);
  const double      n[2] = {-0.5e-3 / len, 0.25e-3 / len}; // outward normal of the right flank
  x[i]                   = {{x[a][0] + t * (x[b][0] - x[a][0]) - delta * n[0],
                             x[a][1] + t * (x[b][1] - x[a][1]) - delta * n[1]}};
  const double                       m = 2e-4, scale = 1e15; // k = scale m
  std::vector<double>                masses(c.n_nodes(), m);
  std::vector<std::array<double, 2>> f;
  const double                       energy = c.forces(x, masses, scale, f);
  const double                       k      = scale * m;
  EXPECT_NEAR(energy, 0.5 * k * delta * delta, 1e-9 * energy);
  for (unsigned int d = 0; d < 2; ++d)
    {
      EXPECT_NEAR(f[i][d], k * delta * n[d], 1e-9 * k * delta);
      EXPECT_NEAR(f[a][d], -(1. - t) * k * delta * n[d], 1e-9 * k * delta);
      EXPECT_NEAR(f[b][d], -t * k * delta * n[d], 1e-9 * k * delta);
      double total = 0.;
      for (const auto &fi : f)
        total += fi[d];
      EXPECT_NEAR(total, 0., 1e-12 * k * delta);
    }
  // The force on the node is minus the derivative of the stored energy.
  for (unsigned int d = 0; d < 2; ++d)
    {
      const double h  = 1e-9;
      auto         xp = x, xm = x;
      xp[i][d] += h;
      xm[i][d] -= h;
      std::vector<std::array<double, 2>> g;
      const double dE = (c.forces(xp, masses, scale, g) - c.forces(xm, masses, scale, g)) / (2 * h);
      EXPECT_NEAR(-dE, f[i][d], 1e-6 * k * delta);
    }
  // A node as deep as half the shortest segment is taken to lie across the
  // body: no force.
  x[i] = {{x[a][0] + t * (x[b][0] - x[a][0]) - 0.6 * len * n[0],
           x[a][1] + t * (x[b][1] - x[a][1]) - 0.6 * len * n[1]}};
  EXPECT_EQ(c.forces(x, masses, scale, f), 0.);
}

TEST(FlankContact, ForcesFollowPositionsNotKeys)
{
  const FlankContact c1 = v_notch(0), c2 = v_notch(1000);
  for (const FlankContact *c : {&c1, &c2})
    for (std::size_t i = 0; i < c->n_nodes(); ++i)
      EXPECT_EQ(c->node(i).X, c1.node(i).X);
  auto x = reference(c1);
  x[1][0] += 0.52e-3; // the left middle node pushed through the right flank
  std::vector<std::array<double, 2>> f1, f2;
  const std::vector<double>          m(c1.n_nodes(), 1e-4);
  const double                       e1 = c1.forces(x, m, 1e14, f1);
  EXPECT_GT(e1, 0.);
  EXPECT_EQ(e1, c2.forces(x, m, 1e14, f2));
  EXPECT_EQ(f1, f2);
}
