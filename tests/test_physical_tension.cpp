// The physical surface tension (TensionParams::form = physical, engine/physical_tension.h): the
// normalisation of the surface delta on a flat lattice face, the Laplace pressure force on a
// lattice ball at three spacings, the contact-line force's direction and its cos(theta_e).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <vector>

#include <cstdio>
#include <string>
#include "engine/abe_tension.h"
#include "engine/measure.h"
#include "engine/neighbour_grid.h"
#include "engine/physical_tension.h"
#include "scenes/scene.h"
#include "setup/setup.h"
#include "tools/rayleigh_mode2.h"
#include "tools/young_laplace.h"

namespace droplet {
namespace {

constexpr double kDx = 1e-4;
constexpr double kRatio = 1.3;    // h / dx, the default smoothing ratio
constexpr double kGamma = 0.072;  // N/m
constexpr double kPi = std::numbers::pi;
constexpr double kMass = 1000.0 * kDx * kDx * kDx;  // kg, rho0 dx^3

struct Cloud {
  Particles p;
  NeighbourLists nl;
  void connect() {
    NeighbourGrid grid;
    grid.build(p.position, 2.0 * kRatio * kDx, nl);
    for (std::size_t i = 0; i < p.size(); ++i) p.neighbour_count[i] = static_cast<int>(nl.count(i));
  }
};

struct Forms {
  CubicSplineKernel kernel{kRatio * kDx};
  WallBoundary wall{kernel, kDx};
  PhysicalTension tension{kernel, wall, kDx};
};

// Lattice sites within radius (dx) of the origin, as seed_sphere puts them.
// A number as a scene file holds it, every bit kept.
std::string exact(double v) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", v);
  return std::string(text);
}

Cloud lattice_ball(double radius) {
  Cloud c;
  const int m = static_cast<int>(radius);
  for (int z = -m; z <= m; ++z)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x)
        if (Vec3(x, y, z).norm() <= radius) c.p.add(kDx * Vec3(x, y, z), Vec3::Zero(), 20.0, kMass);
  c.connect();
  return c;
}

// Lattice sites of a sphere of radius R (dx) about (0, 0, zc) above the wall z = 0, sites at
// z = (k + 1/2) dx: a spherical cap of angle acos(-zc / R).
Cloud lattice_cap(double radius, double zc) {
  Cloud c;
  const int m = static_cast<int>(radius) + 2;
  for (int k = 0; k < 2 * m; ++k)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x) {
        const Vec3 s(x, y, k + 0.5);
        if ((s - Vec3(0, 0, zc)).norm() <= radius) c.p.add(kDx * s, Vec3::Zero(), 20.0, kMass);
      }
  for (std::size_t i = 0; i < c.p.size(); ++i) {
    c.p.set_wall_surface(i, 0);
    c.p.set_wall_distance(i, c.p.position[i].z());
    c.p.set_wall_normal(i, Vec3::UnitZ());
  }
  c.connect();
  return c;
}

// Lattice sites within radius (dx) of the origin, each moved by up to +-jitter (dx) per
// coordinate (a fixed hash of the site, the same on every platform).
Cloud jittered_ball(double radius, double jitter) {
  Cloud c;
  const int m = static_cast<int>(radius);
  std::uint64_t state = 0x9E3779B97F4A7C15ull;
  auto uniform = [&state]() {  // splitmix64, in [-1, 1)
    state += 0x9E3779B97F4A7C15ull;
    std::uint64_t z = state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return 2.0 * static_cast<double>(z >> 11) / 9007199254740992.0 - 1.0;
  };
  for (int z = -m; z <= m; ++z)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x)
        if (Vec3(x, y, z).norm() <= radius) {
          const Vec3 shift(uniform(), uniform(), uniform());
          c.p.add(kDx * (Vec3(x, y, z) + jitter * shift), Vec3::Zero(), 20.0, kMass);
        }
  c.connect();
  return c;
}

