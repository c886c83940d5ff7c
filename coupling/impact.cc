// Whether an impact is over: the rule the studies use to tell a run that
// holds from one that was cut short (docs/studies.md, "When an impact is
// finished"; keep the two together).
#include <hybeam/coupling/impact.h>
#include <hybeam/io/json.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace hybeam
{
  namespace
  {
    std::string
    text(const double x, const int digits = 3)
    {
      std::ostringstream s;
      s.precision(digits);
      s << x;
      return s.str();
    }

    std::string
    percent(const double fraction)
    {
      return text(100. * fraction) + " %";
    }

    double
    fraction_of_peak(const double value, const double peak)
    {
      if (peak > 0.)
        return std::max(0., value) / peak;
      return value > 0. ? std::numeric_limits<double>::infinity() : 0.;
    }
  } // namespace

  ImpactState
  impact_state(const ImpactEvidence &e)
  {
    ImpactState  s;
    const double limit      = e.kinetic_fraction_max;
    s.beam_kinetic_fraction = fraction_of_peak(e.beam_kinetic, e.beam_kinetic_peak);
    const std::string limit_text =
      " (at most " + percent(limit) + ": checks/impact end kinetic fraction)";
    const std::string over_text =
      " (more than " + percent(limit) + ": checks/impact end kinetic fraction)";
    if (!e.striker)
      {
        s.striker          = "none";
        s.kinetic_fraction = s.beam_kinetic_fraction;
        s.finished         = s.kinetic_fraction <= limit;
        s.reason = "no striker; the beam's kinetic energy is " + percent(s.kinetic_fraction) +
                   " of its peak" + (s.finished ? limit_text : over_text);
        return s;
      }
    const std::string v_text = "v_y = " + text(e.striker_vy) + " m/s";
    const std::string beam_text =
      std::isfinite(e.beam_vy) ? ", the beam under it " + text(e.beam_vy) + " m/s" : "";
    const double speed = std::max(std::abs(e.striker_initial_speed), 1e-12);
    if (e.striker_vy > 0.)
      {
        s.striker          = "rebounded";
        s.kinetic_fraction = s.beam_kinetic_fraction;
        s.finished         = s.kinetic_fraction <= limit;
        s.reason           = "the striker has rebounded (" + v_text + ", away from the beam)" +
                   (s.finished ? " and" : ", but") + " the beam's kinetic energy is " +
                   percent(s.kinetic_fraction) + " of its peak" +
                   (s.finished ? limit_text : over_text);
        return s;
      }
    s.kinetic_fraction = fraction_of_peak(e.beam_kinetic + e.striker_kinetic, e.beam_kinetic_peak);
    if (std::isfinite(e.beam_vy) &&
        std::abs(e.striker_vy - e.beam_vy) <= impact_with_beam_tolerance * speed)
      {
        s.striker  = "moves with the beam";
        s.finished = s.kinetic_fraction <= limit;
        s.reason   = "the striker moves with the beam (" + v_text + beam_text + ")" +
                   (s.finished ? " and" : ", but") + " the kinetic energy of beam and striker is " +
                   percent(s.kinetic_fraction) + " of the beam's peak" +
                   (s.finished ? limit_text : over_text);
        return s;
      }
    s.striker  = "moves into the beam";
    s.finished = false;
    s.reason   = "the striker still moves into the beam (" + v_text + beam_text +
               "); the kinetic energy of beam and striker is " + percent(s.kinetic_fraction) +
               " of the beam's peak";
    return s;
  }

  Json
  impact_summary_json(const ImpactEvidence &e, const ImpactState &s)
  {
    return Json{{"finished", s.finished},
                {"reason", s.reason},
                {"striker", s.striker},
                {"striker_velocity", e.striker ? json_number(e.striker_vy) : Json(nullptr)},
                {"beam_velocity_under_striker", e.striker ? json_number(e.beam_vy) : Json(nullptr)},
                {"kinetic_fraction", json_number(s.kinetic_fraction)},
                {"beam_kinetic_fraction", json_number(s.beam_kinetic_fraction)},
                {"kinetic_fraction_limit", json_number(e.kinetic_fraction_max)}};
  }
} // namespace hybeam
