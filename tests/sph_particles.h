// What the tests of the SPH passes share (tests/test_sph.cpp, tests/test_dfsph.cpp): a jittered,
// moving ball of particles with a wall under it, a bit-for-bit comparison, and the instruction
// sets this CPU runs.
#pragma once

#include <cstring>
#include <random>
#include <vector>

#include "engine/particles.h"
#include "engine/sph.h"

namespace droplet::sph_test {

// A ball of radius 6 dx on the seeding lattice, jittered by up to 0.2 dx, moving at random (up
// to 0.05 m/s a component), each particle of mass `mass`: bulk and surface particles, lists of
// every length modulo the lane count, and the particles below z = -5 dx near a wall at z = -7 dx
// (surface 0, normal +z). `seed` picks the jitter and the velocities.
inline Particles moving_ball(const Model& model, double mass, unsigned seed) {
  const double dx = model.fluid.particle_spacing;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.2 * dx, 0.2 * dx), speed(-0.05, 0.05);
  Particles p;
  for (int z = -6; z <= 6; ++z)
    for (int y = -6; y <= 6; ++y)
      for (int x = -6; x <= 6; ++x)
        if (x * x + y * y + z * z <= 36)
          p.add(Vec3(x * dx + jitter(rng), y * dx + jitter(rng), z * dx + jitter(rng)),
                Vec3(speed(rng), speed(rng), speed(rng)), 20.0, mass);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.position[i].z() < -5 * dx) {
      p.set_wall_surface(i, 0);
      p.set_wall_distance(i, p.position[i].z() + 7 * dx);
      p.set_wall_normal(i, Vec3::UnitZ());
    }
  }
  return p;
}

inline bool same_bits(const void* a, const void* b, std::size_t bytes) {
  return std::memcmp(a, b, bytes) == 0;
}

// Every instruction set this CPU runs: each must follow the equations on its own.
inline std::vector<PairCode> pair_codes() {
  std::vector<PairCode> codes{PairCode::baseline};
  if (__builtin_cpu_supports("avx2")) codes.push_back(PairCode::avx2);
  return codes;
}

}  // namespace droplet::sph_test
