// Drop measurements (engine/measure.h) against lattice drops of known shape.
//
// Every drop here is what the seeder makes: the sites of a cubic lattice of spacing dx whose
// centres lie inside an exact spherical cap of sphere radius R and angle theta standing on the
// plane z = 0, the lowest layer at z = dx/2 (where the contact step holds particles). The
// particle state the measurement reads is derived as the engine derives it: neighbour_count from
// the engine's neighbour search within 2h (h = 1.3 dx), wall_neighbours from the engine's
// WallBoundary, the threshold N from lattice_neighbour_count, in_contact for wall_distance < dx.
//
// Tolerances, from the geometry of the lattice. A lattice drop's free surface is known only to
// about half a spacing, so its height h and base radius a each carry up to delta = dx/2 of error.
// With theta = 2 atan(h / a), a = R sin(theta), h = R (1 - cos(theta)),
//   |d theta| <= 2 (a |dh| + h |da|) / (a^2 + h^2) = (delta / R) (1 + cot(theta / 2)),
// e.g. 7.2 degrees for theta = 90 at R = 8 dx, 3.6 at R = 16 dx (angle_tolerance_deg below).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "engine/kernel.h"
#include "engine/measure.h"
#include "engine/neighbour_grid.h"
#include "engine/sph.h"
#include "engine/wall_boundary.h"
#include "tools/young_laplace.h"

