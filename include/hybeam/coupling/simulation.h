#pragma once

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <hybeam/core/case_settings.h>
#include <hybeam/core/energy.h>
#include <hybeam/core/geometry.h>
#include <hybeam/core/material.h>
#include <hybeam/core/striker.h>

#include <memory>
#include <string>
#include <vector>

namespace hybeam
{
  class Log;
  class RunFolder;
  template <int dim>
  class FESolver;

  /// Parameters of subsection "output": what is written how often.
  struct OutputParameters
  {
    double                        history_interval = 0.; ///< [s]; 0: end time / 2000
    std::vector<dealii::Point<3>> probes;                ///< reference points

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// Parameters of subsection "checks": numerical-fault detection and the
  /// test-only fault injection.
  struct CheckParameters
  {
    double       energy_error_warning = 0.05;
    double       energy_error_stop    = 0.5;
    double       domain_margin        = 1.; ///< bounds = body box enlarged by this x its size
    unsigned int inject_nan_at_step   = 0;  ///< test only; 0 = never
    unsigned int collapse_dt_at_step  = 0;  ///< test only; 0 = never
    unsigned int good_state_interval =
      500; ///< steps between in-memory copies of the state; 0: at outputs only
    /// summary.json impact/finished: the fraction of its peak the kinetic
    /// energy must have decayed to (coupling/impact.h).
    double impact_end_kinetic_fraction = 0.1;

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };

  /// Set by SIGINT/SIGTERM: the run writes a checkpoint and stops.
  void
  install_signal_handlers();

  /// Check that @p folder holds a checkpoint this HyBeam can continue on
  /// this number of MPI ranks (meta.txt, the format and step of this rank's
  /// file); throws InputError before anything is written.
  void
  check_checkpoint(const std::string &folder);
  bool
  interrupt_requested();

  /// One row of what a run reports, and the final summary.
  struct StepReport
  {
    double       time = 0., dt = 0.;
    unsigned int step = 0;
    EnergyReport fe, sph;
    double       striker_kinetic = 0., contact = 0., input = 0., balance_error = 0.;
    /// Hybrid: work of the slaves' stress on the free-slave pairs (SPHSolver::slave_stress_work).
    double               coupling = 0.;
    dealii::Tensor<1, 3> midspan_u, midspan_v;
  };

  /// The work of the numerical terms, each apart [J]: the FE bulk viscosity
  /// and one-point hourglass control, the SPH artificial viscosity (with the
  /// artificial stress) and hourglass control. Their sum is the viscous
  /// energy of the balance.
  struct NumericalWork
  {
    double fe_bulk_viscosity = 0., fe_hourglass = 0., sph_viscosity = 0., sph_hourglass = 0.;
  };

  /**
   * The driver of one run in any mode: builds the discretisations of the
   * case, advances them with one global time step (docs/architecture.md, "One
   * time step"), keeps the energy balance, writes output and history, and stops
   * cleanly on numerical faults.
   */
  template <int dim>
  class Simulation
  {
  public:
    /// @p restart: continue from the checkpoint in the run folder.
    Simulation(dealii::ParameterHandler &prm,
               const CaseSettings       &settings,
               const RunFolder          &folder,
               Log                      &log,
               bool                      restart = false);
    ~Simulation();

    /// Run to the end time. Throws NumericalFault after writing the last state.
    void
    run();

    /// Also print the table of wall time by phase (always in log.txt) on
    /// the screen at the end of the run.
    void
    show_timings(bool on_screen);
    /// The case file, recorded in history.h5 and summary.json ("run").
    void
    set_case_file(const std::string &case_file);
    /// "result: <failure mode>, N broken springs, M eroded cells" of the
    /// last summary.json written (empty before).
    const std::string &
    result_line() const;
    /// Whether setup passed and the run began its steps (a refusal before
    /// leaves the run folder as it was found).
    bool
    stepping() const;

    const StepReport &
    last_report() const
    {
      return report;
    }

  private:
    struct Impl;
    std::unique_ptr<Impl> impl;
    StepReport            report;
  };
} // namespace hybeam
