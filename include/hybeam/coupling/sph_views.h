#pragma once

#include <hybeam/io/vtk_writer.h>

namespace hybeam
{
  template <int dim>
  class SPHSolver;

  /// The SPH particles as VTK vertices at their current positions (z = 0
  /// in 2D), one point per particle in the solver's order; point data
  /// displacement, velocity (3 components), stress (9, row-major Cauchy
  /// stress), von_mises, pressure, density, plastic_strain, damage,
  /// plastic_work, broken_springs (number of broken springs of the
  /// particle), kind (0 free, 1 fixed: wall particles and removed debris,
  /// 2 slave).
  template <int dim>
  PolyView
  make_particle_view(const SPHSolver<dim> &sph);

  /// The springs (pseudo-spring mode: the network; full support: the
  /// current pair list) as VTK lines between the current positions of
  /// their two particles (the points are all particles, in the solver's
  /// order); cell data factor (f_ij), damage (D_ij) and broken (1 where
  /// f_ij = 0), so that intact, softened and broken springs can be shown
  /// apart (e.g. Threshold on broken).
  template <int dim>
  PolyView
  make_spring_view(const SPHSolver<dim> &sph);
} // namespace hybeam
