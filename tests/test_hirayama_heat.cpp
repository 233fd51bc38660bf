// Heat transfer and evaporation (Hirayama et al. eqs. 4-7) against exact solutions.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/hirayama_heat.h"
#include "engine/neighbour_grid.h"

namespace droplet {
namespace {

constexpr int kThreshold = 60;

struct HeatFixture {
  Particles p;
  NeighbourLists nl;
  std::vector<double> scratch;
  std::vector<SurfaceMaterial> surfaces{SurfaceMaterial{}};

  // Neighbours within `radius`; neighbour_count follows the lists.
  void connect(double radius) {
    brute_force_neighbours(p.position, radius, nl);
    for (std::size_t i = 0; i < p.size(); ++i) p.neighbour_count[i] = static_cast<int>(nl.count(i));
  }
  HeatFlow step(const HeatParams& params, double dt) {
    return apply_hirayama_heat(params, surfaces, kThreshold, nl, dt, p, scratch);
  }
};

TEST(HirayamaHeat, ParticleOnSolidFollowsTheExactGeometricLaw) {
  HeatFixture f;
  f.p.add(Vec3::Zero(), Vec3::Zero(), 10.0);
  f.p.in_contact[0] = 1;
  f.p.wall_surface[0] = 0;
  f.surfaces[0].temperature = 80.0;
  f.surfaces[0].conductivity_l = 0.3;
  f.connect(1.0);
  HeatParams params;
  params.conductivity_k = 0.0;  // air exchange off
  const double dt = 0.01, t0 = 10.0, ts = 80.0, l = 0.3;
  for (int n = 1; n <= 500; ++n) {
    f.step(params, dt);
    const double exact = ts + (t0 - ts) * std::pow(1.0 - l * dt, n);
    ASSERT_NEAR(f.p.temperature[0], exact, 1e-12 * std::abs(ts)) << "step " << n;
  }
}

TEST(HirayamaHeat, LoneParticleDividesByNothing) {
  HeatFixture f;
  f.p.add(Vec3::Zero(), Vec3::Zero(), 20.0);
  f.connect(1.0);
  ASSERT_EQ(f.p.neighbour_count[0], 0);
  HeatParams params;
  params.air_temperature = 40.0;
  const double dt = 0.01;
  f.step(params, dt);
  EXPECT_TRUE(std::isfinite(f.p.temperature[0]));
  // N_i = 0 counts as one: Q_ia = k (t_a - t_i) dt, and no neighbour term.
  EXPECT_DOUBLE_EQ(f.p.temperature[0], 20.0 + params.conductivity_k * 20.0 * dt);
}

TEST(HirayamaHeat, UniformDropGainsNothingFromNeighbours) {
  HeatFixture f;
  for (int x = 0; x < 6; ++x)
    for (int y = 0; y < 6; ++y)
      for (int z = 0; z < 6; ++z) f.p.add(Vec3(x, y, z), Vec3::Zero(), 25.0);
  f.connect(2.6);
  for (auto rule : {NeighbourHeatRule::paper_one_sided, NeighbourHeatRule::symmetric}) {
    HeatParams params;
    params.air_temperature = 25.0;  // no air exchange either: every Q is zero
    params.neighbour_rule = rule;
    const HeatFlow flow = f.step(params, 0.05);
    EXPECT_EQ(flow.between_particles, 0.0);
    for (double t : f.p.temperature) EXPECT_EQ(t, 25.0);
  }
}

TEST(HirayamaHeat, HeatFlowsOnlyFromWarmerToColder) {
  HeatFixture f;
  f.p.add(Vec3(0, 0, 0), Vec3::Zero(), 10.0);
  f.p.add(Vec3(1, 0, 0), Vec3::Zero(), 50.0);
  f.p.add(Vec3(2, 0, 0), Vec3::Zero(), 30.0);
  f.connect(1.5);  // a chain 0 - 1 - 2
  HeatParams params;
  params.conductivity_k = 0.5;
  params.air_temperature = 30.0;
  // Switch the air off by making every particle count as fully surrounded.
  for (double& w : f.p.wall_neighbours) w = kThreshold;
  const double dt = 0.1;
  f.step(params, dt);
  // Paper's Step 4: the colder particles gain (k/N_i) * (t_j - t_i) dt; the warmest gains nothing.
  EXPECT_DOUBLE_EQ(f.p.temperature[0], 10.0 + 0.5 / 1 * 40.0 * dt);
  EXPECT_DOUBLE_EQ(f.p.temperature[1], 50.0);
  EXPECT_DOUBLE_EQ(f.p.temperature[2], 30.0 + 0.5 / 1 * 20.0 * dt);
}

TEST(HirayamaHeat, SymmetricRuleConservesHeatBetweenParticles) {
  HeatFixture f;
  for (int i = 0; i < 40; ++i) f.p.add(Vec3(i % 4, (i / 4) % 4, i / 16), Vec3::Zero(), 10.0 + i);
  f.connect(1.8);
  HeatParams params;
  params.neighbour_rule = NeighbourHeatRule::symmetric;
  params.conductivity_k = 0.6;
  for (double& w : f.p.wall_neighbours) w = kThreshold;  // no air
  double before = 0, after = 0;
  for (double t : f.p.temperature) before += t;
  const HeatFlow flow = f.step(params, 0.1);
  for (double t : f.p.temperature) after += t;
  EXPECT_NEAR(after, before, 1e-12 * before);
  EXPECT_NEAR(flow.between_particles, 0.0, 1e-12 * before);
}

TEST(HirayamaHeat, AirHeatsOnlyExposedParticles) {
  HeatFixture f;
  f.p.add(Vec3::Zero(), Vec3::Zero(), 20.0);
  f.p.add(Vec3(1, 0, 0), Vec3::Zero(), 20.0);
  f.connect(1.5);
  f.p.wall_neighbours[1] = kThreshold;  // particle 1 is buried in the solid's share
  HeatParams params;
  params.air_temperature = 30.0;
  f.step(params, 0.1);
  EXPECT_GT(f.p.temperature[0], 20.0);
  EXPECT_EQ(f.p.temperature[1], 20.0);
}

TEST(HirayamaHeat, EvaporationMarksParticlesAtTheThreshold) {
  Particles p;
  p.add(Vec3::Zero(), Vec3::Zero(), 28.9);
  p.add(Vec3::Zero(), Vec3::Zero(), 29.0);
  p.add(Vec3::Zero(), Vec3::Zero(), 35.0);
  HeatParams params;
  params.evaporation_temperature = 29.0;
  std::vector<std::uint8_t> flags;
  EXPECT_EQ(mark_evaporated(params, p, flags), 2u);
  EXPECT_EQ(flags, (std::vector<std::uint8_t>{0, 1, 1}));
}

}  // namespace
}  // namespace droplet
