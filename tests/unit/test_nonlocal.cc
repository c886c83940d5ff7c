// The nonlocal average of the damage driver (core/nonlocal.cc): the
// normalisation keeps a uniform field, also at a free edge; the line-of-sight
// test stops the average at a cut; and a band of fixed integral averages to
// the analytic value 16 K / (5 pi l) of the bell weight (1 - r^2/l^2)^2 in 2D
// (integral over a disc: pi l^2 / 3; over a thin band of width b through
// the centre: b 16 l / 15), whatever the lattice spacing: the property that
// makes failure converge (docs/theory_material.md §6).
#include <hybeam/core/nonlocal.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace hybeam;

namespace
{
  /// A square lattice of spacing dx over [-L/2, L/2]^2, unit volumes.
  struct Lattice
  {
    std::vector<NonlocalAverage::Position> x;
    std::vector<double>                    vol;
    Lattice(const double L, const double dx)
    {
      const int n = int(std::lround(L / dx));
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
          {
            x.push_back({{-0.5 * L + i * dx, -0.5 * L + j * dx, 0.}});
            vol.push_back(dx * dx);
          }
    }
    std::size_t
    nearest(const double px, const double py) const
    {
      std::size_t best = 0;
      double      d2   = 1e300;
      for (std::size_t k = 0; k < x.size(); ++k)
        {
          const double e = (x[k][0] - px) * (x[k][0] - px) + (x[k][1] - py) * (x[k][1] - py);
          if (e < d2)
            {
              d2   = e;
              best = k;
            }
        }
      return best;
    }
  };
} // namespace

TEST(Nonlocal, UniformFieldIsUnchangedAlsoAtTheEdge)
{
  const Lattice   lat(0.01, 0.0005);
  NonlocalAverage avg;
  avg.build(lat.x, lat.vol, lat.x.size(), 0.002, nullptr);
  std::vector<double> D(lat.x.size(), 0.37), out(lat.x.size());
  avg.apply(D.data(), out.data());
  for (const double d : out)
    EXPECT_NEAR(d, 0.37, 1e-14);
  // Above 1 the average is capped.
  std::fill(D.begin(), D.end(), 3.);
  avg.apply(D.data(), out.data());
  for (const double d : out)
    EXPECT_EQ(d, 1.);
}

TEST(Nonlocal, NoAverageAcrossACut)
{
  const Lattice lat(0.01, 0.0005);
  // a cut along x = 0.00025 (between two lattice columns)
  const auto visible = [](const NonlocalAverage::Position &a, const NonlocalAverage::Position &b) {
    return (a[0] - 0.00025) * (b[0] - 0.00025) > 0.;
  };
  NonlocalAverage avg;
  avg.build(lat.x, lat.vol, lat.x.size(), 0.002, visible);
  std::vector<double> D(lat.x.size()), out(lat.x.size());
  for (std::size_t k = 0; k < D.size(); ++k)
    D[k] = lat.x[k][0] < 0.00025 ? 0.8 : 0.;
  avg.apply(D.data(), out.data());
  for (std::size_t k = 0; k < D.size(); ++k)
    EXPECT_NEAR(out[k], D[k], 1e-14) << "at x = " << lat.x[k][0];
}

TEST(Nonlocal, ThinBandOfFixedIntegralConverges)
{
  // A band one spacing wide along y through x = 0 with driver K/dx: its
  // integral K is the same at every spacing (a localised band whose
  // opening is fixed). The average at the band's centre tends to
  // 16 K / (5 pi l); reference: the integrals of the bell weight above.
  const double l = 0.002, K = 1e-4;
  const double expected = 16. * K / (5. * M_PI * l);
  double       error    = 1.;
  for (const double dx : {l / 4., l / 8., l / 16.})
    {
      const Lattice   lat(0.006, dx);
      NonlocalAverage avg;
      avg.build(lat.x, lat.vol, lat.x.size(), l, nullptr);
      std::vector<double> D(lat.x.size(), 0.), out(lat.x.size());
      for (std::size_t k = 0; k < D.size(); ++k)
        if (std::abs(lat.x[k][0]) < 0.5 * dx)
          D[k] = K / dx;
      avg.apply(D.data(), out.data());
      const double centre = out[lat.nearest(0., 0.)];
      error               = std::abs(centre / expected - 1.);
      EXPECT_LT(error, 0.05) << "dx = " << dx; // within 5% from l/dx = 4 on
    }
  EXPECT_LT(error, 0.01); // within 1% at l/dx = 16, where the driver is 16 times that at l/4
}

TEST(Nonlocal, RowsSplitOverThreadsGiveTheSameNumbers)
{
  const Lattice   lat(0.006, 0.00025);
  NonlocalAverage avg;
  avg.build(lat.x, lat.vol, lat.x.size(), 0.001, nullptr);
  std::vector<double> D(lat.x.size()), whole(lat.x.size()), split(lat.x.size());
  for (std::size_t k = 0; k < D.size(); ++k)
    D[k] = 0.5 + 0.5 * std::sin(1e3 * lat.x[k][0]) * std::cos(700. * lat.x[k][1]);
  avg.apply(D.data(), whole.data());
  const std::size_t half = D.size() / 3;
  avg.apply(D.data(), split.data(), half, D.size());
  avg.apply(D.data(), split.data(), 0, half);
  for (std::size_t k = 0; k < D.size(); ++k)
    EXPECT_EQ(whole[k], split[k]);
}

TEST(Nonlocal, ZeroVolumePointsTakeNoPart)
{
  const Lattice lat(0.004, 0.0005);
  auto          vol = lat.vol;
  // the left column is a wall: volume 0, a huge driver that must not leak
  std::vector<double> D(lat.x.size(), 0.1), out(lat.x.size());
  for (std::size_t k = 0; k < D.size(); ++k)
    if (lat.x[k][0] < -0.0019)
      {
        vol[k] = 0.;
        D[k]   = 50.;
      }
  NonlocalAverage avg;
  avg.build(lat.x, vol, lat.x.size(), 0.0015, nullptr);
  avg.apply(D.data(), out.data());
  for (std::size_t k = 0; k < D.size(); ++k)
    {
      if (vol[k] > 0.)
        {
          EXPECT_NEAR(out[k], 0.1, 1e-14);
        }
    }
}

TEST(Nonlocal, ActiveRowsGiveTheNumbersOfAllRows)
{
  // A driver that grows from one patch: the rows apply_rows() computes on
  // the active set equal apply() on all rows, and the others are 0.
  const Lattice   lat(0.006, 0.00025);
  NonlocalAverage avg;
  avg.build(lat.x, lat.vol, lat.x.size(), 0.001, nullptr);
  std::vector<double> D(lat.x.size(), 0.);
  for (const double radius : {0.0003, 0.001, 0.002})
    {
      for (std::size_t k = 0; k < D.size(); ++k)
        {
          const double r = std::hypot(lat.x[k][0] - 0.001, lat.x[k][1]);
          if (r < radius)
            D[k] = std::max(D[k], 2. * (radius - r) / radius);
        }
      std::vector<double> all(D.size()), some(D.size(), 0.);
      avg.apply(D.data(), all.data());
      const auto &rows = avg.active_rows(D.data());
      avg.apply_rows(D.data(), some.data(), rows, 0, rows.size());
      EXPECT_LT(rows.size(), D.size());
      for (std::size_t k = 0; k < D.size(); ++k)
        EXPECT_EQ(all[k], some[k]) << "radius " << radius << ", point " << k;
    }
}
