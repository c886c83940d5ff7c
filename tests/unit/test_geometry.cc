// Notch shapes with a root radius (core/geometry.cc, fem/mesh.cc): the
// profile of a rounded V and a U notch against plane geometry, the
// line-of-sight test of SPH springs near a rounded root, the allowed radii,
// and an FE mesh that follows the root. References: plane geometry of a
// circle tangent to two lines (docs/geometry.md gives the formulas).
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/tria.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/geometry.h>
#include <hybeam/fem/mesh.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace hybeam;

namespace
{
  Geometry
  plate_with(const Notch::Shape shape, const double depth, const double width, const double r)
  {
    Geometry g;
    g.kind         = Geometry::Kind::plate;
    g.plate_length = 0.02;
    g.plate_height = 0.008;
    Notch n;
    n.shape       = shape;
    n.face        = Notch::Face::bottom;
    n.position    = 0.;
    n.depth       = depth;
    n.width       = width;
    n.root_radius = r;
    g.notches     = {n};
    return g;
  }

  // Area under the notch profile by the midpoint rule (the profile jumps
  // to 0 at the notch edges, which the midpoints never meet).
  double
  profile_area(const Notch &n)
  {
    const unsigned int m = 400000;
    const double       a = -0.5 * n.width, h = n.width / m;
    double             sum = 0.;
    for (unsigned int i = 0; i < m; ++i)
      sum += Geometry::notch_depth_at(n, a + (i + 0.5) * h);
    return sum * h;
  }

  // The tip depth of the sharp V with the flanks of the rounded one, and the
  // flank half-angle, from the tangency of the root circle (independent of
  // the code: the circle's centre (0, D - r) lies r from the flank through
  // (w/2, 0) and (0, tip), solved by bisection).
  double
  sharp_tip(const double D, const double w, const double r)
  {
    const double half = 0.5 * w, c = D - r;
    double       lo = D, hi = 100. * D;
    for (int i = 0; i < 200; ++i)
      {
        const double tip     = 0.5 * (lo + hi);
        const double dist    = (tip - c) / std::sqrt(1. + tip * tip / (half * half));
        (dist < r ? lo : hi) = tip;
      }
    return lo;
  }
} // namespace

// A rounded V notch (Charpy-like: 3 mm deep, 2 mm wide, r = 0.25 mm): the
// deepest point is at the given depth, the profile is continuous with a
// continuous slope where the flank meets the root circle, and its area is
// the sharp triangle's less the region between the flanks and the arc,
// A = w tip / 2 - r^2 (cot(a) - (pi/2 - a)), a the flank half-angle.
TEST(Geometry, RoundedVNotchProfile)
{
  const double D = 0.003, w = 0.002, r = 0.25e-3;
  const Notch  n = plate_with(Notch::Shape::v, D, w, r).notches[0];
  EXPECT_NEAR(Geometry::notch_depth_at(n, 0.), D, 1e-15);
  const double tip = sharp_tip(D, w, r), a = std::atan(0.5 * w / tip);
  // The flank half-way between tangent point and face is the sharp V's.
  const double s_flank = 0.5 * (r * std::cos(a) + 0.5 * w);
  EXPECT_NEAR(Geometry::notch_depth_at(n, s_flank), tip * (1. - s_flank / (0.5 * w)), 1e-12);
  // Value and slope continuous at the tangent point s_t = r cos(a).
  const double st = r * std::cos(a), e = 1e-9;
  EXPECT_NEAR(Geometry::notch_depth_at(n, st - 1e-13), Geometry::notch_depth_at(n, st + 1e-13),
              1e-11);
  const double slope_in =
    (Geometry::notch_depth_at(n, st - e) - Geometry::notch_depth_at(n, st - 2 * e)) / e;
  const double slope_out =
    (Geometry::notch_depth_at(n, st + 2 * e) - Geometry::notch_depth_at(n, st + e)) / e;
  EXPECT_NEAR(slope_in, slope_out, 1e-3 * std::abs(slope_out));
  const double area = 0.5 * w * tip - r * r * (1. / std::tan(a) - (0.5 * M_PI - a));
  EXPECT_NEAR(profile_area(n), area, 1e-7 * area);
  // Radius 0: the sharp triangle.
  const Notch sharp = plate_with(Notch::Shape::v, D, w, 0.).notches[0];
  EXPECT_NEAR(profile_area(sharp), 0.5 * w * D, 1e-7 * w * D);
}

