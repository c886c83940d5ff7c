#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/lac/la_parallel_vector.h>

#include <hybeam/core/body.h>
#include <hybeam/core/energy.h>
#include <hybeam/core/geometry.h>
#include <hybeam/core/material.h>
#include <hybeam/core/nonlocal.h>
#include <hybeam/core/striker.h>
#include <hybeam/core/thread_pool.h>
#include <hybeam/fem/flank_contact.h>
#include <hybeam/fem/mesh.h>

#include <algorithm>
#include <array>
#include <functional>
#include <iosfwd>
#include <limits>
#include <memory>
#include <type_traits>
#include <vector>

namespace hybeam
{
  /**
   * Explicit total-Lagrangian finite elements at finite strain (docs/theory_fem.md).
   *
   * FESystem of FE_Q(p) on Gauss-Lobatto points, lumped mass from nodal
   * quadrature, F = I + Grad u at each quadrature point, L = dF/dt F^-1 into
   * the shared material update, internal force f_a = int P Grad N_a dV with
   * P = J sigma F^-T. Time integration is velocity Verlet (central
   * difference) split into kick/drift/force so one driver can advance the
   * FE side, the SPH side and the striker with one global time step.
   *
   * The element loop works on precomputed reference shape-function
   * gradients and stores the per-quadrature-point material state.
   */
  template <int dim>
  class FESolver : public Body
  {
  public:
    using Vector = dealii::LinearAlgebra::distributed::Vector<double>;

    struct Parameters
    {
      unsigned int degree             = 2;
      bool         reduced_quadrature = false;
      double hourglass_stiffness = 1.; ///< one-point Q1: multiple of the exact bending stiffness
      bool   erosion             = true;
      bool   flank_contact       = true; ///< notch flank contact (2D)
      double erosion_damage      = 1.;
      double linear_viscosity    = 0.06;
      double quadratic_viscosity = 1.2;
      unsigned int   power_iterations = 300;
      double         time_step_factor = 0.8; ///< dt = factor x the measured stability limit
      unsigned int   threads          = 0;   ///< element-loop threads; 0: cores / MPI ranks
      MeshParameters mesh;

      static void
      declare_parameters(dealii::ParameterHandler &prm);
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    FESolver(MPI_Comm          comm,
             const Parameters &parameters,
             const Geometry   &geometry,
             const Material   &material,
             const Material   &jaw_material);

    /// Build the mesh (without cells in @p holes), DoFs, mass and state.
    void
    setup(double impact_x, double impact_half_width, const std::vector<Box2D> &holes = {});

    std::string
    name() const override
    {
      return "fem";
    }

    // ---- time stepping (velocity Verlet) -------------------------------
    /// v += half_dt * a; then enforce fixed and prescribed velocities at @p time.
    void
    kick(double half_dt, double time) override;
    /// u += dt * v
    void
    drift(double dt) override;
    /**
     * Internal forces at the current displacement, with the material update
     * over @p dt from the current (mid-step) velocity; contact with the
     * striker (if given); external work of prescribed velocities. Then
     * a = M^-1 (f_ext - f_int). Forces added with add_nodal_force() since
     * the last call are included.
     */
    void
    compute_forces(double dt, Striker *striker) override;
    /// Stable time step estimate of the current configuration: min over the
    /// p^dim sub-cells spanned by each cell's nodes of l / c (l = area /
    /// longest diagonal in 2D, shortest edge in 3D). The driver scales it by
    /// the power-iteration calibration and the safety factor.
    double
    critical_time_step() const
    {
      return dt_critical;
    }
    /// The FE step rule (set by the model): stable_time_step() is @p factor
    /// x min(@p calibration x critical_time_step(), @p limit), @p limit the
    /// stability limit measured at the start and @p calibration the ratio of
    /// that limit to the element estimate at the start. The estimate lowers
    /// the step as elements distort; it never raises it above the measured
    /// limit (in stretched plastic elements it grows while the true limit
    /// does not: docs/theory_fem.md).
    void
    set_time_step_rule(const double factor, const double calibration, const double limit)
    {
      time_step_scale       = factor;
      time_step_calibration = calibration;
      time_step_limit       = limit;
    }
    /// The FE step of the rule above [s].
    double
    stable_time_step() const override
    {
      return time_step_scale * std::min(time_step_calibration * dt_critical, time_step_limit);
    }
    /// 2 / sqrt(lambda_max(M^-1 K)) from power iteration on the elastic
    /// stiffness in the reference configuration.
    double
    power_iteration_time_step() const;

