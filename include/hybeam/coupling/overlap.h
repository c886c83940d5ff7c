#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/tensor.h>

#include <hybeam/core/geometry.h>
#include <hybeam/core/striker.h>
#include <hybeam/fem/mesh.h>

#include <array>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace hybeam
{
  template <int dim>
  class FESolver;
  template <int dim>
  class SPHSolver;

  /**
   * Parameters of subsection "hybrid": where the SPH windows are and how
   * thick the overlap layer is (docs/theory_coupling.md).
   */
  struct HybridParameters
  {
    /// Explicit windows "x0, x1; x0, x1" [m] (full thickness). Empty: automatic.
    std::string windows;
    /// Automatic impact window: |x - striker axis| < this [m]; 0: striker
    /// half-width plus one thickness.
    double impact_half_length = 0.;
    /// Automatic windows also around every notch on the top or bottom face.
    bool notch_windows = true;
    /// Automatic notch windows: notch half-width plus this [m]; 0: one thickness.
    double notch_margin = 0.;
    /// Overlap thickness in smoothing lengths h (at least 2).
    double overlap_factor = 2.;
    /// The FE segments are one-point Q1 (2D), not the fem section's element.
    bool one_point_far_field = true;
    /// Largest number of SPH substeps per FE step (a power of two; 1: no
    /// multi-time-stepping).
    unsigned int maximum_substeps = 64;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// One SPH window of a hybrid run: the free-particle zone x in [x0, x1]
  /// and the overlap layer of slave particles x in [x0 - delta, x0] and
  /// [x1, x1 + delta], through the whole thickness.
  struct Window
  {
    double x0, x1;
  };

  /**
   * The windows of a hybrid case: explicit or automatic (impact zone and
   * notches), merged where they overlap, snapped to the faces of the SPH
   * lattice (so particle volumes tile the window exactly), and checked
   * against the span and the clamps (InputError naming the parameter).
   * @p dx: sph/particle spacing; @p overlap: thickness of the overlap [m].
   */
  std::vector<Window>
  hybrid_windows(const HybridParameters &p,
                 const Geometry         &geometry,
                 const Striker          &striker,
                 double                  dx,
                 double                  overlap);

  /**
   * Master-slave overlap coupling (docs/theory_coupling.md, and
   * docs/architecture.md "One time step"). The SPH particles in the overlap layer are slaves of the FE
   * field: each keeps its parent cell and reference point, found once in
   * the reference configuration (the FE is total-Lagrangian, so the
   * interpolation operator is constant):
   *   x_p = X_p + sum N_I(xi_p) u_I,  v_p = sum N_I(xi_p) v_I;
   * the SPH pair forces on slaves go to the FE nodes with the same shape
   * functions, f_I += N_I(xi_p) f_p, so momentum is conserved exactly and
   * the interface power seen by the FE equals sum f_p . v_p. The slave's
   * stress (its whole material state) is that of the nearest quadrature
   * point of its parent cell, and its density rho0 / det F(xi_p). Slave-
   * slave pairs carry no force (the FE carries that stiffness); the slaves
   * have no mass of their own (it stays with the FE).
   * One MPI rank (the hybrid mode refuses more).
   */
  template <int dim>
  class OverlapCoupling
  {
  public:
    OverlapCoupling(FESolver<dim> &fe, SPHSolver<dim> &sph);

    /// Mark the particles outside every window's free zone as slaves and
    /// find their parent cells. Throws InputError if a slave is outside the FE mesh.
    void
    setup(const std::vector<Window> &windows);

    /// Positions and velocities of the slaves from the FE field.
    void
    gather();
    /// Material state and density of the slaves from the FE field.
    void
    set_slave_state();
    /// SPH forces on the slaves to the FE nodes, into the FE accelerations
    /// of this step (after the FE compute_forces); adds their work over
    /// @p dt to the interface work.
    void
    scatter(double dt);

    /// Multi-time-stepping (the FE step is n SPH substeps): before the FE
    /// moves, keep the slaves' positions at the start of the FE step.
    void
    begin_substeps();
    /// After the FE drift: the slaves' end positions and (constant)
    /// velocities over the FE step from the FE field.
    void
    gather_end_of_substeps();
    /// Substep @p j of @p n: the slaves at the linear interpolation between
    /// the start and end positions, at the FE mid-step velocity.
    void
    place_slaves(unsigned int j, unsigned int n);
    /// After the SPH forces of a substep of length @p dt: add the impulse
    /// of the slave forces over it and their work.
    void
    accumulate_substep(double dt);
    /// After the last substep, before the FE's end kick: the slave force at
    /// the end of the FE step that makes the FE's two half kicks give the
    /// window's impulse, into the FE accelerations.
    void
    scatter_substeps();
    /// After the FE's end kick: replace that force in the FE accelerations
    /// by the slave forces of the last substep (for the next first kick).
    void
    end_substeps();

    std::size_t
    n_slaves() const
    {
      return slaves.size();
    }
    /// Work done on the FE through the slaves so far [J].
    double
    interface_work() const
    {
      return work;
    }
    /// Total force the SPH puts on the FE through the slaves at the last scatter [N].
    dealii::Tensor<1, dim>
    interface_force() const
    {
      return last_force;
    }

    void
    save(std::ostream &out) const;
    void
    load(std::istream &in);

  private:
    /// f N_I(xi_k) of slave k to its parent cell's FE nodes.
    void
    add_to_fe(std::size_t k, const dealii::Tensor<1, dim> &f);

    /// Slave positions at the start and end of the FE step, their
    /// velocities over it, their forces at its start and (as the FE's end
    /// kick takes them) its end, and their impulse over its substeps.
    std::vector<dealii::Point<dim>>     x_start, x_end;
    std::vector<dealii::Tensor<1, dim>> v_step, f_start, f_end, impulse;
    double                              substep_time = 0.;

    struct Slave
    {
      std::uint32_t particle;
      std::uint32_t cell;  ///< index among the FE solver's cells
      std::uint32_t q;     ///< nearest quadrature point
      std::uint32_t first; ///< into dof/N/dN
    };
    FESolver<dim>                      &fe;
    SPHSolver<dim>                     &sph;
    std::vector<Slave>                  slaves;
    std::vector<std::uint32_t>          dof;       ///< local dof index
    std::vector<unsigned char>          component; ///< vector component of the dof
    std::vector<double>                 N;         ///< shape value at the slave's reference point
    std::vector<dealii::Tensor<1, dim>> dN;        ///< reference shape gradient there
    unsigned int                        dofs_per_cell = 0;
    double                              work          = 0.;
    std::vector<dealii::Tensor<1, dim>> f_prev; ///< force on each slave at the last scatter
    dealii::Tensor<1, dim>              last_force;
  };

  extern template class OverlapCoupling<2>;
  extern template class OverlapCoupling<3>;
} // namespace hybeam
