#pragma once

#include <deal.II/base/parameter_handler.h>

#include <hybeam/core/stress_state.h>

#include <string>

namespace hybeam
{
  /// Which discretisation a case runs with (`set mode = ...`).
  enum class Mode
  {
    fem,
    sph,
    hybrid
  };
  Mode
  mode_from_string(const std::string &name);
  std::string
  to_string(Mode m);

  /**
   * The top-level entries of a case (mode, dimension, stress state) and the
   * "run" subsection: name, end time, output interval and the time step
   * rule. Every run reads these; the modules read their own subsections.
   */
  struct CaseSettings
  {
    Mode        mode         = Mode::fem;
    int         dimension    = 2;
    StressState stress_state = StressState::plane_stress;

    std::string name;                              ///< empty: take the case file name
    double      end_time                   = 1e-3; ///< [s]
    double      output_interval            = 1e-4; ///< [s]
    double      time_step_safety_factor    = 1.;   ///< extra factor on both step rules
    double      maximum_time_step          = 1.;   ///< [s]
    double      minimum_time_step_fraction = 1e-3; ///< stop if dt < this * dt0
    double      progress_interval          = 5.;   ///< wall-clock seconds
    double      checkpoint_interval        = 600.; ///< wall-clock seconds

    static void
    declare_parameters(dealii::ParameterHandler &prm);
    void
    parse_parameters(dealii::ParameterHandler &prm);
  };
} // namespace hybeam