    // ---- results -------------------------------------------------------
    EnergyReport
    energies() const override;
    /// Work of the hourglass forces of one-point Q1 in the intact cells
    /// (reported in energies() with the viscous work, as numerical work; 0
    /// for other elements). Collective.
    double
    hourglass_energy() const;
    /// Reaction forces of the fixed faces on the body, left and right clamp [N].
    std::array<dealii::Tensor<1, 3>, 2>
    clamp_reactions() const;
    /// Displacement and velocity at a point of the reference configuration
    /// (evaluated once, then from the stored interpolation). Collective.
    struct ProbeValue
    {
      dealii::Tensor<1, 3> u, v;
      dealii::Tensor<2, 3> stress; ///< average over the quadrature points of the cell
      bool                 found = false;
    };
    ProbeValue
    probe(const dealii::Point<3> &reference_point);
    /// Set the velocity of every node from a function of its reference position.
    void
    set_initial_velocity(
      const std::function<dealii::Tensor<1, 3>(const dealii::Point<3> &)> &velocity);
    /// Largest damage and plastic strain over the quadrature points (global).
    std::pair<double, double>
    max_damage_and_plastic_strain() const;
    unsigned int
    n_eroded_cells() const;
    /// Of these, the cells eroded because a point's damage reached the
    /// erosion damage (the others inverted, J <= 0; collective).
    unsigned int
    n_cells_eroded_by_damage() const;
    /// Reference centres of all eroded cells, in the order they eroded on
    /// each rank (gathered over ranks; collective).
    std::vector<dealii::Point<dim>>
    eroded_cell_centres() const;
    /// Per locally owned intact cell: its reference centre and its plastic
    /// work sum_q w_p JxW [J] (for the energy partition by zone).
    std::vector<std::pair<dealii::Point<dim>, double>>
    cell_plastic_work() const;
    /// Time of the first erosion anywhere (infinity if none; collective).
    double
    first_erosion_time() const;

    // ---- for output and coupling ---------------------------------------
    const dealii::DoFHandler<dim> &
    get_dof_handler() const
    {
      return dof_handler;
    }
    const dealii::parallel::distributed::Triangulation<dim> &
    get_triangulation() const
    {
      return triangulation;
    }
    const Vector &
    displacement() const
    {
      return u;
    }
    const Vector &
    velocity() const
    {
      return v;
    }
    Vector &
    velocity()
    {
      return v;
    }
    Vector &
    displacement()
    {
      return u;
    }
    const Vector &
    lumped_mass() const
    {
      return mass;
    }
    /**
     * Add a layer of material of thickness @p depth (normal to the faces)
     * on every boundary face with @p boundary_id, lumped at the face nodes
     * with the face's Gauss-Lobatto (nodal) weights. The hybrid mode gives
     * the FE the mass of the strip between a window face and the first
     * free particles this way (docs/theory_coupling.md). Returns the added
     * mass [kg] (all ranks).
     */
    double
    add_boundary_layer_mass(unsigned int boundary_id, double depth);

    /// Add a nodal force (local dof index) after compute_forces(): its
    /// acceleration goes straight into the accelerations of this step (the
    /// hybrid coupling scatters the SPH forces on the slaves this way, once
    /// the FE stress of the step is known). Fixed and prescribed dofs keep
    /// their velocities (kick() resets them).
    void
    add_force_to_acceleration(unsigned int local_dof, double value)
    {
      a.local_element(local_dof) += value * inv_mass.local_element(local_dof);
    }

    /// Add a nodal force (global dof index, locally owned) for the next
    /// compute_forces().
    void
    add_nodal_force(dealii::types::global_dof_index dof, double value);