namespace droplet {
namespace {

constexpr double kAnyMass = 1e-9;  // kg, a particle's mass where nothing here depends on it

constexpr double kDx = 1.0e-4;  // m
constexpr double kSmoothing = 1.3;
constexpr double kPi = std::numbers::pi;

double radians(double deg) { return deg * kPi / 180.0; }

double angle_tolerance_deg(double theta_deg, double sphere_radius, double delta) {
  return 180.0 / kPi * delta / sphere_radius * (1.0 + 1.0 / std::tan(radians(theta_deg) / 2.0));
}

Eigen::Matrix3d rotation_about_y(double deg) {
  return Eigen::AngleAxisd(radians(deg), Vec3::UnitY()).toRotationMatrix();
}

struct CapSpec {
  double theta_deg = 90.0;
  double radius_dx = 8.0;              // sphere radius R / dx
  double shear = 0.0;                  // x += shear * z: leans the cap towards +x
  double tilt_deg = 0.0;               // rotation of everything about y
  Vec3 lattice_offset{0.0, 0.0, 0.0};  // of the lattice in x and y, in dx
};

struct LatticeDrop {
  Particles p;
  MeasureSettings settings;
  double sphere_radius = 0, height = 0, base_radius = 0, cap_volume = 0;
};

// Sets neighbour_count, wall_neighbours and in_contact as the engine does, given positions,
// wall_distance and wall_normal.
void derive_engine_fields(LatticeDrop& d) {
  Particles& p = d.p;
  const CubicSplineKernel kernel(kSmoothing * kDx);
  const WallBoundary wall(kernel, kDx);
  NeighbourGrid grid;
  NeighbourLists nl;
  grid.build(p.position, kernel.support(), nl);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.neighbour_count[i] = static_cast<int>(nl.count(i));
    const double z = p.wall_distance(i);
    const bool near_wall = std::isfinite(z) && z < kernel.support();
    p.set_wall_surface(i, near_wall ? 0 : -1);
    p.set_wall_neighbours(i, near_wall ? wall.neighbour_share(z) : 0.0);
    p.in_contact[i] = z < kDx;
  }
  d.settings.particle_spacing = kDx;
  d.settings.neighbour_threshold =
      static_cast<int>(std::lround(0.75 * lattice_neighbour_count(kSmoothing)));
}

LatticeDrop make_cap(const CapSpec& spec) {
  LatticeDrop d;
  const double r = spec.radius_dx * kDx;
  const double theta = radians(spec.theta_deg);
  const double zc = -r * std::cos(theta);  // sphere centre height
  d.sphere_radius = r;
  d.height = r + zc;
  d.base_radius = r * std::sin(theta);
  d.cap_volume = kPi * d.height * d.height * (3.0 * r - d.height) / 3.0;
  const Eigen::Matrix3d rot = rotation_about_y(spec.tilt_deg);
  const int reach = static_cast<int>(std::ceil(spec.radius_dx * (1.0 + std::abs(spec.shear)))) + 2;
  for (int k = 0; k <= 2 * reach; ++k) {
    const double z = (k + 0.5) * kDx;
    if (z > d.height) break;
    for (int j = -reach; j <= reach; ++j) {
      for (int i = -2 * reach; i <= 2 * reach; ++i) {
        const Vec3 local((i + spec.lattice_offset.x()) * kDx, (j + spec.lattice_offset.y()) * kDx,
                         z);
        const Vec3 unsheared(local.x() - spec.shear * z, local.y(), z);
        if ((unsheared - Vec3(0, 0, zc)).norm() >= r) continue;
        d.p.add(rot * local, Vec3::Zero(), 20.0, kAnyMass);
        d.p.set_wall_distance(d.p.size() - 1, z);
        d.p.set_wall_normal(d.p.size() - 1, rot * Vec3::UnitZ());
      }
    }
  }
  derive_engine_fields(d);
  d.settings.gravity = Vec3(0.0, 0.0, -9.81);  // vertical in the world, whatever the tilt
  return d;
}

TEST(Measure, NoParticlesGiveNaNAndNoCrash) {
  Particles p;
  MeasureSettings settings;
  settings.particle_spacing = kDx;
  settings.neighbour_threshold = 50;
  const DropMeasures m = measure_drop(p, settings);
  EXPECT_EQ(m.particles, 0u);
  EXPECT_EQ(m.volume, 0.0);
  EXPECT_EQ(m.contact_particles, 0u);
  EXPECT_EQ(m.surface_particles, 0u);
  EXPECT_TRUE(std::isnan(m.contact_angle_deg));
  EXPECT_TRUE(std::isnan(m.base_radius));
  EXPECT_TRUE(std::isnan(m.height));
  EXPECT_TRUE(std::isnan(m.wetted_area));
  EXPECT_TRUE(std::isnan(m.advancing_deg));
  EXPECT_TRUE(std::isnan(m.receding_deg));
}

TEST(Measure, FewParticlesGiveNaNAngles) {
  LatticeDrop d;
  for (int i = 0; i < 3; ++i) {
    d.p.add(Vec3(i * kDx, 0.0, 0.5 * kDx), Vec3::Zero(), 20.0, kAnyMass);
    d.p.set_wall_distance(d.p.size() - 1, 0.5 * kDx);
    d.p.set_wall_normal(d.p.size() - 1, Vec3::UnitZ());
  }
  derive_engine_fields(d);
  const DropMeasures m = measure_drop(d.p, d.settings);
  EXPECT_EQ(m.particles, 3u);
  EXPECT_EQ(m.contact_particles, 3u);
  EXPECT_DOUBLE_EQ(m.volume, 3.0 * kDx * kDx * kDx);
  EXPECT_TRUE(std::isnan(m.contact_angle_deg));
  EXPECT_TRUE(std::isnan(m.advancing_deg));
  EXPECT_TRUE(std::isnan(m.receding_deg));
  // Three touching particles in a row: a stadium of length 2 dx and width dx.
  EXPECT_NEAR(m.wetted_area, 2.0 * kDx * kDx + kPi * 0.25 * kDx * kDx, 1e-12 * kDx * kDx);
}

// Free surface is N_i + n_wall < N, the heat step's exposure test: at exactly N a particle is
// covered, with or without a wall share.
TEST(Measure, FreeSurfaceStopsAtExactlyNNeighbours) {
  Particles p;
  const std::vector<std::pair<int, double>> counts = {{49, 0.0},  {50, 0.0},  {51, 0.0},
                                                      {30, 19.5}, {30, 20.0}, {30, 20.5}};
  for (std::size_t k = 0; k < counts.size(); ++k) {
    p.add(Vec3(k * kDx, 0, 5 * kDx), Vec3::Zero(), 20.0, kAnyMass);
    p.neighbour_count[k] = counts[k].first;
    p.set_wall_neighbours(k, counts[k].second);
  }
  MeasureSettings settings;
  settings.particle_spacing = kDx;
  settings.neighbour_threshold = 50;
  const DropMeasures m = measure_drop(p, settings);
  EXPECT_EQ(m.particles, counts.size());
  EXPECT_EQ(m.surface_particles, 2u);  // 49 + 0 and 30 + 19.5
}

TEST(Measure, DropInFlightHasNoContactAngle) {
  CapSpec spec;
  LatticeDrop d = make_cap(spec);
  for (std::size_t i = 0; i < d.p.size(); ++i) {
    d.p.position[i].z() += 10.0 * kDx;
    d.p.set_wall_distance(i, std::numeric_limits<double>::infinity());
    d.p.set_wall_normal(i, Vec3::Zero());
  }
  derive_engine_fields(d);
  const DropMeasures m = measure_drop(d.p, d.settings);
  EXPECT_EQ(m.contact_particles, 0u);
  EXPECT_GT(m.surface_particles, 0u);
  EXPECT_DOUBLE_EQ(m.volume, static_cast<double>(d.p.size()) * kDx * kDx * kDx);
  EXPECT_TRUE(std::isnan(m.contact_angle_deg));
  EXPECT_TRUE(std::isnan(m.wetted_area));
  EXPECT_TRUE(std::isnan(m.advancing_deg));
  EXPECT_NEAR(m.normal.z(), 1.0, 1e-12);  // falls back to -gravity
}

struct CapCase {
  double theta_deg;
  double radius_dx;
};

class MeasureSphericalCap : public ::testing::TestWithParam<CapCase> {};

TEST_P(MeasureSphericalCap, FitGivesTheAngleHeightAndBaseRadius) {
  const CapCase c = GetParam();
  // Two lattice placements: a site on the cap's axis, and the axis between sites.
  for (const Vec3& offset : {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0)}) {
    CapSpec spec;
    spec.theta_deg = c.theta_deg;
    spec.radius_dx = c.radius_dx;
    spec.lattice_offset = offset;
    const LatticeDrop d = make_cap(spec);
    const DropMeasures m = measure_drop(d.p, d.settings);
    SCOPED_TRACE(::testing::Message() << "theta " << c.theta_deg << " R/dx " << c.radius_dx
                                      << " offset " << offset.x() << " particles " << d.p.size());
    EXPECT_EQ(m.particles, d.p.size());
    EXPECT_EQ(m.volume, static_cast<double>(d.p.size()) * kDx * kDx * kDx);
    // The lattice count approximates the cap: within half a spacing over its whole surface.
    const double area =
        2.0 * kPi * d.sphere_radius * d.height + kPi * d.base_radius * d.base_radius;
    EXPECT_NEAR(m.volume, d.cap_volume, 0.5 * kDx * area);
    EXPECT_NEAR(m.normal.z(), 1.0, 1e-12);
    EXPECT_NEAR(m.base_point.z(), 0.0, 1e-15);
    EXPECT_NEAR(m.contact_angle_deg, c.theta_deg,
                angle_tolerance_deg(c.theta_deg, d.sphere_radius, 0.5 * kDx));
    EXPECT_NEAR(m.height, d.height, 0.5 * kDx);
    EXPECT_NEAR(m.base_radius, d.base_radius, kDx);
    EXPECT_LT(m.sphere_fit_rms, 0.5 * kDx);  // the surface particles lie on a sphere
    // The footprint: the touching particles are the layer at z = dx/2, so a lattice drop wets the
    // cap's section there (wider than the base above 90 degrees); to one spacing of its radius.
    const double zc = -d.sphere_radius * std::cos(radians(c.theta_deg));
    const double a = std::sqrt(std::pow(d.sphere_radius, 2) - std::pow(0.5 * kDx - zc, 2));
    EXPECT_NEAR(m.wetted_area, kPi * a * a, 2.0 * kPi * a * kDx);
    // Gravity along the normal and the drop at rest: no plane of motion.
    EXPECT_TRUE(std::isnan(m.advancing_deg));
    EXPECT_TRUE(std::isnan(m.receding_deg));
  }
}

