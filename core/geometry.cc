#include <array>
#include <deal.II/base/utilities.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/geometry.h>
#include <hybeam/core/parameters.h>

#include <algorithm>
#include <cmath>

namespace hybeam
{
  namespace
  {
    Notch::Shape
    shape_from_string(const std::string &s, const std::string &where)
    {
      if (s == "rectangular")
        return Notch::Shape::rectangular;
      if (s == "u" || s == "U")
        return Notch::Shape::u;
      if (s == "v" || s == "V")
        return Notch::Shape::v;
      throw InputError(where + " shape = '" + s + "' is not known; allowed: rectangular, u, v.");
    }

    Notch::Face
    face_from_string(const std::string &s, const std::string &where)
    {
      if (s == "bottom")
        return Notch::Face::bottom;
      if (s == "top")
        return Notch::Face::top;
      if (s == "left")
        return Notch::Face::left;
      if (s == "right")
        return Notch::Face::right;
      throw InputError(where + " face = '" + s +
                       "' is not known; allowed: bottom, top, left, right.");
    }

    double
    to_number(const std::string &text, const std::string &where)
    {
      char        *end = nullptr;
      const double x   = std::strtod(text.c_str(), &end);
      HYBEAM_CHECK_INPUT(!text.empty() && end && *end == '\0' && std::isfinite(x), where, ": '",
                         text, "' is not a number.");
      return x;
    }

    // The V notch with a root circle, in the notch frame (s from the centre
    // line, d the depth below the face): the flanks run from the face points
    // (+-w/2, 0) to the sharp tip they would meet at, depth `tip`; the root
    // circle of radius r, centre (0, centre) = (0, depth - r), touches them
    // at (+-tangent_s, tangent_d). Tangency (distance r from the centre to
    // a flank) gives, with k = 2/w and c = depth - r,
    //   tip = (c + r sqrt(1 + k^2 (c^2 - r^2))) / (1 - r^2 k^2).
    struct RoundedV
    {
      double half, r, centre, tip, sin_a, cos_a, tangent_s, tangent_d;
      bool   valid; ///< r < w/2 and the tangent points below the face
    };

    RoundedV
    rounded_v(const Notch &n, const double r)
    {
      RoundedV v{};
      v.half         = 0.5 * n.width;
      v.r            = r;
      v.centre       = n.depth - r;
      const double k = 1. / v.half;
      const double q = 1. + k * k * (v.centre * v.centre - r * r);
      v.valid        = r * k < 1. && q >= 0.;
      v.tip          = v.valid ? (v.centre + r * std::sqrt(q)) / (1. - r * r * k * k) : n.depth;
      const double a = std::atan2(v.half, v.tip); // half-angle between flank and centre line
      v.sin_a        = std::sin(a);
      v.cos_a        = std::cos(a);
      v.tangent_s    = r * v.cos_a;
      v.tangent_d    = v.centre + r * v.sin_a;
      v.valid        = v.valid && v.tangent_d > 0.;
      return v;
    }

    // A convex function of the point (s from the centre line, d depth below
    // the face) whose value is <= 0 exactly on the closed notch and which
    // grows like the distance from it outside: max(-d, dist(p, K) - r),
    // where K is the notch shrunk by its root radius r and continued above
    // the face (a wedge with its apex at the root circle's centre for a V
    // notch, a strip of half-width w/2 - r ending at depth - r for U and
    // rectangular ones). Used for the line-of-sight test of a segment;
    // @p v: rounded_v(n, n.radius()) for a V notch.
    double
    notch_excess(const Notch &n, const RoundedV &v, const double s, const double d)
    {
      const double r     = n.radius();
      const double sigma = std::abs(s);
      double       dist;
      if (n.shape == Notch::Shape::v)
        {
          const double vs = sigma, vd = d - v.centre;        // from the apex of K
          const double normal = vs * v.cos_a + vd * v.sin_a; // out of the flank
          const double along  = vs * v.sin_a - vd * v.cos_a; // up the flank
          dist                = normal <= 0. ? 0. : (along >= 0. ? normal : std::hypot(vs, vd));
        }
      else
        {
          const double a = 0.5 * n.width - r, b = n.depth - r;
          dist = std::hypot(std::max(sigma - a, 0.), std::max(d - b, 0.));
        }
      return std::max(-d, dist - r);
    }

    std::vector<double>
    unique_sorted(std::vector<double> v, const double tol)
    {
      std::sort(v.begin(), v.end());
      std::vector<double> out;
      for (const double x : v)
        if (out.empty() || x - out.back() > tol)
          out.push_back(x);
      return out;
    }
  } // namespace

