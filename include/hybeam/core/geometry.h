#pragma once

#include <array>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <string>
#include <vector>

namespace hybeam
{
  /**
   * A notch cut into a face of the beam or plate.
   *
   * For face = bottom or top, `position` is the x coordinate of the notch
   * centre line (x = 0 is midspan), `depth` goes into the thickness (y) and
   * `width` is measured along x at the face. For face = left or right (plate
   * edge notches), `position` is the y coordinate of the centre line
   * measured from mid-height, depth goes along x.
   * A rectangular notch removes the box (sharp corners); a U notch the same
   * box with its two root corners rounded to `root_radius` (a semicircular
   * root when the radius is half the width); a V notch the triangle with its
   * base (the width) on the face, its flanks tangent to a root circle of
   * `root_radius` whose deepest point is at the given depth (radius 0: a
   * sharp tip, a stress singularity; docs/geometry.md).
   */
  struct Notch
  {
    enum class Shape
    {
      rectangular,
      u,
      v
    };
    enum class Face
    {
      bottom,
      top,
      left,
      right
    };
    Shape  shape    = Shape::rectangular;
    Face   face     = Face::bottom;
    double position = 0.;    ///< [m]
    double depth    = 0.002; ///< [m]
    double width    = 0.001; ///< [m]
    /// Root radius: the V tip, the U root corners; not used by a
    /// rectangular notch [m].
    double root_radius = 0.;

    /// The default of geometry/notch/root radius [m]: 0.25 mm, the root
    /// radius of the Charpy V notch (ISO 148-1).
    static constexpr double default_root_radius = 0.25e-3;
    /// The radius the shape uses: root_radius, or 0 for a rectangular notch.
    double
    radius() const;
    /// The largest root radius this notch allows (its shape, width, depth):
    /// a V notch needs radius < width/2 and the root circle's tangent points
    /// below the face; a U notch radius <= min(width/2, depth).
    double
    max_root_radius() const;

    static std::string
    to_string(Shape s);
    static std::string
    to_string(Face f);
  };

  /**
   * The shape of the body every discretisation is built from (FE mesh, SPH
   * lattice): a clamped beam or a plain rectangular plate, with notches.
   * Coordinates (SI, m):
   *  - beam: the free span runs from x = -span/2 (left support) to
   *    x = +span/2 (right support), x = 0 is midspan; a clamped end adds a
   *    clamp region of `clamp length` beyond its support. y = 0 is the bottom
   *    face, y = thickness the top (struck) face. In 3D z runs over the
   *    breadth, 0 <= z <= breadth; in 2D the breadth is the out-of-plane
   *    thickness of the plane-stress (or plane-strain) slice.
   *  - plate: -length/2 <= x <= length/2, 0 <= y <= height.
   *  - rod (3D only; the Taylor impact test): a cylinder of `rod radius` R
   *    along y, 0 <= y <= rod length, its axis at x = 0, z = R (so the
   *    breadth is 2R and the body lies in -R <= x <= R, 0 <= z <= 2R); the
   *    top face y = rod length is the impact face.
   * With one clamped end, the left end is clamped (a cantilever).
   */
  class Geometry
  {
  public:
    enum class Kind
    {
      beam,
      plate,
      rod
    };
    enum class ClampModel
    {
      rigid, ///< the beam faces over the clamp length are fixed
      jaws   ///< elastic jaw blocks on both faces, their outer faces fixed
    };

    /// Prescribed velocity on part of a plate edge (verification cases).
    struct VelocityPatch
    {
      bool                 enabled = false;
      Notch::Face          edge    = Notch::Face::left;
      double               from    = 0.;     ///< start of the patch along the edge [m]
      double               to      = 0.;     ///< end of the patch along the edge [m]
      dealii::Tensor<1, 3> velocity;         ///< [m/s]
      double               rise_time = 0.;   ///< linear ramp from 0 [s]
      double               duration  = 1e30; ///< velocity held this long, then 0 [s]
    };

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);

    Kind               kind          = Kind::beam;
    double             span          = 0.16;
    double             thickness     = 0.008;
    double             breadth       = 0.01;
    unsigned           clamped_ends  = 2;
    double             clamp_length  = 0.02;
    ClampModel         clamp_model   = ClampModel::rigid;
    double             jaw_thickness = 0.004;
    double             plate_length  = 0.1;
    double             plate_height  = 0.02;
    double             rod_length    = 0.0324;
    double             rod_radius    = 0.0032;
    std::vector<Notch> notches;
    VelocityPatch      velocity_patch;

    /// Height (y extent) of the body: thickness, plate height or rod length.
    double
    height() const;
    /// Smallest and largest x of the body (clamp regions included).
    double
    x_min() const;
    double
    x_max() const;
    /// Whether the left / right end is clamped.
    bool
    left_clamped() const;
    bool
    right_clamped() const;
    /// Whether @p x lies in a clamp region (beyond a clamped support).
    bool
    in_clamp_region(double x) const;

    /// Whether the point (x, y) is inside the material (inside the outline
    /// and outside every notch). Points on the outline count as inside.
    bool
    inside(double x, double y) const;
    /// The same in 3D: for a rod the cylinder, otherwise inside(x, y) with
    /// 0 <= z <= breadth.
    bool
    inside(double x, double y, double z) const;
    /// Whether (x, y) is inside one of the notches.
    bool
    in_notch(double x, double y) const;
    /// Whether the straight segment from (x0, y0) to (x1, y1) touches a
    /// notch, its surface included, anywhere but at its end points: the
    /// line-of-sight test of two material points (SPH springs and
    /// neighbours). A segment through the tip of a V notch, or a corner of a
    /// rectangular one, touches it: its two particles lie on either side of
    /// the notch, and their spring would bridge it.
    bool
    segment_touches_notch(double x0, double y0, double x1, double y1) const;
    /// The depth of the notch surface below the face at coordinate s along
    /// the face (the notch profile: V flanks and root circle, U or
    /// rectangular bottom); negative outside the notch.
    static double
    notch_depth_at(const Notch &n, double s);
    /// (x, y) in the frame of notch @p n: s along its face (the coordinate
    /// Notch::position is given in) and d, the depth below the face.
    std::array<double, 2>
    notch_frame(const Notch &n, double x, double y) const;

    /// x coordinates the FE mesh should have lines at (ends, supports,
    /// clamp ends, notch edges and centres).
    std::vector<double>
    x_breakpoints() const;
    /// y coordinates the mesh should have lines at (faces, notch depths).
    std::vector<double>
    y_breakpoints() const;

    /// The midspan probe point: (0, thickness/2) for a beam, the centre for a plate.
    dealii::Point<3>
    midspan_point() const;

    /// Checks that concern the geometry alone (notch deeper than the beam,
    /// notch outside the span, clamp longer than the beam, ...).
    void
    check() const;
  };
} // namespace hybeam