    /// Per locally owned cell (in active_cell_iterators order): whether it
    /// is eroded and the quadrature-point states.
    struct CellData
    {
      bool                            eroded = false;
      std::vector<MaterialPointState> states;
    };
    const std::vector<CellData> &
    cell_data() const
    {
      return cells;
    }
    /// The damage that acts at point q of locally owned cell c (erodes the
    /// cell; output): with `material/damage/nonlocal length` > 0 the
    /// nonlocal average of the local drivers (of the last step), else the
    /// point's local indicator.
    double
    point_damage(const std::size_t c, const unsigned int q) const
    {
      return nonlocal_on ? damage_nl[c * n_q + q] : cells[c].states[q].damage;
    }
    /// Threads of the element loop (fem/threads, after setup()).
    unsigned int
    n_threads() const
    {
      return team.n_threads();
    }
    const Parameters &
    get_parameters() const
    {
      return params;
    }
    unsigned int
    n_quadrature_points() const
    {
      return n_q;
    }
    /// Total mass of the FE body [kg].
    double
    total_mass() const;
    /// Out-of-plane thickness used in 2D (the breadth); 1 in 3D.
    double
    thickness_factor() const
    {
      return dim == 2 ? geometry.breadth : 1.;
    }
    /// The first locally owned node (in dof order) whose current position
    /// lies outside the box [lo, hi], described for a fault message; empty
    /// if none. Not collective.
    std::string
    node_outside(const dealii::Point<dim> &lo, const dealii::Point<dim> &hi) const;
    /// Retire the fragments that have left the box [lo, hi]: pieces of
    /// intact cells (connected through shared nodes) of which a node is
    /// outside and that hold no fixed dof (a clamp), while another piece
    /// does. Their cells stop carrying stress (as eroded ones, but not
    /// counted as failed material), their internal energy goes to eroded,
    /// their nodes fly on. Returns the number retired now (the same on every
    /// rank). For a step where node_outside() found a node on some rank;
    /// collective: pieces are joined across the ranks where they share a
    /// node.
    unsigned int
    retire_fragments(const dealii::Point<dim> &lo, const dealii::Point<dim> &hi);
    const std::vector<Fragment> &
    retired_fragments() const
    {
      return fragments;
    }
    /// The pieces that no intact cell ties to a fixed dof any more but that
    /// have not left the box (not retired), as fragments of now (the same
    /// list on every rank). Collective.
    std::vector<Fragment>
    detached_pieces() const;
    /// The notch flank contact's penalty: k = 0.1 m (2 / @p dt)^2 for a
    /// node of mass m, as the striker's default (set by the model with the
    /// FE stability limit at the start).
    void
    set_flank_contact_time_step(const double dt)
    {
      flank_scale = 0.1 * 4. / (dt * dt);
    }
    /// Stored energy of the notch flank contact penalty [J] (the whole body).
    double
    contact_energy() const
    {
      return flank_energy;
    }
    /// Nodes on notch flanks that the flank contact checks (all ranks).
    std::size_t
    n_flank_nodes() const
    {
      return flanks.n_nodes();
    }
    /// Whether a numerical fault was found in the last compute_forces():
    /// message empty if none.
    std::string
    fault() const override
    {
      return fault_message;
    }
    /// Write / read the complete time-dependent state of this rank (nodal
    /// vectors, quadrature-point states, erosion, energy accumulators) in
    /// binary. The mesh is rebuilt from the parameters, so a checkpoint fits
    /// only the same case on the same number of ranks (checked).
    void
    save(std::ostream &out) const override;
    void
    load(std::istream &in) override;
    /// Test hook: put NaN into the velocity of one dof.
    void
    inject_nan() override;
    /// Where the first NaN or Inf of this rank is (field, node or cell,
    /// reference position), for the numerical-fault message; empty if the
    /// displacement, velocity, acceleration and stress are all finite.
    std::string
    non_finite_location() const override;

  private:
    void
    setup_cell_data();
    void
    setup_nonlocal(const std::vector<NonlocalAverage::Position> &qp_X);
    void
    average_damage();
    void
    compute_mass();
    void
    setup_boundary_dofs();
    /// The flank segments and nodes of the notches (fem/fe_flank_contact.cc).
    void
    setup_flank_contact();
    /// Adds the flank contact forces to f_ext and sets flank_energy.
    void
    flank_contact_forces();
    /// The fragment index of every local cell (-1: none): pieces without a
    /// fixed dof (while another piece has one) of which a node lies outside
    /// [*lo, *hi], or all of them for @p lo null. Collective.
    std::vector<long long>
    fragment_cells(const dealii::Point<dim> *lo, const dealii::Point<dim> *hi) const;
    /// The fragments of @p piece_of (fragment_cells()), summed over the
    /// ranks, and this rank's part of each one's internal energy. Collective.
    std::vector<Fragment>
    fragment_books(const std::vector<long long> &piece_of,
                   std::vector<double>          &internal_here) const;
    /// fragment_cells(): the fragment index of every local cell (-1: not
    /// retired) from this rank's pieces (roots by @p find) joined across
    /// the ranks. Collective.
    template <typename Find>
    std::vector<long long>
    pieces_across_ranks(const std::vector<long long>     &cell_of_node,
                        Find                             &find,
                        const std::vector<unsigned char> &anchored,
                        const std::vector<unsigned char> &outside) const;
    void
    internal_forces(double        dt,
                    bool          update_state,
                    const Vector &u_in,
                    const Vector &v_in,
                    Vector       &f_out,
                    bool          linear_elastic);
    /// The element loop of internal_forces() for elements of n_nodes nodes
    /// and n_qp quadrature points (fem/element_loop.cc).
    template <unsigned int n_nodes, unsigned int n_qp>
    class ElementLoop;

