// The parameter file that `hybeam --print-parameters` writes parses back
// unchanged: declare every case parameter, print them (PRM and
// JSON), read the printed text into a fresh handler, print again and compare.
// Also: --set overrides (prm::apply_overrides) reach the handler, and reading
// rejects unknown entries with the entry's name. The one value check
// (prm::check_value) against deal.II's own patterns, and the one number
// reader (prm::parse_number).
#include <deal.II/base/parameter_handler.h>

#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>
#include <hybeam/coupling/case.h>

#include <gtest/gtest.h>

#include <sstream>

using dealii::ParameterHandler;

namespace
{
  std::string
  print(const ParameterHandler &prm, ParameterHandler::OutputStyle style)
  {
    std::ostringstream s;
    prm.print_parameters(s, style);
    return s.str();
  }
} // namespace

TEST(Parameters, PrintedPrmParsesBackUnchanged)
{
  ParameterHandler a;
  hybeam::declare_case_parameters(a);
  const std::string first = print(a, ParameterHandler::OutputStyle::PRM);
  ParameterHandler  b;
  hybeam::declare_case_parameters(b);
  b.parse_input_from_string(first);
  EXPECT_EQ(first, print(b, ParameterHandler::OutputStyle::PRM));
}

TEST(Parameters, PrintedJsonParsesBackUnchanged)
{
  ParameterHandler a;
  hybeam::declare_case_parameters(a);
  const std::string first = print(a, ParameterHandler::OutputStyle::JSON);
  ParameterHandler  b;
  hybeam::declare_case_parameters(b);
  std::istringstream in(first);
  b.parse_input_from_json(in);
  EXPECT_EQ(first, print(b, ParameterHandler::OutputStyle::JSON));
}

TEST(Parameters, OverridesReachTheHandler)
{
  ParameterHandler prm;
  hybeam::declare_case_parameters(prm);
  hybeam::prm::apply_overrides(prm,
                               {"run/end time=0.25", "geometry/notch/depth=0.003", "mode=hybrid"});
  prm.enter_subsection("run");
  EXPECT_DOUBLE_EQ(prm.get_double("end time"), 0.25);
  prm.leave_subsection();
  prm.enter_subsection("geometry");
  prm.enter_subsection("notch");
  EXPECT_DOUBLE_EQ(prm.get_double("depth"), 0.003);
  prm.leave_subsection();
  prm.leave_subsection();
  EXPECT_EQ(prm.get("mode"), "hybrid");
}

