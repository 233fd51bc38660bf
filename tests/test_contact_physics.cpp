// Contact on hard geometry, through whole runs: open (zero-thickness) surfaces are two-sided
// and never passed through, and nothing ends up inside a solid or absurdly fast on the
// committed CAD part and grooved plate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "scenes/scene.h"
#include "setup/setup.h"

namespace droplet {
namespace {

// A 1 mm drop at R/5 resolution (about 500 particles) keeps each run to seconds.
constexpr double kRadius = 1.0e-3;
constexpr double kSpacing = 2.0e-4;

// A level plate at z = 0 (an open surface: 10 mm x 10 mm, front side up), a drop of radius
// kRadius centred at `centre` with `velocity`, and gravity `gravity_z`.
std::string under_plate_scene(const Vec3& centre, const Vec3& velocity, double gravity_z,
                              double radius = kRadius, const std::string& extra_fluid = "",
                              double plate = 0.01) {
  std::ostringstream s;
  auto vec = [&](const Vec3& v) { s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]"; };
  s.precision(17);
  s << "name: test\n"
       "time: { end: 1, output_interval: 0.1 }\n"
       "domain: { min: [-0.03, -0.03, -0.03], max: [0.03, 0.03, 0.03] }\n"
       "fluid: { particle_spacing: "
    << kSpacing << ", gravity: [0, 0, " << gravity_z << "]" << extra_fluid
    << " }\n"
       "model: { tension_c: 1.0e-5, remove_net_tension: true, evaporation_temperature: 100 }\n"
       "drops:\n"
       "  - { radius: "
    << radius << ", position: ";
  vec(centre);
  s << ", velocity: ";
  vec(velocity);
  s << ", temperature: 20 }\n"
       "surfaces:\n"
       "  - { slope_deg: 0, length: "
    << plate << ", width: " << plate
    << " }\n"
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
  BuiltScene built = build_scene(
      scenes::parse_scene(under_plate_scene(Vec3(0, 0, -lift), Vec3::Zero(), 9.81), "under.yaml"));
  Simulation& sim = *built.simulation;
  const std::size_t count = sim.particles().size();
  ASSERT_GT(count, 300u);
  // The first layer sits dx/2 below the plate; the contact keeps it at least that far.
  EXPECT_LE(highest_z(sim.particles()), -0.5 * kSpacing * (1 - 1e-9));
  while (sim.time() < 0.03) {
    sim.step();
    ASSERT_LT(highest_z(sim.particles()), 0.0)
        << "a particle went through the plate at t = " << sim.time();
  }
  EXPECT_EQ(sim.particles().size(), count);
  // Pushed away downward, not pulled through: the drop hangs under the plate, flattened by the
  // weak tension into a puddle more than two layers thick (centroid over a spacing below).
  EXPECT_LT(centroid_z(sim.particles()), -kSpacing);
  // The wall is seen from below: the normal of every particle within reach points down.
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    if (sim.particles().wall_surface(i) >= 0) {
      EXPECT_LT(sim.particles().wall_normal(i).z(), 0.0);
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

struct Shot {
  double angle_deg;  // from the plate normal, in the x-z plane
  double speed;      // m/s
  double side;       // +1: fired down at the front side, -1: fired up at the back side
};

class ContactThinShell : public testing::TestWithParam<Shot> {};

TEST_P(ContactThinShell, DropsFiredAtAnOpenPlateNeverGoThrough) {
  // A 0.6 mm drop fired at a 20 mm level plate, with a weak sound speed (0.5 m/s) and a Courant
  // number of 1, so that a particle moves up to h v / (c0 + v) per step: at 2 m/s 1.04 dx, more
  // than the contact radius dx/2 (at 1 m/s 0.87 dx), so end-of-step overlap alone would let
  // particles through. No gravity: only the plate stops them.
  const Shot shot = GetParam();
  const double a = shot.angle_deg * std::numbers::pi / 180.0;
  const double radius = 6e-4, gap = 4e-4;  // the drop's surface starts 0.4 mm from the plate
  const Vec3 direction(std::sin(a), 0, -shot.side * std::cos(a));
  const Vec3 centre = -(radius + gap) / std::cos(a) * direction;  // aimed at the plate's centre
  BuiltScene built =
      build_scene(scenes::parse_scene(under_plate_scene(centre, shot.speed * direction, 0.0, radius,
                                                        ", sound_speed: 0.5, cfl: 1", 0.02),
                                      "shot.yaml"));
  Simulation& sim = *built.simulation;
  const Particles& p = sim.particles();
  const std::size_t count = p.size();
  double longest_step = 0;
  // Until the drop has had time to reach the plate and spread twice over.
  const double end = 3.0 * (radius + gap) / shot.speed;
  while (sim.time() < end) {
    std::vector<Vec3> before = p.position;
    sim.step();
    ASSERT_EQ(p.size(), count);
    for (std::size_t i = 0; i < p.size(); ++i) {
      longest_step = std::max(longest_step, (p.position[i] - before[i]).norm());
      // Over the plate (it spans +-10 mm; nothing gets near its rim in this time) no particle
      // is on the far side or on the plate itself.
      ASSERT_GT(shot.side * p.position[i].z(), 0.0)
          << "particle " << p.id[i] << " at t = " << sim.time();
      // and the two-sided distance (re-probed) is positive
      const auto probe = collision::seen_from(sim.solids()->probe(p.position[i], 1.0),
                                              p.position[i], p.position[i]);
      ASSERT_GT(probe.signed_distance, 0.0);
      ASSERT_GT(shot.side * probe.normal.z(), 0.0);
    }
  }
  // The plate stopped it: nothing kept going along the plate normal, and some steps were
  // longer than the contact radius (so the sweep, not the overlap test, held them).
  if (shot.speed >= 2.0) {
    EXPECT_GT(longest_step, 0.5 * kSpacing);
  }
}

INSTANTIATE_TEST_SUITE_P(Shots, ContactThinShell,
                         testing::Values(Shot{0, 2.0, 1}, Shot{30, 2.0, 1}, Shot{60, 2.0, 1},
                                         Shot{0, 1.0, 1}, Shot{30, 3.0, 1}, Shot{0, 2.0, -1},
                                         Shot{45, 2.0, -1}),
                         [](const testing::TestParamInfo<Shot>& shot_info) {
                           const Shot& s = shot_info.param;
                           return std::string(s.side > 0 ? "front" : "back") + "_" +
                                  std::to_string(int(s.angle_deg)) + "deg_" +
                                  std::to_string(int(10 * s.speed)) + "dm_s";
                         });

// ---------------------------------------------------------------------------------------------
// FCL and Bullet through a whole run on the CAD part: they find the same candidate triangles
// and share the exact narrow phase (ties to the lower index), so every contact flag and every
// bit of the state agree.

struct RunRecord {
  std::vector<int> contact_counts;  // particles in contact, every 1 ms
  std::vector<double> state;        // positions and velocities at the end
};

RunRecord cad_part_run(scenes::CollisionBackend backend, double end) {
  scenes::Scene scene = scenes::load_scene(
      std::string(DROPLET_SOURCE_DIR) + "/scenes/cad_part.yaml", {{"threads", "1"}});
  scene.collision.backend = backend;
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const Particles& p = sim.particles();
  RunRecord r;
  double next = 0;
  while (sim.time() < end) {
    sim.step();
    if (sim.time() < next) continue;
    next += 1e-3;
    int contacts = 0;
    for (const std::uint8_t c : p.in_contact) contacts += c;
    r.contact_counts.push_back(contacts);
  }
  for (std::size_t i = 0; i < p.size(); ++i)
    r.state.insert(r.state.end(), {p.position[i].x(), p.position[i].y(), p.position[i].z(),
                                   p.velocity[i].x(), p.velocity[i].y(), p.velocity[i].z()});
  return r;
}

TEST(ContactBackends, CadPartRunIsBitIdenticalOnFclAndBullet) {
  const RunRecord fcl = cad_part_run(scenes::CollisionBackend::fcl, 0.02);
  const RunRecord bullet = cad_part_run(scenes::CollisionBackend::bullet, 0.02);
  EXPECT_EQ(fcl.contact_counts, bullet.contact_counts);
  ASSERT_FALSE(fcl.contact_counts.empty());
  EXPECT_GT(fcl.contact_counts.back(), 50);  // both drops touch the part
  EXPECT_EQ(fcl.state, bullet.state);
}

// ---------------------------------------------------------------------------------------------
// Sharp edges, grooves and concave corners: the committed CAD part (a closed solid), grooved
// plate and two-material plate (open sheets), through their own scenes, whole: the drops slide
// and evaporate on the mesh, and every output frame is checked.

struct HardScene {
  const char* file;
};

class ContactHardGeometry : public testing::TestWithParam<HardScene> {};

TEST_P(ContactHardGeometry, NothingInsideTheSolidOrFasterThanItCouldFall) {
  const HardScene hs = GetParam();
  const scenes::Scene scene = scenes::load_scene(
      std::string(DROPLET_SOURCE_DIR) + "/scenes/" + hs.file, {{"threads", "1"}});
  BuiltScene built = build_scene(scene);
  Simulation& sim = *built.simulation;
  const Particles& p = sim.particles();
  const collision::ContactBackend& solids = *sim.solids();
  // The fastest a particle can be without work done on it by the fluid: its start speed plus a
  // fall from where it started to the bottom of the domain, sqrt(v0^2 + 2 g dz). Pressure and
  // tension redistribute that energy between particles, so allow twice it.
  const double g = scene.model.fluid.gravity.norm();
  double start_energy = 0;  // J/kg, the highest v^2/2 + g z of any particle
  for (std::size_t i = 0; i < p.size(); ++i)
    start_energy = std::max(start_energy, 0.5 * p.velocity[i].squaredNorm() +
                                              g * (p.position[i].z() - scene.model.domain_min.z()));
  const double speed_bound = 2.0 * std::sqrt(2.0 * start_energy);
  // The side of the open surfaces each particle starts on (all front).
  double fastest = 0, closest = std::numeric_limits<double>::infinity();
  double next_frame = 0;
  const std::size_t initial = p.size();
  while (sim.time() < scene.time.end && p.size() > 0) {
    sim.step();
    if (sim.time() < next_frame) continue;
    next_frame += scene.time.output_interval;
    for (std::size_t i = 0; i < p.size(); ++i) {
      // The nearest surface point within 10 cm: every point of these parts.
      const collision::SurfaceProbe probe = solids.probe(p.position[i], 0.1);
      ASSERT_GE(probe.surface, 0);
      // Closed solid: not inside. Open sheet: still on the front side it started on.
      ASSERT_GT(probe.signed_distance, 0.0) << "particle " << p.id[i] << " at t = " << sim.time();
      closest = std::min(closest, probe.signed_distance);
      fastest = std::max(fastest, p.velocity[i].norm());
      ASSERT_LT(p.velocity[i].norm(), speed_bound)
          << "particle " << p.id[i] << " at t = " << sim.time();
    }
  }
  std::printf(
      "%s: fastest %.3f m/s (bound %.3f), closest to the solid %.3g dx, evaporated %zu of %zu by "
      "%.3f s\n",
      hs.file, fastest, speed_bound, closest / scene.model.fluid.particle_spacing, sim.evaporated(),
      initial, sim.time());
  // They evaporated on the mesh: every particle, none having left the domain (fallen off).
  EXPECT_EQ(sim.evaporated(), initial);
  EXPECT_EQ(sim.left_domain(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Scenes, ContactHardGeometry,
                         testing::Values(HardScene{"cad_part.yaml"}, HardScene{"grooved.yaml"},
                                         HardScene{"two_materials.yaml"}),
                         [](const testing::TestParamInfo<HardScene>& scene_info) {
                           std::string name = scene_info.param.file;
                           return name.substr(0, name.find('.'));
                         });

}  // namespace
}  // namespace droplet