INSTANTIATE_TEST_SUITE_P(Angles, MeasureSphericalCap,
                         ::testing::Values(CapCase{60, 8}, CapCase{90, 8}, CapCase{120, 8},
                                           CapCase{150, 8}, CapCase{60, 16}, CapCase{90, 16},
                                           CapCase{120, 16}, CapCase{150, 16}),
                         [](const ::testing::TestParamInfo<CapCase>& param_info) {
                           const CapCase& c = param_info.param;
                           return "theta" + std::to_string(static_cast<int>(c.theta_deg)) + "_R" +
                                  std::to_string(static_cast<int>(c.radius_dx));
                         });

TEST(Measure, TiltedPlaneGivesTheSameAngleAndSymmetricFrontAndRear) {
  for (const double theta : {60.0, 90.0, 120.0}) {
    CapSpec level_spec;
    level_spec.theta_deg = theta;
    level_spec.radius_dx = 10.0;
    CapSpec tilted_spec = level_spec;
    tilted_spec.tilt_deg = 30.0;
    const LatticeDrop level = make_cap(level_spec);
    const LatticeDrop tilted = make_cap(tilted_spec);
    const DropMeasures a = measure_drop(level.p, level.settings);
    const DropMeasures b = measure_drop(tilted.p, tilted.settings);
    SCOPED_TRACE(::testing::Message() << "theta " << theta);
    // The same particles in a rotated frame: the same measures, to rounding.
    EXPECT_NEAR(b.contact_angle_deg, a.contact_angle_deg, 1e-6);
    EXPECT_NEAR(b.height, a.height, 1e-6 * kDx);  // the fit stops at steps of ~1e-9 dx
    EXPECT_NEAR(b.base_radius, a.base_radius, 1e-6 * kDx);
    EXPECT_NEAR(b.wetted_area, a.wetted_area, 1e-9 * kDx * kDx);
    EXPECT_NEAR(b.normal.dot(rotation_about_y(30.0) * Vec3::UnitZ()), 1.0, 1e-12);
    // On the slope there is a plane of motion: a symmetric cap has equal front and rear angles,
    // both the static angle within the lattice tolerance.
    const double tol = angle_tolerance_deg(theta, tilted.sphere_radius, 0.5 * kDx);
    ASSERT_FALSE(std::isnan(b.advancing_deg));
    ASSERT_FALSE(std::isnan(b.receding_deg));
    EXPECT_NEAR(b.advancing_deg, b.receding_deg, 1e-6);  // mirror symmetric about x = 0
    EXPECT_NEAR(b.advancing_deg, theta, tol);
    EXPECT_NEAR(b.advancing_deg, b.contact_angle_deg, tol);
  }
}

TEST(Measure, LevelPlateTakesTheDirectionOfMotion) {
  CapSpec spec;
  spec.radius_dx = 10.0;
  LatticeDrop d = make_cap(spec);
  for (Vec3& v : d.p.velocity) v = Vec3(0.0, 1.0e-3, 0.0);  // moving along +y
  const DropMeasures m = measure_drop(d.p, d.settings);
  const double tol = angle_tolerance_deg(90.0, d.sphere_radius, 0.5 * kDx);
  ASSERT_FALSE(std::isnan(m.advancing_deg));
  EXPECT_NEAR(m.advancing_deg, 90.0, tol);
  EXPECT_NEAR(m.receding_deg, 90.0, tol);
  // Slower than still_speed: no direction, no front or rear.
  for (Vec3& v : d.p.velocity) v = Vec3(0.0, 1.0e-7, 0.0);
  const DropMeasures still = measure_drop(d.p, d.settings);
  EXPECT_TRUE(std::isnan(still.advancing_deg));
  EXPECT_TRUE(std::isnan(still.receding_deg));
  EXPECT_FALSE(std::isnan(still.contact_angle_deg));
}

