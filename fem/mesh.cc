#include <deal.II/base/table.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>
#include <hybeam/fem/mesh.h>

#include <algorithm>
#include <cmath>

namespace hybeam
{
  void
  MeshParameters::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm.declare_entry("elements through thickness", "4", dealii::Patterns::Integer(1, 1000),
                      "Number of elements through the thickness of the beam "
                      "(through the height of a plate).");
    prm::declare_real(prm, "fine element size", 0., 0., 1e3, "m",
                      "Element length along x near notches, the impact point and "
                      "(optionally) the supports. 0: thickness / elements through thickness.");
    prm::declare_real(prm, "coarse element size", 0., 0., 1e3, "m",
                      "Largest element length along x far from the fine zones. "
                      "0: four times the fine size for a beam, the fine size for a plate.");
    prm::declare_real(prm, "grading", 1.2, 1., 3., "",
                      "Growth ratio of the element length per element away from a fine zone.");
    prm.declare_entry("refine at supports", "true", dealii::Patterns::Bool(),
                      "Use the fine element size next to the supports, where beams tear.");
    prm.declare_entry("elements across v notch", "4", dealii::Patterns::Integer(0, 64),
                      "Elements along the face across the width of a V notch in the FE "
                      "mesh (at most the fine size), graded to the fine size beside it; "
                      "fewer leave slivers at the root that set the time step and fold "
                      "when the notch is pressed. 0: the fine size.");
  }

  void
  MeshParameters::parse_parameters(dealii::ParameterHandler &prm)
  {
    elements_through_thickness = prm.get_integer("elements through thickness");
    fine_element_size          = prm.get_double("fine element size");
    coarse_element_size        = prm.get_double("coarse element size");
    grading                    = prm.get_double("grading");
    refine_at_supports         = prm.get_bool("refine at supports");
    elements_across_v_notch    = prm.get_integer("elements across v notch");
  }

  std::vector<double>
  graded_lines(const std::vector<double>    &breakpoints,
               const std::vector<SizedZone> &zones,
               const double                  coarse,
               const double                  grading)
  {
    double finest = coarse;
    for (const auto &z : zones)
      finest = std::min(finest, z.size);
    // Element size as a function of x: a zone's size inside it, growing
    // linearly (a geometric series of ratio `grading`) with the distance.
    auto size = [&](const double x) {
      const auto dist = [x](const double lo, const double hi) {
        return x < lo ? lo - x : (x > hi ? x - hi : 0.);
      };
      double h = coarse;
      for (const auto &z : zones)
        h = std::min(h, z.size + (grading - 1.) * dist(z.lo, z.hi));
      return h;
    };
    std::vector<double> lines = {breakpoints.front()};
    for (unsigned int i = 0; i + 1 < breakpoints.size(); ++i)
      {
        const double        a = breakpoints[i], b = breakpoints[i + 1];
        const unsigned int  n_samples = 400;
        std::vector<double> s(n_samples + 1, 0.);
        for (unsigned int k = 1; k <= n_samples; ++k)
          {
            const double x0 = a + (b - a) * (k - 1) / n_samples;
            const double x1 = a + (b - a) * k / n_samples;
            s[k]            = s[k - 1] + 0.5 * (x1 - x0) * (1. / size(x0) + 1. / size(x1));
          }
        HYBEAM_CHECK_INPUT(s.back() < 1e6, "the FE mesh would need about ", s.back(),
                           " elements between x = ", a, " and ", b, " m (element size ", finest,
                           " to ", coarse,
                           " m); at most 1e6 along the beam are allowed. Check the "
                           "geometry sizes and fem/fine element size, fem/coarse element size.");
        const unsigned int n = std::max<unsigned int>(1, std::lround(s.back()));
        for (unsigned int e = 1; e < n; ++e)
          {
            const double target = s.back() * e / n;
            const auto   it     = std::lower_bound(s.begin(), s.end(), target);
            const auto   k      = static_cast<unsigned int>(it - s.begin());
            const double t      = (target - s[k - 1]) / (s[k] - s[k - 1]);
            lines.push_back(a + (b - a) * (k - 1 + t) / n_samples);
          }
        lines.push_back(b);
      }
    return lines;
  }

  namespace
  {
    std::vector<double>
    uniform_lines(const std::vector<double> &breakpoints, const double size)
    {
      std::vector<double> lines = {breakpoints.front()};
      for (unsigned int i = 0; i + 1 < breakpoints.size(); ++i)
        {
          const double a = breakpoints[i], b = breakpoints[i + 1];
          HYBEAM_CHECK_INPUT((b - a) / size < 1e6, "the FE mesh would need ", (b - a) / size,
                             " elements across a length of ", b - a,
                             " m; at most 1e6 are allowed. Check the geometry sizes.");
          const unsigned int n = std::max<unsigned int>(1, std::lround((b - a) / size));
          for (unsigned int e = 1; e <= n; ++e)
            lines.push_back(a + (b - a) * e / n);
        }
      return lines;
    }

    std::vector<double>
    steps_of(const std::vector<double> &lines)
    {
      std::vector<double> steps;
      for (unsigned int i = 0; i + 1 < lines.size(); ++i)
        steps.push_back(lines[i + 1] - lines[i]);
      return steps;
    }

    bool
    in_rectangular_notch(const Geometry &g, const double x, const double y)
    {
      Geometry only_rect = g;
      only_rect.notches.clear();
      for (const auto &n : g.notches)
        if (n.shape != Notch::Shape::v)
          {
            only_rect.notches.push_back(n);
            only_rect.notches.back().shape = Notch::Shape::rectangular;
          }
      return only_rect.in_notch(x, y);
    }

    // Put (x, y) at depth @p d below the face of notch @p n, its
    // coordinate along the face kept (the inverse of notch_frame's depth).
    void
    set_depth(const Geometry &g, const Notch &n, const double d, double &x, double &y)
    {
      switch (n.face)
        {
          case Notch::Face::bottom:
            y = d;
            break;
          case Notch::Face::top:
            y = g.height() - d;
            break;
          case Notch::Face::left:
            x = g.x_min() + d;
            break;
          default:
            x = g.x_max() - d;
        }
    }

    // The cells of a U notch's box are removed; the vertices left on its
    // walls and root within the root radius of a root corner move radially
    // onto the corner's circle (centre at |s| = w/2 - r, depth - r), so the
    // mesh follows the rounded root where it has vertices there.
    dealii::Point<2>
    u_notch_map(const Geometry &g, const dealii::Point<2> &p)
    {
      double       x = p[0], y = p[1];
      const double h   = g.height();
      const double tol = 1e-9 * std::max(h, g.x_max() - g.x_min());
      for (const auto &n : g.notches)
        {
          const double r = n.radius();
          if (n.shape != Notch::Shape::u || r <= 0.)
            continue;
          const auto [s, d]  = g.notch_frame(n, x, y);
          const double side  = s < n.position ? -1. : 1.;
          const double sigma = std::abs(s - n.position);
          const double a = 0.5 * n.width - r, b = n.depth - r;
          if (sigma <= a || d <= b || sigma > 0.5 * n.width + tol || d > n.depth + tol)
            continue;
          const double len = std::hypot(sigma - a, d - b);
          const double s2  = n.position + side * (a + r * (sigma - a) / len);
          const double d2  = b + r * (d - b) / len;
          if (n.face == Notch::Face::bottom || n.face == Notch::Face::top)
            x = s2;
          else
            y = s2 + 0.5 * h;
          set_depth(g, n, d2, x, y);
        }
      return dealii::Point<2>(x, y);
    }

    // Move the vertices in the band of a V notch so that the face follows
    // the V: along the depth coordinate d, d' = v(s)(1 - d/D) + d for
    // d < D, where v(s) is the V profile and D the height of the band.
    dealii::Point<2>
    v_notch_map(const Geometry &g, const dealii::Point<2> &p)
    {
      double       x = p[0], y = p[1];
      const double h = g.height();
      for (const auto &n : g.notches)
        {
          if (n.shape != Notch::Shape::v)
            continue;
          const bool across   = n.face == Notch::Face::bottom || n.face == Notch::Face::top;
          const auto [s, d]   = g.notch_frame(n, x, y);
          const double extent = across ? h : g.x_max() - g.x_min();
          const double band   = std::min(extent, std::max(2. * n.depth, 0.5 * extent));
          const double v      = Geometry::notch_depth_at(n, s);
          if (v <= 0. || d >= band || d < -1e-12 * extent)
            continue;
          const double dn = v * (1. - d / band) + d;
          set_depth(g, n, dn, x, y);
        }
      return dealii::Point<2>(x, y);
    }

    template <int dim>
    dealii::Point<dim>
    map_point(const Geometry &g, const dealii::Point<dim> &p)
    {
      const auto         q = u_notch_map(g, v_notch_map(g, dealii::Point<2>(p[0], p[1])));
      dealii::Point<dim> r = p;
      r[0]                 = q[0];
      r[1]                 = q[1];
      return r;
    }

    template <int dim>
    void
    assign_boundary_ids(dealii::Triangulation<dim> &tria,
                        const Geometry             &g,
                        const std::vector<Box2D>   &holes)
    {
      const double h   = g.height();
      const double tol = 1e-8 * (g.x_max() - g.x_min());
      const bool   jaws =
        g.kind == Geometry::Kind::beam && g.clamp_model == Geometry::ClampModel::jaws;
      const double y_lo = jaws ? -g.jaw_thickness : 0.;
      const double y_hi = jaws ? h + g.jaw_thickness : h;
      for (const auto &cell : tria.active_cell_iterators())
        for (const auto f : cell->face_indices())
          {
            if (!cell->face(f)->at_boundary())
              continue;
            const auto   c  = cell->face(f)->center();
            const double xf = c[0], yf = c[1];
            unsigned int id            = boundary_id::free_surface;
            const bool   on_clamp_face = (std::abs(yf - y_lo) < tol || std::abs(yf - y_hi) < tol);
            if (on_clamp_face && g.in_clamp_region(xf))
              id = xf < 0 ? boundary_id::clamp_left : boundary_id::clamp_right;
            if (g.velocity_patch.enabled)
              {
                const auto &vp      = g.velocity_patch;
                double      along   = 0.;
                bool        on_edge = false;
                switch (vp.edge)
                  {
                    case Notch::Face::bottom:
                      on_edge = std::abs(yf) < tol, along = xf;
                      break;
                    case Notch::Face::top:
                      on_edge = std::abs(yf - h) < tol, along = xf;
                      break;
                    case Notch::Face::left:
                      on_edge = std::abs(xf - g.x_min()) < tol, along = yf;
                      break;
                    case Notch::Face::right:
                      on_edge = std::abs(xf - g.x_max()) < tol, along = yf;
                      break;
                  }
                if (on_edge && along > vp.from - tol && along < vp.to + tol)
                  id = boundary_id::velocity;
              }
            for (const auto &b : holes)
              {
                const bool on_x = (std::abs(xf - b.x0) < tol || std::abs(xf - b.x1) < tol) &&
                                  yf > b.y0 - tol && yf < b.y1 + tol;
                const bool on_y = (std::abs(yf - b.y0) < tol || std::abs(yf - b.y1) < tol) &&
                                  xf > b.x0 - tol && xf < b.x1 + tol;
                if (on_x || on_y)
                  id = boundary_id::window;
              }
            cell->face(f)->set_boundary_id(id);
          }
    }
    // A rod: deal.II's cylinder (axis x, a square core and four curved
    // cells in the section), subdivided along the axis so the cells are
    // about as long as wide, refined k times with the hull on its
    // cylindrical manifold and the interior by transfinite interpolation,
    // so that 2^(k+1) cells span the radius, k the smallest with
    // 2^(k+1) >= fem/elements through thickness. Then flattened into a
    // coarse mesh and turned so the axis is y (a cyclic permutation of the
    // axes, orientation kept): y from 0 to the rod length, the axis at
    // x = 0, z = R. Every face is free surface.
    void
    build_rod_mesh(dealii::Triangulation<3> &tria, const Geometry &g, const MeshParameters &mp)
    {
      const double R = g.rod_radius, L = g.rod_length;
      unsigned int k = 0;
      while ((2u << k) < mp.elements_through_thickness && k < 8)
        ++k;
      const auto n_axial = static_cast<unsigned int>(std::max(1L, std::lround(2. * L / R)));
      HYBEAM_CHECK_INPUT(5. * n_axial * std::pow(8., k) <= 4e6,
                         "the FE mesh of the rod would have ", 5. * n_axial * std::pow(8., k),
                         " cells; at most 4e6 are allowed. Check geometry/rod length, rod "
                         "radius and fem/elements through thickness.");
      dealii::Triangulation<3> cylinder;
      dealii::GridGenerator::subdivided_cylinder(cylinder, n_axial, R, 0.5 * L);
      cylinder.set_all_manifold_ids(1);
      cylinder.set_all_manifold_ids_on_boundary(0, 0);
      dealii::TransfiniteInterpolationManifold<3> interior;
      interior.initialize(cylinder);
      cylinder.set_manifold(1, interior);
      cylinder.refine_global(k);
      dealii::Triangulation<3> flat;
      dealii::GridGenerator::flatten_triangulation(cylinder, flat);
      dealii::GridTools::transform(
        [&](const dealii::Point<3> &p) { return dealii::Point<3>(p[2], p[0] + 0.5 * L, p[1] + R); },
        flat);
      const auto description = dealii::GridTools::get_coarse_mesh_description(flat);
      tria.create_triangulation(std::get<0>(description), std::get<1>(description),
                                std::get<2>(description));
      // The hull (faces with every vertex on the radius) on a cylindrical
      // manifold, for the curved cells of a higher-degree mapping.
      const dealii::Point<3> on_axis(0., 0., R);
      for (const auto &cell : tria.active_cell_iterators())
        {
          cell->set_material_id(material_id::beam);
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              {
                cell->face(f)->set_boundary_id(boundary_id::free_surface);
                bool hull = true;
                for (const auto v : cell->face(f)->vertex_indices())
                  {
                    const auto &p = cell->face(f)->vertex(v);
                    hull          = hull && std::abs(std::hypot(p[0], p[2] - R) - R) < 1e-9 * R;
                  }
                if (hull)
                  cell->face(f)->set_all_manifold_ids(0);
              }
        }
      tria.set_manifold(0, dealii::CylindricalManifold<3>(dealii::Tensor<1, 3>({0., 1., 0.}),
                                                          on_axis));
    }
  } // namespace

  template <int dim>
  void
  build_mesh(dealii::Triangulation<dim> &tria,
             const Geometry             &g,
             const MeshParameters       &mp,
             const double                impact_x,
             const double                impact_half_width,
             const std::vector<Box2D>   &holes)
  {
    if (g.kind == Geometry::Kind::rod)
      {
        if constexpr (dim == 3)
          return build_rod_mesh(tria, g, mp);
        throw InputError("geometry/kind = rod needs dimension = 3.");
      }
    const double h = g.height();
    const double fine =
      mp.fine_element_size > 0 ? mp.fine_element_size : h / mp.elements_through_thickness;
    const double coarse = mp.coarse_element_size > 0 ?
                            std::max(mp.coarse_element_size, fine) :
                            (g.kind == Geometry::Kind::beam ? 4. * fine : fine);
    const double h_y    = h / mp.elements_through_thickness;

    // Along x: lines at every breakpoint, fine zones around the impact
    // point, the notches, the supports and the SPH windows.
    std::vector<double>    xb = g.x_breakpoints();
    std::vector<SizedZone> zones;
    if (g.kind == Geometry::Kind::beam)
      {
        zones.push_back({impact_x - impact_half_width - h, impact_x + impact_half_width + h, fine});
        if (mp.refine_at_supports)
          for (const double s : {-0.5 * g.span, 0.5 * g.span})
            zones.push_back({s - 0.5 * h, s + 0.5 * h, fine});
      }
    for (const auto &n : g.notches)
      if (n.face == Notch::Face::bottom || n.face == Notch::Face::top)
        {
          zones.push_back(
            {n.position - 0.5 * n.width - 0.5 * h, n.position + 0.5 * n.width + 0.5 * h, fine});
          // A V notch in the FE body (not in an SPH window): its own columns.
          const double yc      = n.face == Notch::Face::bottom ? 0. : h;
          bool         in_hole = false;
          for (const auto &b : holes)
            in_hole = in_hole || (n.position >= b.x0 && n.position <= b.x1 && yc >= b.y0 - 1e-12 &&
                                  yc <= b.y1 + 1e-12);
          if (n.shape == Notch::Shape::v && mp.elements_across_v_notch > 0 && !in_hole)
            zones.push_back({n.position - 0.5 * n.width, n.position + 0.5 * n.width,
                             std::min(fine, n.width / mp.elements_across_v_notch)});
        }
    for (const auto &b : holes)
      {
        xb.push_back(b.x0);
        xb.push_back(b.x1);
        zones.push_back({b.x0 - h, b.x1 + h, fine});
      }
    std::sort(xb.begin(), xb.end());
    xb.erase(std::unique(xb.begin(), xb.end(),
                         [&](double a, double b) { return std::abs(a - b) < 1e-9 * h; }),
             xb.end());
    std::vector<double> xb_in;
    for (const double x : xb)
      if (x >= g.x_min() - 1e-12 && x <= g.x_max() + 1e-12)
        xb_in.push_back(x);
    const std::vector<double> x_lines = graded_lines(xb_in, zones, coarse, mp.grading);

    // Along y: uniform through the thickness, lines at notch depths and
    // window edges; jaw blocks above and below.
    std::vector<double> yb = g.y_breakpoints();
    for (const auto &b : holes)
      for (const double y : {b.y0, b.y1})
        if (y > 0 && y < h)
          yb.push_back(y);
    std::sort(yb.begin(), yb.end());
    yb.erase(std::unique(yb.begin(), yb.end(),
                         [&](double a, double b) { return std::abs(a - b) < 1e-9 * h; }),
             yb.end());
    const bool jaws = g.kind == Geometry::Kind::beam &&
                      g.clamp_model == Geometry::ClampModel::jaws && g.clamped_ends > 0;
    if (jaws)
      {
        yb.insert(yb.begin(), -g.jaw_thickness);
        yb.push_back(h + g.jaw_thickness);
      }
    const std::vector<double> y_lines = uniform_lines(yb, h_y);

    std::vector<std::vector<double>> spacing = {steps_of(x_lines), steps_of(y_lines)};
    if (dim == 3)
      spacing.push_back(steps_of(uniform_lines({0., g.breadth}, std::min(h_y, g.breadth))));

    {
      double n_cells = 1.;
      for (unsigned int d = 0; d < dim; ++d)
        n_cells *= spacing[d].size();
      HYBEAM_CHECK_INPUT(n_cells <= 4e6, "the FE mesh would have ", n_cells,
                         " cells; at most 4e6 are allowed (one core holds about that). "
                         "Check the geometry sizes and fem/elements through thickness, "
                         "fem/fine element size, fem/coarse element size.");
    }
    dealii::TableIndices<dim> sizes;
    for (unsigned int d = 0; d < dim; ++d)
      sizes[d] = spacing[d].size();
    dealii::Table<dim, dealii::types::material_id> ids;
    ids.reinit(sizes);
    unsigned int n_kept = 0;
    for (unsigned int i = 0; i < spacing[0].size(); ++i)
      for (unsigned int j = 0; j < spacing[1].size(); ++j)
        {
          const double               xc = 0.5 * (x_lines[i] + x_lines[i + 1]);
          const double               yc = 0.5 * (y_lines[j] + y_lines[j + 1]);
          dealii::types::material_id id = material_id::beam;
          if (yc < 0 || yc > h)
            id = (jaws && g.in_clamp_region(xc)) ? material_id::jaw :
                                                   dealii::numbers::invalid_material_id;
          else if (in_rectangular_notch(g, xc, yc))
            id = dealii::numbers::invalid_material_id;
          for (const auto &b : holes)
            if (b.contains(xc, yc))
              id = dealii::numbers::invalid_material_id;
          const unsigned int nk = dim == 3 ? spacing[2].size() : 1;
          for (unsigned int k = 0; k < nk; ++k)
            {
              dealii::TableIndices<dim> idx;
              idx[0] = i;
              idx[1] = j;
              if (dim == 3)
                idx[dim - 1] = k;
              ids(idx) = id;
              if (id != dealii::numbers::invalid_material_id)
                ++n_kept;
            }
        }
    HYBEAM_CHECK_INPUT(n_kept > 0, "the FE mesh has no cells (is the SPH window the whole body?)");

    dealii::Point<dim> origin;
    origin[0] = x_lines.front();
    origin[1] = y_lines.front();
    dealii::Triangulation<dim> serial;
    dealii::GridGenerator::subdivided_hyper_rectangle(serial, spacing, origin, ids);
    dealii::GridTools::transform([&](const dealii::Point<dim> &p) { return map_point(g, p); },
                                 serial);

    const auto description = dealii::GridTools::get_coarse_mesh_description(serial);
    tria.create_triangulation(std::get<0>(description), std::get<1>(description),
                              std::get<2>(description));
    assign_boundary_ids(tria, g, holes);
  }

  template void
  build_mesh<2>(dealii::Triangulation<2> &,
                const Geometry &,
                const MeshParameters &,
                double,
                double,
                const std::vector<Box2D> &);
  template void
  build_mesh<3>(dealii::Triangulation<3> &,
                const Geometry &,
                const MeshParameters &,
                double,
                double,
                const std::vector<Box2D> &);
} // namespace hybeam
