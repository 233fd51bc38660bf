// The vapour field's grid (engine/vapour_field.h) on an exact sphere of radius R = 1 mm in free
// space, cells of R / n in a core of 2.6 R, growing by 1.2 out to 8 R, Robin far field:
//   vapour_sample/n   sample_functions: classification, interfaces, the operator and its
//                     solver set-up (what a run pays each time the liquid changes)
//   vapour_solve/n    one solve from a zero field to a relative residual of 1e-6 (the run's
//                     tolerance, diffusion_evaporation.cpp); counter: iterations
//   vapour_resolve/n  the same from the converged field of a sphere 1 % smaller (a warm start
//                     as a run does it after the liquid has changed)
// One thread (the solve is serial by design).
#include <benchmark/benchmark.h>

#include <vector>

#include "engine/vapour_field.h"

namespace {

using droplet::Vec3;
constexpr double kRadius = 1e-3;

droplet::VapourGrid sphere_grid(int per_radius, double radius) {
  const double cell = kRadius / per_radius;
  droplet::VapourGridLayout layout{cell, 1.2, 8 * kRadius, droplet::FarField::robin};
  droplet::VapourGrid grid(Vec3::Constant(-1.3 * kRadius), Vec3::Constant(1.3 * kRadius), layout,
                           nullptr, std::nullopt);
  grid.sample_functions([=](const Vec3& x) { return 0.5 - (x.norm() - radius) / (4.0 * cell); },
                        [](const Vec3&) { return 20.0; }, Vec3::Zero());
  return grid;
}

void vapour_sample(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    droplet::VapourGrid grid = sphere_grid(n, kRadius);
    benchmark::DoNotOptimize(grid.air_cells());
  }
}

void vapour_solve(benchmark::State& state, bool warm) {
  const int n = static_cast<int>(state.range(0));
  const droplet::VapourGrid grid = sphere_grid(n, kRadius);
  const std::vector<double> one(grid.interfaces().size(), 1.0);
  std::vector<double> start;
  if (warm) {
    const droplet::VapourGrid smaller = sphere_grid(n, 0.99 * kRadius);
    const std::vector<double> ones(smaller.interfaces().size(), 1.0);
    smaller.solve(ones, start, 1e-6);
  }
  int iterations = 0;
  for (auto _ : state) {
    std::vector<double> field = start;
    iterations = grid.solve(one, field, 1e-6).iterations;
    benchmark::DoNotOptimize(field.data());
  }
  state.counters["iterations"] = iterations;
  state.counters["unknowns"] = static_cast<double>(grid.air_cells());
}

}  // namespace

BENCHMARK(vapour_sample)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(vapour_solve, cold, false)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(vapour_solve, warm, true)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