    MPI_Comm                                          comm;
    Parameters                                        params;
    const Geometry                                   &geometry;
    const Material                                   &material;
    const Material                                   &jaw_material;
    dealii::parallel::distributed::Triangulation<dim> triangulation;
    std::unique_ptr<dealii::FESystem<dim>>            fe;
    dealii::DoFHandler<dim>                           dof_handler;
    unsigned int                                      n_q           = 0;
    unsigned int                                      dofs_per_cell = 0;

    Vector u, v, a, f_int, f_ext, mass, inv_mass;

    // Precomputed per locally owned cell: local dof indices (into the
    // local part + ghosts of the vectors), reference gradients and weights.
    std::vector<unsigned int> cell_dofs; ///< [cell][node*dim + d]
    /// Locally owned dofs of a node of an intact cell (node_outside()),
    /// valid for attached_eroded_count eroded cells.
    mutable std::vector<unsigned char> attached;
    mutable unsigned int               attached_eroded_count = ~0u;
    std::vector<double>                grad_N; ///< [cell][node][dim][q], q padded to q_stride
    unsigned int        q_stride = 0; ///< n_q rounded up to a multiple of 4 (1 for one point)
    std::vector<double> JxW;          ///< [cell][q], times thickness in 2D
    std::vector<unsigned char> cell_is_jaw;
    std::vector<CellData>      cells;
    std::vector<double>        cell_length0; ///< reference element length

    // Nonlocal damage (material/damage/nonlocal length > 0): the weights
    // over the points of this rank and the copies of other ranks' points
    // within reach (nonlocal_import: how many, after this rank's own);
    // nonlocal_export: this rank's points (c n_q + q) that others read.
    bool                     nonlocal_on = false;
    NonlocalAverage          nonlocal;
    std::vector<double>      damage_nl;     ///< [cell][q]: the average
    std::vector<double>      damage_driver; ///< own points, then the imported ones
    std::vector<std::size_t> nonlocal_export;
    std::vector<std::size_t> nonlocal_import_from; ///< index into the gathered export values

    // One-point Q1 in 2D (fem/quadrature = reduced, degree 1): hourglass
    // control by generalised hourglass stresses (docs/theory_fem.md,
    // "One-point Q1"). Per cell, from the reference geometry: the
    // hourglass vector gamma (orthogonal to all linear fields), the unit
    // xi axis e1, and with the half lengths a, b along xi and eta and the
    // volume V: rate = kappa E' (1/a, 1/b) (stress amplitude per hourglass
    // displacement) and force = V/3 (1/a, 1/b) (generalised force per
    // stress amplitude); per cell, the state: the bending stress amplitudes sigma_h (local
    // corotational axes), the last hourglass displacement q and force Q
    // (spatial), the work of Q, and the cached yield stress of the cell's
    // point for its last plastic strain.
    struct HourglassGeometry
    {
      double gamma[4] = {0., 0., 0., 0.};
      double e1[2]    = {1., 0.};
      double rate[2]  = {0., 0.};
      double force[2] = {0., 0.};
    };
    struct HourglassState
    {
      double sigma[2] = {0., 0.};
      double q[2]     = {0., 0.};
      double Q[2]     = {0., 0.};
      double work     = 0.;
      double cap      = -1.; ///< cached yield stress (< 0: not computed)
      double cap_eps  = -1.; ///< the plastic strain it was computed for
    };
    static_assert(std::is_trivially_copyable<HourglassState>::value,
                  "checkpoints copy hourglass states as bytes");
    bool one_point_hourglass = false;
    void
                                   setup_hourglass();
    std::vector<HourglassGeometry> hourglass_geometry; ///< [cell]
    std::vector<HourglassState>    hourglass;          ///< [cell]

