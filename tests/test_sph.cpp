// The SPH density and force passes against the equations of docs/model.md section 1 (one
// particle, one pair, momentum), their physics on lattices and random clouds (the interior
// density is rho0 times the kernel's lattice sum, a uniform pressure and a linear velocity field
// push no interior particle, momentum and angular momentum are conserved), the automatic sound
// speed, and the AVX2 code against the baseline x86-64 code: the same bits (engine/sph.cpp
// splits every pair sum into the same partial sums for any vector width).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "engine/neighbour_grid.h"
#include "engine/sph.h"
#include "tests/sph_particles.h"

namespace droplet {
namespace {

using sph_test::pair_codes;
using sph_test::same_bits;

// The ball of tests/sph_particles.h, of the seeded mass.
Particles moving_ball(const Model& model) {
  return sph_test::moving_ball(model, lattice_particle_mass(model.fluid), 3);
}

TEST(SphPasses, Avx2AndBaselineGiveTheSameBits) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2";
  Model model;
  const SphConstants k(model, 2.0e-3);
  Particles base = moving_ball(model);
  NeighbourLists nl;
  NeighbourGrid().build(base.position, k.kernel.support(), nl);
  Particles wide = base;
  const std::size_t n = base.size();

  std::vector<double> scratch;
  compute_density(model, k, nl, base, scratch, PairCode::baseline);
  compute_density(model, k, nl, wide, scratch, PairCode::avx2);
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
  compute_fluid_forces(model, k, nl, net, base, 1.0, scratch, PairCode::baseline);
  compute_fluid_forces(model, k, nl, net, wide, 1.0, scratch, PairCode::avx2);
  EXPECT_TRUE(same_bits(base.acceleration.data(), wide.acceleration.data(), n * sizeof(Vec3)));
  // And the pressure forces are not all zero (a sum of zeros would be the same bits too).
  double largest = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    largest = std::max(largest, (base.acceleration[i] - model.fluid.gravity).norm());
  EXPECT_GT(largest, 1.0);  // m/s^2
}

// The constants of docs/model.md: N = round(0.75 x the full-lattice count), contact within dx,
// push-out to dx/2, m = rho0 dx^3, B = rho0 c0^2 / gamma.
TEST(SphConstants, ThresholdContactDistancesMassAndStiffness) {
  Model model;
  model.fluid.sound_speed = 3.0;
  const double dx = model.fluid.particle_spacing;
  const SphConstants k(model, 2e-3);
  EXPECT_EQ(k.neighbour_threshold, 60);  // 0.75 x 80
  EXPECT_EQ(k.contact_distance, dx);
  EXPECT_EQ(k.contact_radius, 0.5 * dx);
  EXPECT_DOUBLE_EQ(k.particle_mass, 1000.0 * dx * dx * dx);
  EXPECT_DOUBLE_EQ(k.tait_stiffness, 1000.0 * 3.0 * 3.0 / 7.0);
  model.fluid.smoothing_ratio = 1.0;
  EXPECT_EQ(SphConstants(model, 2e-3).neighbour_threshold, 20);  // round(0.75 x 26 = 19.5)
  model.tension.neighbour_threshold = 45;                        // set by the scene: used as it is
  EXPECT_EQ(SphConstants(model, 2e-3).neighbour_threshold, 45);
}

// One particle with no neighbours: rho = m W(0), plus rho0 Phi(d) and the cap's lattice sites
// n_wall = pi depth^2 (3 (2h) - depth) / 3 / dx^3 near a wall; below rho0 the pressure is
// clamped to 0, and with p = 0 its acceleration is gravity plus (F - Fbar) / m.
TEST(SphSingleParticle, DensityIsTheSelfTermPlusTheWallShareAndPressureIsClampedAtZero) {
  Model model;
  const double dx = model.fluid.particle_spacing;
  const SphConstants k(model, 2e-3);
  for (PairCode code : pair_codes()) {
    Particles p;
    p.add(Vec3::Zero(), Vec3(0.1, 0, 0), 20.0, k.particle_mass);
    p.add(Vec3(1, 0, 0), Vec3::Zero(), 20.0, k.particle_mass);  // far away, near a wall
    p.set_wall_surface(1, 0);
    p.set_wall_distance(1, 0.7 * dx);
    p.set_wall_normal(1, Vec3::UnitZ());
    NeighbourLists nl;
    NeighbourGrid().build(p.position, k.kernel.support(), nl);
    std::vector<double> density_scratch;
    compute_density(model, k, nl, p, density_scratch, code);
    const double self = k.particle_mass * k.kernel.value(0.0);
    EXPECT_DOUBLE_EQ(p.density[0], self);
    EXPECT_DOUBLE_EQ(p.density[1], self + 1000.0 * k.wall.density_fraction(0.7 * dx));
    const double two_h = k.kernel.support(), depth = two_h - 0.7 * dx;
    EXPECT_NEAR(p.wall_neighbours(1),
                std::numbers::pi * depth * depth * (3 * two_h - depth) / 3 / (dx * dx * dx), 1e-12);
    EXPECT_EQ(p.wall_neighbours(0), 0.0);
    EXPECT_EQ(p.neighbour_count[0], 0);
    ASSERT_LT(p.density[1], 1000.0);
    EXPECT_EQ(p.pressure[0], 0.0);  // rho < rho0: clamped
    EXPECT_EQ(p.pressure[1], 0.0);

    const Vec3 force(2e-6, -1e-6, 3e-6), net(0.5e-6, 0.5e-6, 0.0);
    p.tension[0] = force;
    p.drop_label = {0, 1};
    const std::vector<Vec3> net_tension{net, Vec3::Zero()};
    std::vector<double> scratch;
    compute_fluid_forces(model, k, nl, net_tension, p, 1.0, scratch, code);
    const Vec3 want = model.fluid.gravity + (force - net) / k.particle_mass;
    EXPECT_NEAR((p.acceleration[0] - want).norm(), 0.0, 1e-12 * want.norm());
    EXPECT_EQ(p.acceleration[1], model.fluid.gravity);  // no pressure: no wall push either
  }
}

// The Tait equation on a compressed cluster: the centre's density is the kernel sum over its
// neighbours, computed here, and p = B ((rho / rho0)^7 - 1) with std::pow.
TEST(SphSingleParticle, CompressedParticleHasTheTaitPressure) {
  Model model;
  model.fluid.sound_speed = 2.5;
  const double dx = model.fluid.particle_spacing;
  const SphConstants k(model, 2e-3);
  for (PairCode code : pair_codes()) {
    Particles p;
    for (int z = -3; z <= 3; ++z)
      for (int y = -3; y <= 3; ++y)
        for (int x = -3; x <= 3; ++x)
          p.add(0.93 * dx * Vec3(x, y, z), Vec3::Zero(), 20.0, k.particle_mass);
    NeighbourLists nl;
    NeighbourGrid().build(p.position, k.kernel.support(), nl);
    std::vector<double> density_scratch;
    compute_density(model, k, nl, p, density_scratch, code);
    const std::size_t centre = p.size() / 2;
    ASSERT_EQ(p.position[centre], Vec3::Zero());
    double w = k.kernel.value(0.0);
    for (const Vec3& x : p.position)
      if (x.norm() > 0) w += k.kernel.value(x.norm());
    const double rho = k.particle_mass * w;
    EXPECT_NEAR(p.density[centre], rho, 1e-12 * rho);
    ASSERT_GT(rho, 1100.0);
    const double tait = 1000.0 * 2.5 * 2.5 / 7.0 * (std::pow(rho / 1000.0, 7.0) - 1.0);
    EXPECT_NEAR(p.pressure[centre], tait, 1e-11 * tait);
  }
}

// Two particles, every term of the momentum equation written out (docs/model.md section 1):
// pressure, Monaghan's viscosity on an approaching pair only, Morris's laminar term; the pair
// exchanges equal and opposite forces, so m a_0 + m a_1 = 2 m g.
TEST(SphPair, AccelerationIsTheMomentumEquationAndEqualAndOpposite) {
  Model model;
  model.fluid.sound_speed = 2.0;
  const SphConstants k(model, 2e-3);
  const double h = k.kernel.h(), m = k.particle_mass, nu = model.fluid.kinematic_viscosity;
  const double alpha = model.fluid.viscosity_alpha, c0 = k.sound_speed, eta2 = 0.01 * h * h;
  for (PairCode code : pair_codes()) {
    for (double approach : {1.0, -1.0}) {  // approaching, then moving apart
      Particles p;
      const Vec3 x1(1.1 * h, 0.3 * h, -0.2 * h);
      p.add(Vec3::Zero(), approach * Vec3(0.3, 0.05, 0), 20.0, k.particle_mass);
      p.add(x1, approach * Vec3(-0.2, 0, 0.1), 20.0, k.particle_mass);
      NeighbourLists nl;
      NeighbourGrid().build(p.position, k.kernel.support(), nl);
      ASSERT_EQ(nl.count(0), 1u);
      p.density = {1010.0, 1060.0};
      p.pressure = {300.0, 900.0};
      std::vector<double> scratch;
      compute_fluid_forces(model, k, nl, std::vector<Vec3>{Vec3::Zero()}, p, 1.0, scratch, code);

      const Vec3 xij = p.position[0] - p.position[1], vij = p.velocity[0] - p.velocity[1];
      const double r = xij.norm(), rho_i = 1010.0, rho_j = 1060.0;
      const Vec3 grad = k.kernel.derivative(r) * xij / r;
      const double mu = h * vij.dot(xij) / (r * r + eta2);
      const double pi_ij = vij.dot(xij) < 0 ? -alpha * c0 * mu / (0.5 * (rho_i + rho_j)) : 0.0;
      ASSERT_EQ(pi_ij != 0.0, approach > 0);
      const Vec3 pressure = -m * (300.0 / (rho_i * rho_i) + 900.0 / (rho_j * rho_j) + pi_ij) * grad;
      const Vec3 laminar =
          m * nu * (rho_i + rho_j) / (rho_i * rho_j) * xij.dot(grad) / (r * r + eta2) * vij;
      const Vec3 want = model.fluid.gravity + pressure + laminar;
      EXPECT_NEAR((p.acceleration[0] - want).norm(), 0.0,
                  1e-12 * (pressure.norm() + laminar.norm()));
      // Repulsive: the pressure pushes particle 0 away from particle 1.
      EXPECT_LT(pressure.dot(p.position[1] - p.position[0]), 0.0);
      const Vec3 pair_sum = p.acceleration[0] + p.acceleration[1] - 2.0 * model.fluid.gravity;
      EXPECT_NEAR(pair_sum.norm(), 0.0, 1e-12 * pressure.norm());
    }
  }
}

// Momentum: without gravity, wall or tension every force is a pair force, equal and opposite,
// so the accelerations of a moving, jittered, compressed ball sum to zero (to round-off).
TEST(SphPasses, PairForcesConserveMomentum) {
  Model model;
  model.fluid.gravity = Vec3::Zero();
  const SphConstants k(model, 2.0e-3);
  for (PairCode code : pair_codes()) {
    Particles p = moving_ball(model);
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.position[i] *= 0.95;  // compressed: pressure everywhere
      p.set_wall_surface(i, -1);
    }
    NeighbourLists nl;
    NeighbourGrid().build(p.position, k.kernel.support(), nl);
    std::vector<double> density_scratch;
    compute_density(model, k, nl, p, density_scratch, code);
    std::vector<double> scratch;
    compute_fluid_forces(model, k, nl, std::vector<Vec3>{Vec3::Zero()}, p, 1.0, scratch, code);
    Vec3 total = Vec3::Zero();
    double scale = 0.0;
    for (const Vec3& a : p.acceleration) total += a, scale += a.norm();
    ASSERT_GT(scale / p.size(), 10.0);  // m/s^2: the forces are not all zero
    EXPECT_LT(total.norm(), 1e-12 * scale);
  }
}

