// Engine stages on a drop-shaped cloud: a sphere of particles on the seeding lattice of the
// default scene (dx = 3.3e-4 m, h = 1.3 dx, search radius 2h as in a run), jittered by 1% of dx
// so that no distance ties, at rest, 20 degC, in 30 degC air, no solid.
//   neighbours/N        NeighbourGrid::build over N particles (cell sort + lists)
//   verlet_build/N      the same at 2h + skin (the default fluid.neighbour_skin, 0.1 x 2h)
//   verlet_filter/N     filter_neighbours: the pairs within 2h out of those lists, the work
//                       of the neighbour stage in a step that does not rebuild
//   neighbour_query/N   one walk over all lists: sum of squared distances (the memory traffic
//                       every pair pass pays)
//   density/N           compute_density
//   tension/N           compute_abe_tension + label_drops + net_tension_per_drop (as a step)
//   forces/N            compute_fluid_forces
//   heat/N              apply_hirayama_heat
//   erase/N             Particles::erase_if of 1% of the particles, spread evenly (copy untimed)
// Threads: OMP_NUM_THREADS. items_per_second counts particles, so 1 / it is the cost per
// particle per pass; pairs_per_particle is the mean neighbour count.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/abe_tension.h"
#include "engine/hirayama_heat.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"
#include "engine/sph.h"

namespace {

using droplet::Vec3;

constexpr double kSpacing = 3.3e-4;  // m

std::vector<Vec3> lattice_ball(std::int64_t count, double spacing) {
  const double radius = std::cbrt(3.0 * static_cast<double>(count) / (4.0 * M_PI));
  const int r = static_cast<int>(std::ceil(radius));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  std::vector<Vec3> points;
  for (int z = -r; z <= r; ++z)
    for (int y = -r; y <= r; ++y)
      for (int x = -r; x <= r; ++x) {
        const Vec3 p(x, y, z);
        if (p.norm() <= radius) {
          points.push_back(spacing * (p + Vec3(jitter(rng), jitter(rng), jitter(rng))));
        }
      }
  return points;
}

// A drop of about `count` particles with its neighbour lists, density and pressure computed,
// so that each pass can be timed on its own.
struct Drop {
  droplet::Model model;
  droplet::SphConstants constants;
  droplet::Particles particles;
  droplet::NeighbourLists lists;
  std::vector<Vec3> net_tension{Vec3::Zero()};
  std::vector<double> scratch;  // of the density pass

  explicit Drop(std::int64_t count) : model(make_model()), constants(model, 2.0e-3) {
    for (const Vec3& x : lattice_ball(count, kSpacing))
      particles.add(x, Vec3::Zero(), 20.0, droplet::lattice_particle_mass(model.fluid));
    droplet::NeighbourGrid grid;
    grid.build(particles.position, constants.kernel.support(), lists);
    droplet::compute_density(model, constants, lists, particles, scratch);
    droplet::compute_abe_tension(model.tension, constants.neighbour_threshold, lists, particles);
    droplet::label_drops(lists, particles);
  }
  static droplet::Model make_model() {
    droplet::Model m;
    m.fluid.particle_spacing = kSpacing;
    m.tension.remove_net_force = true;
    m.tension.threshold_ramp = 15;
    m.heat.air_temperature = 30.0;
    m.heat.heat_time_scale = 30.0;
    return m;
  }
  void count(benchmark::State& state) const {
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(particles.size()));
    state.counters["particles"] = static_cast<double>(particles.size());
    state.counters["pairs_per_particle"] =
        static_cast<double>(lists.total()) / static_cast<double>(particles.size());
  }
};

void neighbours(benchmark::State& state) {
  Drop d(state.range(0));
  droplet::NeighbourGrid grid;
  for (auto _ : state) {
    grid.build(d.particles.position, d.constants.kernel.support(), d.lists);
    benchmark::DoNotOptimize(d.lists.offset.data());
  }
  d.count(state);
}

// The Verlet lists of a run with the default skin.
constexpr double kDefaultSkin = 0.1;

