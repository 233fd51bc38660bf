// Mass bookkeeping of evaporation by diffusion (engine/evaporation.h): what leaves the
// particles is what their fluxes take, removed particles hand on all they hold, and heat and
// momentum mix by mass.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/evaporation.h"
#include "engine/neighbour_grid.h"

namespace droplet {
namespace {

constexpr double kDx = 1e-4;                        // m
constexpr double kMass = 1000.0 * kDx * kDx * kDx;  // kg, seeded

struct Block {
  Particles p;
  CubicSplineKernel kernel{1.3 * kDx};
  NeighbourLists nl;
  void lists() { NeighbourGrid().build(p.position, kernel.support(), nl); }
};

// A 6 x 6 x 6 lattice block with random temperatures, velocities and fluxes.
Block random_block(unsigned seed) {
  Block b;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> t(15.0, 30.0), v(-0.01, 0.01), flux(0.0, 2e-9);
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 6; ++y)
      for (int x = 0; x < 6; ++x) {
        b.p.add(kDx * Vec3(x, y, z), Vec3(v(rng), v(rng), v(rng)), t(rng), kMass);
        b.p.vapour_flux.back() = flux(rng);
        b.p.air_heat.back() = 1e-3 * flux(rng) / 2e-9;
      }
  b.lists();
  return b;
}

double total_mass(const Particles& p) {
  double m = 0.0;
  for (double x : p.mass) m += x;
  return m;
}

TEST(MassLoss, IsTheFluxTimesTheStepButNeverMoreThanTheParticleHolds) {
  Particles p;
  p.add(Vec3::Zero(), Vec3::Zero(), 20.0, kMass);
  p.add(Vec3(1, 0, 0), Vec3::Zero(), 20.0, kMass);
  p.add(Vec3(2, 0, 0), Vec3::Zero(), 20.0, kMass);
  p.vapour_flux = {1e-9, 1.0, -1e-9};  // kg/s: small, more than the particle holds, condensing
  std::vector<double> loss;
  mass_loss(p, 0.01, loss);
  EXPECT_DOUBLE_EQ(loss[0], 1e-11);
  EXPECT_EQ(loss[1], kMass);
  EXPECT_DOUBLE_EQ(loss[2], -1e-11);
}

// Many steps of random fluxes: the mass that stays plus what evaporated plus what was orphaned
// is the mass at the start, to rounding; the removed particles' heat (m T) and momentum (m v)
// are where their mass went; the fluxes and air heat are kept.
TEST(MassLoss, RemovedParticlesHandOnAllTheyHold) {
  Block b = random_block(7);
  const double start = total_mass(b.p);
  double evaporated = 0.0, orphaned = 0.0, passed = 0.0;
  std::size_t removed = 0;
  std::vector<double> loss;
  std::vector<std::uint8_t> flags;
  for (int step = 0; step < 400 && b.p.size() > 0; ++step) {
    mass_loss(b.p, 0.005, loss);
    double heat_before = 0.0, flux_before = 0.0, air_before = 0.0;
    Vec3 momentum_before = Vec3::Zero();
    for (std::size_t i = 0; i < b.p.size(); ++i) {
      const double staying = b.p.mass[i] - loss[i];
      heat_before += staying * b.p.temperature[i];
      momentum_before += staying * b.p.velocity[i];
      flux_before += b.p.vapour_flux[i];
      air_before += b.p.air_heat[i];
    }
    const std::size_t before = b.p.size();
    const MassExchange e = apply_mass_loss(loss, 0.5 * kMass, b.kernel, b.nl, b.p, flags);
    evaporated += e.evaporated, orphaned += e.orphaned, passed += e.passed_on, removed += e.removed;
    ASSERT_EQ(b.p.size(), before - e.removed);
    double heat = 0.0, flux = 0.0, air = 0.0;
    Vec3 momentum = Vec3::Zero();
    for (std::size_t i = 0; i < b.p.size(); ++i) {
      EXPECT_GE(b.p.mass[i], 0.5 * kMass);
      heat += b.p.mass[i] * b.p.temperature[i];
      momentum += b.p.mass[i] * b.p.velocity[i];
      flux += b.p.vapour_flux[i];
      air += b.p.air_heat[i];
    }
    if (e.orphaned == 0.0) {  // an orphan takes its heat, momentum and flux with it
      EXPECT_NEAR(heat, heat_before, 1e-13 * heat_before);
      EXPECT_NEAR((momentum - momentum_before).norm(), 0.0, 1e-13 * start);
      EXPECT_NEAR(flux, flux_before, 1e-13 * flux_before);
      EXPECT_NEAR(air, air_before, 1e-13 * air_before);
    }
    if (e.removed > 0) b.lists();
  }
  EXPECT_GT(removed, 100u);  // the test went through many removals
  EXPECT_GT(passed, 0.0);
  EXPECT_NEAR(total_mass(b.p) + evaporated + orphaned, start, 1e-14 * start);
}

TEST(MassLoss, ALoneParticleBelowTheLimitIsOrphaned) {
  Block b;
  b.p.add(Vec3::Zero(), Vec3::Zero(), 20.0, 0.3 * kMass);
  b.p.add(Vec3(0.1, 0, 0), Vec3::Zero(), 20.0, kMass);  // far away: no neighbour of the first
  b.lists();
  std::vector<double> loss(2, 0.0);
  std::vector<std::uint8_t> flags;
  const MassExchange e = apply_mass_loss(loss, 0.5 * kMass, b.kernel, b.nl, b.p, flags);
  EXPECT_EQ(e.removed, 1u);
  EXPECT_EQ(e.orphaned, 0.3 * kMass);
  EXPECT_EQ(e.passed_on, 0.0);
  ASSERT_EQ(b.p.size(), 1u);
  EXPECT_EQ(b.p.mass[0], kMass);
}

// Two removed neighbours pass their mass to the ones that stay, never to each other.
TEST(MassLoss, RemovedParticlesDoNotReceive) {
  Block b;
  for (int x = 0; x < 4; ++x)
    b.p.add(kDx * Vec3(x, 0, 0), Vec3::Zero(), 20.0, x < 2 ? 0.4 * kMass : kMass);
  b.lists();
  std::vector<double> loss(4, 0.0);
  std::vector<std::uint8_t> flags;
  const MassExchange e = apply_mass_loss(loss, 0.5 * kMass, b.kernel, b.nl, b.p, flags);
  EXPECT_EQ(e.removed, 2u);
  ASSERT_EQ(b.p.size(), 2u);
  EXPECT_NEAR(b.p.mass[0] + b.p.mass[1], 2.8 * kMass, 1e-15 * kMass);
}

}  // namespace
}  // namespace droplet
