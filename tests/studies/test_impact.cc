// The rule that tells whether an impact is over (impact_state(),
// docs/studies.md, "When an impact is finished"), on hand-made states: each
// branch, both sides of the kinetic-energy limit and of the velocity
// tolerance, and the summary.json object. The numbers are of the kind the
// small notched beam of tests/studies shows at 15 m/s (beam peak 1.04 J,
// striker 0.2 kg).

#include <hybeam/coupling/impact.h>
#include <hybeam/io/json.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace
{
  using namespace hybeam;

  ImpactEvidence
  base()
  {
    ImpactEvidence e;
    e.striker               = true;
    e.striker_initial_speed = 15.;
    e.beam_kinetic_peak     = 1.04;
    e.kinetic_fraction_max  = 0.1;
    return e;
  }
} // namespace

TEST(ImpactState, Rebounded)
{
  ImpactEvidence e  = base();
  e.striker_vy      = 2.57; // moving up, away from the beam
  e.beam_vy         = -1.9; // the beam vibrates
  e.striker_kinetic = 0.66;
  e.beam_kinetic    = 0.0104; // 1 % of the peak
  ImpactState s     = impact_state(e);
  EXPECT_TRUE(s.finished);
  EXPECT_EQ(s.striker, "rebounded");
  EXPECT_NEAR(s.kinetic_fraction, 0.01, 1e-12); // the striker's energy does not count
  EXPECT_NEAR(s.beam_kinetic_fraction, 0.01, 1e-12);

  e.beam_kinetic = 0.105; // just above 10 %
  s              = impact_state(e);
  EXPECT_FALSE(s.finished);
  EXPECT_EQ(s.striker, "rebounded");
  EXPECT_NE(s.reason.find("more than 10 %"), std::string::npos) << s.reason;
  EXPECT_NE(s.reason.find("checks/impact end kinetic fraction"), std::string::npos);

  e.kinetic_fraction_max = 0.2; // the case entry moves the limit
  EXPECT_TRUE(impact_state(e).finished);
}

TEST(ImpactState, MovesWithTheBeam)
{
  // Striker and beam at rest together at the largest deflection.
  ImpactEvidence e  = base();
  e.striker_vy      = -0.9;
  e.beam_vy         = -0.95; // within 5 % of 15 m/s = 0.75 m/s
  e.striker_kinetic = 0.5 * 0.2 * 0.9 * 0.9;
  e.beam_kinetic    = 0.003;
  ImpactState s     = impact_state(e);
  EXPECT_TRUE(s.finished);
  EXPECT_EQ(s.striker, "moves with the beam");
  EXPECT_NEAR(s.kinetic_fraction, (0.081 + 0.003) / 1.04, 1e-12);

  // Still pushing the beam down at a quarter of its speed: the striker's
  // kinetic energy (1.6 J) exceeds the beam's peak, so not finished, though
  // the beam's own kinetic energy is 3 % of its peak.
  e.striker_vy      = -4.0;
  e.beam_vy         = -4.007;
  e.striker_kinetic = 1.6;
  e.beam_kinetic    = 0.0318;
  s                 = impact_state(e);
  EXPECT_FALSE(s.finished);
  EXPECT_EQ(s.striker, "moves with the beam");
  EXPECT_LT(s.beam_kinetic_fraction, 0.1);
}

TEST(ImpactState, MovesIntoTheBeam)
{
  ImpactEvidence e  = base();
  e.striker_vy      = -8.8;
  e.beam_vy         = -7.4; // 1.4 m/s apart: more than 5 % of 15 m/s
  e.striker_kinetic = 7.7;
  e.beam_kinetic    = 0.1;
  ImpactState s     = impact_state(e);
  EXPECT_FALSE(s.finished);
  EXPECT_EQ(s.striker, "moves into the beam");
  EXPECT_NE(s.reason.find("still moves into the beam"), std::string::npos) << s.reason;

  // No material point under the nose (eroded): the striker cannot be said to
  // move with the beam, even slowly.
  e.striker_vy      = -0.01;
  e.beam_vy         = std::numeric_limits<double>::quiet_NaN();
  e.striker_kinetic = 1e-5;
  e.beam_kinetic    = 1e-5;
  EXPECT_FALSE(impact_state(e).finished);

  // Before contact: nothing has moved yet, the striker is on its way.
  e                   = base();
  e.beam_kinetic_peak = 0.;
  e.striker_vy        = -15.;
  e.beam_vy           = 0.;
  e.striker_kinetic   = 22.5;
  s                   = impact_state(e);
  EXPECT_FALSE(s.finished);
  EXPECT_TRUE(std::isinf(s.kinetic_fraction));
  const Json j = impact_summary_json(e, s);
  EXPECT_TRUE(j["kinetic_fraction"].is_null()); // JSON has no infinity
  EXPECT_EQ(j["finished"], false);
}

TEST(ImpactState, NoStrikerAndSummary)
{
  ImpactEvidence e;
  e.striker           = false;
  e.beam_kinetic_peak = 2.;
  e.beam_kinetic      = 0.1;
  ImpactState s       = impact_state(e);
  EXPECT_TRUE(s.finished);
  EXPECT_EQ(s.striker, "none");
  EXPECT_NEAR(s.kinetic_fraction, 0.05, 1e-12);
  const Json j = impact_summary_json(e, s);
  EXPECT_EQ(j["finished"], true);
  EXPECT_EQ(j["striker"], "none");
  EXPECT_TRUE(j["striker_velocity"].is_null());
  EXPECT_DOUBLE_EQ(j["kinetic_fraction_limit"].get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j["beam_kinetic_fraction"].get<double>(), 0.05);
  for (const char *key :
       {"finished", "reason", "striker", "striker_velocity", "beam_velocity_under_striker",
        "kinetic_fraction", "beam_kinetic_fraction", "kinetic_fraction_limit"})
    EXPECT_TRUE(j.contains(key)) << key;

  e.beam_kinetic = 0.3;
  EXPECT_FALSE(impact_state(e).finished);
}
