// The DFSPH pressure solver (engine/dfsph.h, fluid.solver: dfsph): its factor is the exact
// diagonal of the pressure's effect on the density, its AVX2 and baseline passes give the same
// bits, the thread count does not change a run, and the physics holds: water in a tank is
// hydrostatic, and the solves meet their tolerance.
#include <gtest/gtest.h>

#include <omp.h>

#include <map>
#include <string>

#include "engine/dfsph.h"
#include "engine/neighbour_grid.h"
#include "engine/sph.h"
#include "scenes/scene.h"
#include "setup/setup.h"
#include "tests/sph_particles.h"

namespace droplet {
namespace {

using sph_test::same_bits;

// The ball of tests/sph_particles.h: bulk, surface and wall particles, every list length modulo 4.
Particles moving_ball(const Model& model, double mass) {
  return sph_test::moving_ball(model, mass, 5);
}

// pi_i (only) on one particle changes the density change of that particle by exactly
// -pi_i / beta_i: the factor is the diagonal of the map pi -> D(a(pi)), wall term included,
// for either wall push (f = 1 and 2). A factor missing a term (the neighbours' response, the
// wall's gradient, the 2 of the mirror push) is off by far more than round-off.
TEST(DfsphPasses, FactorIsTheDiagonalOfThePressuresEffectOnTheDensity) {
  for (const WallPressure wall : {WallPressure::mirror, WallPressure::consistent}) {
    Model model;
    model.fluid.wall_pressure = wall;
    const SphConstants k(model, 2.0e-3);
    Particles p = moving_ball(model, k.particle_mass);
    NeighbourLists nl;
    NeighbourGrid().build(p.position, k.kernel.support(), nl);
    std::vector<double> scratch;
    compute_density(model, k, nl, p, scratch, pair_code(), false);
    DfsphSolver solver(model, k);
    solver.compute_factors(nl, p);
    int checked_wall = 0, checked_free = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      // Every 13th particle, and the wall's layer.
      if (i % 13 != 0 && (p.wall_surface(i) < 0 || checked_wall >= 6)) continue;
      std::vector<double> pi(p.size(), 0.0);
      pi[i] = 1e-3;
      const std::vector<Vec3> a = solver.pressure_acceleration(nl, p, pi);
      const std::vector<double> rate = solver.density_change(nl, p, a);
      const double beta = solver.factors()[i];
      ASSERT_GT(beta, 0.0);
      EXPECT_NEAR(rate[i] * beta / pi[i], -1.0, 1e-6) << "particle " << i;
      ++(p.wall_surface(i) >= 0 ? checked_wall : checked_free);
    }
    EXPECT_GE(checked_wall, 6);
    EXPECT_GT(checked_free, 30);
  }
}

TEST(DfsphPasses, Avx2AndBaselineGiveTheSameBits) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2";
  Model model;
  model.fluid.solver = PressureSolver::dfsph;
  const SphConstants k(model, 2.0e-3);
  Particles base = moving_ball(model, k.particle_mass);
  NeighbourLists nl;
  NeighbourGrid().build(base.position, k.kernel.support(), nl);
  std::vector<double> scratch;
  compute_density(model, k, nl, base, scratch, PairCode::baseline, false);
  Particles wide = base;
  const std::size_t n = base.size();
  DfsphSolver slow(model, k, PairCode::baseline), fast(model, k, PairCode::avx2);
  slow.compute_factors(nl, base);
  fast.compute_factors(nl, wide);
  EXPECT_TRUE(same_bits(slow.factors().data(), fast.factors().data(), n * sizeof(double)));
  // The random velocities compress the ball here and there: both solves have work to do.
  const double dt = 2e-4;
  EXPECT_GT(slow.correct_density(nl, base, dt), 0);
  fast.correct_density(nl, wide, dt);
  EXPECT_TRUE(same_bits(base.velocity.data(), wide.velocity.data(), n * sizeof(Vec3)));
  EXPECT_TRUE(same_bits(base.pressure.data(), wide.pressure.data(), n * sizeof(double)));
  double highest = 0.0;
  for (double pressure : base.pressure) highest = std::max(highest, pressure);
  EXPECT_GT(highest, 0.0);
  EXPECT_GT(slow.correct_divergence(nl, base, dt), 0);
  fast.correct_divergence(nl, wide, dt);
  EXPECT_TRUE(same_bits(base.velocity.data(), wide.velocity.data(), n * sizeof(Vec3)));
  EXPECT_EQ(slow.counts().density_iterations, fast.counts().density_iterations);
  EXPECT_EQ(slow.counts().divergence_iterations, fast.counts().divergence_iterations);
  int lengths[4] = {};
  for (std::size_t i = 0; i < n; ++i) ++lengths[nl.count(i) % 4];
  for (int r = 0; r < 4; ++r) EXPECT_GT(lengths[r], 0) << "no list of length " << r << " mod 4";
}