TEST(Parameters, BadOverridesNameTheEntry)
{
  ParameterHandler prm;
  hybeam::declare_case_parameters(prm);
  try
    {
      hybeam::prm::apply_overrides(prm, {"run/end time=-1"});
      FAIL() << "a negative end time was accepted";
    }
  catch (const hybeam::InputError &e)
    {
      EXPECT_NE(std::string(e.what()).find("end time"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
    }
  EXPECT_THROW(hybeam::prm::apply_overrides(prm, {"nowhere/x=1"}), hybeam::InputError);
  EXPECT_THROW(hybeam::prm::parse_override("no-equals-sign"), hybeam::InputError);
}

// The one key rule of --set and --vary: a full path, or a unique ending of
// one in whole components; refused keys name the closest paths.
TEST(Parameters, KeysAreFullPathsOrUniqueEndings)
{
  ParameterHandler prm;
  hybeam::declare_case_parameters(prm);
  hybeam::prm::apply_overrides(prm, {"notch/depth=0.0035", "end time=0.125"});
  prm.enter_subsection("geometry");
  prm.enter_subsection("notch");
  EXPECT_DOUBLE_EQ(prm.get_double("depth"), 0.0035);
  prm.leave_subsection();
  prm.leave_subsection();
  prm.enter_subsection("run");
  EXPECT_DOUBLE_EQ(prm.get_double("end time"), 0.125);
  prm.leave_subsection();

  const auto paths = hybeam::prm::entry_paths(prm);
  EXPECT_EQ(hybeam::prm::resolve_entry_path(paths, "geometry/notch/depth", "k"),
            "geometry/notch/depth");
  EXPECT_EQ(hybeam::prm::resolve_override(paths, "notch/depth=1"), "geometry/notch/depth=1");
  const auto message = [&](const std::string &key) {
    try
      {
        hybeam::prm::resolve_entry_path(paths, key, "--set '" + key + "=1'");
      }
    catch (const hybeam::InputError &e)
      {
        return std::string(e.what());
      }
    return std::string("accepted");
  };
  // A part of a component is no ending.
  EXPECT_NE(message("otch/depth")
              .find("no case parameter 'otch/depth'; the closest are "
                    "geometry/notch/depth"),
            std::string::npos)
    << message("otch/depth");
  EXPECT_NE(message("width").find("'width' is ambiguous; it may be geometry/notch/width, "
                                  "striker/width"),
            std::string::npos)
    << message("width");
  EXPECT_EQ(hybeam::prm::closest_entry_paths(paths, "notch/dpth", 1),
            std::vector<std::string>{"geometry/notch/depth"});
}

// check_value (every value of a case file, a JSON case and --set) accepts
// exactly what deal.II's own pattern accepts, except subnormal numbers,
// which deal.II's pattern passes but its get_double() cannot convert.
TEST(Parameters, CheckValueAcceptsWhatThePatternAccepts)
{
  const std::string               real  = "[Double 0...MAX_DOUBLE (inclusive)]";
  const std::string               whole = "[Integer range 1...1000 (inclusive)]";
  const dealii::Patterns::Double  real_pattern(0.);
  const dealii::Patterns::Integer whole_pattern(1, 1000);
  ASSERT_EQ(real_pattern.description(), real);
  ASSERT_EQ(whole_pattern.description(), whole);
  for (const std::string v : {"0.16", "1.", ".5", "+2", "0", "1E3", "1e+05", "7", "-1", "1e999",
                              "inf", "nan", "0x10", "1,5", "", "soon", "1.5.2", "2e", "e5"})
    {
      bool accepted = true;
      try
        {
          hybeam::prm::check_value("test", "x", v, real);
        }
      catch (const hybeam::InputError &)
        {
          accepted = false;
        }
      EXPECT_EQ(accepted, real_pattern.match(v)) << "value '" << v << "'";
    }
  for (const std::string v :
       {"1", "1000", "+5", "0", "1001", "2.5", "1e3", "", "99999999999999999999"})
    {
      bool accepted = true;
      try
        {
          hybeam::prm::check_value("test", "n", v, whole);
        }
      catch (const hybeam::InputError &)
        {
          accepted = false;
        }
      EXPECT_EQ(accepted, whole_pattern.match(v)) << "value '" << v << "'";
    }
  EXPECT_TRUE(real_pattern.match("4.9e-324"));
  EXPECT_THROW(hybeam::prm::check_value("test", "x", "4.9e-324", real), hybeam::InputError);
}

// The reasons and the allowed values in words, one per kind of bad value.
TEST(Parameters, CheckValueSaysWhatIsWrong)
{
  const auto message = [](const std::string &value, const std::string &pattern) {
    try
      {
        hybeam::prm::check_value("line 3 of 'c.prm'", "geometry/span", value, pattern);
      }
    catch (const hybeam::InputError &e)
      {
        return std::string(e.what());
      }
    return std::string("accepted");
  };
  const std::string real = "[Double 0...MAX_DOUBLE (inclusive)]";
  EXPECT_EQ(message("1e999", real),
            "line 3 of 'c.prm': geometry/span = 1e999 is beyond the largest number (1.8e308); "
            "allowed: a number of at least 0 (up to 1.8e308).");
  EXPECT_NE(message("nan", real).find("= nan is not a finite number"), std::string::npos);
  EXPECT_NE(message("-1", real).find("= -1 is out of range"), std::string::npos);
  EXPECT_NE(message("", real).find("= '' (empty) is not a number"), std::string::npos);
  EXPECT_NE(message("2", "[Double 0...1 (inclusive)]").find("allowed: a number from 0 to 1."),
            std::string::npos);
  EXPECT_NE(message("3", "[Selection hybrid|fem|sph ]")
              .find("= 3 is not allowed; allowed: one of hybrid, fem, sph."),
            std::string::npos);
  EXPECT_NE(message("2.5", "[Integer range 1...1000 (inclusive)]")
              .find("is not a whole number; allowed: a whole number from 1 to 1000."),
            std::string::npos);
}

// parse_number: the numbers of list entries and of options.
TEST(Parameters, ParseNumberReadsFiniteDecimalNumbers)
{
  EXPECT_DOUBLE_EQ(hybeam::prm::parse_number(" 1e-3 ", "x"), 1e-3);
  EXPECT_DOUBLE_EQ(hybeam::prm::parse_number("-0.25", "x"), -0.25);
  for (const std::string v : {"inf", "-nan", "1e999", "4.9e-324", "1e-400", "0x10", "", "1,5"})
    EXPECT_THROW(hybeam::prm::parse_number(v, "--min"), hybeam::InputError) << "'" << v << "'";
}
