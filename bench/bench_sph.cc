// Benchmarks of the SPH side: ns per particle-step of one full
// velocity-Verlet step (kick, drift, compute_forces with the Johnson-Cook
// material update, kick) for the 2D pseudo-spring network and for the
// full-support neighbour mode, on 1 and 2 threads. Results: bench/README.md.
//
// Setup: a Weldox 460E strip 0.1 m x 0.01 m in plane stress, dx = 0.2 mm
// (500 x 50 = 25 000 particles), stretched by an initial velocity field
// v = (eps_dot x, -0.5 eps_dot (y - H/2)) with eps_dot = 2000 1/s, so that
// after the warm-up (300 steps) every particle is on the Johnson-Cook yield
// surface (radial return, rate and thermal terms, JC damage accumulation).
//
// Also the SPH-only notched-beam case itself (BM_NotchedBeamCase).
//
// Run: build/bench/bench_sph --benchmark_counters_tabular=true
//      (add --benchmark_repetitions=5 on a shared machine and read the median)

#include <deal.II/base/parameter_handler.h>

#include <hybeam/core/case_settings.h>
#include <hybeam/core/geometry.h>
#include <hybeam/core/material.h>
#include <hybeam/core/striker.h>
#include <hybeam/sph/sph_solver.h>

#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <string>

namespace
{
  using namespace hybeam;
  using Solver = SPHSolver<2>;

  struct Setup
  {
    dealii::ParameterHandler prm;
    CaseSettings             settings;
    Geometry                 geometry;
    Material                 material;
    Solver::Parameters       sph;