    // Threads of the element loop (fem/threads). Each cell's results go to
    // its own slot and are added in cell order afterwards, so the numbers do
    // not depend on the thread count.
    struct CellResult
    {
      double internal = 0., plastic = 0., viscous_power = 0.;
      double hourglass = 0.; ///< work of the hourglass forces (booked as viscous)
      double length2   = 0.; ///< (element length)^2 of this step
      /// Largest bulk-viscosity speed c1 c + c2 l |tr D| of its points in
      /// compression (0 in tension) [m/s]: lowers the stable step.
      double q_speed = 0.;
      double fault_J = 0.; ///< J at the first failed point
      /// fault: 1 a point with J <= 0 or not finite, 2 the material update gave up
      unsigned char computed = 0, erode = 0, fault = 0;
      unsigned char erode_by_damage = 0; ///< erode: by damage, not by inversion
    };
    ThreadTeam              team;
    std::vector<double>     cell_force;  ///< [cell][n_dofs] scratch of the element loop
    std::vector<CellResult> cell_result; ///< [cell] scratch of the element loop
    /// [cell] the message of a material update that gave up (CellResult::fault 2)
    std::vector<std::string>  cell_fault_text;
    std::vector<unsigned int> lex_to_node; ///< lexicographic -> FE_Q node index

    // Boundary dofs (local indices): fixed, prescribed, contact candidates.
    std::vector<unsigned int>  fixed_dofs;
    std::vector<unsigned char> fixed_side; ///< 0 left, 1 right
    std::vector<unsigned int>  prescribed_dofs;
    std::vector<unsigned int>  prescribed_component;
    std::vector<double> prescribed_reaction; ///< R = f_int - f_ext at the last force evaluation
    bool has_prescribed = false; ///< prescribed dofs on any rank (the work sum is collective)
    std::vector<unsigned int> contact_nodes; ///< local index of the x dof of a surface node
    // Notch flank contact: the flank nodes of all ranks (FlankContact's
    // order), the local x dof of those this rank owns (invalid otherwise),
    // their masses, the penalty scale f (2/dt)^2 and the stored energy.
    FlankContact                    flanks;
    std::vector<unsigned int>       flank_local;
    std::vector<double>             flank_mass;
    double                          flank_scale  = 0.;
    double                          flank_energy = 0.;
    std::vector<dealii::Point<dim>> node_X; ///< reference position of every local dof's node
    std::vector<unsigned char>      component_of_local; ///< vector component of each local dof
    std::vector<std::array<unsigned int, dim>>
           node_dofs; ///< by component-0 dof: all dofs of the node
    double internal_energy_local  = 0.;
    double plastic_energy_local   = 0.;
    double hourglass_energy_local = 0.; ///< work of the hourglass forces, intact local cells

    double                              dt_critical           = 0.;
    double                              time_step_scale       = 1.;
    double                              time_step_calibration = 1.;
    double                              time_step_limit = std::numeric_limits<double>::infinity();
    double                              viscous_work    = 0.;
    double                              eroded_energy   = 0.;
    double                              external_work   = 0.;
    double                              eroded_plastic  = 0.;
    unsigned int                        n_eroded        = 0;
    unsigned int                        n_eroded_by_damage = 0;
    unsigned int                        n_retired_cells    = 0; ///< cells of retired fragments
    std::vector<Fragment>               fragments;
    std::vector<dealii::Point<dim>>     eroded_centres;
    double                              first_erosion = std::numeric_limits<double>::infinity();
    double                              current_time  = 0.;
    std::string                         fault_message;
    std::array<dealii::Tensor<1, 3>, 2> reactions;

    struct ProbeData
    {
      dealii::Point<3>          point;
      std::vector<unsigned int> dofs; ///< local indices, on the owning rank
      std::vector<double>       N;
      std::vector<unsigned int> component;
      bool                      owned = false;
      bool                      found = false;
      std::size_t               cell  = 0; ///< index into cells (owner only)
    };
    std::vector<ProbeData> probes;

  public:
    /// Reference position of the node of local dof index i.
    const dealii::Point<dim> &
    node_position(unsigned int local_dof) const
    {
      return node_X[local_dof];
    }
    /// Total number of locally stored dofs (owned + ghost).
    unsigned int
    n_local_dofs() const
    {
      return u.locally_owned_size() + u.get_partitioner()->n_ghost_indices();
    }
    /// Local dof indices of locally owned cell @p c, node by node
    /// (FE_Q hierarchic node order), dim components each.
    const unsigned int *
    cell_dof_indices(const std::size_t c) const
    {
      return &cell_dofs[c * dofs_per_cell];
    }
    unsigned int
    n_dofs_per_cell() const
    {
      return dofs_per_cell;
    }
    double
    current_dt_critical() const
    {
      return dt_critical;
    }
  };
} // namespace hybeam