// A disordered interior is no surface: on lattice balls jittered by up to 0.25 dx no particle
// more than 3 dx deep is taken for surface (it would get a curvature force: the free drop of
// R = 13 dx broke up that way), every particle of the outer shell is, and the jitter is strong
// enough that the colour gradient's threshold alone takes a good part of the interior.
TEST(PhysicalTension, JitteredInteriorHasNoSurface) {
  for (double jitter : {0.1, 0.25}) {
    Forms s;
    const double radius = 9.0;
    Cloud c = jittered_ball(radius, jitter);
    s.tension.compute(kGamma, {}, c.nl, c.p);
    int deep = 0, deep_surface = 0, deep_strong = 0, outer = 0, outer_surface = 0;
    for (std::size_t i = 0; i < c.p.size(); ++i) {
      const double r = c.p.position[i].norm() / kDx;
      const bool surface = s.tension.normal()[i].squaredNorm() > 0.0;
      if (r < radius - 3.0) {
        ++deep;
        deep_surface += surface;
        deep_strong += s.tension.colour_gradient()[i].norm() > s.tension.surface_threshold();
      }
      if (r > radius - 0.5 + jitter) ++outer, outer_surface += surface;
    }
    EXPECT_EQ(deep_surface, 0) << "jitter " << jitter;
    EXPECT_EQ(outer_surface, outer) << "jitter " << jitter;
    EXPECT_GT(outer, 0);
    if (jitter >= 0.25) {
      EXPECT_GT(deep_strong, deep / 4) << "the jitter does not test anything";
    }
  }
}

// The delta normalisation D: dx times the sum of |g| over the layers of a flat lattice face,
// so the area each particle of a column through a flat slab stands for sums to dx^2 per face;
// the faces are flat, so no particle feels a force; only the outermost layers are surface.
TEST(PhysicalTension, FlatLatticeFaceCarriesItsAreaAndNoForce) {
  Forms s;
  Cloud c;
  const int half = 7, depth = 8;
  for (int z = -depth; z <= 0; ++z)
    for (int y = -half; y <= half; ++y)
      for (int x = -half; x <= half; ++x) c.p.add(kDx * Vec3(x, y, z), Vec3::Zero(), 20.0, kMass);
  c.connect();
  s.tension.compute(kGamma, {}, c.nl, c.p);
  const double V = kDx * kDx * kDx;
  double column_area = 0.0;
  int column = 0;
  for (std::size_t i = 0; i < c.p.size(); ++i) {
    const Vec3 x = c.p.position[i] / kDx;
    if (std::abs(x.x()) > 0.5 || std::abs(x.y()) > 0.5) continue;  // the central column
    ++column;
    column_area += V * s.tension.colour_gradient()[i].norm() / s.tension.surface_norm();
    EXPECT_LT(c.p.tension[i].norm(), 1e-9 * kGamma * kDx) << "z = " << x.z();
    if (x.z() < -0.5 && x.z() > -depth + 0.5) {  // between the two faces
      EXPECT_EQ(s.tension.normal()[i].squaredNorm(), 0.0) << "z = " << x.z();
    }
  }
  EXPECT_EQ(column, depth + 1);
  EXPECT_NEAR(column_area, 2.0 * kDx * kDx, 1e-9 * kDx * kDx);  // top and bottom face
  // The top layer is surface, with the outward normal +z and no curvature.
  const std::size_t top =
      static_cast<std::size_t>(std::find_if(c.p.position.begin(), c.p.position.end(),
                                            [](const Vec3& x) { return x.norm() < 1e-3 * kDx; }) -
                               c.p.position.begin());
  EXPECT_NEAR(s.tension.normal()[top].z(), 1.0, 1e-12);
  EXPECT_NEAR(s.tension.curvature()[top], 0.0, 1e-9 / kDx);
}

