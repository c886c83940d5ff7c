#pragma once

#include <nlohmann/json_fwd.hpp>

#include <limits>
#include <memory>
#include <optional>
#include <string>

namespace hybeam
{
  namespace studies
  {
    /**
     * A run's summary.json read back (io/json.h). Values are looked up by
     * path, nested objects joined with '/', array items by their index
     * ("energy/balance_error", "eroded_region/y_max", "first_eroded_cell/0").
     */
    class Summary
    {
    public:
      /// Read @p file; throws InputError if it cannot be read or is not JSON.
      static Summary
      read(const std::string &file);
      /// Parse JSON text (@p where names it in messages).
      static Summary
      parse(const std::string &text, const std::string &where);

      bool
      has(const std::string &key) const;
      /// A number; @p fallback if absent, null or not a number.
      double
      number(const std::string &key,
             double             fallback = std::numeric_limits<double>::quiet_NaN()) const;
      /// A string as it is, any other value as its JSON text ("3", "null",
      /// "true"); @p fallback if absent.
      std::string
      text(const std::string &key, const std::string &fallback = "") const;
      /// true/false; empty if absent or not a boolean.
      std::optional<bool>
      boolean(const std::string &key) const;

    private:
      /// The value at @p key, nullptr if there is none.
      const nlohmann::json *
      find(const std::string &key) const;

      std::shared_ptr<const nlohmann::json> document;
    };

    /// What makes a run count as failed in a ballistic-limit search.
    enum class Criterion
    {
      through_crack,
      perforation
    };
    /// "through-crack" or "perforation"; InputError naming --criterion otherwise.
    Criterion
    criterion_from_string(const std::string &name);
    std::string
    to_string(Criterion c);
    /// The summary.json key the criterion reads ("through_crack", "perforation").
    std::string
    summary_key(Criterion c);

    /// Whether a completed run fails by a criterion, and how that was decided.
    struct Outcome
    {
      bool fails   = false;
      bool interim = false; ///< decided by the interim rule, not the classifier key
      /// false: no classifier key, and the run has an SPH part the interim
      /// rule cannot judge (it sees FE erosion only); `fails` means nothing.
      bool        known = true;
      std::string failure_mode; ///< summary's failure_mode, or the interim label
      /// summary.json impact/finished (false when absent: a summary without
      /// it cannot tell that the impact is over) and impact/reason.
      bool        impact_finished = false;
      std::string impact_reason;
      double      crack_length = std::numeric_limits<double>::quiet_NaN(); ///< [m]
    };

    /**
     * The outcome of the completed run in @p run_folder. Reads the key of
     * the criterion from summary.json (written by the failure classifier).
     * Without it (runs of builds whose summary lacks the key) it applies the
     * interim rule on the FE erosion data (docs/studies.md): the eroded
     * region covers >= 90 % of the ligament height (+ one element) for a
     * through crack; a through crack and a striker still moving down at the
     * end for perforation. The case parameters come from the folder's
     * used_parameters.prm. The interim rule judges FE-only runs; for sph
     * and hybrid runs without the key the outcome is not known.
     */
    Outcome
    outcome_of(const Summary &summary, Criterion criterion, const std::string &run_folder);
  } // namespace studies
} // namespace hybeam