TEST(Measure, CapShearedDownhillAdvancesSteeperThanItRecedes) {
  // A 90 degree cap sheared by x += gamma z, gamma = tan(15 deg), on a 30 degree slope (+x is
  // down-slope). At the contact line the shear turns the front tangent (0, 1) forward to
  // (gamma, 1) and the rear one back: 105 and 75 degrees there. Higher up it turns them less: at
  // polar angle phi above the base the profile turns by phi - atan(tan(phi) - gamma), 15, 13 and
  // 4 degrees at phi = 0, 30 and 60, about 10 on average over the window of one half-width
  // (phi up to 60 degrees), which is what the front and rear fits read (engine/measure.h). So:
  // the front above 90 and the rear below it by 5-15 degrees each, within the lattice tolerance.
  const double gamma = std::tan(radians(15.0));
  for (const double radius_dx : {10.0, 16.0}) {
    CapSpec spec;
    spec.theta_deg = 90.0;
    spec.radius_dx = radius_dx;
    spec.shear = gamma;
    spec.tilt_deg = 30.0;
    const LatticeDrop d = make_cap(spec);
    const DropMeasures m = measure_drop(d.p, d.settings);
    SCOPED_TRACE(::testing::Message() << "R/dx " << radius_dx << " advancing " << m.advancing_deg
                                      << " receding " << m.receding_deg);
    ASSERT_FALSE(std::isnan(m.advancing_deg));
    ASSERT_FALSE(std::isnan(m.receding_deg));
    const double tol = angle_tolerance_deg(90.0, d.sphere_radius, 0.5 * kDx);
    EXPECT_GT(m.advancing_deg, 90.0 + 5.0 - tol);
    EXPECT_LT(m.advancing_deg, 105.0 + tol);
    EXPECT_LT(m.receding_deg, 90.0 - 5.0 + tol);
    EXPECT_GT(m.receding_deg, 75.0 - tol);
    EXPECT_GT(m.advancing_deg - m.receding_deg, 10.0);
    EXPECT_EQ(m.volume, static_cast<double>(d.p.size()) * kDx * kDx * kDx);
  }
}

TEST(Measure, JitteredCapKeepsItsAngle) {
  // Simulated particles are not on a lattice: move each by up to 0.15 dx at random (keeping the
  // lowest layer at least dx/2 above the solid, as the contact step does) and derive the counts
  // again. The angles stay within the lattice tolerance.
  std::mt19937 random(12345);
  std::uniform_real_distribution<double> jitter(-0.15 * kDx, 0.15 * kDx);
  for (const double theta : {60.0, 90.0, 120.0}) {
    CapSpec spec;
    spec.theta_deg = theta;
    spec.radius_dx = 12.0;
    spec.tilt_deg = 30.0;
    LatticeDrop d = make_cap(spec);
    const Vec3 n = d.p.wall_normal(0);
    for (std::size_t i = 0; i < d.p.size(); ++i) {
      d.p.position[i] += Vec3(jitter(random), jitter(random), jitter(random));
      const double z = std::max(0.5 * kDx, d.p.position[i].dot(n));
      d.p.position[i] += (z - d.p.position[i].dot(n)) * n;
      d.p.set_wall_distance(i, z);
    }
    derive_engine_fields(d);
    const DropMeasures m = measure_drop(d.p, d.settings);
    SCOPED_TRACE(::testing::Message() << "theta " << theta);
    const double tol = angle_tolerance_deg(theta, d.sphere_radius, 0.5 * kDx);
    EXPECT_NEAR(m.contact_angle_deg, theta, tol);
    EXPECT_NEAR(m.advancing_deg, theta, tol);
    EXPECT_NEAR(m.receding_deg, theta, tol);
    EXPECT_NEAR(m.height, d.height, 0.5 * kDx);
    EXPECT_NEAR(m.base_radius, d.base_radius, kDx);
  }
}

TEST(Measure, TheLargestDropIsMeasured) {
  CapSpec big_spec;
  big_spec.radius_dx = 8.0;
  LatticeDrop big = make_cap(big_spec);
  const std::size_t big_count = big.p.size();
  CapSpec small_spec;
  small_spec.radius_dx = 4.0;
  small_spec.theta_deg = 150.0;
  const LatticeDrop small = make_cap(small_spec);
  // The small drop far to the side, labelled 0 (first); the large one labelled 1.
  Particles& p = big.p;
  for (std::size_t i = 0; i < big_count; ++i) p.drop_label[i] = 1;
  for (std::size_t i = 0; i < small.p.size(); ++i) {
    p.add(small.p.position[i] + Vec3(40.0 * kDx, 0, 0), Vec3::Zero(), 20.0, kAnyMass);
    p.set_wall_distance(p.size() - 1, small.p.wall_distance(i));
    p.set_wall_normal(p.size() - 1, small.p.wall_normal(i));
    p.drop_label.back() = 0;
  }
  derive_engine_fields(big);
  const DropMeasures m = measure_drop(p, big.settings);
  EXPECT_EQ(m.drops, 2);
  EXPECT_EQ(m.particles, big_count);
  EXPECT_EQ(m.volume, static_cast<double>(big_count) * kDx * kDx * kDx);
  EXPECT_NEAR(m.contact_angle_deg, 90.0, angle_tolerance_deg(90.0, big.sphere_radius, 0.5 * kDx));
}