void verlet_build(benchmark::State& state) {
  Drop d(state.range(0));
  droplet::NeighbourGrid grid;
  droplet::NeighbourLists wide;
  for (auto _ : state) {
    grid.build(d.particles.position, (1.0 + kDefaultSkin) * d.constants.kernel.support(), wide);
    benchmark::DoNotOptimize(wide.offset.data());
  }
  d.count(state);
  state.counters["wide_pairs_per_particle"] =
      static_cast<double>(wide.total()) / static_cast<double>(d.particles.size());
}

void verlet_filter(benchmark::State& state) {
  Drop d(state.range(0));
  droplet::NeighbourLists wide;
  droplet::NeighbourGrid().build(d.particles.position,
                                 (1.0 + kDefaultSkin) * d.constants.kernel.support(), wide);
  for (auto _ : state) {
    droplet::filter_neighbours(wide, d.particles.position, d.constants.kernel.support(), d.lists);
    benchmark::DoNotOptimize(d.lists.offset.data());
  }
  d.count(state);
}

void neighbour_query(benchmark::State& state) {
  Drop d(state.range(0));
  const auto& x = d.particles.position;
  for (auto _ : state) {
    double sum = 0.0;
    const auto n = static_cast<std::int64_t>(x.size());
#pragma omp parallel for reduction(+ : sum) schedule(static)
    for (std::int64_t ii = 0; ii < n; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      for (std::uint32_t j : d.lists.of(i)) sum += (x[i] - x[j]).squaredNorm();
    }
    benchmark::DoNotOptimize(sum);
  }
  d.count(state);
}

void density(benchmark::State& state) {
  Drop d(state.range(0));
  for (auto _ : state) {
    droplet::compute_density(d.model, d.constants, d.lists, d.particles, d.scratch);
    benchmark::DoNotOptimize(d.particles.density.data());
  }
  d.count(state);
}

void tension(benchmark::State& state) {
  Drop d(state.range(0));
  for (auto _ : state) {
    droplet::compute_abe_tension(d.model.tension, d.constants.neighbour_threshold, d.lists,
                                 d.particles);
    const int drops = droplet::label_drops(d.lists, d.particles);
    d.net_tension = droplet::net_tension_per_drop(d.model.tension, drops, d.particles);
    benchmark::DoNotOptimize(d.net_tension.data());
  }
  d.count(state);
}

void forces(benchmark::State& state) {
  Drop d(state.range(0));
  std::vector<double> scratch;
  for (auto _ : state) {
    droplet::compute_fluid_forces(d.model, d.constants, d.lists, d.net_tension, d.particles, 1.0,
                                  scratch);
    benchmark::DoNotOptimize(d.particles.acceleration.data());
  }
  d.count(state);
}

void heat(benchmark::State& state) {
  Drop d(state.range(0));
  std::vector<double> scratch;
  for (auto _ : state) {
    // A tiny step, so that temperatures barely move over the iterations.
    const droplet::HeatFlow flow = droplet::apply_hirayama_heat(
        d.model.heat, {}, d.constants.neighbour_threshold, d.lists, 1e-9, d.particles, scratch);
    benchmark::DoNotOptimize(flow);
  }
  d.count(state);
}

void erase(benchmark::State& state) {
  const Drop d(state.range(0));
  std::vector<std::uint8_t> flags(d.particles.size(), 0);
  for (std::size_t i = 0; i < flags.size(); i += 100) flags[i] = 1;
  droplet::Particles p;
  for (auto _ : state) {
    state.PauseTiming();
    p = d.particles;
    state.ResumeTiming();
    benchmark::DoNotOptimize(p.erase_if(flags));
  }
  d.count(state);
}

#define DROPLET_PASS(f) \
  BENCHMARK(f)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond)->UseRealTime()
DROPLET_PASS(neighbours)->Arg(1000000);
DROPLET_PASS(verlet_build);
DROPLET_PASS(verlet_filter);
DROPLET_PASS(neighbour_query);
DROPLET_PASS(density);
DROPLET_PASS(tension);
DROPLET_PASS(forces);
DROPLET_PASS(heat);
DROPLET_PASS(erase);

}  // namespace

BENCHMARK_MAIN();
