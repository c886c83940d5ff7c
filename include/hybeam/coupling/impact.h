#pragma once

#include <nlohmann/json_fwd.hpp>

#include <limits>
#include <string>

namespace hybeam
{
  /**
   * What tells whether an impact is over (impact_state(); the rule is in
   * docs/studies.md, "When an impact is finished"). The striker strikes the
   * top face moving down (-y), so "away from the beam" is +y.
   */
  struct ImpactEvidence
  {
    bool   striker               = true; ///< the run has a striker
    double striker_initial_speed = 0.;   ///< downward speed at t = 0 [m/s], >= 0
    double striker_vy            = 0.;   ///< now [m/s], + = up, away from the beam
    /// The beam's vertical velocity at the struck face under the nose [m/s];
    /// NaN: not known (no material point there).
    double beam_vy              = std::numeric_limits<double>::quiet_NaN();
    double beam_kinetic         = 0.;  ///< kinetic energy of the beam (FE + SPH) now [J]
    double beam_kinetic_peak    = 0.;  ///< its largest value so far [J]
    double striker_kinetic      = 0.;  ///< [J] now
    double kinetic_fraction_max = 0.1; ///< the fraction of the peak that counts as decayed
  };

  /// The verdict of impact_state(), as summary.json's "impact" carries it.
  struct ImpactState
  {
    bool finished = false;
    /// "rebounded", "moves with the beam", "moves into the beam" or "none"
    /// (no striker).
    std::string striker;
    /// The kinetic energy the rule looks at over the beam's peak kinetic
    /// energy: the beam's (striker rebounded, or none), beam + striker's
    /// (striker moving with the beam or into it); infinite for a peak of
    /// zero and something moving.
    double      kinetic_fraction      = 0.;
    double      beam_kinetic_fraction = 0.; ///< beam kinetic energy / its peak
    std::string reason;                     ///< one sentence, for people
  };

  /// The striker moves with the beam when its vertical velocity differs from
  /// the beam's under the nose by at most this fraction of its initial speed.
  constexpr double impact_with_beam_tolerance = 0.05;

  /**
   * Whether the impact is over (a pure function):
   * - the striker has rebounded (v_y > 0, away from the beam) and the beam's
   *   kinetic energy is at most kinetic_fraction_max of its peak; or
   * - the striker moves with the beam (|v_y - v_beam| <= 5 % of its initial
   *   speed) and the kinetic energy of beam and striker together is at most
   *   kinetic_fraction_max of the beam's peak kinetic energy;
   * - without a striker: the beam's kinetic energy is at most
   *   kinetic_fraction_max of its peak.
   * A striker still moving into the beam (down, faster than the beam under
   * it) never finishes an impact.
   */
  ImpactState
  impact_state(const ImpactEvidence &evidence);

  /// summary.json's "impact": finished, reason, striker, striker_velocity,
  /// beam_velocity_under_striker, kinetic_fraction, beam_kinetic_fraction,
  /// kinetic_fraction_limit.
  nlohmann::ordered_json
  impact_summary_json(const ImpactEvidence &evidence, const ImpactState &state);
} // namespace hybeam
