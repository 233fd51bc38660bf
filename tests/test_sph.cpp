// The SPH density and force passes: the AVX2 code and the baseline x86-64 code give the same
// bits (engine/sph.cpp splits every pair sum into the same partial sums for any vector width).
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "engine/neighbour_grid.h"
#include "engine/sph.h"

namespace droplet {
namespace {

// A ball on the seeding lattice, jittered, moving at random: inside, surface and every list
// length modulo the lane count; a few particles near a wall.
Particles moving_ball(const Model& model) {
  const double dx = model.fluid.particle_spacing;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.2 * dx, 0.2 * dx), speed(-0.05, 0.05);
  Particles p;
  for (int z = -6; z <= 6; ++z)
    for (int y = -6; y <= 6; ++y)
      for (int x = -6; x <= 6; ++x)
        if (x * x + y * y + z * z <= 36)
          p.add(Vec3(x * dx + jitter(rng), y * dx + jitter(rng), z * dx + jitter(rng)),
                Vec3(speed(rng), speed(rng), speed(rng)), 20.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.position[i].z() < -5 * dx) {
      p.wall_surface[i] = 0;
      p.wall_distance[i] = p.position[i].z() + 7 * dx;
      p.wall_normal[i] = Vec3::UnitZ();
    }
  }
  return p;
}

bool same_bits(const void* a, const void* b, std::size_t bytes) { return std::memcmp(a, b, bytes) == 0; }

TEST(SphPasses, Avx2AndBaselineGiveTheSameBits) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2";
  Model model;
  const SphConstants k(model, 2.0e-3);
  Particles base = moving_ball(model);
  NeighbourLists nl;
  NeighbourGrid().build(base.position, k.kernel.support(), nl);
  Particles wide = base;
  const std::size_t n = base.size();

  compute_density(model, k, nl, base, PairCode::baseline);
  compute_density(model, k, nl, wide, PairCode::avx2);
  EXPECT_TRUE(same_bits(base.density.data(), wide.density.data(), n * sizeof(double)));
  EXPECT_TRUE(same_bits(base.pressure.data(), wide.pressure.data(), n * sizeof(double)));
  // The test must reach pressures and every list length modulo 4 (the padded blocks).
  double highest = 0.0;
  for (double pressure : base.pressure) highest = std::max(highest, pressure);
  EXPECT_GT(highest, 0.0);
  int lengths[4] = {};
  for (std::size_t i = 0; i < n; ++i) ++lengths[nl.count(i) % 4];
  for (int r = 0; r < 4; ++r) EXPECT_GT(lengths[r], 0) << "no list of length " << r << " mod 4";

  const std::vector<Vec3> net{Vec3::Zero()};
  std::vector<double> scratch;
  compute_fluid_forces(model, k, nl, net, base, 1.0, scratch, PairCode::baseline);
  compute_fluid_forces(model, k, nl, net, wide, 1.0, scratch, PairCode::avx2);
  EXPECT_TRUE(same_bits(base.acceleration.data(), wide.acceleration.data(), n * sizeof(Vec3)));
  // And the pressure forces are not all zero (a sum of zeros would be the same bits too).
  double largest = 0.0;
  for (std::size_t i = 0; i < n; ++i) largest = std::max(largest, (base.acceleration[i] - model.fluid.gravity).norm());
  EXPECT_GT(largest, 1.0);  // m/s^2
}

}  // namespace
}  // namespace droplet