    Setup(const std::string &neighbours, const unsigned int threads, const std::string &strength)
    {
      CaseSettings::declare_parameters(prm);
      Geometry::declare_parameters(prm);
      Material::declare_parameters(prm);
      Solver::Parameters::declare_parameters(prm);
      prm.parse_input_from_string(R"(
        set mode = sph
        set stress state = plane stress
        subsection geometry
          set kind = plate
          set plate length = 0.1
          set plate height = 0.01
          set breadth = 0.01
        end
        subsection material
          set preset = weldox460e
          set strength model = )" +
                                  strength + R"(
        end
        subsection sph
          set particle spacing = 0.0002
          set neighbours = )" + neighbours +
                                  R"(
          set threads = )" + std::to_string(threads) +
                                  R"(
        end
      )");
      settings.parse_parameters(prm);
      geometry.parse_parameters(prm);
      material.parse_parameters(prm);
      material.set_stress_state(settings.stress_state);
      sph.parse_parameters(prm);
    }
  };

  void
  step(Solver &s, double &t)
  {
    const double dt = 0.3 * s.critical_time_step();
    s.kick(0.5 * dt, t);
    s.drift(dt);
    s.compute_forces(dt, nullptr);
    s.kick(0.5 * dt, t + dt);
    t += dt;
  }

  // The stretched strip after its 300 warm-up steps, with its clock.
  struct Strip
  {
    Setup                   setup;
    std::unique_ptr<Solver> s;
    double                  t    = 0.;
    double                  wall = 0.; ///< seconds spent in timed steps

    Strip(const std::string &neighbours, const unsigned int threads, const std::string &strength)
      : setup(neighbours, threads, strength)
    {
      s = std::make_unique<Solver>(setup.sph, setup.geometry, setup.material);
      s->setup();
      s->set_initial_velocity([](const dealii::Point<3> &X) {
        dealii::Tensor<1, 3> u;
        u[0] = 2000. * X[0];
        u[1] = -1000. * (X[1] - 0.005);
        return u;
      });
      s->compute_forces(0., nullptr);
      for (int k = 0; k < 300; ++k)
        step(*s, t);
    }

    void
    timed_steps(const int n)
    {
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < n; ++k)
        step(*s, t);
      wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
  };

  void
  run_benchmark(benchmark::State &state, const std::string &neighbours, const std::string &strength)
  {
    Strip       strip(neighbours, static_cast<unsigned int>(state.range(0)), strength);
    std::size_t n_steps = 0;
    for (auto _ : state)
      {
        strip.timed_steps(1);
        ++n_steps;
      }
    const Solver &s = *strip.s;
    if (!s.fault().empty())
      state.SkipWithError(s.fault().c_str());
    const double n                         = double(s.n_particles());
    state.counters["particles"]            = n;
    state.counters["ns_per_particle_step"] = strip.wall / (n * double(n_steps)) * 1e9;
    state.counters["max_eps_p"]            = s.max_plastic_strain();
  }

  // The two-thread speed-up measured against its own baseline in the same
  // minutes: two solvers of the same strip (1 and 2 threads) step in
  // alternating chunks of range(0) steps, each chunk timed, so that a change of
  // the VM's speed (up to 1.75x within an hour here) falls on both
  // alike. Separate runs of /1/ and /2/ minutes apart do not show the
  // speed-up reliably. Counters: ns per particle-step on each, their ratio.
  void
  run_speed_up(benchmark::State &state, const std::string &neighbours)
  {
    const int   chunk = static_cast<int>(state.range(0));
    Strip       one(neighbours, 1, "johnson-cook"), two(neighbours, 2, "johnson-cook");
    std::size_t n_steps = 0, round = 0;
    for (auto _ : state)
      {
        // alternate which goes first, so neither always follows the other
        Strip &first = (round % 2 == 0) ? one : two, &second = (round % 2 == 0) ? two : one;
        first.timed_steps(chunk);
        second.timed_steps(chunk);
        n_steps += chunk;
        ++round;
      }
    if (!one.s->fault().empty() || !two.s->fault().empty())
      state.SkipWithError("a solver reported a fault");
    // the same steps on both: the states must agree (thread-count independence)
    if (one.s->max_plastic_strain() != two.s->max_plastic_strain())
      state.SkipWithError("the 1- and 2-thread strips differ");
    const double n                            = double(one.s->n_particles()) * double(n_steps);
    state.counters["ns_per_particle_step_1t"] = one.wall / n * 1e9;
    state.counters["ns_per_particle_step_2t"] = two.wall / n * 1e9;
    state.counters["speed_up"]                = one.wall / two.wall;
    state.counters["max_eps_p_1t"]            = one.s->max_plastic_strain();
    state.counters["max_eps_p_2t"]            = two.s->max_plastic_strain();
  }
  void
  BM_PseudoSpringJCSpeedUp(benchmark::State &state)
  {
    run_speed_up(state, "pseudo-spring");
  }
  void
  BM_FullSupportJCSpeedUp(benchmark::State &state)
  {
    run_speed_up(state, "full support");
  }

  // The SPH-only notched-beam case (cases/sph_notched_beam): Weldox 460E,
  // 6 870 particles, 1 kg striker at 60 m/s; timed after 2 000 steps
  // (70 us: contact established, plastic zones under the striker and at
  // the notch, the rest elastic).
  void
  BM_NotchedBeamCase(benchmark::State &state)
  {
    dealii::ParameterHandler prm;
    CaseSettings::declare_parameters(prm);
    Geometry::declare_parameters(prm);
    Material::declare_parameters(prm);
    Striker::declare_parameters(prm);
    Solver::Parameters::declare_parameters(prm);
    prm.parse_input_from_string(R"(
      set mode = sph
      set stress state = plane stress
      subsection geometry
        set kind = beam
        set span = 0.16
        set thickness = 0.008
        set breadth = 0.01
        set clamped ends = 2
        set clamp length = 0.02
        subsection notch
          set shape = v
          set depth = 0.003
          set width = 0.002
        end
      end
      subsection material
        set preset = weldox460e
      end
      subsection striker
        set mass = 1
        set velocity = 60
        set radius = 0.005
      end
      subsection sph
        set particle spacing = 0.0005
        set threads = )" + std::to_string(state.range(0)) +
                                R"(
      end
    )");
    CaseSettings settings;
    settings.parse_parameters(prm);
    Geometry geometry;
    geometry.parse_parameters(prm);
    Material material;
    material.parse_parameters(prm);
    material.set_stress_state(settings.stress_state);
    Striker striker;
    striker.parse_parameters(prm, geometry.height());
    Solver::Parameters sph;
    sph.parse_parameters(prm);
    Solver s(sph, geometry, material);
    s.setup();
    double t = 0.;
    striker.begin_contact(s.critical_time_step());
    s.compute_forces(0., &striker);
    auto full_step = [&] {
      const double dt_crit = s.critical_time_step();
      const double dt      = 0.3 * dt_crit;
      s.kick(0.5 * dt, t);
      striker.kick(0.5 * dt);
      s.drift(dt);
      striker.drift(dt);
      striker.begin_contact(dt_crit);
      s.compute_forces(dt, &striker);
      s.kick(0.5 * dt, t + dt);
      striker.kick(0.5 * dt);
      t += dt;
    };
    for (int k = 0; k < 2000; ++k)
      full_step();
    std::size_t n_steps = 0;
    double      wall    = 0.;
    for (auto _ : state)
      {
        const auto t0 = std::chrono::steady_clock::now();
        full_step();
        wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ++n_steps;
      }
    if (!s.fault().empty())
      state.SkipWithError(s.fault().c_str());
    state.counters["particles"] = double(s.n_particles());
    state.counters["ns_per_particle_step"] =
      wall / (double(s.n_particles()) * double(n_steps)) * 1e9;
    state.counters["max_eps_p"] = s.max_plastic_strain();
  }

  void
  BM_PseudoSpringJC(benchmark::State &state)
  {
    run_benchmark(state, "pseudo-spring", "johnson-cook");
  }
  void
  BM_PseudoSpringElastic(benchmark::State &state)
  {
    run_benchmark(state, "pseudo-spring", "elastic");
  }
  void
  BM_FullSupportJC(benchmark::State &state)
  {
    run_benchmark(state, "full support", "johnson-cook");
  }
} // namespace

// A fixed number of steps (not a minimum time): the state changes from step
// to step (plastic zones, contact, cracks), so every run on any binary and
// under any load times the same steps (as in bench_fem); about 3 s each on
// one thread.
BENCHMARK(BM_NotchedBeamCase)
  ->Arg(1)
  ->Arg(2)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime()
  ->Iterations(1500);
BENCHMARK(BM_PseudoSpringJC)
  ->Arg(1)
  ->Arg(2)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime()
  ->Iterations(300);
// Chunks of 10 steps, 30 rounds (300 steps on each solver, as
// BM_PseudoSpringJC): alternating every step instead (Arg(1)) gave 1.50-1.61
// where 10 gave 1.67-2.02 in the same minutes, as each switch then costs the
// waking of the pool's sleeping worker and a refill of the caches.
BENCHMARK(BM_PseudoSpringJCSpeedUp)
  ->Arg(10)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime()
  ->Iterations(30);
BENCHMARK(BM_FullSupportJCSpeedUp)
  ->Arg(10)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime()
  ->Iterations(15);
BENCHMARK(BM_PseudoSpringElastic)
  ->Arg(1)
  ->Arg(2)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime()
  ->Iterations(500);
BENCHMARK(BM_FullSupportJC)
  ->Arg(1)
  ->Arg(2)
  ->Unit(benchmark::kMillisecond)
  ->UseRealTime()
  ->Iterations(150);

BENCHMARK_MAIN();