// The acceleration of a particle alone at distance d from a wall of normal n (surface 0),
// moving at v, at density 1040 kg/m^3 and pressure 450 Pa: one force pass.
Vec3 lone_wall_particle_acceleration(const Model& model, const SphConstants& k, PairCode code,
                                     double d, const Vec3& n, const Vec3& v) {
  Particles p;
  p.add(Vec3::Zero(), v, 20.0, k.particle_mass);
  p.set_wall_surface(0, 0);
  p.set_wall_distance(0, d);
  p.set_wall_normal(0, n);
  p.density = {1040.0};
  p.pressure = {450.0};
  NeighbourLists nl;
  NeighbourGrid().build(p.position, k.kernel.support(), nl);
  std::vector<double> scratch;
  compute_fluid_forces(model, k, nl, std::vector<Vec3>{Vec3::Zero()}, p, 1.0, scratch, code);
  return p.acceleration[0];
}

// The wall continuum's push (docs/model.md section 2) on a particle alone by a wall:
// a = g + f (p / rho^2) rho0 G(d) n, f = 2 (mirror, the default) or 1 (consistent).
TEST(SphSingleParticle, WallPushIsTheMirrorOrTheConsistentTerm) {
  for (WallPressure form : {WallPressure::mirror, WallPressure::consistent}) {
    Model model;
    model.fluid.wall_pressure = form;
    const double dx = model.fluid.particle_spacing;
    const SphConstants k(model, 2e-3);
    for (PairCode code : pair_codes()) {
      const Vec3 n = Vec3(1, 2, 2) / 3.0;
      const Vec3 acceleration =
          lone_wall_particle_acceleration(model, k, code, 0.6 * dx, n, Vec3::Zero());
      const double factor = form == WallPressure::mirror ? 2.0 : 1.0;
      const Vec3 push =
          factor * 450.0 / (1040.0 * 1040.0) * 1000.0 * k.wall.density_gradient(0.6 * dx) * n;
      EXPECT_NEAR((acceleration - model.fluid.gravity - push).norm(), 0.0, 1e-12 * push.norm());
    }
  }
}