  std::string
  Notch::to_string(const Shape s)
  {
    switch (s)
      {
        case Shape::rectangular:
          return "rectangular";
        case Shape::u:
          return "u";
        case Shape::v:
          return "v";
      }
    return "?";
  }

  double
  Notch::radius() const
  {
    return shape == Shape::rectangular ? 0. : root_radius;
  }

  double
  Notch::max_root_radius() const
  {
    if (shape == Shape::rectangular)
      return 0.;
    if (shape == Shape::u)
      return std::min(0.5 * width, depth);
    // V: bisection for the largest radius whose root circle still meets
    // both flanks below the face.
    double lo = 0., hi = 0.5 * width;
    for (unsigned int i = 0; i < 60; ++i)
      {
        const double mid                        = 0.5 * (lo + hi);
        (rounded_v(*this, mid).valid ? lo : hi) = mid;
      }
    return lo;
  }

  std::string
  Notch::to_string(const Face f)
  {
    switch (f)
      {
        case Face::bottom:
          return "bottom";
        case Face::top:
          return "top";
        case Face::left:
          return "left";
        case Face::right:
          return "right";
      }
    return "?";
  }

  void
  Geometry::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("geometry");
    {
      prm::declare_selection(prm, "kind", "beam", {"beam", "plate", "rod"},
                             "Body: a beam with clamped ends, a plain rectangular "
                             "plate (verification cases), or a rod (a cylinder along y, "
                             "3D only: the Taylor impact test, docs/geometry.md).");
      prm::declare_positive(prm, "span", 0.16, "m",
                            "Beam: free span 2L between the supports. x = 0 is midspan.");
      prm::declare_positive(prm, "thickness", 0.008, "m",
                            "Beam: thickness H (y direction); y = 0 is the bottom "
                            "face, y = H the struck (top) face.");
      prm::declare_positive(prm, "breadth", 0.01, "m",
                            "Breadth B: out-of-plane thickness of a 2D model, z extent in 3D.");
      prm.declare_entry("clamped ends", "2", dealii::Patterns::Integer(0, 2),
                        "Beam: number of clamped ends: 0 (free), 1 (left end "
                        "clamped: a cantilever) or 2.");
      prm::declare_positive(prm, "clamp length", 0.02, "m",
                            "Beam: length of each clamp region beyond its support.");
      prm::declare_selection(prm, "clamp model", "rigid", {"rigid", "jaws"},
                             "rigid: the beam faces over the clamp length are fixed; "
                             "jaws: elastic jaw blocks tied to both faces over the "
                             "clamp length, their outer faces fixed.");
      prm::declare_positive(prm, "jaw thickness", 0.004, "m",
                            "Clamp model jaws: thickness of each jaw block.");
      prm::declare_positive(prm, "plate length", 0.1, "m", "Plate: x extent.");
      prm::declare_positive(prm, "plate height", 0.02, "m", "Plate: y extent.");
      prm::declare_positive(prm, "rod length", 0.0324, "m",
                            "Rod: length along y; y = rod length is the impact face.");
      prm::declare_positive(prm, "rod radius", 0.0032, "m",
                            "Rod: radius; the axis is at x = 0, z = radius.");

      prm.enter_subsection("notch");
      {
        prm::declare_selection(prm, "shape", "none", {"none", "rectangular", "u", "v"},
                               "The main notch: none, rectangular (a box with sharp "
                               "corners), u (the box with its root corners rounded to "
                               "the root radius; radius = width/2 gives a semicircular "
                               "root) or v (V-shaped, its flanks tangent to the root "
                               "circle, the deepest point at the given depth).");
        prm::declare_selection(prm, "face", "bottom", {"bottom", "top", "left", "right"},
                               "Face the notch is cut into: bottom (opposite the "
                               "striker), top (struck face), or left/right (plate "
                               "edge notches).");
        prm::declare_real(prm, "position", 0., -1e3, 1e3, "m",
                          "Centre line of the notch: x for bottom/top faces "
                          "(0 = midspan), y from mid-height for left/right faces.");
        prm::declare_positive(prm, "depth", 0.002, "m", "Notch depth into the body.");
        prm::declare_positive(prm, "width", 0.001, "m",
                              "Notch width at the face (the base of a V notch).");
        prm::declare_real(prm, "root radius", Notch::default_root_radius, 0., 1e3, "m",
                          "Radius of the notch root: the tip of a V notch, the root "
                          "corners of a U notch (not used by a rectangular one). 0 "
                          "gives a sharp root, a stress singularity whose strains grow "
                          "without bound as the resolution is refined. Default: the "
                          "0.25 mm of the Charpy V notch (ISO 148-1).");
      }
      prm.leave_subsection();

      prm.declare_entry("additional notches", "", dealii::Patterns::Anything(),
                        "Further notches, separated by ';', each as 'shape face "
                        "position depth width [root radius]' with SI lengths (root "
                        "radius: as geometry/notch/root radius, whose default it "
                        "takes when left out), e.g. 'v bottom 0.04 0.002 0.001; "
                        "u top -0.04 0.001 0.0005 0.0001'.");

      prm.enter_subsection("velocity patch");
      {
        prm.declare_entry("enabled", "false", dealii::Patterns::Bool(),
                          "Plate: prescribe a velocity on part of an edge.");
        prm::declare_selection(prm, "edge", "left", {"bottom", "top", "left", "right"},
                               "Edge that carries the patch.");
        prm::declare_real(prm, "from", 0., -1e3, 1e3, "m",
                          "Start of the patch along the edge (x for bottom/top, y "
                          "for left/right, in body coordinates).");
        prm::declare_real(prm, "to", 0., -1e3, 1e3, "m", "End of the patch along the edge.");
        prm.declare_entry("velocity", "0, 0, 0",
                          dealii::Patterns::List(dealii::Patterns::Double(), 3, 3, ","),
                          "Prescribed velocity vx, vy, vz [m/s].");
        prm::declare_real(prm, "rise time", 0., 0., 1e3, "s",
                          "Linear ramp of the velocity from zero.");
        prm::declare_real(prm, "duration", 1e3, 0., 1e30, "s",
                          "Time the velocity is held; the patch is released after it.");
      }
      prm.leave_subsection();
    }
    prm.leave_subsection();
  }

  void
  Geometry::parse_parameters(dealii::ParameterHandler &prm)
  {
    prm.enter_subsection("geometry");
    {
      const std::string k = prm.get("kind");
      kind                = k == "beam" ? Kind::beam : (k == "plate" ? Kind::plate : Kind::rod);
      span                = prm::get_positive(prm, "span", "geometry/span");
      thickness           = prm::get_positive(prm, "thickness", "geometry/thickness");
      breadth             = prm::get_positive(prm, "breadth", "geometry/breadth");
      clamped_ends        = prm.get_integer("clamped ends");
      clamp_length        = prm::get_positive(prm, "clamp length", "geometry/clamp length");
      clamp_model   = prm.get("clamp model") == "rigid" ? ClampModel::rigid : ClampModel::jaws;
      jaw_thickness = prm::get_positive(prm, "jaw thickness", "geometry/jaw thickness");
      plate_length  = prm::get_positive(prm, "plate length", "geometry/plate length");
      plate_height  = prm::get_positive(prm, "plate height", "geometry/plate height");
      rod_length    = prm::get_positive(prm, "rod length", "geometry/rod length");
      rod_radius    = prm::get_positive(prm, "rod radius", "geometry/rod radius");
      if (kind != Kind::beam)
        clamped_ends = 0;
      if (kind == Kind::rod)
        breadth = 2. * rod_radius;

      notches.clear();
      prm.enter_subsection("notch");
      {
        const std::string shape = prm.get("shape");
        if (shape != "none")
          {
            Notch n;
            n.shape       = shape_from_string(shape, "geometry/notch");
            n.face        = face_from_string(prm.get("face"), "geometry/notch");
            n.position    = prm.get_double("position");
            n.depth       = prm::get_positive(prm, "depth", "geometry/notch/depth");
            n.width       = prm::get_positive(prm, "width", "geometry/notch/width");
            n.root_radius = prm.get_double("root radius");
            notches.push_back(n);
          }
      }
      prm.leave_subsection();

      const std::string extra = prm.get("additional notches");
      for (const auto &item : dealii::Utilities::split_string_list(extra, ';'))
        {
          if (item.empty())
            continue;
          const std::string        where = "geometry/additional notches '" + item + "'";
          std::vector<std::string> words;
          for (const auto &w : dealii::Utilities::split_string_list(item, ' '))
            if (!w.empty())
              words.push_back(w);
          HYBEAM_CHECK_INPUT(words.size() == 5 || words.size() == 6, where,
                             ": expected 5 or 6 words 'shape face position depth width "
                             "[root radius]', found ",
                             words.size(), ".");
          Notch n;
          n.shape    = shape_from_string(words[0], where);
          n.face     = face_from_string(words[1], where);
          n.position = to_number(words[2], where);
          n.depth    = to_number(words[3], where);
          n.width    = to_number(words[4], where);
          n.root_radius =
            words.size() == 6 ? to_number(words[5], where) : Notch::default_root_radius;
          HYBEAM_CHECK_INPUT(n.depth > 0 && n.width > 0, where,
                             ": depth and width must be > 0 (found ", n.depth, ", ", n.width, ").");
          HYBEAM_CHECK_INPUT(n.root_radius >= 0, where, ": root radius must be >= 0 (found ",
                             n.root_radius, ").");
          notches.push_back(n);
        }

      prm.enter_subsection("velocity patch");
      {
        velocity_patch.enabled = prm.get_bool("enabled");
        velocity_patch.edge    = face_from_string(prm.get("edge"), "geometry/velocity patch");
        velocity_patch.from    = prm.get_double("from");
        velocity_patch.to      = prm.get_double("to");
        const auto v           = dealii::Utilities::string_to_double(
                    dealii::Utilities::split_string_list(prm.get("velocity"), ','));
        for (unsigned int d = 0; d < 3; ++d)
          velocity_patch.velocity[d] = v[d];
        velocity_patch.rise_time = prm.get_double("rise time");
        velocity_patch.duration  = prm.get_double("duration");
      }
      prm.leave_subsection();
    }
    prm.leave_subsection();
    check();
  }

  double
  Geometry::height() const
  {
    switch (kind)
      {
        case Kind::beam:
          return thickness;
        case Kind::plate:
          return plate_height;
        case Kind::rod:
        default:
          return rod_length;
      }
  }

  bool
  Geometry::left_clamped() const
  {
    return kind == Kind::beam && clamped_ends >= 1;
  }

  bool
  Geometry::right_clamped() const
  {
    return kind == Kind::beam && clamped_ends >= 2;
  }

  double
  Geometry::x_min() const
  {
    if (kind == Kind::plate)
      return -0.5 * plate_length;
    if (kind == Kind::rod)
      return -rod_radius;
    return -0.5 * span - (left_clamped() ? clamp_length : 0.);
  }

  double
  Geometry::x_max() const
  {
    if (kind == Kind::plate)
      return 0.5 * plate_length;
    if (kind == Kind::rod)
      return rod_radius;
    return 0.5 * span + (right_clamped() ? clamp_length : 0.);
  }

  bool
  Geometry::in_clamp_region(const double x) const
  {
    return (left_clamped() && x < -0.5 * span) || (right_clamped() && x > 0.5 * span);
  }

  double
  Geometry::notch_depth_at(const Notch &n, const double s)
  {
    const double half = 0.5 * n.width;
    const double a    = std::abs(s - n.position);
    if (a >= half)
      return -1.;
    const double r = n.radius();
    if (n.shape != Notch::Shape::v)
      {
        // Flat root at the depth, its corners rounded (centres at
        // |s| = w/2 - r, depth - r).
        const double corner = a - (half - r);
        return corner <= 0. ? n.depth :
                              n.depth - r + std::sqrt(std::max(0., r * r - corner * corner));
      }
    if (r == 0.)
      return n.depth * (1. - a / half);
    const RoundedV v = rounded_v(n, r);
    if (a <= v.tangent_s)
      return v.centre + std::sqrt(std::max(0., r * r - a * a));
    return v.tip * (1. - a / half);
  }

  std::array<double, 2>
  Geometry::notch_frame(const Notch &n, const double x, const double y) const
  {
    switch (n.face)
      {
        case Notch::Face::bottom:
          return {{x, y}};
        case Notch::Face::top:
          return {{x, height() - y}};
        case Notch::Face::left:
          return {{y - 0.5 * height(), x - x_min()}};
        case Notch::Face::right:
        default:
          return {{y - 0.5 * height(), x_max() - x}};
      }
  }

  bool
  Geometry::in_notch(const double x, const double y) const
  {
    const double h   = height();
    const double eps = 1e-12 * std::max(h, x_max() - x_min());
    for (const auto &n : notches)
      {
        const auto [s, d] = notch_frame(n, x, y); // along the face, and depth below it
        const double nd   = notch_depth_at(n, s);
        // Strictly inside: points on the notch surface belong to the body.
        if (nd > 0 && d < nd - eps && std::abs(s - n.position) < 0.5 * n.width - eps)
          return true;
      }
    return false;
  }

  bool
  Geometry::segment_touches_notch(const double x0,
                                  const double y0,
                                  const double x1,
                                  const double y1) const
  {
    const double h   = height();
    const double eps = 1e-12 * std::max(h, x_max() - x_min());
    // The end points themselves may lie on a notch surface.
    const double t_end = 1e-9;
    for (const auto &n : notches)
      {
        // Both ends in the notch's frame, s measured from its centre.
        auto a = notch_frame(n, x0, y0), b = notch_frame(n, x1, y1);
        a[0] -= n.position, b[0] -= n.position;
        // Quick rejection: the segment's box misses the notch's box.
        const double half = 0.5 * n.width;
        if (std::min(a[0], b[0]) > half + eps || std::max(a[0], b[0]) < -half - eps ||
            std::min(a[1], b[1]) > n.depth + eps || std::max(a[1], b[1]) < -eps)
          continue;
        // notch_excess is convex along the segment: golden-section search
        // for its minimum over the segment without its end points; the
        // segment touches the notch where that minimum is within eps of 0.
        const RoundedV v      = rounded_v(n, n.radius());
        const auto     excess = [&](const double t) {
          return notch_excess(n, v, a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]));
        };
        const double g  = 0.5 * (std::sqrt(5.) - 1.);
        double       lo = t_end, hi = 1. - t_end;
        double       t1 = hi - g * (hi - lo), t2 = lo + g * (hi - lo);
        double       f1 = excess(t1), f2 = excess(t2);
        for (unsigned int it = 0; it < 100 && hi - lo > 1e-15; ++it)
          {
            if (std::min(f1, f2) <= eps)
              break;
            if (f1 <= f2)
              hi = t2, t2 = t1, f2 = f1, t1 = hi - g * (hi - lo), f1 = excess(t1);
            else
              lo = t1, t1 = t2, f1 = f2, t2 = lo + g * (hi - lo), f2 = excess(t2);
          }
        if (std::min({f1, f2, excess(lo), excess(hi)}) <= eps)
          return true;
      }
    return false;
  }

  bool
  Geometry::inside(const double x, const double y) const
  {
    const double h   = height();
    const double eps = 1e-12 * std::max(h, x_max() - x_min());
    if (x < x_min() - eps || x > x_max() + eps || y < -eps || y > h + eps)
      return false;
    return !in_notch(x, y);
  }

  bool
  Geometry::inside(const double x, const double y, const double z) const
  {
    const double eps = 1e-12 * std::max(height(), x_max() - x_min());
    if (kind != Kind::rod)
      return inside(x, y) && z >= -eps && z <= breadth + eps;
    const double r = std::hypot(x, z - rod_radius);
    return r <= rod_radius + eps && y >= -eps && y <= rod_length + eps;
  }

  std::vector<double>
  Geometry::x_breakpoints() const
  {
    std::vector<double> x = {x_min(), x_max()};
    if (kind == Kind::beam)
      {
        x.push_back(-0.5 * span);
        x.push_back(0.5 * span);
        x.push_back(0.);
      }
    for (const auto &n : notches)
      if (n.face == Notch::Face::bottom || n.face == Notch::Face::top)
        {
          x.push_back(n.position - 0.5 * n.width);
          x.push_back(n.position + 0.5 * n.width);
          x.push_back(n.position);
        }
      else
        x.push_back(n.face == Notch::Face::left ? x_min() + n.depth : x_max() - n.depth);
    if (velocity_patch.enabled &&
        (velocity_patch.edge == Notch::Face::bottom || velocity_patch.edge == Notch::Face::top))
      {
        x.push_back(velocity_patch.from);
        x.push_back(velocity_patch.to);
      }
    std::vector<double> inside_x;
    for (const double v : x)
      if (v >= x_min() && v <= x_max())
        inside_x.push_back(v);
    return unique_sorted(inside_x, 1e-9 * (x_max() - x_min()));
  }

  std::vector<double>
  Geometry::y_breakpoints() const
  {
    const double        h = height();
    std::vector<double> y = {0., h};
    for (const auto &n : notches)
      if (n.face == Notch::Face::bottom || n.face == Notch::Face::top)
        {
          if (n.shape != Notch::Shape::v)
            y.push_back(n.face == Notch::Face::bottom ? n.depth : h - n.depth);
        }
      else
        {
          y.push_back(0.5 * h + n.position - 0.5 * n.width);
          y.push_back(0.5 * h + n.position + 0.5 * n.width);
          y.push_back(0.5 * h + n.position);
        }
    if (velocity_patch.enabled &&
        (velocity_patch.edge == Notch::Face::left || velocity_patch.edge == Notch::Face::right))
      {
        y.push_back(velocity_patch.from);
        y.push_back(velocity_patch.to);
      }
    std::vector<double> inside_y;
    for (const double v : y)
      if (v >= 0 && v <= h)
        inside_y.push_back(v);
    return unique_sorted(inside_y, 1e-9 * h);
  }

  dealii::Point<3>
  Geometry::midspan_point() const
  {
    if (kind == Kind::rod)
      return dealii::Point<3>(0., 0.5 * rod_length, rod_radius);
    // The mid-plane at midspan, or a face if a notch removes the mid-plane there.
    for (const double y : {0.5 * height(), height(), 0.})
      if (inside(0., y))
        return dealii::Point<3>(0., y, 0.5 * breadth);
    return dealii::Point<3>(0., 0.5 * height(), 0.5 * breadth);
  }

  void
  Geometry::check() const
  {
    const double h = height();
    if (kind == Kind::beam)
      {
        HYBEAM_CHECK_INPUT(clamped_ends == 0 || clamp_length <= span,
                           "geometry/clamp length = ", clamp_length,
                           " m is longer than geometry/span = ", span,
                           " m; allowed: 0 < clamp length <= span.");
      }
    HYBEAM_CHECK_INPUT(kind != Kind::rod || notches.empty(),
                       "geometry/kind = rod takes no notches (geometry/notch/shape = ",
                       notches.empty() ? "none" : Notch::to_string(notches[0].shape),
                       "); allowed: shape = none and no additional notches.");
    for (unsigned int i = 0; i < notches.size(); ++i)
      {
        const Notch      &n      = notches[i];
        const std::string name   = i == 0 ? "geometry/notch" : "geometry/additional notches";
        const bool        across = n.face == Notch::Face::bottom || n.face == Notch::Face::top;
        HYBEAM_CHECK_INPUT(kind == Kind::plate || across, name,
                           "/face = ", Notch::to_string(n.face),
                           " is only allowed for a plate; a beam's notches are on "
                           "the bottom or top face.");
        const double depth_limit = across ? h : (x_max() - x_min());
        HYBEAM_CHECK_INPUT(n.depth < depth_limit, name, "/depth = ", n.depth,
                           " m is not less than the ", across ? "thickness" : "length",
                           " of the body (", depth_limit,
                           " m): the notch would cut the body apart. Allowed: 0 < depth < ",
                           depth_limit, " m.");
        const double lo = across ? (kind == Kind::beam ? -0.5 * span : x_min()) : -0.5 * h;
        const double hi = across ? (kind == Kind::beam ? 0.5 * span : x_max()) : 0.5 * h;
        HYBEAM_CHECK_INPUT(n.position - 0.5 * n.width >= lo && n.position + 0.5 * n.width <= hi,
                           name, "/position = ", n.position, " m with width ", n.width,
                           " m puts the notch outside the ",
                           kind == Kind::beam ? "free span" : "edge",
                           "; allowed: ", lo + 0.5 * n.width,
                           " <= position <= ", hi - 0.5 * n.width, " m.");
        if (n.shape != Notch::Shape::rectangular)
          {
            const double r_max = n.max_root_radius();
            const bool   fits =
              n.root_radius >= 0. &&
              (n.shape == Notch::Shape::u ? n.root_radius <= r_max : n.root_radius < r_max);
            HYBEAM_CHECK_INPUT(fits, name, "/root radius = ", n.root_radius, " m does not fit a ",
                               Notch::to_string(n.shape), " notch ", n.width, " m wide and ",
                               n.depth, " m deep; allowed: 0 <= root radius ",
                               n.shape == Notch::Shape::u ? "<= " : "< ", r_max,
                               n.shape == Notch::Shape::u ?
                                 " m (half the width, at most the depth)." :
                                 " m (the root circle must touch both flanks below the face).");
          }
      }
    if (velocity_patch.enabled)
      {
        HYBEAM_CHECK_INPUT(kind == Kind::plate,
                           "geometry/velocity patch/enabled = true is only allowed for "
                           "geometry/kind = plate.");
        HYBEAM_CHECK_INPUT(velocity_patch.to > velocity_patch.from,
                           "geometry/velocity patch: to = ", velocity_patch.to,
                           " must be greater than from = ", velocity_patch.from, ".");
      }
  }
} // namespace hybeam
