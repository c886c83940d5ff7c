#pragma once

#include <hybeam/studies/summary.h>

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace hybeam
{
  namespace studies
  {
    /// What every study command shares: the case, the overrides, where the
    /// results go and how many runs go at once.
    struct StudyOptions
    {
      std::string              case_file;
      std::vector<std::string> overrides; ///< --set
      std::string              output_root = "output";
      unsigned int             jobs        = 0;     ///< 0: the number of cores
      bool                     rerun       = false; ///< ignore completed runs in the folders
      /// --max-end-time [s]: how far a run whose impact has not finished is
      /// continued (ballistic-limit, sweep); 0: 4 x the run's run/end time.
      double max_end_time = 0.;
    };

    struct BallisticLimitOptions
    {
      double    v_min = 0., v_max = 0., tol = 0.;
      Criterion criterion = Criterion::through_crack;
    };

    /// `hybeam ballistic-limit`: returns the exit code.
    int
    run_ballistic_limit(const StudyOptions &o, const BallisticLimitOptions &b, std::ostream &out);

    /// `hybeam sweep`: @p vary holds (parameter path as given, values);
    /// @p ballistic is set with --ballistic-limit.
    int
    run_sweep(const StudyOptions                                                  &o,
              const std::vector<std::pair<std::string, std::vector<std::string>>> &vary,
              const BallisticLimitOptions                                         *ballistic,
              std::ostream                                                        &out);

    /// `hybeam compare`: runs the case in each mode of @p modes.
    int
    run_compare(const StudyOptions &o, const std::vector<std::string> &modes, std::ostream &out);

    /// Every entry of the case parameters as a path "section/sub/entry".
    std::vector<std::string>
    parameter_paths();
    /**
     * The full path of a parameter given in full or by a unique ending
     * ("notch/depth" -> "geometry/notch/depth"). InputError naming
     * @p option otherwise (unknown, or the candidates when ambiguous).
     */
    std::string
    resolve_parameter_path(const std::string &key, const std::string &option);
  } // namespace studies
} // namespace hybeam