// The wall's viscous stress (fluid.wall_slip, docs/model.md section 2) on a particle alone by
// a wall, moving along it and towards it: a = g + push - nu (1 + rho0 / rho) K(d, b) v_t, its
// tangential part only; with `free` (the default) no tangential force at all.
TEST(SphSingleParticle, WallViscosityDampsTheTangentialVelocityOnly) {
  const Vec3 n = Vec3(1, 2, 2) / 3.0;
  const Vec3 v(0.03, -0.01, 0.02);
  const Vec3 tangential = v - v.dot(n) * n;
  for (WallSlip slip : {WallSlip::free, WallSlip::no_slip, WallSlip::navier}) {
    Model model;
    model.fluid.wall_slip = slip;
    model.fluid.wall_slip_length = 2e-4;
    model.fluid.kinematic_viscosity = 1e-4;
    const double dx = model.fluid.particle_spacing;
    const SphConstants k(model, 2e-3);
    for (PairCode code : pair_codes()) {
      for (double d : {0.6 * dx, 0.3 * dx}) {  // below dx / 2 it is taken at dx / 2
        const Vec3 acceleration = lone_wall_particle_acceleration(model, k, code, d, n, v);
        const Vec3 push = 2.0 * 450.0 / (1040.0 * 1040.0) * 1000.0 * k.wall.density_gradient(d) * n;
        const Vec3 a = acceleration - model.fluid.gravity - push;
        const double b = slip == WallSlip::navier ? 2e-4 : 0.0;
        const Vec3 expected =
            slip == WallSlip::free
                ? Vec3::Zero()
                : Vec3(-1e-4 * (1.0 + 1000.0 / 1040.0) *
                       k.wall.viscous_coefficient(std::max(d, 0.5 * dx), b) * tangential);
        EXPECT_NEAR((a - expected).norm(), 0.0, 1e-12 * (push.norm() + expected.norm()));
        EXPECT_NEAR(a.dot(n), 0.0, 1e-12 * push.norm());
        if (slip != WallSlip::free) {
          EXPECT_GT(expected.norm(), 0.1);  // m/s^2: a real damping
        }
      }
    }
  }
  // Navier's slip length weakens it: K(d, b) = (d K0 + K1) / (d + b).
  Model model;
  const SphConstants k(model, 2e-3);
  const double d = 0.5 * model.fluid.particle_spacing;
  EXPECT_NEAR(k.wall.viscous_coefficient(d, 3.0 * d), 0.25 * k.wall.viscous_coefficient(d, 0.0),
              1e-12 * k.wall.viscous_coefficient(d, 0.0));
}

