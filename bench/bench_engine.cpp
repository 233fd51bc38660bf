// Engine stages on a drop-shaped cloud: a sphere of particles on the seeding lattice (dx = 1,
// h = 1.3 dx, search radius 2h as in a run), jittered by 1% of dx so that no distance ties.
//   neighbours/N   NeighbourGrid::build over N particles (threads: OMP_NUM_THREADS)
// items_per_second counts particles, so 1 / it is the cost per particle per build.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/neighbour_grid.h"

namespace {

using droplet::Vec3;

std::vector<Vec3> lattice_ball(std::int64_t count) {
  const double radius = std::cbrt(3.0 * static_cast<double>(count) / (4.0 * M_PI));
  const int r = static_cast<int>(std::ceil(radius));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  std::vector<Vec3> points;
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) {
        const Vec3 p(x, y, z);
        if (p.norm() <= radius) points.push_back(p + Vec3(jitter(rng), jitter(rng), jitter(rng)));
      }
  return points;
}

void neighbours(benchmark::State& state) {
  const std::vector<Vec3> points = lattice_ball(state.range(0));
  droplet::NeighbourGrid grid;
  droplet::NeighbourLists lists;
  for (auto _ : state) {
    grid.build(points, 2.0 * 1.3, lists);
    benchmark::DoNotOptimize(lists.index.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points.size()));
  state.counters["particles"] = static_cast<double>(points.size());
  state.counters["neighbours_per_particle"] =
      static_cast<double>(lists.index.size()) / static_cast<double>(points.size());
}
BENCHMARK(neighbours)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
