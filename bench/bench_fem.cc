// Explicit FE cost per element-step: one velocity-Verlet step
// (kick, drift, internal forces with the material update at every
// quadrature point, kick) on the clamped-beam mesh of cases/fem_clamped_beam
// (span 160 mm, thickness 8 mm, 4 elements through the thickness), 2D plane
// stress, Johnson-Cook plasticity (Weldox 460E preset), one MPI rank, one
// thread (fem/threads = 1; one variant with 2 threads). Two states:
//  - "impact": the beam moving with 20 m/s at midspan (a sine profile), so
//    the points near the clamps and midspan yield, most stay elastic;
//  - "all plastic": the yield stress A set to 1 MPa so every point yields
//    in every step (the worst case);
//  - "Q2 reduced": Q2 with 2x2 Gauss points (`fem/quadrature = reduced`),
//    for comparison only (the default and the target are full
//    3x3 quadrature).
//  - "Q1 one point": Q1 with one Gauss point and hourglass control
//    (`fem/quadrature = reduced`, degree 1; docs/theory_fem.md "One-point
//    Q1"), the element explicit codes use for speed.
// Reported: ns per element-step (counter "ns_per_element_step").
#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <hybeam/core/case_settings.h>
#include <hybeam/core/geometry.h>
#include <hybeam/core/material.h>
#include <hybeam/core/striker.h>
#include <hybeam/coupling/case.h>
#include <hybeam/fem/fe_solver.h>

#include <benchmark/benchmark.h>

#include <cmath>

namespace
{
  using namespace hybeam;

  void
  fe_step(benchmark::State  &state,
          const unsigned int degree,
          const bool         all_plastic,
          const bool         reduced = false,
          const unsigned int threads = 1)
  {
    dealii::ParameterHandler prm;
    declare_case_parameters(prm);
    prm.parse_input_from_string(
      std::string("set stress state = plane stress\n"
                  "subsection material\n set preset = weldox460e\n"
                  " set damage model = none\n") +
      (all_plastic ? " subsection hardening\n  set yield stress A = 1e6\n end\n" : "") +
      "end\nsubsection fem\n set degree = " + std::to_string(degree) +
      "\n set elements through thickness = 4\n set quadrature = " + (reduced ? "reduced" : "full") +
      "\nend\n");
    Geometry geometry;
    geometry.parse_parameters(prm);
    Material material;
    material.parse_parameters(prm);
    material.set_stress_state(StressState::plane_stress);
    FESolver<2>::Parameters fp;
    fp.parse_parameters(prm);
    fp.power_iterations = 0;
    fp.threads          = threads;
    FESolver<2> fe(MPI_COMM_WORLD, fp, geometry, material, material);
    fe.setup(0., 0.005);
    fe.set_initial_velocity([&](const dealii::Point<3> &X) {
      dealii::Tensor<1, 3> v;
      if (std::abs(X[0]) < 0.5 * geometry.span)
        v[1] = -20. * std::cos(M_PI * X[0] / geometry.span);
      return v;
    });
    fe.compute_forces(0., nullptr);
    const double dt = 0.3 * fe.critical_time_step();
    double       t  = 0.;
    for (auto _ : state)
      {
        fe.kick(0.5 * dt, t);
        fe.drift(dt);
        fe.compute_forces(dt, nullptr);
        t += dt;
        fe.kick(0.5 * dt, t);
      }
    const double n_cells    = fe.get_triangulation().n_global_active_cells();
    state.counters["cells"] = n_cells;
    state.counters["ns_per_element_step"] =
      benchmark::Counter(state.iterations() * n_cells * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  }

  void
  BM_Q1_impact(benchmark::State &s)
  {
    fe_step(s, 1, false);
  }
  void
  BM_Q2_impact(benchmark::State &s)
  {
    fe_step(s, 2, false);
  }
  void
  BM_Q2_reduced_impact(benchmark::State &s)
  {
    fe_step(s, 2, false, true);
  }
  void
  BM_Q1_one_point_impact(benchmark::State &s)
  {
    fe_step(s, 1, false, true);
  }
  void
  BM_Q1_one_point_all_plastic(benchmark::State &s)
  {
    fe_step(s, 1, true, true);
  }
  void
  BM_Q2_impact_2threads(benchmark::State &s)
  {
    fe_step(s, 2, false, false, 2);
  }
  void
  BM_Q1_all_plastic(benchmark::State &s)
  {
    fe_step(s, 1, true);
  }
  void
  BM_Q2_all_plastic(benchmark::State &s)
  {
    fe_step(s, 2, true);
  }
} // namespace

// A fixed number of steps (not a minimum time): the beam state evolves
// from step to step (plastic zones spread), so every run, on any binary and
// any machine load, must time the same steps to be comparable.
BENCHMARK(BM_Q1_impact)->Unit(benchmark::kMicrosecond)->Iterations(8000);
BENCHMARK(BM_Q2_impact)->Unit(benchmark::kMicrosecond)->Iterations(4000);
BENCHMARK(BM_Q2_reduced_impact)->Unit(benchmark::kMicrosecond)->Iterations(4000);
BENCHMARK(BM_Q1_one_point_impact)->Unit(benchmark::kMicrosecond)->Iterations(8000);
// Two element-loop threads (fem/threads = 2): wall-clock time, not CPU time.
BENCHMARK(BM_Q2_impact_2threads)->Unit(benchmark::kMicrosecond)->Iterations(4000)->UseRealTime();
BENCHMARK(BM_Q1_all_plastic)->Unit(benchmark::kMicrosecond)->Iterations(8000);
BENCHMARK(BM_Q2_all_plastic)->Unit(benchmark::kMicrosecond)->Iterations(4000);
BENCHMARK(BM_Q1_one_point_all_plastic)->Unit(benchmark::kMicrosecond)->Iterations(8000);

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