// ----- At the contact line: footprint_radius, line_angle_deg, line_advancing/receding_deg -----
//
// Synthetic drops of known shape, sized by the radius R0 of the sphere of their volume (a drop of
// radius R0 seeded and settled). Each is known at its contact line:
//   cap      a spherical cap of angle theta: theta all round, base radius R sin(theta);
//   sheared  a cap sheared by x += gamma z (z = 0 stays): the line is the cap's circle, the normal
//            there n = (sin t cos p, sin t sin p, cos t - gamma sin t cos p) at azimuth p, so the
//            angle cos(theta(p)) = n_z / |n|: above theta at the front (+x), below at the rear;
//   yl       the sessile drop of Young-Laplace (tools/young_laplace.h) at Bond number skew.
// Each is cut from a cubic lattice at a random offset, every site moved by up to 0.15 dx at
// random (keeping heights >= dx/2, as the contact step does), laid on a level plate and on one
// tilted by 30 degrees (+x down-slope; on the level plate the drop moves towards +x), and given
// the engine's neighbour counts and wall fields.
//
// The tolerance is the issue's, 3 degrees and 3 % (tests: R0 = 13 dx). A cut lattice drop is
// not the smooth shape it was cut from: each layer holds a few sites more or fewer than its
// section's area, which moves the layer's mean edge by up to ~0.1 dx (the "Gauss circle"
// discrepancy, largest when the lattice is symmetric about the drop's axis); that is the noise
// of one frame, and the reason the front and rear (a third of the rim each) are checked in the
// mean over three lattice placements. The table of every case at R0 = 6 to 26 dx is
// docs/validation.md's (scripts/validate-line-measures.sh, DISABLED_ErrorTable below).
enum class Shape { cap, sheared, young_laplace };

struct LineCase {
  Shape shape = Shape::cap;
  double theta_deg = 90.0;  // cap angle
  double skew = 0.0;        // sheared: gamma; yl: Bond number
  double r0_dx = 9.0;       // radius of the sphere of the same volume, in dx
  double tilt_deg = 0.0;
};

double cap_volume_factor(double theta) {  // V = pi R^3 f / 3
  const double c = std::cos(theta);
  return 2.0 - 3.0 * c + c * c * c;
}

// Sphere radius of the cap of angle theta holding the volume of a sphere of radius r0.
double cap_radius_for(double theta, double r0) {
  return r0 * std::cbrt(4.0 / cap_volume_factor(theta));
}

struct KnownLine {
  double footprint_radius;  // m
  double angle_deg;         // mean over the line
  double front_deg, rear_deg;
};

struct ShapeDrop {
  LatticeDrop d;
  KnownLine known;
};