// Masses between 0.3 and 1.2 of the seeded one, as evaporation leaves them.
void shrink_masses_at_random(const SphConstants& k, Particles& p) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> fraction(0.3, 1.2);
  for (double& m : p.mass) m = fraction(rng) * k.particle_mass;
}

TEST(SphPasses, Avx2AndBaselineGiveTheSameBitsWithUnequalMasses) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "this CPU has no AVX2";
  Model model;
  const SphConstants k(model, 2.0e-3);
  Particles base = moving_ball(model);
  shrink_masses_at_random(k, base);
  NeighbourLists nl;
  NeighbourGrid().build(base.position, k.kernel.support(), nl);
  Particles wide = base;
  const std::size_t n = base.size();
  std::vector<double> scratch;
  compute_density(model, k, nl, base, scratch, PairCode::baseline);
  compute_density(model, k, nl, wide, scratch, PairCode::avx2);
  EXPECT_TRUE(same_bits(base.density.data(), wide.density.data(), n * sizeof(double)));
  const std::vector<Vec3> net{Vec3::Zero()};
  compute_fluid_forces(model, k, nl, net, base, 1.0, scratch, PairCode::baseline);
  compute_fluid_forces(model, k, nl, net, wide, 1.0, scratch, PairCode::avx2);
  EXPECT_TRUE(same_bits(base.acceleration.data(), wide.acceleration.data(), n * sizeof(Vec3)));
}

// The passes skip the mass weights while every particle has the seeded mass. With one far
// particle of another mass they weigh every pair, and the ball, all of the seeded mass, must
// come out with the same bits as without it (1 * x = x).
TEST(SphPasses, WeighingBySeededMassesChangesNoBit) {
  Model model;
  const SphConstants k(model, 2.0e-3);
  Particles plain = moving_ball(model);
  Particles weighed = plain;
  weighed.add(Vec3(1.0, 0.0, 0.0), Vec3::Zero(), 20.0, 0.5 * k.particle_mass);  // 1 m away
  const std::size_t n = plain.size();
  for (PairCode code : {PairCode::baseline, pair_code()}) {
    Particles a = plain, b = weighed;
    NeighbourLists nl_a, nl_b;
    NeighbourGrid().build(a.position, k.kernel.support(), nl_a);
    NeighbourGrid().build(b.position, k.kernel.support(), nl_b);
    ASSERT_EQ(nl_b.count(n), 0u);
    std::vector<double> scratch;
    compute_density(model, k, nl_a, a, scratch, code);
    compute_density(model, k, nl_b, b, scratch, code);
    EXPECT_TRUE(same_bits(a.density.data(), b.density.data(), n * sizeof(double)));
    const std::vector<Vec3> net{Vec3::Zero()};
    compute_fluid_forces(model, k, nl_a, net, a, 1.0, scratch, code);
    compute_fluid_forces(model, k, nl_b, net, b, 1.0, scratch, code);
    EXPECT_TRUE(same_bits(a.acceleration.data(), b.acceleration.data(), n * sizeof(Vec3)));
  }
}

TEST(SphPasses, DensityIsTheSumOfEachNeighboursOwnMass) {
  Model model;
  const SphConstants k(model, 2.0e-3);
  Particles p = moving_ball(model);
  shrink_masses_at_random(k, p);
  NeighbourLists nl;
  NeighbourGrid().build(p.position, k.kernel.support(), nl);
  std::vector<double> scratch;
  compute_density(model, k, nl, p, scratch);
  for (std::size_t i = 0; i < p.size(); ++i) {
    double rho = p.mass[i] * k.kernel.value(0.0);
    for (std::uint32_t j : nl.of(i))
      rho += p.mass[j] * k.kernel.value((p.position[i] - p.position[j]).norm());
    if (p.wall_surface(i) >= 0 && p.wall_distance(i) < k.kernel.support())
      rho += model.fluid.rest_density * k.wall.density_fraction(p.wall_distance(i));
    ASSERT_NEAR(p.density[i], rho, 1e-12 * rho) << "particle " << i;
  }
}

// The pair terms are antisymmetric in i and j once weighted by m_i m_j, so the pressure and
// viscous forces of particles of unequal masses sum to zero (no gravity, wall or tension).
TEST(SphPasses, PairForcesConserveMomentumWithUnequalMasses) {
  Model model;
  model.fluid.gravity = Vec3::Zero();
  const SphConstants k(model, 2.0e-3);
  Particles p = moving_ball(model);
  for (std::size_t i = 0; i < p.size(); ++i) p.set_wall_surface(i, -1);
  shrink_masses_at_random(k, p);
  NeighbourLists nl;
  NeighbourGrid().build(p.position, k.kernel.support(), nl);
  std::vector<double> scratch;
  compute_density(model, k, nl, p, scratch);
  const std::vector<Vec3> net{Vec3::Zero()};
  compute_fluid_forces(model, k, nl, net, p, 1.0, scratch);
  Vec3 total = Vec3::Zero();
  double scale = 0.0;  // N, the sum of the magnitudes, for the rounding
  for (std::size_t i = 0; i < p.size(); ++i) {
    total += p.mass[i] * p.acceleration[i];
    scale += p.mass[i] * p.acceleration[i].norm();
  }
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(total.norm(), 1e-12 * scale);
}