// A U notch: flat root, corners rounded to r; r = w/2 is a semicircular
// root. Area A = w D - (2 - pi/2) r^2. A rectangular notch ignores the
// radius (sharp corners).
TEST(Geometry, UNotchProfile)
{
  const double D = 0.002, w = 0.001;
  for (const double r : {0., 0.2e-3, 0.5e-3})
    {
      const Notch n = plate_with(Notch::Shape::u, D, w, r).notches[0];
      EXPECT_NEAR(profile_area(n), w * D - (2. - 0.5 * M_PI) * r * r, 1e-7 * w * D) << r;
      EXPECT_NEAR(Geometry::notch_depth_at(n, 0.), D, 1e-15);
    }
  const Notch rect = plate_with(Notch::Shape::rectangular, D, w, 0.5e-3).notches[0];
  EXPECT_NEAR(profile_area(rect), w * D, 1e-7 * w * D);
}

// The largest radius a notch takes, and the refusal above it, naming the
// entry and the allowed range.
TEST(Geometry, RootRadiusLimits)
{
  const double D = 0.003, w = 0.002;
  const Notch  v = plate_with(Notch::Shape::v, D, w, 0.).notches[0];
  // Plane geometry: the root circle fits while r < w/2 and its tangent
  // points lie below the face; for this deep notch w/2 is the bound.
  EXPECT_NEAR(v.max_root_radius(), 0.5 * w, 1e-9 * w);
  // A shallow wide V (0.5 mm deep, 4 mm wide): its root circle's centre
  // lies above the face near r = w/2, but the flanks still meet it below
  // the face; the bound is again below w/2, and just under it the profile
  // is continuous with its deepest point at the depth.
  Notch shallow       = plate_with(Notch::Shape::v, 0.5e-3, 4e-3, 0.).notches[0];
  shallow.root_radius = 0.999 * shallow.max_root_radius();
  EXPECT_LT(shallow.root_radius, 2e-3);
  EXPECT_NEAR(Geometry::notch_depth_at(shallow, 0.), shallow.depth, 1e-15);
  for (double s = 0.; s + 1e-7 < 2e-3 - 1e-12; s += 1e-6)
    EXPECT_LT(std::abs(Geometry::notch_depth_at(shallow, s + 1e-7) -
                       Geometry::notch_depth_at(shallow, s)),
              1e-6)
      << s;
  // A shallow U notch (1 mm deep, 4 mm wide): the depth is the bound.
  EXPECT_NEAR(plate_with(Notch::Shape::u, 1e-3, 4e-3, 0.).notches[0].max_root_radius(), 1e-3,
              1e-15);

  Geometry g = plate_with(Notch::Shape::v, D, w, 0.5 * w);
  try
    {
      g.check();
      ADD_FAILURE() << "a root radius of half the width was accepted";
    }
  catch (const InputError &e)
    {
      const std::string m = e.what();
      EXPECT_NE(m.find("geometry/notch/root radius = 0.001 m"), std::string::npos) << m;
      EXPECT_NE(m.find("allowed: 0 <= root radius < 0.001"), std::string::npos) << m;
    }
  EXPECT_NO_THROW(plate_with(Notch::Shape::u, D, w, 0.5 * w).check());
  EXPECT_THROW(plate_with(Notch::Shape::u, D, w, 0.6 * w).check(), InputError);
}