// Young-Laplace in the coefficients: on a seeded ball the surface force pushes inward with
// 2 gamma / R per unit area, within the 10 % the free drop's pressure is held to (issue 14), at
// R/dx = 6, 9, 13. R from the particles' volume, N dx^3 = 4/3 pi R^3. Measured 0.904, 0.958,
// 1.015 (docs/validation.md). The force is linear in gamma and sums to zero over the ball.
TEST(PhysicalTension, BallIsPressedWithLaplacesPressureAtThreeSpacings) {
  for (double radius : {6.0, 9.0, 13.0}) {
    Forms s;
    Cloud c = lattice_ball(radius);
    const double r_eff = std::cbrt(3.0 * static_cast<double>(c.p.size()) / (4.0 * kPi)) * kDx;
    s.tension.compute(kGamma, {}, c.nl, c.p);
    double inward = 0.0, largest = 0.0;
    Vec3 total = Vec3::Zero();
    for (std::size_t i = 0; i < c.p.size(); ++i) {
      if (c.p.position[i].norm() > 0.0) inward -= c.p.tension[i].dot(c.p.position[i].normalized());
      total += c.p.tension[i];
      largest = std::max(largest, c.p.tension[i].norm());
    }
    const double pressure = inward / (4.0 * kPi * r_eff * r_eff);
    EXPECT_NEAR(pressure / (2.0 * kGamma / r_eff), 1.0, 0.10) << "R/dx = " << radius;
    EXPECT_LT(total.norm(), 1e-9 * largest) << "R/dx = " << radius;
    // Twice gamma, twice the force, particle by particle.
    const std::vector<Vec3> once = c.p.tension;
    s.tension.compute(2.0 * kGamma, {}, c.nl, c.p);
    for (std::size_t i = 0; i < c.p.size(); ++i)
      ASSERT_NEAR((c.p.tension[i] - 2.0 * once[i]).norm(), 0.0, 1e-12 * largest);
  }
}

// The contact-line force: zero at theta_e = 90 deg, along the wall, outward (spreading) for
// theta_e < 90 and inward for theta_e > 90, and proportional to cos(theta_e) sin(theta_e) on a
// fixed shape (gamma cos theta_e per unit length of line, times the sin theta_e of the line's
// cross-section; engine/physical_tension.h); only within the wall's support.
TEST(PhysicalTension, ContactLineForceFollowsCosThetaAlongTheWall) {
  Forms s;
  Cloud c = lattice_cap(9.0, 0.0);  // a hemisphere
  s.tension.compute(kGamma, std::vector<double>{0.0}, c.nl, c.p);
  const std::vector<Vec3> surface_only = c.p.tension;
  auto line_force = [&](double theta_deg) {
    s.tension.compute(kGamma, std::vector<double>{std::cos(theta_deg * kPi / 180.0)}, c.nl, c.p);
    std::vector<Vec3> line(c.p.size());
    for (std::size_t i = 0; i < c.p.size(); ++i) line[i] = c.p.tension[i] - surface_only[i];
    return line;
  };
  const std::vector<Vec3> at60 = line_force(60.0), at120 = line_force(120.0),
                          at30 = line_force(30.0);
  double radial60 = 0.0, radial120 = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < c.p.size(); ++i) {
    scale = std::max(scale, at60[i].norm());
    Vec3 r = c.p.position[i];
    r.z() = 0.0;
    if (c.p.position[i].z() >= s.kernel.support()) {
      EXPECT_EQ(at60[i].norm(), 0.0) << "beyond the wall's support";
      continue;
    }
    EXPECT_NEAR(at60[i].z(), 0.0, 1e-12 * kGamma * kDx);  // along the wall
    if (r.norm() > 0.0)
      radial60 += at60[i].dot(r.normalized()), radial120 += at120[i].dot(r.normalized());
    // cos 30 sin 30 = cos 60 sin 60 = -cos 120 sin 120, particle by particle.
    EXPECT_NEAR((at30[i] - at60[i]).norm(), 0.0, 1e-9 * kGamma * kDx);
    EXPECT_NEAR((at120[i] + at60[i]).norm(), 0.0, 1e-9 * kGamma * kDx);
  }
  EXPECT_GT(scale, 0.0);
  EXPECT_GT(radial60, 0.0);   // a wetting solid pulls the line outward
  EXPECT_LT(radial120, 0.0);  // a non-wetting one pulls it in
}