// ---------------------------------------------------------------------------------------------
// The passes on the seeding lattice and on a random cloud: what the equations of docs/model.md
// section 1 give there whatever the implementation.

// Monaghan's M4 spline times h^3, and its slope d(W h^3)/dq, written out here from the
// piecewise form of docs/model.md rather than taken from engine/kernel.h, so that the expected
// sums do not rest on the code under test.
double m4_spline(double q) {
  if (q < 1.0) return (1.0 - 1.5 * q * q + 0.75 * q * q * q) / std::numbers::pi;
  if (q < 2.0) return 0.25 * (2.0 - q) * (2.0 - q) * (2.0 - q) / std::numbers::pi;
  return 0.0;
}
double m4_slope(double q) {
  if (q < 1.0) return (-3.0 * q + 2.25 * q * q) / std::numbers::pi;
  if (q < 2.0) return -0.75 * (2.0 - q) * (2.0 - q) / std::numbers::pi;
  return 0.0;
}

// A cube of n^3 particles of the seeded mass on the lattice of spacing dx, at rest; particle
// x + n (y + n z) at dx (x, y, z).
constexpr int kCube = 10;
Particles lattice_cube(const Model& model) {
  const double dx = model.fluid.particle_spacing;
  Particles p;
  for (int z = 0; z < kCube; ++z)
    for (int y = 0; y < kCube; ++y)
      for (int x = 0; x < kCube; ++x)
        p.add(dx * Vec3(x, y, z), Vec3::Zero(), 20.0, lattice_particle_mass(model.fluid));
  return p;
}

// Whether the site of particle i has its whole kernel support inside the cube: every site within
// 2h < 3 dx of it (h/dx < 1.5) is at most 2 sites away along each axis.
constexpr int kSupportSites = 2;
bool inside_cube(std::size_t i) {
  const int c[3] = {static_cast<int>(i % kCube), static_cast<int>(i / kCube % kCube),
                    static_cast<int>(i / (kCube * kCube))};
  for (int a : c)
    if (a < kSupportSites || a >= kCube - kSupportSites) return false;
  return true;
}

// Inside a lattice of spacing dx, rho_i = m sum_j W(|x_i - x_j|) with m = rho0 dx^3, that is
// rho0 times the lattice sum S = sum_n dx^3 W(|n| dx) over the integer sites n (self included),
// which is the kernel's integral, 1, only to the lattice's discretisation of it. S is summed here
// from the spline of docs/model.md; the pass must give rho0 S to rounding, for three smoothing
// ratios and at three spacings a factor 10 apart overall (S does not depend on dx, so neither
// must rho), with the full lattice's neighbour count.
TEST(SphLattice, InteriorDensityIsRho0TimesTheKernelsLatticeSum) {
  for (const double ratio : {1.2, 1.3, 1.45}) {
    double lattice_sum = 0.0;  // S, dimensionless
    for (int z = -3; z <= 3; ++z)
      for (int y = -3; y <= 3; ++y)
        for (int x = -3; x <= 3; ++x)
          lattice_sum += m4_spline(std::sqrt(x * x + y * y + z * z) / ratio) / std::pow(ratio, 3);
    std::printf("h/dx %.2f: sum of W dx^3 over the lattice %.6f\n", ratio, lattice_sum);
    for (const double dx : {1e-4, 3.3e-4, 1e-3}) {
      Model model;
      model.fluid.particle_spacing = dx;
      model.fluid.smoothing_ratio = ratio;
      const SphConstants k(model, 2e-3);
      for (PairCode code : pair_codes()) {
        Particles p = lattice_cube(model);
        NeighbourLists nl;
        NeighbourGrid().build(p.position, k.kernel.support(), nl);
        std::vector<double> scratch;
        compute_density(model, k, nl, p, scratch, code);
        int inside = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
          if (!inside_cube(i)) continue;
          ++inside;
          EXPECT_NEAR(p.density[i], 1000.0 * lattice_sum, 1e-12 * 1000.0)
              << "h/dx " << ratio << ", dx " << dx << ", particle " << i;
          EXPECT_EQ(p.neighbour_count[i], lattice_neighbour_count(ratio));
        }
        EXPECT_EQ(inside, (kCube - 2 * kSupportSites) * (kCube - 2 * kSupportSites) *
                              (kCube - 2 * kSupportSites));
      }
    }
  }
}

