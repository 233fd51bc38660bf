// Contact on hard geometry, through whole runs: open (zero-thickness) surfaces are two-sided
// and never passed through, and nothing ends up inside a solid or absurdly fast on the
// committed CAD part and grooved plate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "cli/setup.h"
#include "scenes/scene.h"

namespace droplet {
namespace {

// A 1 mm drop at R/5 resolution (about 500 particles) keeps each run to seconds.
constexpr double kRadius = 1.0e-3;
constexpr double kSpacing = 2.0e-4;

// A level plate at z = 0 (an open surface: 10 mm x 10 mm, front side up), a drop of radius
// kRadius centred at `centre` with `velocity`, and gravity `gravity_z`.
std::string under_plate_scene(const Vec3& centre, const Vec3& velocity, double gravity_z) {
  std::ostringstream s;
  auto vec = [&](const Vec3& v) { s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]"; };
  s.precision(17);
  s << "name: test\n"
       "time: { end: 1, output_interval: 0.1 }\n"
       "domain: { min: [-0.03, -0.03, -0.03], max: [0.03, 0.03, 0.03] }\n"
       "fluid: { particle_spacing: " << kSpacing << ", gravity: [0, 0, " << gravity_z << "] }\n"
       "model: { tension_c: 1.0e-5, remove_net_tension: true, evaporation_temperature: 100 }\n"
       "drops:\n"
       "  - { radius: " << kRadius << ", position: ";
  vec(centre);
  s << ", velocity: ";
  vec(velocity);
  s << ", temperature: 20 }\n"
       "surfaces:\n"
       "  - { slope_deg: 0, length: 0.01, width: 0.01 }\n"
       "air: { temperature: 20 }\n";
  return s.str();
}

double highest_z(const Particles& p) {
  double z = -std::numeric_limits<double>::infinity();
  for (const Vec3& x : p.position) z = std::max(z, x.z());
  return z;
}

double centroid_z(const Particles& p) {
  double z = 0;
  for (const Vec3& x : p.position) z += x.z();
  return z / static_cast<double>(p.size());
}

TEST(ContactOpenSurface, DropUnderAPlateIsHeldBelowIt) {
  // Gravity up presses the drop against the underside of the plate. One-sided contact would
  // count every particle within 2h below the plate as inside and put it on top.
  const double lift = kRadius + 0.5 * kSpacing;
  BuiltScene built = build_scene(scenes::parse_scene(
      under_plate_scene(Vec3(0, 0, -lift), Vec3::Zero(), 9.81), "under.yaml"));
  Simulation& sim = *built.simulation;
  const std::size_t count = sim.particles().size();
  ASSERT_GT(count, 300u);
  // The first layer sits dx/2 below the plate; the contact keeps it at least that far.
  EXPECT_LE(highest_z(sim.particles()), -0.5 * kSpacing * (1 - 1e-9));
  while (sim.time() < 0.03) {
    sim.step();
    ASSERT_LT(highest_z(sim.particles()), 0.0) << "a particle went through the plate at t = " << sim.time();
  }
  EXPECT_EQ(sim.particles().size(), count);
  // Pushed away downward, not pulled through: the drop hangs under the plate, flattened by the
  // weak tension into a puddle more than two layers thick (centroid over a spacing below).
  EXPECT_LT(centroid_z(sim.particles()), -kSpacing);
  // The wall is seen from below: the normal of every particle within reach points down.
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    if (sim.particles().wall_surface[i] >= 0) {
      EXPECT_LT(sim.particles().wall_normal[i].z(), 0.0);
    }
}

TEST(ContactOpenSurface, ParticlesBelowThePlateEdgeAreNotPutOnTop) {
  // A drop centred under the plate's edge (x = 5 mm), falling away from it: the particles
  // within reach of the rim from below must stay below.
  const double lift = kRadius + 0.5 * kSpacing;
  BuiltScene built = build_scene(scenes::parse_scene(
      under_plate_scene(Vec3(0.005, 0, -lift), Vec3::Zero(), -9.81), "edge.yaml"));
  Simulation& sim = *built.simulation;
  EXPECT_LT(highest_z(sim.particles()), 0.0);
  while (sim.time() < 0.02) {
    sim.step();
    ASSERT_LT(highest_z(sim.particles()), 0.0) << "t = " << sim.time();
  }
}

}  // namespace
}  // namespace droplet
