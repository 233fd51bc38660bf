// The vapour field's grid (engine/vapour_field.h) on an exact sphere of radius R = 1 mm in free
// space, cells of R / n in a core of 2.6 R, out to 8 R, Robin far field:
//   vapour_sample/n   sample_functions: classification, interfaces, the operator and its
//                     solver set-up (what a run pays each time the liquid changes)
//   vapour_solve/cold/n  one solve from a zero field to the run's tolerance
//                     (DiffusionEvaporation::kSolveTolerance); counter: iterations
//   vapour_solve/warm/n  the same from the converged field of a sphere 1 % smaller (a warm start
//                     as a run does it after the liquid has changed)
//   vapour_film/n     a film: a cap of 15 deg and contact radius 3 mm on a plane (the grid's faces
//                     on it), cells of 0.1 mm, out to 6 times its radius; n = 1:
//                     from zero, n = 0: set-up only. The grid the 1 uL scene reaches as the
//                     paper's tension spreads the drop (docs/validation.md).
// The second argument of each is the layout: 0 the stretched tensor-product grid (cells growing by
// 1.2 beyond the core), 4 the nested levels the run lays out (each reaching 4 of its own cells,
// twice as wide as the finer level's, beyond that level).
// One thread (the solve is serial by design).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "engine/diffusion_evaporation.h"
#include "engine/vapour_field.h"

namespace {

using droplet::Vec3;
constexpr double kRadius = 1e-3;
constexpr double kTolerance = droplet::DiffusionEvaporation::kSolveTolerance;

droplet::VapourGrid sphere_grid(int per_radius, double radius, int nested) {
  const double cell = kRadius / per_radius;
  droplet::VapourGridLayout layout{cell, 1.2, 8 * kRadius, droplet::FarField::robin, nested};
  droplet::VapourGrid grid(Vec3::Constant(-1.3 * kRadius), Vec3::Constant(1.3 * kRadius), layout,
                           nullptr, std::nullopt);
  grid.sample_functions([=](const Vec3& x) { return 0.5 - (x.norm() - radius) / (4.0 * cell); },
                        [](const Vec3&) { return 20.0; }, Vec3::Zero());
  return grid;
}

void vapour_sample(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), nested = static_cast<int>(state.range(1));
  for (auto _ : state) {
    droplet::VapourGrid grid = sphere_grid(n, kRadius, nested);
    benchmark::DoNotOptimize(grid.air_cells());
  }
}

void vapour_solve(benchmark::State& state, bool warm) {
  const int n = static_cast<int>(state.range(0)), nested = static_cast<int>(state.range(1));
  const droplet::VapourGrid grid = sphere_grid(n, kRadius, nested);
  const std::vector<double> one(grid.interfaces().size(), 1.0);
  std::vector<double> start;
  if (warm) {
    const droplet::VapourGrid smaller = sphere_grid(n, 0.99 * kRadius, nested);
    const std::vector<double> ones(smaller.interfaces().size(), 1.0);
    smaller.solve(ones, start, kTolerance);
  }
  int iterations = 0;
  for (auto _ : state) {
    std::vector<double> field = start;
    iterations = grid.solve(one, field, kTolerance).iterations;
    benchmark::DoNotOptimize(field.data());
  }
  state.counters["iterations"] = iterations;
  state.counters["unknowns"] = static_cast<double>(grid.air_cells());
}

void vapour_film(benchmark::State& state) {
  const double a = 3e-3, theta = 15.0 * 3.141592653589793 / 180.0, cell = 1e-4;
  const double rs = a / std::sin(theta), zc = -rs * std::cos(theta), top = zc + rs;
  droplet::VapourGridLayout layout{cell, 1.2, 6 * a, droplet::FarField::robin,
                                   static_cast<int>(state.range(1))};
  auto make = [&] {
    droplet::VapourGrid grid(Vec3(-a - 2 * cell, -a - 2 * cell, -2 * cell),
                             Vec3(a + 2 * cell, a + 2 * cell, top + 2 * cell), layout, nullptr,
                             droplet::GridPlane{2, 0.0});
    grid.sample_functions(
        [=](const Vec3& x) {
          return x.z() > 0.0 ? 0.5 - ((x - Vec3(0, 0, zc)).norm() - rs) / (4.0 * cell) : 0.0;
        },
        [](const Vec3&) { return 20.0; }, Vec3::Zero());
    return grid;
  };
  const droplet::VapourGrid grid = make();
  const std::vector<double> one(grid.interfaces().size(), 1.0);
  int iterations = 0;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      benchmark::DoNotOptimize(make().air_cells());
      continue;
    }
    std::vector<double> field;
    iterations = grid.solve(one, field, kTolerance).iterations;
    benchmark::DoNotOptimize(field.data());
  }
  state.counters["iterations"] = iterations;
  state.counters["unknowns"] = static_cast<double>(grid.air_cells());
}

}  // namespace

BENCHMARK(vapour_film)->ArgsProduct({{0, 1}, {0, 4}})->Unit(benchmark::kMillisecond);
BENCHMARK(vapour_sample)->ArgsProduct({{10, 20}, {0, 4}})->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(vapour_solve, cold, false)
    ->ArgsProduct({{10, 20}, {0, 4}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(vapour_solve, warm, true)
    ->ArgsProduct({{10, 20}, {0, 4}})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