// A lattice at one density and one pressure, moving with a linear velocity field v = v0 + A x
// (translation, rotation, shear and expansion at once): grad p = 0 and lap v = 0, so in the
// continuum neither the pressure nor a viscosity pushes. On the lattice each pair term of
// j = i + n is cancelled by that of j = i - n (x_ij and v_ij change sign, v_ij . x_ij does not),
// so no interior particle is pushed, to rounding: 1e-12 of the sum of the magnitudes of its pair
// terms (summed here from the equations). On a face the pressure has nothing to push against and
// pushes the particle out of the cube; the forces sum to zero.
TEST(SphLattice, UniformPressureAndLinearVelocityPushNoInteriorParticle) {
  Model model;
  model.fluid.gravity = Vec3::Zero();
  model.fluid.sound_speed = 3.0;
  model.fluid.kinematic_viscosity = 1e-4;  // large enough that its terms are not lost in rounding
  const double dx = model.fluid.particle_spacing;
  const SphConstants k(model, 2e-3);
  const double h = k.kernel.h(), m = k.particle_mass, eta2 = 0.01 * h * h;
  const double rho = 1003.0, pressure = 450.0, nu = model.fluid.kinematic_viscosity;
  const double alpha = model.fluid.viscosity_alpha, c0 = k.sound_speed;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> rate(-20.0, 20.0);  // 1/s
  Eigen::Matrix3d gradient;                                  // A = dv/dx
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) gradient(r, c) = rate(rng);
  const Vec3 v0(0.02, -0.01, 0.03);

  // The magnitudes of the terms an interior particle sums (acceleration, m/s^2).
  double pressure_scale = 0.0, viscous_scale = 0.0;
  for (int z = -3; z <= 3; ++z)
    for (int y = -3; y <= 3; ++y)
      for (int x = -3; x <= 3; ++x) {
        const Vec3 xij = -dx * Vec3(x, y, z), vij = gradient * xij;
        const double r = xij.norm();
        if (r == 0.0 || r >= 2.0 * h) continue;
        const double slope = std::abs(m4_slope(r / h)) / (h * h * h * h);  // |dW/dr|
        const double mu = h * std::abs(vij.dot(xij)) / (r * r + eta2);
        pressure_scale += m * 2.0 * pressure / (rho * rho) * slope;
        viscous_scale += m * alpha * c0 * mu / rho * slope;
        viscous_scale += m * nu * 2.0 / rho * r * slope / (r * r + eta2) * vij.norm();
      }
  ASSERT_GT(viscous_scale, 1e-6 * pressure_scale);  // the viscous terms are above the rounding

  for (PairCode code : pair_codes()) {
    Particles p = lattice_cube(model);
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.velocity[i] = v0 + gradient * p.position[i];
      p.density[i] = rho;
      p.pressure[i] = pressure;
    }
    NeighbourLists nl;
    NeighbourGrid().build(p.position, k.kernel.support(), nl);
    std::vector<double> scratch;
    compute_fluid_forces(model, k, nl, std::vector<Vec3>{Vec3::Zero()}, p, 1.0, scratch, code);
    Vec3 total = Vec3::Zero();
    for (std::size_t i = 0; i < p.size(); ++i) {
      total += m * p.acceleration[i];
      if (inside_cube(i)) {
        EXPECT_LT(p.acceleration[i].norm(), 1e-12 * (pressure_scale + viscous_scale))
            << "particle " << i << " at " << p.position[i].transpose() / dx << " dx";
      }
      const int x = static_cast<int>(i % kCube);
      if (x == 0) {
        EXPECT_LT(p.acceleration[i].x(), 0.0) << "particle " << i;
      } else if (x == kCube - 1) {
        EXPECT_GT(p.acceleration[i].x(), 0.0) << "particle " << i;
      }
    }
    EXPECT_LT(total.norm(), 1e-12 * m * (pressure_scale + viscous_scale) * p.size());
  }
}

// M = -(1/3) sum_n dx^3 W'(|n| dx) |n| dx over the lattice sites n, from the spline above: the
// lattice's form of the kernel's moment -(1/3) int W'(r) r dV = 1.
double lattice_kernel_moment(double smoothing_ratio) {
  double moment = 0.0;
  for (int z = -3; z <= 3; ++z)
    for (int y = -3; y <= 3; ++y)
      for (int x = -3; x <= 3; ++x) {
        const double q = std::sqrt(x * x + y * y + z * z) / smoothing_ratio;
        moment -= m4_slope(q) * q / std::pow(smoothing_ratio, 3) / 3.0;
      }
  return moment;
}

// The continuity equation on the lattice (FluidParams::density_form continuity). With a linear
// velocity field v = v0 + A x, each interior particle's rate is
// sum_j m (A x_ij) . x_ij W'(r)/r = -rho0 tr(A) M with M = -(1/3) sum_n dx^3 W'(|n| dx) |n| dx
// over the lattice sites (the kernel's moment, 1 in the continuum): M is summed here from the
// spline of docs/model.md, and the pass must give it to rounding. A uniform density diffuses
// nowhere, so the density diffusion adds nothing; the faces, with half a kernel, keep rho0 when
// the field is a translation (the summed density reads about 0.6 rho0 there). The carried
// density gives the Tait pressure unclamped: a stretched lattice goes below 0.
TEST(SphLattice, ContinuityCarriesTheDensityAtRhoTimesTheDivergence) {
  Model model;
  model.fluid.density_form = DensityForm::continuity;
  model.fluid.sound_speed = 3.0;
  const double dx = model.fluid.particle_spacing, rho0 = model.fluid.rest_density;
  const SphConstants k(model, 2e-3);
  const double h = k.kernel.h();
  const double moment = lattice_kernel_moment(h / dx);  // M
  std::printf("kernel moment on the lattice, h/dx %.2f: %.6f\n", h / dx, moment);
  EXPECT_NEAR(moment, 1.0, 0.05);  // the lattice's discretisation of the integral
  Eigen::Matrix3d gradient;        // A, 1/s: a stretch (tr A > 0) with shear and rotation
  gradient << 30.0, -12.0, 5.0, 8.0, 25.0, -4.0, 2.0, 9.0, 15.0;
  const Vec3 v0(0.02, -0.01, 0.03);
  const double dt = 1e-6;
  for (const bool translation_only : {false, true}) {
    Particles p = lattice_cube(model);
    for (std::size_t i = 0; i < p.size(); ++i) {
      p.velocity[i] = v0 + (translation_only ? Eigen::Matrix3d::Zero() : gradient) * p.position[i];
      p.fluid_density[i] = rho0;
    }
    NeighbourLists nl;
    NeighbourGrid().build(p.position, k.kernel.support(), nl);
    std::vector<double> scratch;
    advance_continuity_density(model, k, nl, dt, p, scratch);
    compute_density(model, k, nl, p, scratch);
    const double expected = translation_only ? rho0 : rho0 * (1.0 - dt * gradient.trace() * moment);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!translation_only && !inside_cube(i)) continue;
      EXPECT_NEAR(p.fluid_density[i], expected, 1e-10 * rho0) << "particle " << i;
      EXPECT_EQ(p.density[i], p.fluid_density[i]) << "particle " << i;
      const double tait = k.tait_stiffness * (std::pow(p.density[i] / rho0, 7.0) - 1.0);
      EXPECT_NEAR(p.pressure[i], tait, 1e-9 * k.tait_stiffness) << "particle " << i;
      if (!translation_only) {
        EXPECT_LT(p.pressure[i], 0.0) << "particle " << i;
      }
    }
  }
}

