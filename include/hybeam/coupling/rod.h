#pragma once

#include <nlohmann/json_fwd.hpp>

#include <array>
#include <vector>
namespace hybeam
{
  template <int dim>
  class Model;

  /**
   * The figures of a rod impact (geometry/kind = rod, the Taylor test),
   * from the current shape of the body (FE nodes or SPH particles, on every
   * rank): the length along the axis, the diameter of the impact face
   * (the material points that started on the face y = rod length, their
   * largest distance from the axis, doubled), the largest plastic strain
   * and temperature of the material points, and the largest plastic strain
   * of a cell (the average over its quadrature points; what an element
   * with one integration point, as in the published references, reports;
   * for particles the particle value). For particles, which stand for
   * a cube of side dx about their position, the length and the diameter
   * include the half spacing on either side (docs/geometry.md, "Rods").
   */
  struct RodShape
  {
    double length                  = 0.; ///< [m]
    double impact_face_diameter    = 0.; ///< [m]
    double max_plastic_strain      = 0.;
    double max_cell_plastic_strain = 0.;
    double max_temperature         = 0.; ///< [K]
    /// The outline now: for each axial level of the reference mesh (or
    /// lattice layer), the current axial position and the largest distance
    /// from the axis of the points that started on the hull (the particles
    /// of the outermost ring, with dx/2), ordered by reference position.
    std::vector<std::array<double, 2>> profile; ///< (y, r) [m]
  };

  template <int dim>
  RodShape
  measure_rod(const Model<dim> &model);

  /// summary.json's "rod" entry.
  nlohmann::ordered_json
  rod_json(const RodShape &shape);
} // namespace hybeam