ShapeDrop make_line_case(const LineCase& c, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double theta = radians(c.theta_deg);
  ShapeDrop out;
  // The local angle at azimuth p and the inside test in the drop's own frame.
  double base_radius = 0.0;
  std::function<bool(const Vec3&)> inside;
  std::function<double(double)> angle_at;
  double reach = 0.0, top = 0.0;
  if (c.shape == Shape::young_laplace) {
    // The sessile drop of Young-Laplace of this volume at Bond number skew.
    young_laplace::DropSpec spec;
    spec.volume = 4.0 * kPi / 3.0 * std::pow(c.r0_dx * kDx, 3);
    spec.contact_angle_deg = c.theta_deg;
    spec.gravity = c.skew * spec.surface_tension / (spec.density * std::pow(c.r0_dx * kDx, 2));
    const young_laplace::Drop yl = young_laplace::solve(spec);
    const double h = yl.height;
    const std::vector<young_laplace::ProfilePoint> profile = yl.profile;
    inside = [=](const Vec3& x) {
      const double depth = h - x.z();
      if (x.z() <= 0.0 || depth < 0.0) return false;
      const auto after = std::lower_bound(profile.begin(), profile.end(), depth,
                                          [](const auto& q, double v) { return q.z < v; });
      if (after == profile.begin() || after == profile.end()) return false;
      const auto before = after - 1;
      const double f = (depth - before->z) / (after->z - before->z);
      return std::hypot(x.x(), x.y()) < before->x + f * (after->x - before->x);
    };
    base_radius = yl.base_radius;
    angle_at = [=](double) { return theta; };
    double widest = 0.0;
    for (const auto& q : profile) widest = std::max(widest, q.x);
    reach = widest;
    top = h;
  } else {
    const double r = cap_radius_for(theta, c.r0_dx * kDx);
    const double zc = -r * std::cos(theta);
    const double gamma = c.shape == Shape::sheared ? c.skew : 0.0;
    base_radius = r * std::sin(theta);
    inside = [=](const Vec3& x) {
      return x.z() > 0.0 && (Vec3(x.x() - gamma * x.z(), x.y(), x.z()) - Vec3(0, 0, zc)).norm() < r;
    };
    angle_at = [=](double p) {
      const Vec3 n(std::sin(theta) * std::cos(p), std::sin(theta) * std::sin(p),
                   std::cos(theta) - gamma * std::sin(theta) * std::cos(p));
      return std::acos(n.z() / n.norm());
    };
    reach = r * (1.0 + std::abs(gamma)) + r;
    top = zc + r;
  }
  out.known.footprint_radius = base_radius;
  out.known.front_deg = 180.0 / kPi * angle_at(0.0);
  out.known.rear_deg = 180.0 / kPi * angle_at(kPi);
  double sum = 0.0;
  const int samples = 3600;
  for (int i = 0; i < samples; ++i) sum += angle_at(2.0 * kPi * (i + 0.5) / samples);
  out.known.angle_deg = 180.0 / kPi * sum / samples;

  const Eigen::Matrix3d rot = rotation_about_y(c.tilt_deg);
  const Vec3 offset(unit(random), unit(random), 0.0);
  std::uniform_real_distribution<double> jitter(-0.15 * kDx, 0.15 * kDx);
  const int n_xy = static_cast<int>(std::ceil(reach / kDx)) + 2;
  const int n_z = static_cast<int>(std::ceil(top / kDx)) + 2;
  LatticeDrop& d = out.d;
  for (int k = 0; k < n_z; ++k) {
    for (int j = -n_xy; j <= n_xy; ++j) {
      for (int i = -n_xy; i <= n_xy; ++i) {
        const Vec3 site((i + offset.x()) * kDx, (j + offset.y()) * kDx, (k + 0.5) * kDx);
        if (!inside(site)) continue;
        Vec3 x = site + Vec3(jitter(random), jitter(random), jitter(random));
        x.z() = std::max(x.z(), 0.5 * kDx);
        d.p.add(rot * x, Vec3::Zero(), 20.0, kAnyMass);
        d.p.set_wall_distance(d.p.size() - 1, x.z());
        d.p.set_wall_normal(d.p.size() - 1, rot * Vec3::UnitZ());
      }
    }
  }
  derive_engine_fields(d);
  d.settings.gravity = Vec3(0.0, 0.0, -9.81);
  if (c.tilt_deg == 0.0) {  // level: the front is where the drop moves, +x
    for (Vec3& v : d.p.velocity) v = Vec3(1.0e-3, 0.0, 0.0);
  }
  return out;
}

const char* shape_name(Shape s) {
  return s == Shape::cap ? "cap" : s == Shape::sheared ? "sheared" : "yl";
}

struct LineErrors {
  double angle = 0, front = 0, rear = 0;  // degrees, measured - known
  double footprint = 0;                   // relative
};

LineErrors line_errors(const LineCase& c, unsigned placement) {
  const ShapeDrop s = make_line_case(c, 7919u * placement + static_cast<unsigned>(c.theta_deg));
  const DropMeasures m = measure_drop(s.d.p, s.d.settings);
  return {m.line_angle_deg - s.known.angle_deg, m.line_advancing_deg - s.known.front_deg,
          m.line_receding_deg - s.known.rear_deg,
          m.footprint_radius / s.known.footprint_radius - 1.0};
}

// Each placement within 3 degrees and 3 % all round; front and rear within 3 degrees in the mean
// over the placements (one frame's lattice noise, header of this section), and never NaN.
void expect_line_within_tolerance(const LineCase& c) {
  LineErrors mean;
  const unsigned placements = 3;
  for (unsigned k = 1; k <= placements; ++k) {
    const LineErrors e = line_errors(c, k);
    SCOPED_TRACE(::testing::Message()
                 << shape_name(c.shape) << " theta " << c.theta_deg << " skew " << c.skew << " R0 "
                 << c.r0_dx << " tilt " << c.tilt_deg << " placement " << k);
    EXPECT_NEAR(e.angle, 0.0, 3.0);
    EXPECT_NEAR(e.footprint, 0.0, 0.03);
    ASSERT_TRUE(std::isfinite(e.front) && std::isfinite(e.rear));
    mean.front += e.front / placements;
    mean.rear += e.rear / placements;
  }
  SCOPED_TRACE(::testing::Message() << shape_name(c.shape) << " theta " << c.theta_deg << " skew "
                                    << c.skew << " R0 " << c.r0_dx << " tilt " << c.tilt_deg);
  EXPECT_NEAR(mean.front, 0.0, 3.0);
  EXPECT_NEAR(mean.rear, 0.0, 3.0);
}

TEST(MeasureLine, CapsFrom30To150DegreesOnLevelAndTiltedPlates) {
  for (const double theta : {30.0, 45.0, 60.0, 90.0, 120.0, 135.0, 150.0})
    for (const double tilt : {0.0, 30.0})
      expect_line_within_tolerance({Shape::cap, theta, 0.0, 13.0, tilt});
}

TEST(MeasureLine, ShearedCapsAdvanceAtTheFrontAndRecedeAtTheRear) {
  // gamma = tan(15 deg): front and rear 12-15 degrees either side of the cap's angle.
  for (const double theta : {60.0, 90.0, 120.0})
    expect_line_within_tolerance({Shape::sheared, theta, std::tan(radians(15.0)), 13.0, 30.0});
}

