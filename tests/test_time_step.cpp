// The adaptive time step (engine/time_step.h): each limit binds when it is the smallest, the
// capillary limit is Brackbill's, and eq. 1's equivalent surface tension is the Laplace
// pressure its force builds on lattice drops.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "engine/abe_tension.h"
#include "engine/cohesion.h"
#include "engine/neighbour_grid.h"
#include "engine/sph.h"
#include "engine/time_step.h"

namespace droplet {
namespace {

Particles one_particle(const Vec3& v, const Vec3& a) {
  Particles p;
  p.add(Vec3::Zero(), v, 20.0, lattice_particle_mass(Model{}.fluid));
  p.acceleration[0] = a;
  return p;
}

TEST(TimeStep, EachLimitBindsWhenItIsTheSmallest) {
  Model model;
  const SphConstants k(model, 2.0e-3);
  const double h = k.kernel.h();
  const double inf = std::numeric_limits<double>::infinity();
  // At rest under gravity alone the sound speed sets the step: cfl h / c0.
  TimeStepChoice c =
      stable_time_step(model, k, one_particle(Vec3::Zero(), model.fluid.gravity), inf);
  EXPECT_EQ(c.limit, TimeStepLimit::sound);
  EXPECT_DOUBLE_EQ(c.dt, model.fluid.cfl * h / k.sound_speed);
  // A large acceleration: 0.25 sqrt(h / a).
  c = stable_time_step(model, k, one_particle(Vec3::Zero(), Vec3(0, 0, 1e4)), inf);
  EXPECT_EQ(c.limit, TimeStepLimit::force);
  EXPECT_DOUBLE_EQ(c.dt, 0.25 * std::sqrt(h / 1e4));
  // A capillary limit below the others.
  c = stable_time_step(model, k, one_particle(Vec3::Zero(), Vec3::Zero()), 1e-7);
  EXPECT_EQ(c.limit, TimeStepLimit::capillary);
  EXPECT_EQ(c.dt, 1e-7);
  // A viscous fluid: 0.125 h^2 / (nu + alpha c0 h / 10).
  Model honey = model;
  honey.fluid.kinematic_viscosity = 1e-2;
  c = stable_time_step(honey, k, one_particle(Vec3::Zero(), Vec3::Zero()), inf);
  EXPECT_EQ(c.limit, TimeStepLimit::viscous);
  EXPECT_DOUBLE_EQ(c.dt, 0.125 * h * h / (1e-2 + 0.2 * k.sound_speed * h / 10.0));
  // And the upper bound.
  Model capped = model;
  capped.fluid.max_time_step = 1e-6;
  c = stable_time_step(capped, k, one_particle(Vec3::Zero(), Vec3::Zero()), inf);
  EXPECT_EQ(c.limit, TimeStepLimit::maximum);
  EXPECT_EQ(c.dt, 1e-6);
}

TEST(TimeStep, CapillaryLimitIsBrackbills) {
  // Water (0.072 N/m) at dx = 0.11 mm: sqrt(1000 (1.1e-4)^3 / (2 pi 0.072)) = 5.42e-5 s.
  Model model;
  model.fluid.particle_spacing = 1.1e-4;
  EXPECT_NEAR(capillary_time_step(model, 0.072), 5.42e-5, 0.01e-5);
  EXPECT_EQ(capillary_time_step(model, 0.0), std::numeric_limits<double>::infinity());
}

TEST(TimeStep, NoTensionNoCapillaryLimit) {
  Model model;
  model.tension.c = 0.0;
  const SphConstants k(model, 2.0e-3);
  const PairCohesion cohesion(k.kernel.support(), model.fluid.particle_spacing,
                              k.neighbour_threshold);
  EXPECT_EQ(equivalent_surface_tension(model, k, cohesion), 0.0);
}

// Eq. 1 is a force on each particle, so in a drop at rest the SPH pressure balances it as a
// body force: the pressure at the centre is the sum over the particles of F_i . (-r_i / |r_i|)
// / (4 pi r_i^2). On lattice spheres of radius R that is p_flat + 2 gamma / R; the slope of a
// straight-line fit against 1 / R gives the lattice's gamma. The continuum derivation smooths
// the one discrete surface layer of the lattice into a layer of continuous depth, and the
// staircase of a lattice sphere changes from one radius to the next: the slope taken over the
// windows 6-12, 8-16 and 16-32 dx scatters by 7 % (ramp 15) and 17 % (ramp 0) about its mean
// (measured once, for this tolerance). 30 % allows for that scatter and the continuum's
// smoothing; an error in the derivation's factors (2, pi, 4) exceeds it.
double lattice_surface_tension(const Model& model) {
  const SphConstants k(model, 2.0e-3);
  const double dx = model.fluid.particle_spacing;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int points = 0;
  for (const double radius : {8.0, 10.0, 12.0, 16.0, 20.0, 24.0}) {
    double pressure = 0.0;
    const double offsets[] = {0.0, 0.25, 0.5};  // three placements of the lattice in the sphere
    for (const double offset : offsets) {
      Particles p;
      const int m = static_cast<int>(radius) + 2;
      for (int z = -m; z <= m; ++z)
        for (int y = -m; y <= m; ++y)
          for (int x = -m; x <= m; ++x) {
            const Vec3 u(x + offset, y + 0.7 * offset, z + 0.3 * offset);
            if (u.squaredNorm() <= radius * radius)
              p.add(u * dx, Vec3::Zero(), 20.0, lattice_particle_mass(model.fluid));
          }
      NeighbourLists nl;
      NeighbourGrid().build(p.position, k.kernel.support(), nl);
      std::vector<double> scratch;
      compute_density(model, k, nl, p, scratch);
      compute_abe_tension(model.tension, k.neighbour_threshold, nl, p);
      Vec3 centre = Vec3::Zero();
      for (const Vec3& x : p.position) centre += x;
      centre /= static_cast<double>(p.size());
      for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec3 r = p.position[i] - centre;
        if (r.squaredNorm() > 0.0) {
          pressure -= p.tension[i].dot(r.normalized()) / (4.0 * std::numbers::pi * r.squaredNorm());
        }
      }
    }
    pressure /= std::size(offsets);
    const double x = 1.0 / (radius * dx);
    sx += x, sy += pressure, sxx += x * x, sxy += x * pressure, ++points;
  }
  const double slope = (points * sxy - sx * sy) / (points * sxx - sx * sx);  // 2 gamma
  return 0.5 * slope;
}

TEST(TimeStep, EquationOneHasTheLaplacePressureOfItsEquivalentTension) {
  for (const double ramp : {15.0, 0.0}) {
    Model model;
    model.tension.c = 8.0e-5;
    model.tension.threshold_ramp = ramp;
    const SphConstants k(model, 2.0e-3);
    const PairCohesion cohesion(k.kernel.support(), model.fluid.particle_spacing,
                                k.neighbour_threshold);
    const double derived = equivalent_surface_tension(model, k, cohesion);
    const double lattice = lattice_surface_tension(model);
    std::printf("ramp %g: derived %g N/m, lattice %g N/m\n", ramp, derived, lattice);
    EXPECT_GT(derived, 0.0);
    EXPECT_NEAR(lattice / derived, 1.0, 0.3)
        << "ramp " << ramp << ": derived " << derived << " N/m, lattice " << lattice << " N/m";
    // gamma is linear in c: the pressure is.
    model.tension.c = 1.6e-4;
    EXPECT_NEAR(equivalent_surface_tension(model, k, cohesion), 2.0 * derived, 1e-12);
  }
}

}  // namespace
}  // namespace droplet
