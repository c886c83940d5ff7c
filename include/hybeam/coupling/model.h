#pragma once

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <hybeam/core/case_settings.h>
#include <hybeam/core/energy.h>
#include <hybeam/core/geometry.h>
#include <hybeam/core/initial_velocity.h>
#include <hybeam/core/material.h>
#include <hybeam/core/phase_timer.h>
#include <hybeam/core/striker.h>
#include <hybeam/coupling/overlap.h>
#include <hybeam/coupling/striker_body.h>
#include <hybeam/fem/fe_solver.h>
#include <hybeam/sph/sph_solver.h>

#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace hybeam
{
  class Log;

  /**
   * The discretisation of one case in any mode, and its time step
   * (docs/architecture.md, "One time step"): the bodies (the FE solver in
   * modes fem and hybrid, the SPH solver in sph and hybrid, the striker)
   * and the overlap coupling between FE and SPH (hybrid). Simulation
   * drives it and does the output; tests drive it directly.
   *
   * Use: construct from a ParameterHandler declared with
   * declare_case_parameters(); setup(); then per step
   * dt = min(time_step(), maximum); step(dt, t).
   */
  template <int dim>
  class Model
  {
  public:
    Model(dealii::ParameterHandler &prm, MPI_Comm comm = MPI_COMM_WORLD);

    /// Build the solvers and the initial accelerations; describe them in
    /// @p log (may be nullptr) and in description().
    void
    setup(Log *log = nullptr);
    /// What setup() built: mesh, particles, windows, stable steps (several
    /// lines).
    const std::string &
    description() const
    {
      return setup_text;
    }

    /// The global stable step: the smallest stable step of the bodies (FE:
    /// fem/time step factor times the element estimate scaled by the
    /// power-iteration calibration; SPH: sph/time step factor times
    /// min h/(c+|v|); both times run/time step safety factor).
    /// @p limiter: the name of the body that sets it ("fem" or "sph").
    /// In a hybrid with hybrid/maximum substeps > 1 the global step is the
    /// FE's: n times the window's (SPH and striker) step, n the power of
    /// two nearest to the ratio of the FE's stable step to the window's,
    /// cut to the FE's stable step; the limiter then reads "sph x n" (or
    /// "fem / n" where the FE's step cuts it).
    double
    time_step(std::string *limiter = nullptr) const;
    /// The SPH substeps step(dt) takes per FE step: the fewest (a power of
    /// two) that keep each within the window's stable step; 1 without
    /// multi-time-stepping.
    unsigned int
    substeps(double dt) const;

    /// Advance every body (and the slaves) from @p time by @p dt.
    void
    step(double dt, double time);

    /// The bodies of the time step in the order the phases visit them:
    /// FE, SPH, striker (those the mode has).
    const std::vector<Body *> &
    bodies() const
    {
      return body_list;
    }

    /// Wall time of every phase of the step (and of what Simulation adds:
    /// output, history, checks, checkpoints), one section each.
    PhaseTimer &
    timer() const
    {
      return *timers;
    }

    /// Displacement, velocity and stress at a reference point: from the FE
    /// mesh if it holds the point, else from the nearest SPH particle
    /// (within 1.5 dx).
    struct Probe
    {
      dealii::Tensor<1, 3> u, v;
      dealii::Tensor<2, 3> stress;
      bool                 found = false;
    };
    Probe
    probe(const dealii::Point<3> &reference_point);

    EnergyReport
    fe_energies() const;
    EnergyReport
    sph_energies() const;
    /// Striker penalty potential plus SPH particle-contact potential [J].
    double
    contact_energy() const;
    /// Kinetic energy of striker, nodes and particles at t = 0 [J].
    double
    initial_energy() const
    {
      return input0;
    }
    std::pair<double, double>
    max_damage_and_plastic_strain() const;
    /// Total linear momentum of FE nodes, free particles and striker [kg m/s].
    dealii::Tensor<1, dim>
    momentum() const;
    /// The fragments retired so far, FE first, then SPH (docs/studies.md,
    /// "Fragments and perforation").
    std::vector<Fragment>
    fragments() const;
    /// The pieces cut off from every anchor that have not left the box (not
    /// retired), as they are now, FE first. Collective.
    std::vector<Fragment>
    detached_pieces() const;
    /// The part of the eroded energy that left the model with them [J]: the
    /// kinetic and internal energy of SPH fragments, the internal energy of
    /// FE fragments (their nodes fly on and keep their kinetic energy).
    double
    ejected_energy() const;

    void
    save(std::ostream &out) const;
    void
    load(std::istream &in);
    /// Test only: put a NaN into a velocity of the first body.
    void
    inject_nan();
    /// Where this rank's first NaN or Inf is (bodies in turn); empty if none.
    std::string
    non_finite_location() const;

    CaseSettings                        settings;
    Geometry                            geometry;
    Material                            material, jaw_material;
    Striker                             striker;
    typename FESolver<dim>::Parameters  fe_params;
    typename SPHSolver<dim>::Parameters sph_params;
    HybridParameters                    hybrid_params;
    InitialVelocity                     initial_velocity;

    std::unique_ptr<FESolver<dim>>        fe;
    std::unique_ptr<SPHSolver<dim>>       sph;
    std::unique_ptr<OverlapCoupling<dim>> coupling;
    std::vector<Window>                   windows;
    double                                overlap = 0.; ///< overlap thickness [m]
    double lattice_dx = 0.; ///< SPH lattice spacing along x (hybrid) [m]

    double dt_power = 0.; ///< FE power-iteration limit at t = 0 [s]
    /// Power-iteration step / element estimate at t = 0 (1 without power
    /// iterations): the element estimate times it is the FE stability
    /// limit, measured at the start and following the element distortion.
    double fe_calibration = 1.;

  private:
    /// The stages of setup(): the SPH windows and the FE holes of a hybrid
    /// model (the far-field element, the node-spacing rule); the bodies and
    /// the coupling, with their initial velocity; the forces at t = 0 and
    /// the FE stability limit measured there (power iteration, calibration
    /// of the element estimate, the contact step); the log lines of the
    /// bodies and of the step rules. Each appends its lines to @p info.
    std::vector<Box2D>
    setup_hybrid_layout(std::ostream &info);
    void
    create_bodies(const std::vector<Box2D> &holes, std::ostream &info);
    void
    initial_forces_and_limits(std::ostream &info);
    void
    log_bodies(std::ostream &info) const;
    void
    log_time_steps(std::ostream &info);
    /// Everything the coupling does between the bodies' force phases: after
    /// the FE forces the slaves follow the FE (position, velocity, stress of
    /// this step), after the SPH forces their forces go to the FE nodes.
    void
    couple_after_forces(const Body &body, double dt);
    /// Each body's stable-step factor from the safety factor (and the FE
    /// calibration).
    void
    set_time_step_scales();
    /// The smallest stable step of the bodies other than the FE [s].
    double
    window_time_step() const;
    /// The substeps (a power of two) per FE step of @p dt_fe: the power of
    /// two nearest to dt_fe over the window's step, at most
    /// hybrid/maximum substeps.
    unsigned int
    substeps_within(double dt_fe) const;
    /// step() with the FE advancing over dt and the window in n substeps.
    void
    step_with_substeps(double dt, double time, unsigned int n);

    MPI_Comm                                              comm;
    std::unique_ptr<StrikerBody>                          striker_body;
    std::vector<Body *>                                   body_list;
    std::unique_ptr<PhaseTimer>                           timers;
    double                                                input0 = 0.;
    std::string                                           setup_text;
    std::vector<std::pair<dealii::Point<3>, std::size_t>> sph_probe_cache;
  };

  extern template class Model<2>;
  extern template class Model<3>;
} // namespace hybeam
