// The time step of Model as a loop over its bodies (docs/architecture.md,
// "One time step"):
//  - A prescribed velocity is evaluated at the time its kick ends at: the
//    first half kick gives v(t + dt/2), so a linearly ramped velocity
//    V t/t_r moves the driven points by exactly V t^2/(2 t_r) (the midpoint
//    rule integrates a linear function exactly). Evaluating it at t
//    instead lags by V t dt/(2 t_r), a relative error dt/t: 1/n after n
//    steps, 0.5% after the 200 steps below; the check allows 1e-9.
//    Checked for the FE nodes (mode fem) and the SPH particles (mode sph)
//    of the velocity patch.
//  - The bodies are the FE solver, the SPH solver and the striker, in that
//    order, as the mode has them; the stable step is the smallest of their
//    steps and is named after the body that sets it. In the hybrid
//    (multi-time-stepping) it is the FE's: n times the window's step, n the
//    power of two nearest to their ratio, cut to the FE's own stable step,
//    and step() takes n window substeps; with hybrid/maximum substeps = 1
//    it is the smallest step again.

#include <deal.II/base/parameter_handler.h>

#include <hybeam/coupling/case.h>
#include <hybeam/coupling/model.h>

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace
{
  using namespace hybeam;

  // An elastic steel strip 20 mm x 2 mm whose left edge is pulled at a
  // velocity that ramps up linearly over rise time = 1 ms (far longer than
  // the 200 steps run), so every step is on the ramp.
  std::string
  ramp_case(const std::string &mode, const bool striker)
  {
    return "set mode = " + mode + R"(
set dimension = 2
set stress state = plane stress
subsection geometry
  set kind         = plate
  set plate length = 0.02
  set plate height = 0.002
  set breadth      = 0.01
  subsection velocity patch
    set enabled   = true
    set edge      = left
    set from      = 0
    set to        = 0.002
    set velocity  = -2, 0, 0
    set rise time = 1e-3
  end
end
subsection material
  set preset          = none
  set Young's modulus = 210e9
  set Poisson's ratio = 0.3
  set density         = 7850
  set strength model  = elastic
  set damage model    = none
end
subsection striker
  set enabled = )" +
           std::string(striker ? "true" : "false") + R"(
end
subsection sph
  set particle spacing = 0.0005
end
subsection fem
  set degree                     = 2
  set elements through thickness = 2
end
)";
  }

  struct Built
  {
    dealii::ParameterHandler  prm;
    std::unique_ptr<Model<2>> model;
    explicit Built(const std::string &text)
    {
      declare_case_parameters(prm);
      prm.parse_input_from_string(text);
      model = std::make_unique<Model<2>>(prm);
      model->setup();
    }
  };

  // Displacement x of a driven point on the left edge
  // after n steps of dt, against V t^2/(2 t_r).
  void
  check_ramp(const std::string &mode)
  {
    Built        b(ramp_case(mode, false));
    Model<2>    &m = *b.model;
    const double V = -2., t_r = 1e-3;
    const double dt = m.time_step();
    double       t  = 0.;
    const int    n  = 200;
    // The node on the left edge (x = -10 mm) or the particle of the first
    // column, 0.25 mm in from it (half a particle spacing).
    const auto at =
      mode == "sph" ? dealii::Point<3>(-0.00975, 0.00075, 0.) : dealii::Point<3>(-0.01, 0.0005, 0.);
    for (int i = 0; i < n; ++i, t += dt)
      m.step(dt, t);
    t                     = n * dt;
    const auto   pr       = m.probe(at);
    const double expected = V * t * t / (2. * t_r);
    ASSERT_TRUE(pr.found);
    EXPECT_NEAR(pr.u[0], expected, 1e-9 * std::abs(expected))
      << mode << ": after " << n << " steps of " << dt << " s the driven point moved " << pr.u[0]
      << " m; a velocity taken at the start of each step would give "
      << V * (t * t - t * dt) / (2. * t_r) << " m";
  }

  TEST(ModelStep, PrescribedVelocityAtMidStepFE)
  {
    check_ramp("fem");
  }

  TEST(ModelStep, PrescribedVelocityAtMidStepSPH)
  {
    check_ramp("sph");
  }

  TEST(ModelStep, BodiesInPhaseOrderAndTheLimitingStep)
  {
    for (const std::string mode : {"fem", "sph", "hybrid"})
      {
        // The hybrid needs a window: the default hybrid windows follow the
        // striker, which this check therefore turns on.
        Built                    b(ramp_case(mode, true) +
                                   (mode == "hybrid" ? "subsection hybrid\n set windows = -0.004, 0.004\nend\n" : ""));
        std::vector<std::string> names;
        for (const Body *body : b.model->bodies())
          names.push_back(body->name());
        const std::vector<std::string> expected =
          mode == "fem" ? std::vector<std::string>{"fem", "striker"} :
          mode == "sph" ? std::vector<std::string>{"sph", "striker"} :
                          std::vector<std::string>{"fem", "sph", "striker"};
        EXPECT_EQ(names, expected) << mode;
        std::string  limiter;
        const double dt       = b.model->time_step(&limiter);
        double       smallest = 1e300, window = 1e300, dt_fe = 1e300;
        std::string  smallest_name;
        for (const Body *body : b.model->bodies())
          {
            if (body->stable_time_step() < smallest)
              smallest = body->stable_time_step(), smallest_name = body->name();
            (body->name() == "fem" ? dt_fe : window) =
              std::min(body->name() == "fem" ? dt_fe : window, body->stable_time_step());
          }
        if (mode != "hybrid")
          {
            EXPECT_EQ(dt, smallest) << mode;
            EXPECT_EQ(limiter, smallest_name) << mode;
            EXPECT_EQ(b.model->substeps(dt), 1u) << mode;
          }
        else
          {
            // This strip's one-point Q1 far field allows about twice the
            // SPH step.
            const unsigned int n = b.model->substeps(dt);
            ASSERT_EQ(n, 2u) << "FE " << dt_fe << " s, window " << window << " s";
            EXPECT_EQ(dt, std::min(dt_fe, n * window));
            EXPECT_LE(dt / n, window * (1. + 1e-12));
            EXPECT_EQ(limiter, dt < n * window ? "fem / 2" : "sph x 2");
            Built one(ramp_case(mode, true) + "subsection hybrid\n set windows = -0.004, 0.004\n"
                                              " set maximum substeps = 1\nend\n");
            std::string limiter1;
            EXPECT_EQ(one.model->time_step(&limiter1), smallest);
            EXPECT_EQ(limiter1, smallest_name);
          }
        EXPECT_TRUE(std::isfinite(dt) && dt > 0.) << mode;
      }
  }
} // namespace
