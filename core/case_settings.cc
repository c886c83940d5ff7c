#include <hybeam/core/case_settings.h>
#include <hybeam/core/exceptions.h>
#include <hybeam/core/parameters.h>

#include <algorithm>

namespace hybeam
{
  Mode
  mode_from_string(const std::string &name)
  {
    if (name == "fem")
      return Mode::fem;
    if (name == "sph")
      return Mode::sph;
    if (name == "hybrid")
      return Mode::hybrid;
    throw InputError("mode = '" + name + "' is not known; allowed: fem, sph, hybrid.");
  }

  std::string
  to_string(const Mode m)
  {
    switch (m)
      {
        case Mode::fem:
          return "fem";
        case Mode::sph:
          return "sph";
        case Mode::hybrid:
          return "hybrid";
      }
    return "?";
  }

  void
  CaseSettings::declare_parameters(dealii::ParameterHandler &prm)
  {
    prm::declare_selection(prm, "mode", "fem", {"hybrid", "fem", "sph"},
                           "Discretisation: hybrid (pseudo-spring SPH in the SPH "
                           "windows, FE elsewhere), fem (FE only) or sph (SPH only).");
    prm.declare_entry("dimension", "2", dealii::Patterns::Integer(2, 3),
                      "Space dimension: 2 (plane stress or plane strain) or 3.");
    prm::declare_selection(prm, "stress state", "plane stress", {"plane stress", "plane strain"},
                           "2D models only: plane stress (thin beam; the breadth "
                           "enters through the thickness of the plane) or plane strain.");

    prm.enter_subsection("run");
    {
      prm.declare_entry("name", "", dealii::Patterns::Anything(),
                        "Name of the run folder below the output folder. Empty: "
                        "the case file name without extension.");
      prm::declare_positive(prm, "end time", 1e-3, "s", "Physical time at which the run ends.");
      prm::declare_positive(prm, "output interval", 1e-4, "s",
                            "Physical time between two ParaView outputs (the first "
                            "and the last state are always written).");
      prm::declare_real(prm, "time step safety factor", 1., 1e-3, 1., "",
                        "An extra factor on both step rules (fem/time step factor, "
                        "sph/time step factor): dt = this x min(FE step, SPH step).");
      prm::declare_positive(prm, "maximum time step", 1., "s", "Upper limit on the time step.");
      prm::declare_real(prm, "minimum time step fraction", 1e-3, 0., 1., "",
                        "Stop the run (numerical fault) when the time step falls "
                        "below this fraction of its initial value.");
      prm::declare_positive(prm, "progress interval", 5., "s",
                            "Wall-clock time between two progress lines.");
      prm::declare_positive(prm, "checkpoint interval", 600., "s",
                            "Wall-clock time between two checkpoints.");
    }
    prm.leave_subsection();
  }

  void
  CaseSettings::parse_parameters(dealii::ParameterHandler &prm)
  {
    mode         = mode_from_string(prm.get("mode"));
    dimension    = prm.get_integer("dimension");
    stress_state = dimension == 3 ? StressState::three_dimensional :
                                    stress_state_from_string(prm.get("stress state"));
    prm.enter_subsection("run");
    {
      name = prm.get("name");
      for (const char c : name)
        HYBEAM_CHECK_INPUT(static_cast<unsigned char>(c) >= 0x20 && c != 0x7f, "run/name = '",
                           internal::printable(name, false),
                           "' holds a control character; allowed: a plain folder name of "
                           "printable characters (no '/').");
      end_time                = prm::get_positive(prm, "end time", "run/end time");
      output_interval         = prm::get_positive(prm, "output interval", "run/output interval");
      time_step_safety_factor = prm.get_double("time step safety factor");
      maximum_time_step = prm::get_positive(prm, "maximum time step", "run/maximum time step");
      minimum_time_step_fraction = prm.get_double("minimum time step fraction");
      progress_interval = prm::get_positive(prm, "progress interval", "run/progress interval");
      checkpoint_interval =
        prm::get_positive(prm, "checkpoint interval", "run/checkpoint interval");
    }
    prm.leave_subsection();

    // A run shortened by --set "run/end time=..." keeps working: the
    // interval becomes the end time (outputs at the start and the end); the
    // run's log says so (output_interval_note() in coupling/case.cc).
    output_interval = std::min(output_interval, end_time);
  }
} // namespace hybeam

namespace hybeam
{
  StressState
  stress_state_from_string(const std::string &name)
  {
    if (name == "plane stress")
      return StressState::plane_stress;
    if (name == "plane strain")
      return StressState::plane_strain;
    if (name == "3d")
      return StressState::three_dimensional;
    throw InputError("stress state = '" + name +
                     "' is not known; allowed: plane stress, plane strain, 3d.");
  }

  std::string
  to_string(const StressState s)
  {
    switch (s)
      {
        case StressState::plane_stress:
          return "plane stress";
        case StressState::plane_strain:
          return "plane strain";
        case StressState::three_dimensional:
          return "3d";
      }
    return "?";
  }
} // namespace hybeam
