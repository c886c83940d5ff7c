// The pure parts of the study commands: the velocity grid, the k-section
// search against a known threshold, reading summary.json, parameter paths.

#include <hybeam/core/exceptions.h>
#include <hybeam/studies/search.h>
#include <hybeam/studies/studies.h>
#include <hybeam/studies/summary.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace hybeam;
using namespace hybeam::studies;

namespace
{
  /// Run a search against the oracle "fails iff v >= v_crit".
  BracketSearch
  search_against(const double       v_crit,
                 const double       lo,
                 const double       hi,
                 const double       tol,
                 const unsigned int k,
                 unsigned int      &n_runs)
  {
    BracketSearch s(lo, hi, tol);
    n_runs = 0;
    for (int round = 0; round < 100 && !s.finished(); ++round)
      for (const double v : s.next(k))
        {
          ++n_runs;
          s.add_result(v,
                       v >= v_crit ? BracketSearch::Result::fails : BracketSearch::Result::holds);
        }
    return s;
  }
} // namespace

TEST(VelocityGrid, QuantumAndFormat)
{
  const VelocityGrid g(10, 60, 2); // tol/10 = 0.2 -> q = 0.1
  EXPECT_DOUBLE_EQ(g.quantum(), 0.1);
  EXPECT_EQ(g.format(26.666666), "26.7");
  EXPECT_EQ(g.format(30), "30"); // canonical: no trailing zeros
  EXPECT_DOUBLE_EQ(g.round(26.666666), 26.7);
  const VelocityGrid h(0.25, 60, 5); // --min needs 0.01
  EXPECT_DOUBLE_EQ(h.quantum(), 0.01);
  EXPECT_EQ(h.format(0.25), "0.25");
  const VelocityGrid c(0, 1000, 100); // q = 10
  EXPECT_EQ(c.format(333.3), "330");
  EXPECT_THROW(VelocityGrid(0, 1, 0), InputError);
}

TEST(BracketSearch, ConvergesWithBisectionAndKSection)
{
  for (const unsigned int k : {1u, 2u, 4u})
    {
      unsigned int n_runs = 0;
      const auto   s      = search_against(37.3, 10, 70, 1, k, n_runs);
      ASSERT_EQ(s.state(), BracketSearch::State::converged) << "k = " << k;
      EXPECT_LE(s.high() - s.low(), 1. + 1e-9);
      EXPECT_LT(s.low(), 37.3);
      EXPECT_GE(s.high(), 37.3);
      // Rounds after the ends: the bracket shrinks by k + 1 each round,
      // 60 m/s down to 1 m/s: ceil(log(60) / log(k + 1)) rounds (+ grid
      // rounding, at most one more).
      const unsigned int expected = std::ceil(std::log(60.) / std::log(k + 1.) - 1e-9);
      EXPECT_LE(s.n_rounds() - 1, expected + 1) << "k = " << k;
      EXPECT_GE(s.n_rounds() - 1, expected - 1) << "k = " << k;
    }
  // Two jobs halve (about) the number of rounds of one.
  unsigned int n1 = 0, n2 = 0;
  const auto   s1 = search_against(37.3, 10, 70, 1, 1, n1);
  const auto   s2 = search_against(37.3, 10, 70, 1, 2, n2);
  EXPECT_LT(s2.n_rounds(), s1.n_rounds());
}

TEST(BracketSearch, NoBracketAndErrors)
{
  unsigned int n = 0;
  EXPECT_EQ(search_against(5, 10, 70, 1, 2, n).state(), BracketSearch::State::fails_at_min);
  EXPECT_EQ(n, 2u);
  EXPECT_EQ(search_against(95, 10, 70, 1, 2, n).state(), BracketSearch::State::holds_at_max);

  BracketSearch s(10, 70, 1);
  for (const double v : s.next(2))
    s.add_result(v, v >= 30 ? BracketSearch::Result::fails : BracketSearch::Result::holds);
  const auto inner = s.next(2); // 30, 50
  ASSERT_EQ(inner.size(), 2u);
  EXPECT_DOUBLE_EQ(inner[0], 30.);
  s.add_result(inner[0], BracketSearch::Result::error);
  s.add_result(inner[1], BracketSearch::Result::fails);
  EXPECT_EQ(s.state(), BracketSearch::State::error);
  EXPECT_DOUBLE_EQ(s.error_velocity(), 30.);
  EXPECT_TRUE(s.next(2).empty());

  EXPECT_THROW(BracketSearch(50, 40, 1), InputError);
}

