// Heat transfer and evaporation (Hirayama et al. eqs. 4-7) against exact solutions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/hirayama_heat.h"
#include "engine/neighbour_grid.h"

namespace droplet {
namespace {

constexpr double kAnyMass = 1e-9;  // kg, a particle's mass where nothing here depends on it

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
  f.p.add(Vec3::Zero(), Vec3::Zero(), 10.0, kAnyMass);
  f.p.in_contact[0] = 1;
  f.p.set_wall_surface(0, 0);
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
  f.p.add(Vec3::Zero(), Vec3::Zero(), 20.0, kAnyMass);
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
      for (int z = 0; z < 6; ++z) f.p.add(Vec3(x, y, z), Vec3::Zero(), 25.0, kAnyMass);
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
  f.p.add(Vec3(0, 0, 0), Vec3::Zero(), 10.0, kAnyMass);
  f.p.add(Vec3(1, 0, 0), Vec3::Zero(), 50.0, kAnyMass);
  f.p.add(Vec3(2, 0, 0), Vec3::Zero(), 30.0, kAnyMass);
  f.connect(1.5);  // a chain 0 - 1 - 2
  HeatParams params;
  params.conductivity_k = 0.5;
  params.air_temperature = 30.0;
  // Switch the air off by making every particle count as fully surrounded.
  for (std::size_t i = 0; i < f.p.size(); ++i) f.p.set_wall_neighbours(i, kThreshold);
  const double dt = 0.1;
  f.step(params, dt);
  // Paper's Step 4: the colder particles gain (k/N_i) * (t_j - t_i) dt; the warmest gains nothing.
  EXPECT_DOUBLE_EQ(f.p.temperature[0], 10.0 + 0.5 / 1 * 40.0 * dt);
  EXPECT_DOUBLE_EQ(f.p.temperature[1], 50.0);
  EXPECT_DOUBLE_EQ(f.p.temperature[2], 30.0 + 0.5 / 1 * 20.0 * dt);
}

TEST(HirayamaHeat, SymmetricRuleConservesHeatBetweenParticles) {
  HeatFixture f;
  for (int i = 0; i < 40; ++i)
    f.p.add(Vec3(i % 4, (i / 4) % 4, i / 16), Vec3::Zero(), 10.0 + i, kAnyMass);
  f.connect(1.8);
  HeatParams params;
  params.neighbour_rule = NeighbourHeatRule::symmetric;
  params.conductivity_k = 0.6;
  for (std::size_t i = 0; i < f.p.size(); ++i) f.p.set_wall_neighbours(i, kThreshold);  // no air
  double before = 0, after = 0;
  for (double t : f.p.temperature) before += t;
  const HeatFlow flow = f.step(params, 0.1);
  for (double t : f.p.temperature) after += t;
  EXPECT_NEAR(after, before, 1e-12 * before);
  EXPECT_NEAR(flow.between_particles, 0.0, 1e-12 * before);
}

TEST(HirayamaHeat, AirHeatsOnlyExposedParticles) {
  HeatFixture f;
  f.p.add(Vec3::Zero(), Vec3::Zero(), 20.0, kAnyMass);
  f.p.add(Vec3(1, 0, 0), Vec3::Zero(), 20.0, kAnyMass);
  f.connect(1.5);
  f.p.set_wall_neighbours(1, kThreshold);  // particle 1 is buried in the solid's share
  HeatParams params;
  params.air_temperature = 30.0;
  f.step(params, 0.1);
  EXPECT_GT(f.p.temperature[0], 20.0);
  EXPECT_EQ(f.p.temperature[1], 20.0);
}

// Eq. 4 at the threshold (the issue-21 boundary): exposed iff N_i + n_wall < N, so a particle
// at exactly N gets no air heat; just below, Q_ia = k / (N_i + n_wall) (t_a - t_i) s dt, the
// area factor counting the wall share too (docs/model.md, section 5).
TEST(HirayamaHeat, AirHeatIsZeroAtExactlyNAndKOverNaBelow) {
  HeatFixture f;
  f.p.add(Vec3::Zero(), Vec3::Zero(), 20.0, kAnyMass);    // alone: N_i = 0
  f.p.add(Vec3(10, 0, 0), Vec3::Zero(), 20.0, kAnyMass);  // a pair: N_i = 1 each
  f.p.add(Vec3(11, 0, 0), Vec3::Zero(), 20.0, kAnyMass);
  f.connect(1.5);
  // N_a = 60, 60, 59.5
  const double wall_neighbours[] = {kThreshold, kThreshold - 1.0, kThreshold - 1.5};
  for (std::size_t i = 0; i < 3; ++i) f.p.set_wall_neighbours(i, wall_neighbours[i]);
  HeatParams params;
  params.air_temperature = 35.0;
  params.heat_time_scale = 3.0;
  const double dt = 0.01, sdt = params.heat_time_scale * dt, k = params.conductivity_k;
  const HeatFlow flow = f.step(params, dt);
  EXPECT_EQ(f.p.temperature[0], 20.0);
  EXPECT_EQ(f.p.temperature[1], 20.0);
  const double q_air = k / (kThreshold - 0.5) * (35.0 - 20.0) * sdt;
  EXPECT_NEAR(f.p.temperature[2], 20.0 + q_air, 1e-14 * 20.0);
  EXPECT_NEAR(flow.from_air, q_air, 1e-15);
  EXPECT_EQ(flow.between_particles, 0.0);  // equal temperatures
}

// Eq. 5: only a particle in contact gets Q_is = l (t_s - t_i) s dt; one that merely has a surface
// within the kernel's reach (wall_surface set, in_contact 0) gets nothing.
TEST(HirayamaHeat, SolidHeatsOnlyParticlesInContactWithTheHeatTimeScale) {
  HeatFixture f;
  f.p.add(Vec3::Zero(), Vec3::Zero(), 10.0, kAnyMass);
  f.p.add(Vec3(10, 0, 0), Vec3::Zero(), 10.0, kAnyMass);
  f.connect(1.0);
  for (int i = 0; i < 2; ++i)
    f.p.set_wall_surface(i, 0), f.p.set_wall_neighbours(i, kThreshold);  // no air
  f.p.in_contact[1] = 1;
  f.surfaces[0].temperature = 70.0;
  f.surfaces[0].conductivity_l = 0.2;
  HeatParams params;
  params.heat_time_scale = 4.0;
  const double dt = 0.02;
  const HeatFlow flow = f.step(params, dt);
  EXPECT_EQ(f.p.temperature[0], 10.0);
  const double q_solid = 0.2 * (70.0 - 10.0) * 4.0 * dt;
  EXPECT_NEAR(f.p.temperature[1], 10.0 + q_solid, 1e-14 * 10.0);
  EXPECT_NEAR(flow.from_solid, q_solid, 1e-15);
  EXPECT_EQ(flow.from_air, 0.0);
}

// Heat bookkeeping (eq. 7, Step 5): each particle's change is Q_ia + Q_is + Q_ij, each computed
// here from the equations of docs/model.md section 5, and the three totals HeatFlow returns are
// the sums of those terms, for both neighbour rules. The symmetric rule's Q_ij sum to zero.
TEST(HirayamaHeat, EachParticleGainsItsThreeTermsAndTheTotalsAreTheirSums) {
  for (auto rule : {NeighbourHeatRule::paper_one_sided, NeighbourHeatRule::symmetric}) {
    HeatFixture f;
    for (int i = 0; i < 64; ++i)
      f.p.add(Vec3(i % 4, (i / 4) % 4, i / 16), Vec3::Zero(), 10.0 + std::fmod(7.3 * i, 23.0),
              kAnyMass);
    f.connect(1.8);
    f.surfaces[0].temperature = 50.0;
    f.surfaces[0].conductivity_l = 0.15;
    for (std::size_t i = 0; i < f.p.size(); ++i) {
      if (f.p.position[i].z() == 0) f.p.in_contact[i] = 1, f.p.set_wall_surface(i, 0);
      f.p.set_wall_neighbours(i, (i % 3 == 0) ? 55.0 : 12.5);  // some exposed, some not
    }
    HeatParams params;
    params.neighbour_rule = rule;
    params.air_temperature = 40.0;
    params.heat_time_scale = 2.0;
    const double dt = 0.05, sdt = params.heat_time_scale * dt, k = params.conductivity_k;
    const std::vector<double> before = f.p.temperature;
    const HeatFlow flow = f.step(params, dt);
    HeatFlow want;
    int exposed = 0;
    for (std::size_t i = 0; i < f.p.size(); ++i) {
      const double ti = before[i];
      const int n = f.p.neighbour_count[i];
      const double n_air = n + f.p.wall_neighbours(i);
      const double q_air = n_air < kThreshold ? k / std::max(n_air, 1.0) * (40.0 - ti) * sdt : 0.0;
      exposed += n_air < kThreshold;
      const double q_solid = f.p.in_contact[i] ? 0.15 * (50.0 - ti) * sdt : 0.0;
      double sum = 0.0;
      for (std::uint32_t j : f.nl.of(i)) {
        sum += rule == NeighbourHeatRule::symmetric
                   ? 2.0 * (before[j] - ti) / (n + f.p.neighbour_count[j])
                   : std::max(before[j] - ti, 0.0) / n;
      }
      const double q_between = k * sum * sdt;
      EXPECT_NEAR(f.p.temperature[i] - ti, q_air + q_solid + q_between, 1e-12) << "particle " << i;
      want.from_air += q_air;
      want.from_solid += q_solid;
      want.between_particles += q_between;
    }
    ASSERT_GT(exposed, 5);
    ASSERT_GT(want.from_solid, 1.0);
    EXPECT_NEAR(flow.from_air, want.from_air, 1e-10);
    EXPECT_NEAR(flow.from_solid, want.from_solid, 1e-10);
    EXPECT_NEAR(flow.between_particles, want.between_particles, 1e-10);
    if (rule == NeighbourHeatRule::symmetric) {
      EXPECT_NEAR(flow.between_particles, 0.0, 1e-10);
    } else {
      EXPECT_GT(flow.between_particles, 1.0);  // the paper's rule creates heat between particles
    }
  }
}

TEST(HirayamaHeat, EvaporationMarksParticlesAtTheThreshold) {
  Particles p;
  p.add(Vec3::Zero(), Vec3::Zero(), 28.9, kAnyMass);
  p.add(Vec3::Zero(), Vec3::Zero(), 29.0, kAnyMass);
  p.add(Vec3::Zero(), Vec3::Zero(), 35.0, kAnyMass);
  HeatParams params;
  params.evaporation_temperature = 29.0;
  std::vector<std::uint8_t> flags;
  EXPECT_EQ(mark_evaporated(params, p, flags), 2u);
  EXPECT_EQ(flags, (std::vector<std::uint8_t>{0, 1, 1}));
}

}  // namespace
}  // namespace droplet