// Springs near a rounded root (the line of sight of two particles): a
// segment that crosses the root circle touches the notch; one that passes
// beside the arc, where a sharp V with the same flanks would still be cut
// away, does not; a segment tangent to the arc touches it (the surface
// belongs to the notch), one 1 nm outside does not.
TEST(Geometry, SegmentsNearARoundedRoot)
{
  const double D = 0.003, w = 0.002, r = 0.25e-3;
  const auto   g   = plate_with(Notch::Shape::v, D, w, r);
  const double tip = sharp_tip(D, w, r);
  // Across the circle at depth D - r/2.
  EXPECT_TRUE(g.segment_touches_notch(-0.5e-3, D - 0.5 * r, 0.5e-3, D - 0.5 * r));
  // Along the centre line from below the root to just below the arc: no.
  EXPECT_FALSE(g.segment_touches_notch(0., D + 1e-3, 0., D + 1e-8));
  // Between the arc and the sharp tip (depth D + (tip - D)/2 on the axis):
  // material in the rounded notch.
  const double y_mid = 0.5 * (D + tip);
  EXPECT_FALSE(g.segment_touches_notch(-0.1e-3, y_mid, 0.1e-3, y_mid));
  EXPECT_TRUE(
    plate_with(Notch::Shape::v, tip, w, 0.).segment_touches_notch(-0.1e-3, y_mid, 0.1e-3, y_mid));
  // Tangent to the arc at 30 degrees from the bottom point, and 1 nm out.
  const double th = M_PI / 6., cx = 0., cy = D - r;
  const double px = cx + r * std::sin(th), py = cy + r * std::cos(th);
  const double tx = std::cos(th), ty = -std::sin(th), L = 0.1e-3;
  EXPECT_TRUE(g.segment_touches_notch(px - L * tx, py - L * ty, px + L * tx, py + L * ty));
  const double ox = 1e-9 * std::sin(th), oy = 1e-9 * std::cos(th);
  EXPECT_FALSE(g.segment_touches_notch(px - L * tx + ox, py - L * ty + oy, px + L * tx + ox,
                                       py + L * ty + oy));
}

// The FE mesh follows the root: with elements of a tenth of the radius at
// the notch, every boundary vertex on a U notch's rounded corner lies on its
// circle, every vertex on a V notch's surface on the profile, and the mesh
// area is the plate's less the notch's within the chord error of the
// polygonal boundary (below 0.5% of the notch area at this resolution).
TEST(Geometry, MeshFollowsTheRoot)
{
  for (const auto shape : {Notch::Shape::u, Notch::Shape::v})
    {
      const double   D = 0.003, w = 0.002, r = shape == Notch::Shape::u ? 0.5e-3 : 0.25e-3;
      const auto     g = plate_with(shape, D, w, r);
      MeshParameters mp;
      mp.elements_through_thickness = 80;
      mp.fine_element_size          = 0.1 * r;
      mp.coarse_element_size        = 1e-3;
      dealii::Triangulation<2> tria;
      build_mesh(tria, g, mp, 0., 0.5e-3);
      const Notch &n     = g.notches[0];
      const double tol   = 1e-12;
      unsigned int n_arc = 0;
      for (const auto &cell : tria.active_cell_iterators())
        for (const auto f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            for (unsigned int v = 0; v < 2; ++v)
              {
                const auto   p = cell->face(f)->vertex(v);
                const double s = p[0], d = p[1];
                if (std::abs(s) >= 0.5 * w - 1e-12 || d <= 1e-12 || d > D + 1e-12)
                  continue; // the faces of the plate
                EXPECT_NEAR(d, Geometry::notch_depth_at(n, s), tol) << s;
                if (shape == Notch::Shape::u && std::abs(s) > 0.5 * w - r)
                  {
                    // on the corner's circle
                    EXPECT_NEAR(std::hypot(std::abs(s) - (0.5 * w - r), d - (D - r)), r, tol);
                    ++n_arc;
                  }
              }
      if (shape == Notch::Shape::u)
        {
          EXPECT_GT(n_arc, 10u);
        }
      const double notch_area =
        shape == Notch::Shape::u ? w * D - (2. - 0.5 * M_PI) * r * r : profile_area(n);
      const double area = dealii::GridTools::volume(tria);
      EXPECT_NEAR(g.plate_length * g.plate_height - area, notch_area, 5e-3 * notch_area);
    }
}