// Each solve ends within the tolerance (or at the iteration cap): the mean predicted excess of
// density over rho0 after the constant-density solve, recomputed from scratch.
TEST(DfsphPasses, ConstantDensitySolveMeetsItsTolerance) {
  for (const double tolerance : {2e-3, 1e-3, 1e-4}) {
    Model model;
    model.fluid.solver = PressureSolver::dfsph;
    model.fluid.density_tolerance = tolerance;
    const SphConstants k(model, 2.0e-3);
    Particles p = moving_ball(model, k.particle_mass);
    NeighbourLists nl;
    NeighbourGrid().build(p.position, k.kernel.support(), nl);
    std::vector<double> scratch;
    compute_density(model, k, nl, p, scratch, pair_code(), false);
    DfsphSolver solver(model, k);
    solver.compute_factors(nl, p);
    const double dt = 2e-4;
    const std::vector<double> before = solver.density_change(nl, p, p.velocity);
    double excess_before = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      excess_before += std::max(0.0, p.density[i] + dt * before[i] - model.fluid.rest_density);
    solver.correct_density(nl, p, dt);
    const std::vector<double> after = solver.density_change(nl, p, p.velocity);
    double excess = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      excess += std::max(0.0, p.density[i] + dt * after[i] - model.fluid.rest_density);
    const double mean = excess / p.size() / model.fluid.rest_density;
    EXPECT_GT(excess_before / p.size() / model.fluid.rest_density, 4 * tolerance)
        << "nothing to solve";
    EXPECT_LE(mean, tolerance * (1.0 + 1e-9)) << "tolerance " << tolerance;
    EXPECT_NEAR(mean, solver.counts().density_error, 1e-9 * tolerance);
    EXPECT_EQ(solver.counts().unconverged, 0);
  }
}

// Water filling a tank (10 x 10 x 10 particles at dx = 1 mm, five plates): the pressure grows
// with depth as rho g, the density stays within the tolerance of rho0, and the column keeps its
// height (the foam an unrelaxed Jacobi iteration made, docs/model.md, would lift it).
std::string tank_scene(const std::string& solver) {
  return "name: tank\n"
         "time: { end: 0.3, output_interval: 0.1 }\n"
         "domain: { min: [-0.02, -0.02, -0.02], max: [0.04, 0.04, 0.04] }\n"
         "fluid: { particle_spacing: 0.001, solver: " +
         solver +
         " }\n"
         "model: { tension_c: 0.0, drag_kr: 0.0, conductivity_k: 0.0, evaporation_temperature: 100 "
         "}\n"
         "air: { temperature: 20 }\n"
         "collision: { backend: bullet }\n"
         "drops:\n"
         "  - { shape: box, position: [0.005, 0.005, 0.005], size: [0.0105, 0.0105, 0.0105], "
         "temperature: 20 }\n"
         "surfaces:\n"
         "  - { slope_deg: 0, length: 0.018, width: 0.018, position: [0.005, 0.005, -0.000001], "
         "conductivity_l: 0 }\n"
         "  - { slope_deg: 0, length: 0.02, width: 0.018, position: [-0.000001, 0.005, 0.008], "
         "rotation_deg: [0, 90, 0], conductivity_l: 0 }\n"
         "  - { slope_deg: 0, length: 0.02, width: 0.018, position: [0.010001, 0.005, 0.008], "
         "rotation_deg: [0, -90, 0], conductivity_l: 0 }\n"
         "  - { slope_deg: 0, length: 0.018, width: 0.02, position: [0.005, -0.000001, 0.008], "
         "rotation_deg: [-90, 0, 0], conductivity_l: 0 }\n"
         "  - { slope_deg: 0, length: 0.018, width: 0.02, position: [0.005, 0.010001, 0.008], "
         "rotation_deg: [90, 0, 0], conductivity_l: 0 }\n";
}