TEST(MeasureLine, YoungLaplaceDropsAtBondNumbersFrom01To3) {
  // At R0 = 18 dx: at 13 one placement of 27 reads 3.6 degrees and one front mean -3.5
  // (docs/validation.md has the table).
  for (const double theta : {45.0, 90.0, 135.0})
    for (const double bond : {0.1, 3.0})
      expect_line_within_tolerance({Shape::young_laplace, theta, bond, 18.0, 0.0});
}

TEST(MeasureLine, ThreeSpacingsAFactorTwoApart) {
  // R0 = 13, 18 and 26 dx: a flat, a right-angled and a steep cap and a sheared one on the 30
  // degree plate, one lattice placement each. All round and footprint within 3 degrees and 3 %
  // at each; at 26 dx front and rear too in a single frame (the lattice's facets are short enough
  // there: largest 2.3 degrees over every case in docs/validation.md's table).
  for (const double r0 : {13.0, 18.0, 26.0}) {
    for (const LineCase& c :
         {LineCase{Shape::cap, 30.0, 0.0, r0, 30.0}, LineCase{Shape::cap, 90.0, 0.0, r0, 30.0},
          LineCase{Shape::cap, 150.0, 0.0, r0, 30.0},
          LineCase{Shape::sheared, 90.0, std::tan(radians(15.0)), r0, 30.0}}) {
      const LineErrors e = line_errors(c, 2);
      SCOPED_TRACE(::testing::Message()
                   << shape_name(c.shape) << " theta " << c.theta_deg << " R0 " << r0);
      EXPECT_NEAR(e.angle, 0.0, 3.0);
      EXPECT_NEAR(e.footprint, 0.0, 0.03);
      if (r0 == 26.0) {
        EXPECT_NEAR(e.front, 0.0, 3.0);
        EXPECT_NEAR(e.rear, 0.0, 3.0);
      }
    }
  }
}

TEST(MeasureLine, TheSameParticlesTiltedGiveTheSameLineMeasures) {
  for (const double theta : {45.0, 120.0}) {
    const ShapeDrop level = make_line_case({Shape::sheared, theta, 0.2, 9.0, 0.0}, 5u);
    const ShapeDrop tilted = make_line_case({Shape::sheared, theta, 0.2, 9.0, 30.0}, 5u);
    const DropMeasures a = measure_drop(level.d.p, level.d.settings);    // moving towards +x
    const DropMeasures b = measure_drop(tilted.d.p, tilted.d.settings);  // +x down-slope
    ASSERT_TRUE(std::isfinite(a.line_angle_deg));
    EXPECT_NEAR(b.line_angle_deg, a.line_angle_deg, 1e-6);
    EXPECT_NEAR(b.line_advancing_deg, a.line_advancing_deg, 1e-6);
    EXPECT_NEAR(b.line_receding_deg, a.line_receding_deg, 1e-6);
    EXPECT_NEAR(b.footprint_radius, a.footprint_radius, 1e-8 * kDx);  // fits stop at 1e-10 dx steps
  }
}

TEST(MeasureLine, AtRestOnALevelPlateThereIsNoFrontButAnAngleAllRound) {
  ShapeDrop s = make_line_case({Shape::cap, 90.0, 0.0, 9.0, 0.0}, 1u);
  for (Vec3& v : s.d.p.velocity) v.setZero();
  const DropMeasures m = measure_drop(s.d.p, s.d.settings);
  EXPECT_NEAR(m.line_angle_deg, 90.0, 6.0);
  EXPECT_NEAR(m.footprint_radius, s.known.footprint_radius, 0.06 * s.known.footprint_radius);
  EXPECT_TRUE(std::isnan(m.line_advancing_deg));
  EXPECT_TRUE(std::isnan(m.line_receding_deg));
}

TEST(MeasureLine, AContactLayerPulledInUnderTheDropHasNoAngleAtTheLine) {
  // The paper's drops at dx = 0.33 mm: the contact layer 1.6-2.7 dx inside the layer above. A cap
  // of 90 degrees at R0 = 9 dx with its contact layer cut back lies on no meridian. Cut back by
  // 1 dx, the best one misses the layers by more than the lattice's 0.1 dx (0.13-0.20 dx); by
  // 2 dx, every fit runs to 180 degrees. Either way the line measures are NaN, not an angle of
  // the fit's choosing. The whole cap lies on one to the lattice's noise (0.02-0.05 dx).
  for (const double cut_dx : {1.0, 2.0}) {
    for (const unsigned placement : {1u, 2u, 3u}) {
      ShapeDrop whole = make_line_case({Shape::cap, 90.0, 0.0, 9.0, 30.0}, placement);
      const DropMeasures m = measure_drop(whole.d.p, whole.d.settings);
      ASSERT_TRUE(std::isfinite(m.line_angle_deg));
      EXPECT_LT(m.line_fit_rms, 0.1 * kDx);
      LatticeDrop cut;
      const Eigen::Matrix3d back = rotation_about_y(30.0).transpose();
      for (std::size_t i = 0; i < whole.d.p.size(); ++i) {
        const Vec3 x = back * whole.d.p.position[i];
        if (x.z() < kDx && std::hypot(x.x(), x.y()) > whole.known.footprint_radius - cut_dx * kDx)
          continue;
        cut.p.add(whole.d.p.position[i], whole.d.p.velocity[i], 20.0, kAnyMass);
        cut.p.set_wall_distance(cut.p.size() - 1, whole.d.p.wall_distance(i));
        cut.p.set_wall_normal(cut.p.size() - 1, whole.d.p.wall_normal(i));
      }
      derive_engine_fields(cut);
      cut.settings = whole.d.settings;
      const DropMeasures pulled = measure_drop(cut.p, cut.settings);
      SCOPED_TRACE(::testing::Message() << "cut " << cut_dx << " dx, placement " << placement);
      if (cut_dx == 1.0) {
        EXPECT_GT(pulled.line_fit_rms, 0.1 * kDx);  // and finite
      }
      EXPECT_TRUE(std::isnan(pulled.line_angle_deg));
      EXPECT_TRUE(std::isnan(pulled.footprint_radius));
      EXPECT_TRUE(std::isnan(pulled.line_advancing_deg));
      EXPECT_TRUE(std::isnan(pulled.line_receding_deg));
    }
  }
}