// Molteni & Colagrossi's diffusion on the lattice at rest with a quadratic density
// rho = rho0 + c |x - x_c|^2: in the interior the term is delta h c0 times the lattice's form of
// the Laplacian, sum_n V_j 2 (rho_j - rho_i) (-W'(r)/r) (summed here from the spline), which
// is 6 c M to the spread of the volumes V_j = m / rho_j about dx^3 (0.3 %), with M the lattice's
// kernel moment of the test above: the continuum's lap rho = 6 c as M tends to 1.
TEST(SphLattice, DensityDiffusionIsDeltaHC0TimesTheLaplacian) {
  Model model;
  model.fluid.density_form = DensityForm::continuity;
  model.fluid.sound_speed = 3.0;
  model.fluid.density_diffusion = 0.1;
  const double dx = model.fluid.particle_spacing, rho0 = model.fluid.rest_density;
  const SphConstants k(model, 2e-3);
  const double h = k.kernel.h();
  const double curvature = 1e6;  // c, kg/m^5: rho within 0.3 % of rho0 over the cube
  const double moment = lattice_kernel_moment(h / dx);
  Particles p = lattice_cube(model);
  const Vec3 centre = dx * Vec3::Constant(0.5 * (kCube - 1));
  for (std::size_t i = 0; i < p.size(); ++i)
    p.fluid_density[i] = rho0 + curvature * (p.position[i] - centre).squaredNorm();
  const std::vector<double> before = p.fluid_density;
  NeighbourLists nl;
  NeighbourGrid().build(p.position, k.kernel.support(), nl);
  std::vector<double> scratch;
  const double dt = 1e-2;  // one pass, linear in dt: large, so the change is far above rounding
  advance_continuity_density(model, k, nl, dt, p, scratch);
  int checked = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!inside_cube(i)) continue;
    double laplacian = 0.0;  // the lattice's form, kg/m^5
    for (int z = -3; z <= 3; ++z)
      for (int y = -3; y <= 3; ++y)
        for (int x = -3; x <= 3; ++x) {
          const Vec3 xj = p.position[i] + dx * Vec3(x, y, z);
          const double r = dx * std::sqrt(x * x + y * y + z * z);
          if (r == 0.0 || r >= 2.0 * h) continue;
          const double rho_j = rho0 + curvature * (xj - centre).squaredNorm();
          const double volume = k.particle_mass / rho_j;
          laplacian += volume * 2.0 * (rho_j - before[i]) * -m4_slope(r / h) / std::pow(h, 4) / r;
        }
    const double rate = model.fluid.density_diffusion * h * k.sound_speed * laplacian;
    EXPECT_NEAR((p.fluid_density[i] - before[i]) / dt, rate, 1e-9 * std::abs(rate)) << i;
    EXPECT_NEAR(laplacian, 6.0 * curvature * moment, 0.01 * 6.0 * curvature) << i;
    ++checked;
  }
  EXPECT_GT(checked, 0);
}

