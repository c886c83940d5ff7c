#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/grid/tria.h>

#include <hybeam/core/geometry.h>

#include <vector>

namespace hybeam
{
  /// An axis-aligned box in the x-y plane (SPH windows, refinement zones).
  struct Box2D
  {
    double x0, x1, y0, y1;
    bool
    contains(const double x, const double y) const
    {
      return x > x0 && x < x1 && y > y0 && y < y1;
    }
  };

  /// Boundary ids the mesh generator assigns to the faces of the body.
  namespace boundary_id
  {
    constexpr unsigned int free_surface = 0;
    constexpr unsigned int clamp_left   = 1; ///< fixed faces of the left clamp
    constexpr unsigned int clamp_right  = 2;
    constexpr unsigned int velocity     = 3; ///< plate velocity patch
    constexpr unsigned int window       = 4; ///< faces towards an SPH window (hybrid)
  }                                          // namespace boundary_id

  /// Material ids of the cells.
  namespace material_id
  {
    constexpr unsigned int beam = 0;
    constexpr unsigned int jaw  = 1;
  } // namespace material_id

  /**
   * Parameters of the FE mesh (subsection "fem"): elements through the
   * thickness, the fine size near notches, the impact point and supports,
   * the coarse size far away and the growth ratio between them.
   */
  struct MeshParameters
  {
    unsigned int elements_through_thickness = 4;
    double       fine_element_size          = 0.; ///< 0: thickness / elements through thickness
    double       coarse_element_size        = 0.; ///< 0: 4 x fine
    double       grading                    = 1.2;
    bool         refine_at_supports         = true;
    unsigned int elements_across_v_notch    = 4; ///< 0: the fine size

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// An interval [lo, hi] of x with its own element size.
  struct SizedZone
  {
    double lo, hi, size;
  };

  /**
   * 1D grid lines between @p breakpoints (all kept as lines) with a size
   * that is a zone's own size inside each of the @p zones, grows by the
   * factor @p grading per element away from them, and never exceeds
   * @p coarse.
   */
  std::vector<double>
  graded_lines(const std::vector<double>    &breakpoints,
               const std::vector<SizedZone> &zones,
               double                        coarse,
               double                        grading);

  /**
   * Build the FE mesh of the body: structured quadrilaterals (hexahedra in
   * 3D, the breadth in z) graded along x, rectangular notches cut out, V
   * notches by moving vertices, jaw blocks for the "jaws" clamp model, and
   * no cells inside @p holes (the SPH windows of a hybrid run; a hole's
   * boundary faces get boundary_id::window). The cells are created in
   * @p tria, which may be a parallel::distributed::Triangulation.
   * @p impact_x: x of the striker axis (refined around it);
   * @p impact_half_width: half-width of the striker nose.
   */
  template <int dim>
  void
  build_mesh(dealii::Triangulation<dim> &tria,
             const Geometry             &geometry,
             const MeshParameters       &parameters,
             double                      impact_x,
             double                      impact_half_width,
             const std::vector<Box2D>   &holes = {});
} // namespace hybeam
