// The parameter file that `hybeam --print-parameters` writes parses back
// unchanged: declare every case parameter, print them (PRM and
// JSON), read the printed text into a fresh handler, print again and compare.
// Also: --set overrides (prm::apply_overrides) reach the handler, and reading
// rejects unknown entries with the entry's name.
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