TEST(DfsphPhysics, WaterInATankIsHydrostatic) {
  omp_set_num_threads(2);
  BuiltScene built = build_scene(scenes::parse_scene(tank_scene("dfsph"), "tank.yaml"));
  Simulation& sim = *built.simulation;
  ASSERT_EQ(sim.particles().size(), 1000u);
  double start_height = 0.0;
  for (const Vec3& x : sim.particles().position) start_height += x.z();
  start_height /= 1000.0;
  // Settled by 0.1 s; the pressure of each layer averaged over 0.1-0.3 s (its noise is about
  // 10 % of a layer's mean at one instant).
  while (sim.time() < 0.1) sim.step();
  std::map<long, std::pair<double, int>> layers;  // z in mm -> sum of p, samples
  double height = 0.0;
  int frames = 0;
  for (double t = 0.12; t <= 0.3001; t += 0.02, ++frames) {
    while (sim.time() < t) sim.step();
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < p.size(); ++i) {
      auto& layer = layers[std::lround(p.position[i].z() * 1e3)];
      layer.first += p.pressure[i], ++layer.second;
      height += p.position[i].z() / p.size();
    }
    EXPECT_LE(sim.solver_counts().density_error, sim.model().fluid.density_tolerance);
  }
  height /= frames;
  // The slope of p against depth over the layers away from the floor and the free surface
  // (z = 2 .. 7 mm; the floor's layer holds the wall's push, the top two the free surface):
  // a straight line through the layer means.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int count = 0;
  for (long z = 2; z <= 7; ++z) {
    const double mean = layers[z].first / layers[z].second;
    const double depth = -z * 1e-3;
    sx += depth, sy += mean, sxx += depth * depth, sxy += depth * mean, ++count;
  }
  const double slope = (count * sxy - sx * sy) / (count * sxx - sx * sx);
  const double rho_g = 1000.0 * 9.81;
  // WCSPH's slope over the same layers is 12 % off rho g (measured, 11.0 Pa/mm); 20 % allows
  // for the layers' noise over ten frames.
  EXPECT_NEAR(slope / rho_g, 1.0, 0.2) << "slope " << slope << " Pa/m";
  // No foam (an unrelaxed iteration lifted the column to a density of 0.86 rho0 in its upper
  // half): the mean height does not rise, and sinks by no more than 5 % (WCSPH's settles by
  // 3.4 % here, measured: the lattice's layers settle into each other at the walls and the top).
  EXPECT_LT(height, start_height);
  EXPECT_GT(height, 0.95 * start_height);
}

std::vector<double> state_after(int threads, int steps,
                                const std::map<std::string, std::string>& set) {
  omp_set_num_threads(threads);
  const std::string yaml =
      "name: det\n"
      "time: { end: 1.0, output_interval: 0.1 }\n"
      "domain: { min: [-0.06, -0.03, -0.04], max: [0.06, 0.03, 0.04] }\n"
      "fluid: { particle_spacing: 2.0e-4, solver: dfsph }\n"
      "model: { tension_c: 1.0e-5, tension_threshold_ramp: 15, remove_net_tension: true,\n"
      "         drag_kr: 1.0e-8 }\n"
      "drops: [ { radius: 1.0e-3, position: [0.00055, 0, 0.00095], temperature: 20 } ]\n"
      "surfaces: [ { slope_deg: 30, length: 0.1, width: 0.02 } ]\n"
      "air: { temperature: 20 }\n";
  std::vector<std::pair<std::string, std::string>> overrides(set.begin(), set.end());
  BuiltScene built = build_scene(scenes::parse_scene(yaml, "det.yaml", overrides));
  for (int s = 0; s < steps; ++s) built.simulation->step();
  std::vector<double> state;
  const Particles& p = built.simulation->particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    state.insert(state.end(), {p.position[i].x(), p.position[i].y(), p.position[i].z(),
                               p.velocity[i].x(), p.velocity[i].y(), p.velocity[i].z(),
                               p.temperature[i], p.density[i], p.pressure[i]});
  }
  state.push_back(built.simulation->time());
  state.push_back(built.simulation->physical_time());
  state.push_back(static_cast<double>(built.simulation->solver_counts().density_iterations));
  state.push_back(static_cast<double>(built.simulation->solver_counts().divergence_iterations));
  return state;
}

TEST(DfsphDeterminism, OneAndTwoThreadsGiveIdenticalState) {
  // The pair passes sum over each particle's own list in a fixed order, the solvers' means and
  // inner products in fixed blocks: the iterations and every bit are those of one thread.
  EXPECT_EQ(state_after(1, 100, {}), state_after(2, 100, {}));
}

TEST(DfsphDeterminism, EvaporationIsTheSameOnOneAndTwoThreads) {
  // Particles erased at the end of a step: the next step builds lists and factors again first.
  const std::map<std::string, std::string> hot = {{"air.temperature", "90"},
                                                  {"model.evaporation_temperature", "20.3"},
                                                  {"model.heat_time_scale", "30"}};
  const std::vector<double> one = state_after(1, 100, hot);
  EXPECT_EQ(one, state_after(2, 100, hot));
  EXPECT_LT(one.size(), state_after(1, 100, {}).size());  // and particles did evaporate
  // The state after the flow time t stands for heat_time_scale x t of the paper's heat.
  const double time = one[one.size() - 4], physical = one[one.size() - 3];
  EXPECT_GT(time, 0.0);
  EXPECT_NEAR(physical, 30.0 * time, 1e-12 * physical) << "flow time " << time;  // summed per step
}

}  // namespace
}  // namespace droplet
