// The adaptive time step (engine/time_step.h): each limit binds when it is the smallest, the step
// is the smallest of the formulas of docs/model.md on random clouds and models, the capillary
// limit is Brackbill's, and eq. 1's equivalent surface tension is the Laplace pressure its force
// builds on lattice drops.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <utility>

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

// docs/model.md section 1, "Time step", on random models and clouds: the step is the smallest of
//   sound      cfl h / (c0 + v_max)                    (WCSPH)
//   flow       cfl h / v_max, none at rest             (DFSPH, in place of sound)
//   force      0.25 sqrt(h / a_max), none for a_max = 0
//   viscous    0.125 h^2 / (nu + alpha c0 h / 10), none for nu + alpha = 0
//   capillary  sqrt(rho0 dx^3 / (2 pi gamma)), none for gamma = 0
//   maximum    fluid.max_time_step
// with v_max and a_max the largest over the particles, and the first of the smallest in this
// order names the limit. The formulas are written out here; every limit binds in some cases.
TEST(TimeStep, TheStepIsTheSmallestOfTheLimitsAsDocsModelWritesThem) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto log_uniform = [&](double lo, double hi) { return lo * std::pow(hi / lo, unit(rng)); };
  const double inf = std::numeric_limits<double>::infinity();
  int bound[kTimeStepLimits] = {};
  for (int trial = 0; trial < 600; ++trial) {
    Model model;
    FluidParams& f = model.fluid;
    f.solver = trial % 2 == 0 ? PressureSolver::wcsph : PressureSolver::dfsph;
    f.particle_spacing = log_uniform(1e-4, 1e-3);
    f.smoothing_ratio = 1.0 + 0.5 * unit(rng);
    f.rest_density = log_uniform(700.0, 1400.0);
    f.sound_speed = log_uniform(0.3, 30.0);
    f.cfl = 0.1 + 0.4 * unit(rng);
    f.viscosity_alpha = trial % 5 == 0 ? 0.0 : log_uniform(0.01, 3.0);
    f.kinematic_viscosity = trial % 7 == 0 ? 0.0 : log_uniform(1e-7, 1e-2);
    f.max_time_step = log_uniform(1e-6, 1e-3);
    const SphConstants k(model, 2e-3);
    const double h = f.smoothing_ratio * f.particle_spacing, dx = f.particle_spacing;
    const double gamma =
        trial % 3 == 0 ? 0.0 : log_uniform(1e-3, 1e2);  // N/m, up to where it binds

    Particles p;
    const int n = 1 + static_cast<int>(rng() % 40);
    double v_max = 0.0, a_max = 0.0;
    const bool at_rest = trial % 11 == 0, unforced = trial % 13 == 0;
    for (int i = 0; i < n; ++i) {
      const Vec3 direction = Vec3(unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5).normalized();
      const Vec3 v = at_rest ? Vec3(Vec3::Zero()) : Vec3(log_uniform(1e-4, 3.0) * direction);
      const Vec3 a =
          unforced ? Vec3(Vec3::Zero()) : Vec3(log_uniform(1e-2, 1e4) * direction.reverse());
      p.add(Vec3::Zero(), v, 20.0, k.particle_mass);
      p.acceleration.back() = a;
      v_max = std::max(v_max, v.norm());
      a_max = std::max(a_max, a.norm());
    }

    const double capillary =
        gamma > 0.0 ? std::sqrt(f.rest_density * dx * dx * dx / (2.0 * std::numbers::pi * gamma))
                    : inf;
    const double capillary_dt = capillary_time_step(model, gamma);
    if (gamma > 0.0) {
      EXPECT_NEAR(capillary_dt, capillary, 1e-14 * capillary);
    } else {
      EXPECT_EQ(capillary_dt, inf);
    }
    const double nu = f.kinematic_viscosity + f.viscosity_alpha * f.sound_speed * h / 10.0;
    const std::pair<double, TimeStepLimit> limits[] = {
        f.solver == PressureSolver::wcsph
            ? std::pair{f.cfl * h / (f.sound_speed + v_max), TimeStepLimit::sound}
            : std::pair{v_max > 0.0 ? f.cfl * h / v_max : inf, TimeStepLimit::flow},
        {a_max > 0.0 ? 0.25 * std::sqrt(h / a_max) : inf, TimeStepLimit::force},
        {nu > 0.0 ? 0.125 * h * h / nu : inf, TimeStepLimit::viscous},
        {capillary, TimeStepLimit::capillary},
        {f.max_time_step, TimeStepLimit::maximum}};
    std::pair<double, TimeStepLimit> want = limits[0];
    for (const auto& limit : limits)
      if (limit.first < want.first) want = limit;

    const TimeStepChoice c = stable_time_step(model, k, p, capillary_dt);
    EXPECT_EQ(c.limit, want.second) << "trial " << trial << ": " << time_step_limit_name(c.limit)
                                    << " instead of " << time_step_limit_name(want.second);
    EXPECT_NEAR(c.dt, want.first, 1e-14 * want.first) << "trial " << trial;
    ++bound[static_cast<std::size_t>(c.limit)];
  }
  for (std::size_t l = 0; l < kTimeStepLimits; ++l) {
    EXPECT_GT(bound[l], 0) << time_step_limit_name(static_cast<TimeStepLimit>(l))
                           << " never set the step";
  }
}

// The largest speed and acceleration are found over every particle, also where the scan runs in
// parallel (from kLightLoopParallelMin particles on): the fastest one last of 20000.
TEST(TimeStep, TheLargestSpeedIsFoundAmongManyParticles) {
  Model model;
  const SphConstants k(model, 2.0e-3);
  const double h = k.kernel.h();
  Particles p;
  for (int i = 0; i < 20000; ++i) p.add(Vec3::Zero(), Vec3(0.01, 0, 0), 20.0, k.particle_mass);
  p.velocity.back() = Vec3(0, 0, -3.0);
  const double inf = std::numeric_limits<double>::infinity();
  TimeStepChoice c = stable_time_step(model, k, p, inf);
  EXPECT_EQ(c.limit, TimeStepLimit::sound);
  EXPECT_DOUBLE_EQ(c.dt, model.fluid.cfl * h / (k.sound_speed + 3.0));
  p.acceleration.back() = Vec3(1e6, 0, 0);
  c = stable_time_step(model, k, p, inf);
  EXPECT_EQ(c.limit, TimeStepLimit::force);
  EXPECT_DOUBLE_EQ(c.dt, 0.25 * std::sqrt(h / 1e6));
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
