#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <hybeam/core/body.h>
#include <hybeam/core/energy.h>
#include <hybeam/core/geometry.h>
#include <hybeam/core/material.h>
#include <hybeam/core/nonlocal.h>
#include <hybeam/core/striker.h>
#include <hybeam/core/thread_pool.h>
#include <hybeam/sph/kernel.h>

#include <array>
#include <cstdint>
#include <exception>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace hybeam
{
  /**
   * Pseudo-spring SPH for the impact and notch zone (formulas and
   * choices in docs/theory_sph.md).
   *
   * Updated-Lagrangian SPH in which each particle interacts only with its
   * immediate neighbours of the initial lattice (offsets in {-1,0,1}^dim:
   * 8 in 2D, 26 in 3D). Every pair carries a pseudo-spring with an
   * interaction factor f_ij in [0, 1] that multiplies every pair term; the
   * spring's damage comes from the damage of its two particles (the shared
   * material update), and a spring is broken for ever once that damage
   * reaches the critical value. A "full support" neighbour mode (all pairs
   * within 2h, rebuilt as the particles move) is kept for comparisons.
   *
   * Gradients use per-pair weights w_ij (L_i = sum (v_j - v_i) (x) w_ij):
   * the Randles-Libersky corrected kernel gradient inside the body, a
   * reference-configuration quadratic fit pushed forward at face particles;
   * the pair force is the adjoint V_i sigma_i w_ij - V_j sigma_j w_ji, so
   * momentum is exact and the force power is the material's stress power.
   * An hourglass control on the pairs removes the zero-energy modes of the
   * nearest-neighbour network.
   *
   * Storage is a structure of arrays (one array per field) and a flat pair
   * list with a per-particle incidence list (CSR) for the gathers. All
   * loops run on a thread pool; every result is independent of the number
   * of threads (pair terms are computed once per pair into arrays, each
   * particle gathers its own pairs in a fixed order, reductions go through
   * fixed blocks).
   *
   * Time integration is velocity Verlet split as on the FE side, so one
   * driver advances FE, SPH and striker with one global time step:
   *   compute_forces(0, s) once at t = 0; then per step
   *   dt = C critical_time_step(); kick(dt/2, t); drift(dt);
   *   s.begin_contact(dt_crit); compute_forces(dt, &s); kick(dt/2, t + dt).
   * compute_forces(dt) integrates the density and updates the material
   * over dt with the mid-step velocities at the new positions, then
   * evaluates the forces with the new stress.
   */
  template <int dim>
  class SPHSolver : public Body
  {
  public:
    enum class Neighbours
    {
      pseudo_spring, ///< immediate initial-lattice neighbours, never rebuilt
      full_support   ///< all pairs within 2h, rebuilt when particles moved more than skin/2
    };
    enum class GradientCorrection
    {
      none,             ///< plain kernel gradients
      linear,           ///< Randles-Libersky / Bonet-Lok: exact for linear fields
      quadratic_surface ///< linear inside; at surface particles a weighted least-squares
                        ///< quadratic fit (exact for quadratic fields, e.g. bending)
    };
    enum class SpringDamage
    {
      mean, ///< D_ij = (D_i + D_j)/2
      max   ///< D_ij = max(D_i, D_j)
    };

    /// Subsection "sph" of a case.
    struct Parameters
    {
      double             dx                         = 0.0005; ///< particle spacing [m]
      double             h_over_dx                  = 1.3;
      sph::KernelType    kernel                     = sph::KernelType::cubic_spline;
      Neighbours         neighbours                 = Neighbours::pseudo_spring;
      double             alpha                      = 0.5; ///< Monaghan viscosity, linear
      double             beta                       = 0.5; ///< Monaghan viscosity, quadratic
      bool               artificial_stress          = false;
      double             artificial_stress_epsilon  = 0.3;
      double             artificial_stress_exponent = 4.;
      bool               xsph                       = false;
      double             xsph_epsilon               = 0.5;
      GradientCorrection gradient_correction        = GradientCorrection::quadratic_surface;
      double       correction_threshold = 0.05; ///< relative eigenvalue cut of the pseudo-inverse
      double       hourglass_control    = 0.1;  ///< c_hg; 0: off
      double       time_step_factor     = 0.3;  ///< Courant number of the SPH step rule
      bool         wall_stress          = true; ///< update the stress of wall particles (v = 0)
      SpringDamage spring_damage        = SpringDamage::mean;
      double       softening_window     = 0.; ///< 0: brittle break at critical damage
      double       critical_damage      = 1.;
      double       contact_stiffness    = 1.;  ///< k = factor m c^2/dx^2
      double       neighbour_skin       = 0.3; ///< in units of dx
      unsigned int wall_layers          = 3;
      double domain_margin = 0.; ///< [m]; 0: domain_margin_factor x the largest extent of the body
      /// Not a case entry: checks/domain margin, set by the driver.
      double       domain_margin_factor = 1.;
      unsigned int threads              = 0; ///< 0: all cores

      static void
      declare_parameters(dealii::ParameterHandler &prm); ///< enters/leaves "sph"
      void
      parse_parameters(dealii::ParameterHandler &prm);
    };

    enum class Kind : unsigned char
    {
      free,  ///< integrated by this solver
      fixed, ///< wall particle: v = 0, stress stays at its initial (zero) value
      slave  ///< position, velocity, stress and density set by the coupling
    };

    SPHSolver(const Parameters &parameters, const Geometry &geometry, const Material &material);
    ~SPHSolver();

    /**
     * Fill the body with a square (cubic) lattice, notches cut out, and
     * build the spring network. @p regions empty: the whole body plus, for
     * clamped beam ends, `wall layers` layers of fixed particles on both
     * faces over each clamp length. Otherwise only the lattice points inside
     * the union of the boxes {x0, x1, y0, y1} (no wall particles); the
     * lattice is the same global lattice in both cases, so windows of a
     * hybrid run line up with an SPH-only run.
     * Lattice: n_d = round(extent_d/dx) points per direction at the cell
     * centres, spacing extent_d/n_d (equal to dx when dx divides the body).
     */
    void
    setup(const std::vector<std::array<double, 4>> &regions = {});
    /// With sph/threads = 0, fewer particles than this run on one thread.
    static constexpr std::size_t min_particles_per_extra_thread = 512;

    /// Mark particle @p i (after setup, before the first compute_forces).
    void
    set_kind(std::size_t i, Kind k);

    /// Set the velocity of every free particle from a field of the
    /// reference position (z = 0 in 2D), as FESolver::set_initial_velocity.
    void
    set_initial_velocity(
      const std::function<dealii::Tensor<1, 3>(const dealii::Point<3> &)> &field);

    std::string
    name() const override
    {
      return "sph";
    }

    // ---- time stepping -------------------------------------------------
    /// v += half_dt a for free particles; fixed: v = 0; velocity-patch
    /// particles get the patch velocity at @p time; slaves untouched.
    void
    kick(double half_dt, double time) override;
    /// x += dt v (plus the XSPH correction when on) for free particles.
    void
    drift(double dt) override;
    /**
     * Density and material update over @p dt (free particles), spring
     * damage, pair forces (free-free, free-fixed and free-slave pairs),
     * particle-particle contact, striker contact (free particles; nullptr:
     * none), accelerations. Records a fault message instead of throwing.
     */
    void
    compute_forces(double dt, Striker *striker) override;
    /// min over free particles of h/(c_i + |v_i|) [s] (no safety factor).
    double
    critical_time_step() const;
    /// The safety factor stable_time_step() applies (set by the model).
    void
    set_time_step_scale(const double scale)
    {
      time_step_scale = scale;
    }
    /// time step scale x critical_time_step() [s].
    double
    stable_time_step() const override
    {
      return time_step_scale * critical_time_step();
    }

    // ---- checkpoints ----------------------------------------------------
    /**
     * Write the complete time-dependent state in binary: particle fields
     * (positions, velocities, forces, density, sound speed, material
     * states, kinds, ...), the pair list with its factors, damage, break
     * distances and cached reference weights, the incidence and contact
     * candidate lists, the broken springs with their times, and the
     * counters and energy accumulators. What setup() builds from the case
     * alone (reference positions, masses, kernel, bounds) is not written, so
     * a checkpoint fits only a solver of the same case after setup()
     * (same windows); load() then continues bitwise as the uninterrupted run.
     * The header (magic, format version, dim, neighbour mode, particle
     * spacing, n_particles, n_pairs) is checked on load.
     */
    void
    save(std::ostream &out) const override;
    /// Read what save() wrote. Throws InputError (a std::runtime_error)
    /// when the checkpoint does not fit this case or is truncated; the
    /// solver must then be set up again.
    void
    load(std::istream &in) override;

    // ---- results -------------------------------------------------------
    /// kinetic (free particles), internal = sum m/rho0 w_int, plastic,
    /// viscous (work of the numerical terms: artificial viscosity, artificial
    /// stress and hourglass control), eroded (kinetic + internal energy of
    /// debris particles removed when they left the domain; broken springs
    /// themselves remove no energy: the particles keep their stress and
    /// w_int), external (work of prescribed velocities), plastic_total
    /// (plastic + that of removed debris). Slaves are left out.
    EnergyReport
    energies() const override;
    /// Part of EnergyReport::viscous done by the hourglass control [J].
    double
    hourglass_work() const
    {
      return hourglass_work_total;
    }
    /**
     * Hybrid runs: the work of the slaves' stress on the free-slave pairs,
     * int sum_{free a, slave b} (P_b w_ba) . (v_a - v_b) dt [J]. The pair
     * force of such a pair is P_a w_ab - P_b w_ba; its first term does the
     * free particle's stress power, the second the slave's, which neither
     * the SPH (slaves have no internal energy) nor the FE (its own stress
     * works on its own gradient) keeps. Kinetic + internal energy of FE and
     * SPH plus this work is what the master-slave coupling conserves
     * (docs/theory_coupling.md).
     */
    double
    slave_stress_work() const
    {
      return slave_work;
    }
    /// Potential of the particle-particle contact penalty at the last step [J].
    double
    contact_energy() const
    {
      return contact_potential;
    }
    /// Linear momentum of the free particles [kg m/s].
    dealii::Tensor<1, dim>
    momentum() const;
    /// Total mass of the free particles [kg].
    double
    total_mass() const;
    /// Force of the wall particles on the body, left (x < 0) and right [N].
    std::array<dealii::Tensor<1, dim>, 2>
    clamp_reactions() const;

    // ---- structure-of-arrays access -------------------------------------
    std::size_t
    n_particles() const
    {
      return x.size();
    }
    dealii::Point<dim>
    position(const std::size_t i) const
    {
      return dealii::Point<dim>(x[i]);
    }
    void
    set_position(const std::size_t i, const dealii::Point<dim> &p)
    {
      x[i] = p;
    }
    dealii::Tensor<1, dim>
    velocity(const std::size_t i) const
    {
      return v[i];
    }
    void
    set_velocity(const std::size_t i, const dealii::Tensor<1, dim> &u)
    {
      v[i] = u;
    }
    dealii::Point<dim>
    reference_position(const std::size_t i) const
    {
      return dealii::Point<dim>(X[i]);
    }
    dealii::Tensor<1, dim>
    displacement(const std::size_t i) const
    {
      return x[i] - X[i];
    }
    /// Total force on particle i from the last compute_forces [N]: pair
    /// forces, particle contact and striker contact. For slaves: the pair
    /// and contact forces to scatter to the FE nodes.
    dealii::Tensor<1, dim>
    force(const std::size_t i) const
    {
      return f_total[i];
    }
    double
    mass(const std::size_t i) const
    {
      return m[i];
    }
    Kind
    kind(const std::size_t i) const
    {
      return static_cast<Kind>(kinds[i]);
    }
    /// Whether particle i is a wall particle of a clamp (SPH-only runs).
    bool
    wall(const std::size_t i) const
    {
      return is_wall[i] != 0;
    }
    /// Whether particle i carries the prescribed velocity of the velocity patch.
    bool
    prescribed(const std::size_t i) const
    {
      return is_prescribed[i] != 0;
    }
    MaterialPointState &
    state(const std::size_t i)
    {
      return states[i];
    }
    const MaterialPointState &
    state(const std::size_t i) const
    {
      return states[i];
    }
    /// Density rho_i [kg/m^3]; in plane stress the in-plane (areal) density
    /// m/(A breadth), i.e. rho0 times the areal ratio.
    double
    density(const std::size_t i) const
    {
      return rho[i];
    }
    void
    set_density(const std::size_t i, const double r)
    {
      rho[i] = r;
    }
    /// Sound speed used for viscosity and time step at particle i [m/s].
    double
    sound_speed(const std::size_t i) const
    {
      return c[i];
    }
    /// Number of broken springs of particle i (pseudo-spring mode).
    unsigned int
    n_broken_springs_of(const std::size_t i) const
    {
      return broken_count[i];
    }

    // ---- springs (pseudo-spring mode: the network; full support: the
    // current pair list, rebuilt as particles move) ------------------------
    std::size_t
    n_springs() const
    {
      return pair_i.size();
    }
    std::pair<std::size_t, std::size_t>
    spring_pair(const std::size_t k) const
    {
      return {pair_i[k], pair_j[k]};
    }
    double
    spring_factor(const std::size_t k) const
    {
      return pair_f[k];
    }
    double
    spring_damage(const std::size_t k) const
    {
      return pair_damage[k];
    }
    std::size_t
    n_broken_springs() const
    {
      return broken.size();
    }
    /// Of these, the springs broken by damage (the rest separated past the
    /// kernel support 2h before their damage was critical).
    std::size_t
    n_springs_broken_by_damage() const
    {
      std::size_t n = 0;
      for (const auto &b : broken)
        n += b.by_damage;
      return n;
    }
    /// Time of the first spring break, or a negative number if none [s].
    double
    first_break_time() const
    {
      return first_break;
    }
    /// Current midpoints of the broken springs, in the order they broke.
    std::vector<dealii::Point<dim>>
    broken_spring_positions() const;
    /// Reference midpoints of the broken springs, in the order they broke.
    std::vector<dealii::Point<dim>>
    broken_spring_reference_positions() const;
    /// Time each broken spring broke, in the order they broke [s].
    std::vector<double>
    broken_spring_times() const;

    double
    max_damage() const;
    /// The damage that acts at particle i (breaks its springs; output): the
    /// nonlocal average of the local drivers with `material/damage/nonlocal
    /// length` > 0, else the particle's local indicator.
    double
    particle_damage(const std::size_t i) const
    {
      return nonlocal_on() ? damage[i] : states[i].damage;
    }
    /// Whether the damage is averaged nonlocally; the number of weights of
    /// the average (0 before the first step).
    bool
    nonlocal_on() const
    {
      return material.nonlocal_length() > 0.;
    }
    std::size_t
    n_nonlocal_weights() const
    {
      return nonlocal.n_weights();
    }
    double
    max_plastic_strain() const;
    double
    particle_spacing() const
    {
      return params.dx;
    }
    /// Lattice spacing along direction d (extent/round(extent/dx)) [m].
    double
    lattice_spacing(const unsigned int d) const
    {
      return spacing[d];
    }
    double
    smoothing_length() const
    {
      return h;
    }
    /// Physical time: the sum of the dt passed to compute_forces [s].
    double
    time() const
    {
      return current_time;
    }
    /// Non-empty after compute_forces if a NaN/Inf appeared, the material
    /// update failed, or a particle left the domain bounds.
    std::string
    fault() const override
    {
      return fault_message;
    }
    /// Where the first NaN or Inf is (field, particle, current and
    /// reference position), for the numerical-fault message; empty if the
    /// positions, velocities, densities and stresses are all finite.
    std::string
    non_finite_location() const override;
    /// Test hook: put NaN into the velocity of the first free particle (a
    /// wall particle's velocity is never used).
    void
    inject_nan() override;
    const Parameters &
    get_parameters() const
    {
      return params;
    }
    unsigned int
    n_threads() const
    {
      return team.n_threads();
    }
    /// Debris particles (no intact spring) removed after leaving the domain,
    /// those of retired fragments included.
    unsigned int
    n_removed_particles() const
    {
      return n_lost;
    }
    /// Fragments retired so far: particles held together by intact springs
    /// but by none to a clamp (wall particles) or to the FE body (slaves),
    /// retired when one of them left the domain bounds.
    const std::vector<Fragment> &
    retired_fragments() const
    {
      return fragments;
    }
    /// The pieces of free particles that no intact spring ties to an
    /// anchor (a wall particle of a clamp, a slave) any more but that have
    /// not left the box, as fragments of now (single particles included;
    /// none without pseudo-springs).
    std::vector<Fragment>
    detached_pieces() const;
    /// Number of rebuilds of the neighbour / contact candidate lists so far.
    unsigned int
    n_neighbour_rebuilds() const
    {
      return n_rebuilds;
    }

  private:
    // setup(), in this order.
    struct Lattice;
    Lattice
    make_lattice();
    void
    set_discretisation_constants();
    void
    fill_lattice(const std::vector<std::array<double, 4>> &regions, Lattice &lattice);
    bool
    in_velocity_patch(const dealii::Tensor<1, dim> &p) const;
    void
    init_particle_fields(double mass);
    void
    build_spring_network(const Lattice &lattice);
    void
    reset_bookkeeping();

    void
    build_incidence();
    void
    build_partners();

    // Neighbour lists: full-support pairs or contact candidates.
    struct CellList;
    bool
    needs_rebuild() const;
    void
    rebuild_neighbour_lists();
    CellList
    make_cell_list(double Rc) const;
    bool
    wanted_in_list(std::size_t i, std::size_t j, double R2) const;
    void
    find_close_pairs(double                      Rc,
                     std::vector<std::uint32_t> &li,
                     std::vector<std::uint32_t> &lj) const;
    void
    build_candidate_incidence();

    // The phases of compute_forces, in this order (1)-(7), and the
    // per-particle and per-pair steps of (2) and (3).
    struct StepSums;
    struct MaterialBatch;
    struct PairArrays;
    struct ParticleConstants;
    void
    evaluate_kernels();
    void
    update_particles(double dt);
    void
    density_fault(std::size_t kb, std::size_t i);
    void
    particle_force_terms(const ParticleConstants &consts, std::size_t b, std::size_t e);
    void
    material_fault(std::size_t kb, std::size_t i, const std::exception &ex);
    void
    compute_pair_forces(StepSums &sums);
    void
    pair_forces_block(std::size_t kb, std::size_t b, std::size_t e, double h2, StepSums &sums);
    __attribute__((always_inline)) inline double
    spring_factor_step(const PairArrays &a,
                       std::size_t       k,
                       std::uint32_t     i,
                       std::uint32_t     j,
                       unsigned char     ki,
                       unsigned char     kj,
                       double            r2,
                       std::uint32_t    &nn) const;
    __attribute__((always_inline)) inline void
    add_artificial_force(const PairArrays             &a,
                         std::size_t                   k,
                         std::uint32_t                 i,
                         std::uint32_t                 j,
                         double                        f,
                         double                        F,
                         const dealii::Tensor<1, dim> &xij,
                         const dealii::Tensor<1, dim> &vij,
                         double                        r2,
                         double                        h2,
                         dealii::Tensor<1, dim>       &fa) const;
    __attribute__((always_inline)) inline void
    add_hourglass_force(const PairArrays             &a,
                        std::size_t                   k,
                        std::uint32_t                 i,
                        std::uint32_t                 j,
                        double                        f,
                        const dealii::Tensor<1, dim> &xij,
                        const dealii::Tensor<1, dim> &vij,
                        double                        r2,
                        dealii::Tensor<1, dim>       &fa,
                        double                       &ph) const;
    __attribute__((always_inline)) inline void
    broken_spring_contact(const PairArrays             &a,
                          std::size_t                   k,
                          std::uint32_t                 i,
                          std::uint32_t                 j,
                          const dealii::Tensor<1, dim> &xij,
                          double                        r2,
                          dealii::Tensor<1, dim>       &fo,
                          double                       &pc) const;
    void
    average_damage();
    void
    compute_candidate_contact(StepSums &sums);
    void
    gather_forces();
    bool
    retire_fragment(std::size_t i);
    Fragment
    piece_books(const std::vector<std::size_t> &piece) const;
    void
    add_striker_contact(Striker *striker);
    void
    update_bookkeeping(double dt, const StepSums &sums);

    void
    init_pair_arrays();
    bool
    reference_dirty(std::size_t i) const;
    void
    update_reference_weights(std::size_t i);
    double
    spring_factor_law(double D, double f_old) const;

    Parameters                params;
    Geometry                  geometry;
    Material                  material;
    sph::Kernel               kernel;
    double                    h                = 0.;
    std::array<double, 3>     spacing          = {{0., 0., 0.}};
    double                    contact_distance = 0.;
    double                    contact_k        = 0.;
    double                    hg_limit  = 0.1; ///< hourglass projection limit (fraction of r)
    double                    eps_yield = 0.;  ///< sigma_y0/E (infinite for an elastic material)
    double                    rho0      = 0.;
    double                    time_step_scale = 1.; ///< safety factor of stable_time_step()
    double                    c_ref           = 0.; ///< wave speed of the stress state
    double                    c_ratio_ref     = 1.; ///< sound_speed(1)
    double                    w_dx            = 0.; ///< W(dx) for the artificial stress
    double                    ks = 1.;  ///< kernel mass per particle mass: 1/breadth in 2D, 1 in 3D
    std::array<double, 2 * 3> bounds{}; ///< domain bounds incl. margin

    ThreadTeam team;

    // Particles (SoA).
    std::vector<dealii::Tensor<1, dim>> X, x, v, f_total, x_at_build, xsph_dv;
    std::vector<double>                 m, rho, rho_next, c;
    std::vector<double>             vol; ///< ks m / rho at the start of compute_forces (scratch)
    std::vector<unsigned char>      kinds, is_prescribed, is_wall;
    std::vector<MaterialPointState> states;
    std::vector<dealii::Tensor<2, dim>> Pst; ///< V sigma_hat / ks: stress term of the pair forces
    std::vector<dealii::Tensor<2, dim>>
      Fdef; ///< deformation gradient from the pairs (hourglass control)
    std::vector<dealii::SymmetricTensor<2, dim>> R; ///< artificial stress / rho^2
    std::vector<unsigned int>                    broken_count;

    // Pairs: the spring network (pseudo-spring) or the neighbour list.
    std::vector<std::uint32_t> pair_i, pair_j;
    std::vector<double>        pair_f, pair_damage;
    std::vector<double>        pair_F, pair_W;   ///< (dW/dr)/r and W at the current positions
    std::vector<double>        pair_F0, pair_W0; ///< the same at the reference positions
    std::vector<dealii::Tensor<1, dim>> pair_X0; ///< X_j - X_i
    std::vector<double> pair_hg; ///< hourglass stiffness times (r0^2 ...): see init_pair_arrays
    std::vector<dealii::Tensor<1, dim>> pair_force; ///< on pair_i; pair_j gets minus
    // Incidence (CSR): for particle i the entries inc[off[i]..off[i+1]) are
    // pair indices, with the top bit set when i is the pair's second particle.
    std::vector<std::uint32_t> inc_offset, inc_entry;
    // The other particle of each incidence (derived from inc_entry, so that
    // the particle loop reads x_j without going through the pair).
    std::vector<std::uint32_t> inc_partner;
    // Gradient weight of each incidence: L_i = sum_e (v_j - v_i) (x) w_e, and
    // the incidence slots of the two ends of each pair.
    std::vector<dealii::Tensor<1, dim>> inc_w;
    std::vector<std::uint32_t>          pair_slot_i, pair_slot_j;
    // Reference (total-Lagrangian) weights t_e of each incidence: F_i =
    // sum_e (x_j - x_i) (x) t_e. Linear-corrected kernel gradients, or the
    // quadratic least-squares weights at face particles (is_face). They
    // change only when a spring factor changes (pair_changed) or the pair
    // list is rebuilt (all_reference_dirty).
    std::vector<dealii::Tensor<1, dim>> inc_t;
    std::vector<unsigned char>          is_face, pair_changed;
    bool                                all_reference_dirty = true;
    std::vector<double>
                    damage; ///< particle damage (particle_damage()), compact copy for the pair loop
    NonlocalAverage nonlocal; ///< weights of the damage average (built at the first step)
    std::vector<double>      damage_driver; ///< local drivers of the average (scratch)
    std::vector<double>      psize;         ///< particle size / dx = (rho0/rho)^(1/dim)
    std::vector<double>      hg_scale; ///< 1 while all springs of the particle are intact, else 0
    std::vector<double>      pair_rbreak; ///< distance at which the spring broke
    std::vector<std::string> block_fault;

    // Contact candidates (pseudo-spring mode): non-spring pairs within
    // contact distance + skin at the last rebuild, with their CSR.
    std::vector<std::uint32_t>          cand_i, cand_j;
    std::vector<dealii::Tensor<1, dim>> cand_force;
    std::vector<std::uint32_t>          cand_offset, cand_entry;

    struct BrokenSpring
    {
      std::uint32_t i, j;
      double        time;
      /// 1: its damage reached the critical damage; 0: its particles moved
      /// apart beyond the kernel support first (the safety net).
      std::uint32_t by_damage = 1;
      std::uint32_t unused    = 0; ///< no padding bytes in checkpoints
    };
    std::vector<BrokenSpring> broken;
    std::vector<Fragment>     fragments;
    double                    first_break = -1.;

    // Bookkeeping.
    double       current_time = 0.;
    double       viscous_work = 0.; ///< work of viscosity, artificial stress, hourglass control
    double       hourglass_work_total = 0.; ///< the hourglass part of it
    double       eroded_energy        = 0.; ///< kinetic + internal energy of removed debris
    double       eroded_plastic       = 0.;
    unsigned int n_lost               = 0;
    double       external_work        = 0.;
    double       slave_work           = 0.; ///< see slave_stress_work()
    double       contact_potential    = 0.;
    unsigned int n_rebuilds           = 0;
    bool         forces_computed      = false;
    std::string  fault_message;
  };

  extern template class SPHSolver<2>;
  extern template class SPHSolver<3>;
} // namespace hybeam