// The surface force of a drop sums to gamma times the line integral of its surface's conormal
// round the contact line: zero on a free drop, -2 pi a gamma sin(theta) n_w on a cap of base
// radius a. A free half ball (flat face, sharp rim): its raw surface force sums to a good part
// of gamma times its rim; net_tension_per_drop takes it away, to rounding. A hemisphere in
// contact with the wall keeps its sum, which is 2 pi a gamma into the wall within 5 % (the
// lattice's steps; measured 0.988).
TEST(PhysicalTension, SurfaceForceSumsToItsContactLinesIntegral) {
  Forms s;
  TensionParams params;
  params.form = TensionForm::physical;
  params.physical_force = PhysicalForce::csf;
  auto corrected_sum = [&](Cloud& c, double cos_e, Vec3& raw) {
    s.tension.compute(kGamma, std::vector<double>{cos_e}, c.nl, c.p);
    for (std::size_t i = 0; i < c.p.size(); ++i) c.p.drop_label[i] = 0;
    const std::vector<Vec3> net = net_tension_per_drop(params, 1, c.p, s.tension.surface_force());
    Vec3 sum = Vec3::Zero();
    raw = Vec3::Zero();
    for (std::size_t i = 0; i < c.p.size(); ++i) {
      raw += c.p.tension[i];
      if (c.p.tension[i].squaredNorm() > 0.0) sum += c.p.tension[i] - net[0];
    }
    return sum;
  };
  const double radius = 9.0 * kDx;
  Cloud half = lattice_cap(9.0, 0.0);
  for (std::size_t i = 0; i < half.p.size(); ++i) {
    half.p.set_wall_surface(i, -1);  // no solid: a free half ball
    half.p.set_wall_distance(i, std::numeric_limits<double>::infinity());
  }
  Vec3 raw;
  const Vec3 free_sum = corrected_sum(half, 0.0, raw);
  const double rim = 2.0 * kPi * radius * kGamma;  // N
  EXPECT_GT(raw.norm(), 0.05 * rim) << "the raw sum is not zero";
  EXPECT_LT(free_sum.norm(), 1e-12 * rim);
  Cloud cap = lattice_cap(9.0, 0.0);
  for (std::size_t i = 0; i < cap.p.size(); ++i)
    cap.p.in_contact[i] = cap.p.position[i].z() < kDx ? 1 : 0;
  const Vec3 on_wall = corrected_sum(cap, 0.0, raw);
  EXPECT_EQ(on_wall, raw) << "a drop in contact keeps its sum";
  EXPECT_NEAR(on_wall.z() / rim, -1.0, 0.05);
  EXPECT_LT(std::hypot(on_wall.x(), on_wall.y()), 1e-9 * rim);
}

}  // namespace
}  // namespace droplet

namespace droplet {
namespace {

// A free drop (no gravity, no solid) of R = 6 dx, from the lattice sphere at rest: after
// 0.015 s of settling (its mode-2 period is 8 ms) its interior (r < R/2) holds Laplace's
// 2 gamma / R over the ambient 0 within 10 % (issue 14; measured 1.095 at this spacing,
// docs/validation.md, where the script scripts/validate-physical-laplace.sh remakes R/dx = 6, 9,
// 13), and it is at rest: kinetic energy below 0.5 % of m g R, g = 9.81 m/s^2 as the scale.
TEST(PhysicalTension, FreeDropHoldsLaplacesPressureAndComesToRest) {
  const double radius = 1.00001e-3, dx = 1e-3 / 6.0;
  const scenes::Scene scene = scenes::parse_scene(
      "name: free\nthreads: 2\ntime: { end: 0.02, output_interval: 0.01 }\n"
      "domain: { min: [-0.005, -0.005, -0.005], max: [0.005, 0.005, 0.005] }\n"
      "fluid: { particle_spacing: " +
          exact(dx) +
          ", gravity: [0, 0, 0] }\n"
          "model: { tension_form: physical, physical_force: csf, surface_tension: 0.072, "
          "evaporation_temperature: 100 }\n"
          "drops: [ { radius: " +
          exact(radius) + ", position: [0, 0, 0], temperature: 20 } ]\n",
      "free.yaml");
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const Particles& p = sim.particles();
  const double count = static_cast<double>(p.size());
  ASSERT_EQ(p.size(), 925u);  // the R = 6 dx lattice ball
  const double r_eff = std::cbrt(3.0 * count / (4.0 * kPi)) * dx;
  const double laplace = 2.0 * 0.072 / r_eff;
  const double mass = count * 1000.0 * dx * dx * dx;
  double pressure_sum = 0.0, kinetic_max = 0.0;
  int samples = 0;
  while (sim.time() < 0.02) {
    sim.step();
    if (sim.time() < 0.015) continue;
    Vec3 centre = Vec3::Zero();
    for (const Vec3& x : p.position) centre += x;
    centre /= count;
    double inner = 0.0, kinetic = 0.0;
    int n_inner = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      kinetic += 0.5 * (mass / count) * p.velocity[i].squaredNorm();
      if ((p.position[i] - centre).norm() < 0.5 * r_eff) inner += p.pressure[i], ++n_inner;
    }
    pressure_sum += inner / n_inner;
    kinetic_max = std::max(kinetic_max, kinetic);
    ++samples;
  }
  ASSERT_GT(samples, 0);
  EXPECT_NEAR(pressure_sum / samples / laplace, 1.0, 0.10);
  EXPECT_LT(kinetic_max, 0.005 * mass * 9.81 * r_eff);
}

}  // namespace
}  // namespace droplet