TEST(BracketSearch, UnfinishedImpactsStopTheSearch)
{
  // A run whose impact did not finish by the maximum end time has no
  // outcome: at an end or inside the bracket it stops the search (state
  // unfinished, its velocity named); outside the bracket it does not matter.
  {
    BracketSearch s(10, 70, 1);
    s.add_result(10, BracketSearch::Result::holds);
    s.add_result(70, BracketSearch::Result::unfinished);
    EXPECT_EQ(s.state(), BracketSearch::State::unfinished);
    EXPECT_DOUBLE_EQ(s.error_velocity(), 70.);
    EXPECT_TRUE(s.finished());
    EXPECT_TRUE(s.next(2).empty());
  }
  {
    BracketSearch s(10, 70, 1);
    for (const double v : s.next(2))
      s.add_result(v, v >= 30 ? BracketSearch::Result::fails : BracketSearch::Result::holds);
    const auto inner = s.next(2); // 30, 50
    ASSERT_EQ(inner.size(), 2u);
    s.add_result(inner[0], BracketSearch::Result::unfinished);
    s.add_result(inner[1], BracketSearch::Result::fails);
    EXPECT_EQ(s.state(), BracketSearch::State::unfinished);
    EXPECT_DOUBLE_EQ(s.error_velocity(), 30.);
    EXPECT_EQ(BracketSearch::to_string(s.state()),
              "stopped: an impact did not finish by the maximum end time");
  }
  {
    // 50 fails, so [10, 50]; 60 is outside and its outcome is not needed,
    // whatever the order the results come in.
    BracketSearch s(10, 70, 1);
    s.add_result(10, BracketSearch::Result::holds);
    s.add_result(70, BracketSearch::Result::fails);
    s.add_result(60, BracketSearch::Result::unfinished);
    EXPECT_EQ(s.state(), BracketSearch::State::unfinished);
    s.add_result(50, BracketSearch::Result::fails); // in any order
    EXPECT_EQ(s.state(), BracketSearch::State::searching);
    EXPECT_DOUBLE_EQ(s.high(), 50.);
  }
}

TEST(BracketSearch, EarlierResultsNarrowTheBracket)
{
  // Results known before the search starts (a resumed search): the ends
  // and a point inside; the first round then starts from [10, 40].
  BracketSearch s(10, 70, 1);
  s.add_result(40, BracketSearch::Result::fails);
  s.add_result(10, BracketSearch::Result::holds);
  s.add_result(70, BracketSearch::Result::fails);
  EXPECT_EQ(s.state(), BracketSearch::State::searching);
  EXPECT_DOUBLE_EQ(s.high(), 40.);
  const auto v = s.next(2);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_DOUBLE_EQ(v[0], 20.);
  EXPECT_DOUBLE_EQ(v[1], 30.);
}

TEST(Summary, ReadsNestedValues)
{
  const Summary s = Summary::parse(
    R"({"status": "completed", "eroded_cells": 3, "first_erosion_time": null,
        "first_eroded_cell": [0.001, 0.004], "through_crack": true,
        "energy": {"input": 200, "balance_error": -0.002}})",
    "test");
  EXPECT_EQ(s.text("status"), "completed");
  EXPECT_DOUBLE_EQ(s.number("eroded_cells"), 3.);
  EXPECT_TRUE(std::isnan(s.number("first_erosion_time")));
  EXPECT_DOUBLE_EQ(s.number("first_eroded_cell/1"), 0.004);
  EXPECT_DOUBLE_EQ(s.number("energy/balance_error"), -0.002);
  EXPECT_EQ(s.boolean("through_crack"), std::optional<bool>(true));
  EXPECT_FALSE(s.boolean("perforation").has_value());
  EXPECT_THROW(Summary::parse("{bad", "bad"), InputError);
}

TEST(Summary, CriterionNames)
{
  EXPECT_EQ(criterion_from_string("through-crack"), Criterion::through_crack);
  EXPECT_EQ(criterion_from_string("perforation"), Criterion::perforation);
  EXPECT_THROW(criterion_from_string("cracked"), InputError);
  EXPECT_EQ(summary_key(Criterion::through_crack), "through_crack");
}

TEST(ParameterPaths, FullAndShortened)
{
  EXPECT_EQ(resolve_parameter_path("geometry/notch/depth", "--vary"), "geometry/notch/depth");
  EXPECT_EQ(resolve_parameter_path("notch/depth", "--vary"), "geometry/notch/depth");
  EXPECT_EQ(resolve_parameter_path("striker/velocity", "--vary"), "striker/velocity");
  try
    {
      resolve_parameter_path("notch/dpth", "--vary");
      FAIL() << "no error for an unknown key";
    }
  catch (const InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("notch/dpth"), std::string::npos);
    }
  // "width" is the notch's and the striker's: ambiguous.
  EXPECT_THROW(resolve_parameter_path("width", "--vary"), InputError);
}