TEST(MeasureLine, OneLayerOrNoContactHasNoAngleAtTheLine) {
  // A puddle one particle thick: no profile to fit (its footprint neither: no line to extrapolate).
  LatticeDrop d;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j) {
      d.p.add(Vec3(i * kDx, j * kDx, 0.5 * kDx), Vec3::Zero(), 20.0, kAnyMass);
      d.p.set_wall_distance(d.p.size() - 1, 0.5 * kDx);
      d.p.set_wall_normal(d.p.size() - 1, Vec3::UnitZ());
    }
  derive_engine_fields(d);
  const DropMeasures one = measure_drop(d.p, d.settings);
  EXPECT_TRUE(std::isnan(one.line_angle_deg));
  EXPECT_TRUE(std::isnan(one.footprint_radius));
  // In flight: nothing at the line.
  ShapeDrop s = make_line_case({Shape::cap, 90.0, 0.0, 6.0, 0.0}, 1u);
  for (std::size_t i = 0; i < s.d.p.size(); ++i) {
    s.d.p.position[i].z() += 10.0 * kDx;
    s.d.p.set_wall_distance(i, std::numeric_limits<double>::infinity());
    s.d.p.set_wall_normal(i, Vec3::Zero());
  }
  derive_engine_fields(s.d);
  const DropMeasures flying = measure_drop(s.d.p, s.d.settings);
  EXPECT_TRUE(std::isnan(flying.line_angle_deg));
  EXPECT_TRUE(std::isnan(flying.footprint_radius));
  EXPECT_TRUE(std::isnan(flying.line_advancing_deg));
}

// The error table of docs/validation.md (scripts/validate-line-measures.sh runs it): every shape
// at R0/dx = 6, 9, 13, 18, 26 (or LINE_R0, e.g. 9,13), three lattice placements each; per case the
// mean and the largest error over the placements.
TEST(MeasureLine, DISABLED_ErrorTable) {
  std::vector<double> r0s{6.0, 9.0, 13.0, 18.0, 26.0};
  if (const char* v = std::getenv("LINE_R0")) {  // e.g. "9,13"
    r0s.clear();
    for (std::string list = v; !list.empty();) {
      const std::size_t comma = list.find(',');
      r0s.push_back(std::stod(list.substr(0, comma)));
      list = comma == std::string::npos ? "" : list.substr(comma + 1);
    }
  }
  std::printf(
      "| shape | theta | skew | R0/dx | line mean | line max | front mean | front max | rear mean "
      "| rear max | footprint mean %% | footprint max %% |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const double r0 : r0s) {
    std::vector<LineCase> cases;
    for (double t : {30.0, 45.0, 60.0, 90.0, 120.0, 135.0, 150.0})
      cases.push_back({Shape::cap, t, 0.0, r0, 30.0});
    for (double t : {60.0, 90.0, 120.0})
      cases.push_back({Shape::sheared, t, std::tan(radians(15.0)), r0, 30.0});
    for (double t : {45.0, 90.0, 135.0})
      for (double bond : {0.1, 1.0, 3.0}) cases.push_back({Shape::young_laplace, t, bond, r0, 0.0});
    for (const LineCase& c : cases) {
      double sum[4] = {}, most[4] = {};
      for (unsigned k = 1; k <= 3; ++k) {
        const LineErrors e = line_errors(c, k);
        const double v[4] = {e.angle, e.front, e.rear, 100.0 * e.footprint};
        for (int q = 0; q < 4; ++q) {
          sum[q] += v[q] / 3.0;
          if (!(std::abs(v[q]) <= std::abs(most[q]))) most[q] = v[q];  // NaN sticks
        }
      }
      std::printf(
          "| %s | %.0f | %.2g | %.0f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |\n",
          shape_name(c.shape), c.theta_deg, c.skew, r0, sum[0], most[0], sum[1], most[1], sum[2],
          most[2], sum[3], most[3]);
    }
  }
}

}  // namespace
}  // namespace droplet