namespace droplet {
namespace {

// A free drop of R = 6 dx given the l = 2 mode's potential flow (tools/rayleigh_mode2.h)
// oscillates at Rayleigh's f = (1/2 pi) sqrt(8 gamma / (rho R^3)) within the 10 % issue 14
// asks, over its first three half periods (measured 0.918 here, 0.932 over 0.03 s, 1.006 at
// R/dx = 9, 1.023 at 13; scripts/validate-physical-rayleigh.sh remakes them), and it is damped,
// not driven: the last half period's amplitude is below the second's.
TEST(PhysicalTension, FreeDropOscillatesAtRayleighsFrequency) {
  rayleigh::DropSpec spec;
  spec.radius_over_spacing = 6.0;
  spec.end_time = 0.02;
  spec.threads = 2;
  const rayleigh::Oscillation o = rayleigh::run(spec);
  ASSERT_EQ(o.particles, 925u);  // the R = 6 dx lattice ball
  ASSERT_GE(o.crossings, 3u);
  EXPECT_NEAR(o.frequency / o.rayleigh_frequency, 1.0, 0.10);
  EXPECT_LT(o.last_half_amplitude, o.second_half_amplitude);
}

}  // namespace
}  // namespace droplet

namespace droplet {
namespace {

// physical_force: pairwise. A 1 mm sphere of water seeded dx/2 above a level plate of Young's
// angle 90 deg, R0 = 6 dx, gravity on (Bo = 0.136): it wets the plate, stays on it and comes to
// rest, with the angle at the contact line near 90 deg and the footprint near Young-Laplace's
// (tools/young_laplace, the same volume, angle and gravity). Over 0.04-0.05 s. Measured here
// (docs/validation.md): line angle 88-93 deg over 0.045-0.1 s, footprint 0.94 of
// Young-Laplace's, kinetic energy below 1e-3 of m g R0. Tolerances: 8 deg and 15 % at this
// coarse spacing (92 deg and 0.89 at R0/dx = 9); rest as issue 14's bound, 0.5 % of m g R0.
// (The continuum surface force, physical_force: csf, left the plate.)
TEST(PhysicalTension, PairwiseSessileDropRestsOnThePlateAtYoungsAngle) {
  const double dx = 1e-3 / 6.0;
  const scenes::Scene scene = scenes::parse_scene(
      "name: sessile\nthreads: 1\ntime: { end: 0.05, output_interval: 0.05 }\n"
      "domain: { min: [-0.012, -0.012, -0.004], max: [0.012, 0.012, 0.012] }\n"
      "fluid: { particle_spacing: " +
          exact(dx) +
          ", gravity: [0, 0, -9.81], wall_pressure: consistent }\n"
          "model: { tension_form: physical, surface_tension: 0.072, "
          "evaporation_temperature: 100 }\n"
          "drops: [ { radius: 1.00001e-3, position: [0, 0, " +
          exact(1.00001e-3 + 0.5 * dx) +
          "], temperature: 20 } ]\n"
          "surfaces: [ { slope_deg: 0, length: 0.02, width: 0.02, temperature: 20, "
          "contact_angle_deg: 90 } ]\n",
      "sessile.yaml");
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const Particles& p = sim.particles();
  ASSERT_EQ(p.size(), 925u);  // the R = 6 dx lattice ball
  const MeasureSettings settings = measure_settings(sim.model(), sim.constants());
  const double mass = 925.0 * 1000.0 * dx * dx * dx;
  young_laplace::DropSpec spec;
  spec.volume = 925.0 * dx * dx * dx;
  const young_laplace::Drop reference = young_laplace::solve(spec);
  double line_sum = 0.0, footprint_sum = 0.0, kinetic_max = 0.0;
  int samples = 0;
  double next_sample = 0.04;
  while (sim.time() < 0.05) {
    sim.step();
    if (sim.time() < next_sample) continue;
    next_sample += 0.0025;
    const DropMeasures m = measure_drop(p, settings);
    ASSERT_GT(m.contact_particles, 0u) << "off the plate at t = " << sim.time();
    line_sum += m.line_angle_deg, footprint_sum += m.footprint_radius, ++samples;
    double kinetic = 0.0;
    for (const Vec3& v : p.velocity) kinetic += 0.5 * (mass / 925.0) * v.squaredNorm();
    kinetic_max = std::max(kinetic_max, kinetic);
  }
  ASSERT_GE(samples, 3);
  EXPECT_EQ(p.size(), 925u);  // none lost
  EXPECT_NEAR(line_sum / samples, 90.0, 8.0);
  EXPECT_NEAR(footprint_sum / samples / reference.base_radius, 1.0, 0.15);
  EXPECT_LT(kinetic_max, 0.005 * mass * 9.81 * 1e-3);
}

// scenes/physical_slope.yaml as shipped (one thread, its first 3 ms): the drop lands on the
// slope whole and starts down it, and the wall's no-slip stress holds it back against the
// frictionless wall's g sin(30 deg) (the drop's mean velocity along the slope, same 3 ms).
TEST(PhysicalTension, ShippedSlopeSceneStartsDownThePlateSlowerThanOnAFrictionlessWall) {
  const std::filesystem::path file =
      std::filesystem::path(DROPLET_SOURCE_DIR) / "scenes" / "physical_slope.yaml";
  const double sim_end = 0.003;  // s
  auto downhill_speed = [&](const char* slip) {
    const scenes::Scene scene =
        scenes::load_scene(file, {{"threads", "1"}, {"fluid.wall_slip", slip}});
    EXPECT_EQ(scene.model.fluid.wall_slip == WallSlip::no_slip, std::string(slip) == "no_slip");
    BuiltScene built = build_scene(scene);
    Simulation& sim = *built.simulation;
    const Particles& p = sim.particles();
    EXPECT_EQ(p.size(), 925u);  // the R = 6 dx lattice ball, all of it above the plate
    while (sim.time() < sim_end) sim.step();
    const Vec3 down(std::cos(kPi / 6.0), 0.0, -std::sin(kPi / 6.0));  // down the 30 deg slope
    double speed = 0.0;
    std::size_t touching = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      speed += p.velocity[i].dot(down) / static_cast<double>(p.size());
      if (p.wall_surface(i) >= 0 && p.wall_distance(i) < 0.5e-3) ++touching;
    }
    EXPECT_GT(touching, 0u) << slip;
    return speed;
  };
  const double free_speed = downhill_speed("free");
  const double held_speed = downhill_speed("no_slip");
  // On the frictionless wall the drop slides as a block: g sin(30 deg) t = 0.0147 m/s by 3 ms
  // (measured 0.01472); the wall's stress takes some of that away (0.01465).
  const double block = 9.81 * 0.5 * sim_end;
  EXPECT_NEAR(free_speed, block, 0.02 * block);
  EXPECT_GT(held_speed, 0.5 * block);
  EXPECT_LT(held_speed, free_speed);
}

}  // namespace
}  // namespace droplet