// A random cloud (uniform in a box: no lattice, no symmetry to lean on) with random masses,
// densities, pressures and velocities, and no gravity, wall or tension. The pressure and viscous
// terms of a pair are equal and opposite once weighted by m_i m_j, so sum_i m_i a_i = 0 to
// rounding (1e-12 of sum_i |m_i a_i|). The pressure and Monaghan's viscosity act along x_ij
// (central forces), so without Morris's term the torque sum_i (x_i - c) x m_i a_i vanishes too;
// Morris's term acts along v_ij, not along x_ij, and with it the torque does not vanish (checked
// as well, so that the torque check is seen to bite: docs/model.md section 1).
TEST(SphPasses, RandomCloudConservesMomentumAndCentralForcesAngularMomentum) {
  for (const double nu : {0.0, 1e-3}) {
    Model model;
    model.fluid.gravity = Vec3::Zero();
    model.fluid.sound_speed = 3.0;
    model.fluid.kinematic_viscosity = nu;
    const double dx = model.fluid.particle_spacing;
    const SphConstants k(model, 2e-3);
    for (const bool seeded_masses : {true, false}) {
      std::mt19937 rng(11);
      std::uniform_real_distribution<double> place(0.0, 7.0 * dx), speed(-0.05, 0.05);
      std::uniform_real_distribution<double> density(950.0, 1080.0), pressure(0.0, 800.0);
      std::uniform_real_distribution<double> mass(0.3, 1.2);
      Particles p;
      for (int i = 0; i < 400; ++i) {
        p.add(Vec3(place(rng), place(rng), place(rng)), Vec3(speed(rng), speed(rng), speed(rng)),
              20.0, seeded_masses ? k.particle_mass : mass(rng) * k.particle_mass);
        p.density.back() = density(rng);
        p.pressure.back() = pressure(rng);
      }
      NeighbourLists nl;
      NeighbourGrid().build(p.position, k.kernel.support(), nl);
      Vec3 centre = Vec3::Zero();
      for (const Vec3& x : p.position) centre += x / static_cast<double>(p.size());
      for (PairCode code : pair_codes()) {
        std::vector<double> scratch;
        compute_fluid_forces(model, k, nl, std::vector<Vec3>{Vec3::Zero()}, p, 1.0, scratch, code);
        Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
        double force_scale = 0.0, torque_scale = 0.0;  // N and N m, for the rounding
        for (std::size_t i = 0; i < p.size(); ++i) {
          const Vec3 f = p.mass[i] * p.acceleration[i], arm = p.position[i] - centre;
          force += f, torque += arm.cross(f);
          force_scale += f.norm(), torque_scale += arm.norm() * f.norm();
        }
        const std::string what =
            "nu " + std::to_string(nu) + (seeded_masses ? ", seeded masses" : ", random masses");
        ASSERT_GT(force_scale / p.size() / k.particle_mass, 10.0) << what;  // m/s^2: not all 0
        EXPECT_LT(force.norm(), 1e-12 * force_scale) << what;
        if (nu == 0.0) {
          EXPECT_LT(torque.norm(), 1e-12 * torque_scale) << what;
        } else {
          EXPECT_GT(torque.norm(), 1e-9 * torque_scale) << what;  // Morris's term is not central
        }
      }
    }
  }
}

// docs/model.md section 1, when fluid.sound_speed is 0: c0 = max(c_gravity, c_tension, 1e-3 m/s),
// c_gravity = 10 sqrt(2 |g| max(D, dx)), c_tension = sqrt(100 p_t / rho0), p_t = |c| / (40 dx^2)
// with c the largest of the model's and its surfaces', or gamma / dx for the physical form.
TEST(SphConstants, AutomaticSoundSpeedIsTheLargestOfGravityTensionAndTheFloor) {
  Model model;
  const double dx = model.fluid.particle_spacing, rho0 = model.fluid.rest_density;
  // The built-in scene's 4 mm drop: gravity (2.80 m/s, docs/model.md).
  EXPECT_DOUBLE_EQ(SphConstants(model, 4e-3).sound_speed, 10.0 * std::sqrt(2.0 * 9.81 * 4e-3));
  EXPECT_NEAR(SphConstants(model, 4e-3).sound_speed, 2.80, 0.005);
  // Its tension alone would ask for 1.36 m/s (docs/model.md).
  const double default_tension = std::sqrt(100.0 * 8e-5 / (40.0 * dx * dx) / rho0);
  EXPECT_NEAR(default_tension, 1.36, 0.005);
  EXPECT_DOUBLE_EQ(SphConstants(model, 1e-5).sound_speed, default_tension);
  // A drop smaller than dx counts as dx.
  model.tension.c = 0.0;
  EXPECT_DOUBLE_EQ(SphConstants(model, 1e-5).sound_speed, 10.0 * std::sqrt(2.0 * 9.81 * dx));
  // Weak gravity, strong tension.
  model.fluid.gravity = Vec3(0.0, 0.0, -0.01);
  model.tension.c = -1e-3;  // its magnitude counts
  const double c_tension = std::sqrt(100.0 * 1e-3 / (40.0 * dx * dx) / rho0);
  EXPECT_DOUBLE_EQ(SphConstants(model, 4e-3).sound_speed, c_tension);
  // A surface's own c, when larger than the model's.
  model.surfaces.resize(2);
  model.surfaces[1].tension_c = 4e-3;
  EXPECT_DOUBLE_EQ(SphConstants(model, 4e-3).sound_speed, 2.0 * c_tension);
  // The physical form: gamma / dx with the continuum surface force, whatever c; five times
  // that with the balanced pairs, which hold stresses of several gamma / dx inside.
  model.tension.form = TensionForm::physical;
  model.tension.surface_tension = 0.072;
  model.tension.physical_force = PhysicalForce::csf;
  EXPECT_DOUBLE_EQ(SphConstants(model, 4e-3).sound_speed, std::sqrt(100.0 * 0.072 / dx / rho0));
  model.tension.physical_force = PhysicalForce::pairwise;
  EXPECT_DOUBLE_EQ(SphConstants(model, 4e-3).sound_speed,
                   std::sqrt(100.0 * 5.0 * 0.072 / dx / rho0));
  // Neither gravity nor tension: the floor.
  model = Model{};
  model.fluid.gravity = Vec3::Zero();
  model.tension.c = 0.0;
  EXPECT_EQ(SphConstants(model, 4e-3).sound_speed, 1e-3);
  // A sound speed the scene sets is used as it is.
  model.fluid.sound_speed = 12.5;
  EXPECT_EQ(SphConstants(model, 4e-3).sound_speed, 12.5);
}

}  // namespace
}  // namespace droplet
