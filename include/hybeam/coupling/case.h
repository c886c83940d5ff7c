#pragma once

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

namespace hybeam
{
  /// Options of `hybeam CASE.prm ...` that are not case parameters.
  struct RunOptions
  {
    std::string              output_root = "output";
    std::vector<std::string> overrides; ///< --set section/entry=value
    bool                     overwrite = false;
    bool                     quiet     = false;
    bool                     timings   = false; ///< --timings: the phase table on the screen too
    std::string              restart_folder;    ///< --restart RUN_FOLDER
  };

  /// Declare every parameter of a case: the top level, run, and each
  /// module's own subsection.
  void
  declare_case_parameters(dealii::ParameterHandler &prm);

  /// Read a case file and the overrides into @p prm and run every check on
  /// the case as a whole (throws InputError).
  void
  read_and_check_case(dealii::ParameterHandler       &prm,
                      const std::string              &case_file,
                      const std::vector<std::string> &overrides);

  /**
   * Build the model of a case that read_and_check_case() accepted, as a run
   * does before its first step (mesh, particles, windows, coupling, the
   * stable steps), without stepping it: every check setup runs, runs. Returns
   * what was built, the time step, the estimated number of steps and an
   * estimate of the wall time and the memory. Refuses (InputError naming
   * @p case_file) what setup refuses, and a run of more than 1e8 steps of
   * the model's stable step.
   */
  std::string
  check_case_setup(dealii::ParameterHandler &prm, const std::string &case_file);

  /**
   * The name of a case's run folder below the output folder: run/name if it
   * is set, else the case file's name without extension, followed by
   * "-<mode>" when the mode in @p prm (the case with its overrides) is not
   * the one the case file itself sets, so that `--set mode=fem` on a hybrid
   * case does not run into the hybrid run's folder.
   */
  std::string
  run_folder_name(const std::string &case_file, dealii::ParameterHandler &prm);

  /// Empty, or the note a run logs when run/output interval is longer than
  /// run/end time and so is taken as the end time (CaseSettings clamps it).
  std::string
  output_interval_note(dealii::ParameterHandler &prm);

  /// The entries a restart may change (section/entry): the end time, the
  /// output, history, checkpoint and progress intervals, run/name and the
  /// thread counts; everything else is the physics of the checkpoint.
  const std::vector<std::string> &
  restart_may_change();

  /**
   * Compare the case @p prm (with its overrides) with the one the run in
   * @p folder ran (its used_parameters.prm). Throws InputError naming every
   * entry that differs and may not change (restart_may_change()); returns
   * the allowed changes ("key = new (the checkpoint's run: old); ...").
   */
  std::string
  check_restart_case(const std::string &folder, dealii::ParameterHandler &prm);

  /// Run a case from start to end (or restart). Returns the exit code.
  int
  run_case(const std::string &case_file, const RunOptions &options);
} // namespace hybeam
