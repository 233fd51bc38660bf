// Scene reader: every key, every check, overrides, and the YAML round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "scenes/scene.h"

namespace droplet::scenes {
// GoogleTest prints a scene that differs as its YAML.
void PrintTo(const Scene& s, std::ostream* out) { *out << "\n" << to_yaml(s); }
}  // namespace droplet::scenes

namespace {

using namespace droplet;
using namespace droplet::scenes;
namespace fs = std::filesystem;

const fs::path kSource = DROPLET_SOURCE_DIR;

// `s` without the name of the file it came from, so that scenes read from different files
// compare equal when every field parse_scene sets is (operator== compares every field).
Scene without_source(Scene s) {
  s.source.clear();
  return s;
}

// The SceneError message of parsing `yaml` as scenes/x.yaml, or "" when it parses.
std::string error_of(const std::string& yaml, const std::vector<Override>& overrides = {}) {
  try {
    parse_scene(yaml, "scenes/x.yaml", overrides);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

// A scene that sets every key to a value other than its default.
const char* const kEverything = R"(name: everything
threads: 3
time: { end: 2.5, output_interval: 0.01 }
domain: { min: [-0.1, -0.2, -0.3], max: [0.4, 0.5, 0.6] }
fluid:
  rest_density: 998.2
  particle_spacing: 2.5e-4
  smoothing_ratio: 1.5
  sound_speed: 12.5
  tait_gamma: 3.0
  viscosity_alpha: 0.05
  kinematic_viscosity: 8.9e-7
  cfl: 0.4
  max_time_step: 5.0e-4
  gravity: [0.1, -0.2, -9.7]
  gravity_ramp_time: 0.15
  wall_pressure: consistent
  wall_density: layered
  wall_slip: navier
  wall_slip_length: 2.5e-5
  density_diffusion: 0.05
  neighbour_skin: 0.08
air: { temperature: 41.5 }
model:
  tension_c: 7.2e-5
  neighbour_threshold: 17
  remove_net_tension: true
  tension_threshold_ramp: 12.5
  tension_form: conservative
  tension_wall_adhesion: 0.35
  tension_c_per_length: 0.25
  drag_kr: 1.5e-6
  drag_contact_line_kr: 0.04
  drag_contact_line_friction: 0.75
  drag_pinning: 3.5e-3
  drag_velocity_epsilon: 2.0e-3
  conductivity_k: 0.55
  evaporation_temperature: 33.3
  heat_time_scale: 12.0
  neighbour_heat_rule: symmetric
collision: { backend: fcl }
drops:
  - { shape: sphere, position: [0.001, 0.002, 0.003], radius: 1.5e-3, velocity: [0.1, 0.2, 0.3], temperature: 21.5 }
  - { shape: box, position: [-0.001, 0, 0.01], size: [1e-3, 2e-3, 3e-3], velocity: [0, 0, -0.5], temperature: 18 }
surfaces:
  - { slope_deg: -12.5, length: 0.07, width: 0.02, position: [0.01, 0.02, 0.03], rotation_deg: [1, 2, 3], temperature: 22, conductivity_l: 0.3, friction: 0.25, restitution: 0.5, contact_angle_deg: 75 }
  - { mesh: meshes/part.stl, scale: 0.001, up_axis: y, parts: [body], materials: [steel, ptfe], position: [0, 0, -0.01], rotation_deg: [90, 0, 45], temperature: 40, conductivity_l: 0.5, friction: 1, restitution: 1, tension_c: 9.5e-5,
      material_overrides: { ptfe: { friction: 0.125, tension_c: 2.5e-4 } } }
stop_when_evaporated: false
)";

TEST(SceneDefaults, EmptyMapGivesStructDefaultsAndOneDrop) {
  const Scene s = parse_scene("name: scene\n", "x.yaml");
  Scene expected;
  expected.drops.push_back(DropSpec{});
  EXPECT_EQ(without_source(s), without_source(expected));
  EXPECT_EQ(s.source, fs::path("x.yaml"));
}

TEST(SceneDefaults, DefaultSceneMatchesTheIssue) {
  const Scene s = default_scene();
  EXPECT_EQ(s.name, "default-slope");
  EXPECT_TRUE(s.source.empty());
  ASSERT_EQ(s.drops.size(), 1u);
  ASSERT_EQ(s.surfaces.size(), 1u);
  const DropSpec& d = s.drops[0];
  const SurfaceSpec& p = s.surfaces[0];
  EXPECT_EQ(d.shape, DropSpec::Shape::sphere);
  EXPECT_EQ(d.radius, 2e-3);
  EXPECT_EQ(d.temperature, 20.0);
  EXPECT_EQ(p.kind, SurfaceSpec::Kind::slope);
  EXPECT_EQ(p.slope_deg, 30.0);
  EXPECT_EQ(p.length, 0.08);
  // What the issue asks of the default: air warmer than the drop, so it heats up and
  // evaporates; the exact constants are tuned in scenes/slope.yaml.
  EXPECT_GT(s.model.heat.air_temperature, d.temperature);
  EXPECT_GT(s.model.heat.evaporation_temperature, d.temperature);
  EXPECT_LE(s.model.heat.evaporation_temperature, s.model.heat.air_temperature);
  EXPECT_GE(s.model.heat.heat_time_scale, 1.0);
  EXPECT_GT(s.model.tension.c, 0.0);
  EXPECT_TRUE(s.stop_when_evaporated);
  EXPECT_EQ(s.time.output_interval, 0.05);
  ASSERT_EQ(s.model.surfaces.size(), 1u);
  EXPECT_EQ(s.model.surfaces[0].conductivity_l, 0.05);

  // The drop's centre is radius + dx/2 above the plate along its normal (sin a, 0, cos a),
  // up-slope (x < 0) of the plate centre.
  const double a = p.slope_deg * M_PI / 180.0;
  const Vec3 normal(std::sin(a), 0.0, std::cos(a));
  const double height = (d.position - p.position).dot(normal);
  EXPECT_NEAR(height, d.radius + s.model.fluid.particle_spacing / 2, 1e-6);
  EXPECT_LT(d.position.x(), p.position.x());

  // The whole plate fits in the domain with room to spare.
  const double half_x = p.length / 2 * std::cos(a);
  const double half_z = p.length / 2 * std::sin(a);
  EXPECT_LE(s.model.domain_max.x(), 1.0);
  EXPECT_GE(s.model.domain_max.x(), half_x + 0.01 - 1e-9);
  EXPECT_LE(s.model.domain_min.x(), -half_x - 0.01 + 1e-9);
  EXPECT_GE(s.model.domain_max.y(), p.width / 2 + 0.01 - 1e-9);
  EXPECT_LE(s.model.domain_min.y(), -p.width / 2 - 0.01 + 1e-9);
  EXPECT_GE(s.model.domain_max.z(), half_z + 0.01 - 1e-9);
  EXPECT_LE(s.model.domain_min.z(), -half_z - 0.01 + 1e-9);
  EXPECT_LT(s.drops[0].position.z() + d.radius, s.model.domain_max.z());
}

TEST(SceneDefaults, DefaultsRoundTripThroughYaml) {
  const Scene s = default_scene();
  EXPECT_EQ(without_source(parse_scene(to_yaml(s), "again.yaml")), without_source(s));
  Scene plain;  // no drops, no surfaces: stays so
  EXPECT_EQ(without_source(parse_scene(to_yaml(plain), "plain.yaml")), without_source(plain));
}

TEST(SceneKeys, EveryDocumentedKeyLandsInItsField) {
  const Scene s = parse_scene(kEverything, "/data/scenes/everything.yaml");
  EXPECT_EQ(s.name, "everything");
  EXPECT_EQ(s.threads, 3);
  EXPECT_FALSE(s.stop_when_evaporated);
  EXPECT_EQ(s.time.end, 2.5);
  EXPECT_EQ(s.time.output_interval, 0.01);
  const Model& m = s.model;
  EXPECT_EQ(m.domain_min, Vec3(-0.1, -0.2, -0.3));
  EXPECT_EQ(m.domain_max, Vec3(0.4, 0.5, 0.6));
  EXPECT_EQ(m.fluid.rest_density, 998.2);
  EXPECT_EQ(m.fluid.particle_spacing, 2.5e-4);
  EXPECT_EQ(m.fluid.smoothing_ratio, 1.5);
  EXPECT_EQ(m.fluid.sound_speed, 12.5);
  EXPECT_EQ(m.fluid.tait_gamma, 3.0);
  EXPECT_EQ(m.fluid.viscosity_alpha, 0.05);
  EXPECT_EQ(m.fluid.kinematic_viscosity, 8.9e-7);
  EXPECT_EQ(m.fluid.cfl, 0.4);
  EXPECT_EQ(m.fluid.max_time_step, 5.0e-4);
  EXPECT_EQ(m.fluid.gravity, Vec3(0.1, -0.2, -9.7));
  EXPECT_EQ(m.fluid.gravity_ramp_time, 0.15);
  EXPECT_EQ(m.fluid.wall_pressure, WallPressure::consistent);
  EXPECT_EQ(m.fluid.wall_density, WallDensity::layered);
  EXPECT_EQ(m.fluid.wall_slip, WallSlip::navier);
  EXPECT_EQ(m.fluid.wall_slip_length, 2.5e-5);
  EXPECT_EQ(m.fluid.density_diffusion, 0.05);
  EXPECT_EQ(m.fluid.neighbour_skin, 0.08);
  EXPECT_EQ(m.heat.air_temperature, 41.5);
  EXPECT_EQ(m.tension.c, 7.2e-5);
  EXPECT_EQ(m.tension.neighbour_threshold, 17);
  EXPECT_TRUE(m.tension.remove_net_force);
  EXPECT_EQ(m.tension.threshold_ramp, 12.5);
  EXPECT_EQ(m.drag.contact_line_k, 0.04);
  EXPECT_EQ(m.tension.c_per_length, 0.25);
  EXPECT_EQ(m.tension.form, TensionForm::conservative);
  EXPECT_EQ(m.tension.wall_adhesion, 0.35);
  EXPECT_EQ(m.drag.contact_line_friction, 0.75);
  EXPECT_EQ(m.drag.pinning, 3.5e-3);
  EXPECT_EQ(m.drag.k_r, 1.5e-6);
  EXPECT_EQ(m.drag.velocity_epsilon, 2.0e-3);
  EXPECT_EQ(m.heat.conductivity_k, 0.55);
  EXPECT_EQ(m.heat.evaporation_temperature, 33.3);
  EXPECT_EQ(m.heat.heat_time_scale, 12.0);
  EXPECT_EQ(m.heat.neighbour_rule, NeighbourHeatRule::symmetric);

  ASSERT_EQ(s.drops.size(), 2u);
  EXPECT_EQ(s.drops[0].shape, DropSpec::Shape::sphere);
  EXPECT_EQ(s.drops[0].position, Vec3(0.001, 0.002, 0.003));
  EXPECT_EQ(s.drops[0].radius, 1.5e-3);
  EXPECT_EQ(s.drops[0].velocity, Vec3(0.1, 0.2, 0.3));
  EXPECT_EQ(s.drops[0].temperature, 21.5);
  EXPECT_EQ(s.drops[1].shape, DropSpec::Shape::box);
  EXPECT_EQ(s.drops[1].position, Vec3(-0.001, 0.0, 0.01));
  EXPECT_EQ(s.drops[1].box_size, Vec3(1e-3, 2e-3, 3e-3));
  EXPECT_EQ(s.drops[1].velocity, Vec3(0.0, 0.0, -0.5));
  EXPECT_EQ(s.drops[1].temperature, 18.0);

  ASSERT_EQ(s.surfaces.size(), 2u);
  const SurfaceSpec& slope = s.surfaces[0];
  EXPECT_EQ(slope.kind, SurfaceSpec::Kind::slope);
  EXPECT_EQ(slope.slope_deg, -12.5);
  EXPECT_EQ(slope.length, 0.07);
  EXPECT_EQ(slope.width, 0.02);
  EXPECT_EQ(slope.position, Vec3(0.01, 0.02, 0.03));
  EXPECT_EQ(slope.rotation_deg, Vec3(1, 2, 3));
  EXPECT_EQ(slope.material.temperature, 22.0);
  EXPECT_EQ(slope.material.conductivity_l, 0.3);
  EXPECT_EQ(slope.material.friction, 0.25);
  EXPECT_EQ(slope.material.restitution, 0.5);
  const SurfaceSpec& mesh = s.surfaces[1];
  EXPECT_EQ(mesh.kind, SurfaceSpec::Kind::mesh);
  EXPECT_EQ(mesh.mesh, fs::path("/data/scenes/meshes/part.stl"));
  EXPECT_EQ(mesh.scale, 0.001);
  EXPECT_EQ(mesh.position, Vec3(0, 0, -0.01));
  EXPECT_EQ(mesh.rotation_deg, Vec3(90, 0, 45));
  EXPECT_EQ(mesh.material.temperature, 40.0);
  EXPECT_EQ(mesh.material.conductivity_l, 0.5);
  EXPECT_EQ(mesh.material.friction, 1.0);
  EXPECT_EQ(mesh.material.restitution, 1.0);
  EXPECT_EQ(slope.contact_angle_deg, 75.0);
  EXPECT_EQ(mesh.up_axis, SurfaceSpec::UpAxis::y);
  EXPECT_EQ(mesh.parts, std::vector<std::string>{"body"});
  EXPECT_EQ(mesh.materials, (std::vector<std::string>{"steel", "ptfe"}));
  EXPECT_EQ(mesh.material.tension_c, 9.5e-5);
  ASSERT_EQ(mesh.material_overrides.size(), 1u);
  EXPECT_EQ(mesh.material_overrides[0].name, "ptfe");
  EXPECT_EQ(mesh.material_overrides[0].material.friction, 0.125);
  EXPECT_EQ(mesh.material_overrides[0].material.tension_c, 2.5e-4);
  EXPECT_EQ(mesh.material_overrides[0].material.temperature, 40.0);  // from the surface
  EXPECT_EQ(s.collision.backend, CollisionBackend::fcl);

  ASSERT_EQ(m.surfaces.size(), 2u);  // model.surfaces mirrors surfaces[i].material, in order
  EXPECT_EQ(m.surfaces[0].conductivity_l, 0.3);
  EXPECT_EQ(m.surfaces[1].conductivity_l, 0.5);
  EXPECT_EQ(m.surfaces[1].temperature, 40.0);
}

TEST(SceneKeys, EmptySectionsMeanDefaults) {
  const Scene s = parse_scene("fluid:\nmodel:\ndrops:\n", "x.yaml");
  ASSERT_EQ(s.drops.size(), 1u);  // `drops:` with nothing is the default drop
  EXPECT_EQ(s.drops[0].radius, DropSpec{}.radius);
  EXPECT_EQ(s.model.fluid.cfl, FluidParams{}.cfl);
  EXPECT_TRUE(parse_scene("drops: []\n", "x.yaml").drops.empty());  // explicitly none
}

TEST(SceneKeys, ShapeDefaultsToSphereAndPaperRule) {
  const Scene s = parse_scene(
      "drops:\n  - { radius: 1e-3 }\nmodel: { neighbour_heat_rule: paper }\n", "x.yaml");
  ASSERT_EQ(s.drops.size(), 1u);
  EXPECT_EQ(s.drops[0].shape, DropSpec::Shape::sphere);
  EXPECT_EQ(s.model.heat.neighbour_rule, NeighbourHeatRule::paper_one_sided);
}

// The solver's name for output (droplet bench) is the one the reader takes, from one list.
TEST(SceneKeys, SolverNameIsTheOneTheReaderTakes) {
  for (const std::string name : {"wcsph", "dfsph"}) {
    const Scene s = parse_scene("fluid: { solver: " + name + " }\n", "x.yaml");
    EXPECT_EQ(pressure_solver_name(s.model.fluid.solver), name);
  }
}

TEST(SceneRoundTrip, NonDefaultSceneSurvivesToYamlAndBack) {
  const Scene s = parse_scene(kEverything, "/data/scenes/everything.yaml");
  const std::string yaml = to_yaml(s);
  const Scene t =
      parse_scene(yaml, "/elsewhere/copy.yaml");  // absolute mesh path: folder irrelevant
  EXPECT_EQ(without_source(t), without_source(s));
  EXPECT_EQ(to_yaml(t), yaml);
}

TEST(SceneRoundTrip, DoublesKeepEveryBit) {
  Scene s = default_scene();
  s.time.end = 0.1 + 0.2;  // 0.30000000000000004
  s.model.fluid.particle_spacing = 1.0 / 3.0 * 1e-3;
  s.drops[0].radius = std::nextafter(2e-3, 1.0);
  s.drops[0].position = Vec3(-1.0 / 7.0 * 1e-2, 1e-300, 5e-3);
  s.name = "quote \" and: colon # hash";
  const Scene t = parse_scene(to_yaml(s), "x.yaml");
  EXPECT_EQ(without_source(t), without_source(s));
}

TEST(SceneRoundTrip, ToYamlWritesEveryKeyInBlockStyle) {
  const std::string y = "\n" + to_yaml(parse_scene(kEverything, "/d/e.yaml"));
  for (const char* key : {"name:",
                          "threads:",
                          "time:",
                          "  end:",
                          "  output_interval:",
                          "domain:",
                          "  min:",
                          "  max:",
                          "fluid:",
                          "  rest_density:",
                          "  particle_spacing:",
                          "  smoothing_ratio:",
                          "  sound_speed:",
                          "  tait_gamma:",
                          "  viscosity_alpha:",
                          "  kinematic_viscosity:",
                          "  cfl:",
                          "  max_time_step:",
                          "  gravity:",
                          "air:",
                          "  temperature:",
                          "model:",
                          "  tension_c:",
                          "  neighbour_threshold:",
                          "  remove_net_tension:",
                          "  drag_kr:",
                          "  drag_velocity_epsilon:",
                          "  conductivity_k:",
                          "  evaporation_temperature:",
                          "  heat_time_scale:",
                          "  neighbour_heat_rule: symmetric",
                          "drops:",
                          "  - shape: sphere",
                          "  - shape: box",
                          "    size:",
                          "    radius:",
                          "surfaces:",
                          "  - slope_deg:",
                          "  - mesh: \"/d/meshes/part.stl\"",
                          "    scale:",
                          "    rotation_deg:",
                          "    conductivity_l:",
                          "    friction:",
                          "    restitution:",
                          "stop_when_evaporated: false"}) {
    EXPECT_NE(y.find(std::string("\n") + key), std::string::npos) << key << "\n" << y;
  }
  EXPECT_EQ(y.find('#'), std::string::npos);
}

TEST(SceneErrors, UnknownKeyNamesLineAndSuggests) {
  const std::string e = error_of("name: a\ntime:\n  end: 1\nmodel:\n  tension_cc: 8e-5\n");
  EXPECT_EQ(e, "scenes/x.yaml:5: model.tension_cc: unknown field (did you mean tension_c?)");
  EXPECT_EQ(error_of("nmae: a\n"), "scenes/x.yaml:1: nmae: unknown field (did you mean name?)");
  // Nothing close: list what is allowed.
  const std::string far = error_of("time: { end: 1, zzzzzz: 2 }\n");
  EXPECT_NE(far.find("scenes/x.yaml:1: time.zzzzzz: unknown field (expected one of: end, "
                     "output_interval, checkpoint_interval)"),
            std::string::npos)
      << far;
  EXPECT_NE(error_of("drops:\n  - { radius: 1e-3, temprature: 3 }\n")
                .find("drops[0].temprature: unknown field (did you mean temperature?)"),
            std::string::npos);
  EXPECT_NE(error_of("name: a\nname: b\n").find("scenes/x.yaml:2: name: given twice"),
            std::string::npos);
}

struct BadCase {
  const char* yaml;
  const char* expected;  // the whole message
};

TEST(SceneErrors, BadValuesNameFileLineAndField) {
  const BadCase cases[] = {
      {"name: a\ndrops:\n  - radius: -0.001\n",
       "scenes/x.yaml:3: drops[0].radius: must be > 0 m, got -0.001"},
      {"drops:\n  - radius: big\n",
       "scenes/x.yaml:2: drops[0].radius: expected a number (m), got \"big\""},
      {"drops:\n  - radius: \"2e-3\"\n",
       "scenes/x.yaml:2: drops[0].radius: expected a number (m), got the string \"2e-3\""},
      {"drops:\n  - radius:\n",
       "scenes/x.yaml:2: drops[0].radius: expected a number (m), got nothing"},
      {"drops:\n  - radius: .nan\n",
       "scenes/x.yaml:2: drops[0].radius: must be a finite number, got .nan"},
      {"time:\n  end: .inf\n", "scenes/x.yaml:2: time.end: must be a finite number, got .inf"},
      {"fluid:\n  gravity: [0, -.inf, 0]\n",
       "scenes/x.yaml:2: fluid.gravity[1]: must be a finite number, got -.inf"},
      {"fluid:\n  gravity: [0, 0]\n",
       "scenes/x.yaml:2: fluid.gravity: expected a list of 3 numbers [x, y, z] (m/s^2), got a list "
       "of 2"},
      {"fluid:\n  gravity: 9.81\n",
       "scenes/x.yaml:2: fluid.gravity: expected a list of 3 numbers [x, y, z] (m/s^2), got "
       "\"9.81\""},
      {"surfaces:\n  - conductivity_l: 1.0\n",
       "scenes/x.yaml:2: surfaces[0].conductivity_l: must be in [0, 1) 1/s, got 1"},
      {"surfaces:\n  - conductivity_l: -0.1\n",
       "scenes/x.yaml:2: surfaces[0].conductivity_l: must be in [0, 1) 1/s, got -0.1"},
      {"surfaces:\n  - friction: -1.5\n",
       "scenes/x.yaml:2: surfaces[0].friction: must be >= 0 1/s, got -1.5"},
      {"surfaces:\n  - restitution: -1\n",
       "scenes/x.yaml:2: surfaces[0].restitution: must be in [0, 1], got -1"},
      {"surfaces:\n  - slope_deg: 90\n",
       "scenes/x.yaml:2: surfaces[0].slope_deg: must be in (-90, 90) deg, got 90"},
      {"surfaces:\n  - mesh: a.stl\n    scale: 0\n",
       "scenes/x.yaml:3: surfaces[0].scale: must be > 0, got 0"},
      {"surfaces:\n  - mesh: \"\"\n",
       "scenes/x.yaml:2: surfaces[0].mesh: must name a mesh file, got an empty string"},
      {"fluid: { particle_spacing: 0 }\n",
       "scenes/x.yaml:1: fluid.particle_spacing: must be > 0 m, got 0"},
      {"fluid: { rest_density: -1000 }\n",
       "scenes/x.yaml:1: fluid.rest_density: must be > 0 kg/m^3, got -1000"},
      {"fluid: { smoothing_ratio: 0.9 }\n",
       "scenes/x.yaml:1: fluid.smoothing_ratio: must be in [1, 3], got 0.9"},
      {"fluid: { cfl: 0 }\n", "scenes/x.yaml:1: fluid.cfl: must be in (0, 1], got 0"},
      {"fluid: { cfl: 1.01 }\n", "scenes/x.yaml:1: fluid.cfl: must be in (0, 1], got 1.01"},
      {"fluid: { neighbour_skin: -0.1 }\n",
       "scenes/x.yaml:1: fluid.neighbour_skin: must be in [0, 1], got -0.1"},
      {"time: { end: 0 }\n", "scenes/x.yaml:1: time.end: must be > 0 s, got 0"},
      {"time: { output_interval: -1 }\n",
       "scenes/x.yaml:1: time.output_interval: must be > 0 s, got -1"},
      {"model: { heat_time_scale: 0 }\n",
       "scenes/x.yaml:1: model.heat_time_scale: must be > 0, got 0"},
      {"model: { conductivity_k: -0.5 }\n",
       "scenes/x.yaml:1: model.conductivity_k: must be >= 0 1/s, got -0.5"},
      {"model: { neighbour_threshold: -1 }\n",
       "scenes/x.yaml:1: model.neighbour_threshold: must be >= 0, got -1"},
      {"model: { neighbour_threshold: 2.5 }\n",
       "scenes/x.yaml:1: model.neighbour_threshold: expected a whole number, got \"2.5\""},
      {"model: { neighbour_heat_rule: sym }\n",
       "scenes/x.yaml:1: model.neighbour_heat_rule: expected one of paper | symmetric, got "
       "\"sym\""},
      {"fluid: { wall_pressure: soft }\n",
       "scenes/x.yaml:1: fluid.wall_pressure: expected one of mirror | consistent, got \"soft\""},
      {"fluid: { wall_density: lattice }\n",
       "scenes/x.yaml:1: fluid.wall_density: expected one of continuum | layered, got "
       "\"lattice\""},
      {"fluid: { wall_slip: sticky }\n",
       "scenes/x.yaml:1: fluid.wall_slip: expected one of free | no_slip | navier, got "
       "\"sticky\""},
      {"fluid: { wall_slip_length: -1e-6 }\n",
       "scenes/x.yaml:1: fluid.wall_slip_length: must be >= 0 m, got -1e-06"},
      {"fluid: { density_form: sum }\n",
       "scenes/x.yaml:1: fluid.density_form: expected one of summation | continuity, got \"sum\""},
      {"fluid: { density_form: continuity, wall_pressure: consistent }\n",
       "scenes/x.yaml:1: fluid: density_form: continuity needs wall_pressure: mirror (the carried "
       "density has no wall share, whose gradient the consistent form is)"},
      {"fluid: { density_form: continuity, solver: dfsph }\n",
       "scenes/x.yaml:1: fluid: density_form: continuity needs solver: wcsph (dfsph solves for the "
       "density itself)"},
      {"model: { tension_form: abe }\n",
       "scenes/x.yaml:1: model.tension_form: expected one of paper | conservative | physical, got "
       "\"abe\""},
      {"model: { remove_net_tension: maybe }\n",
       "scenes/x.yaml:1: model.remove_net_tension: expected true or false, got \"maybe\""},
      {"threads: -2\n", "scenes/x.yaml:1: threads: must be >= 0, got -2"},
      {"time: 5\n",
       "scenes/x.yaml:1: time: expected a map with keys end, output_interval, checkpoint_interval, "
       "got \"5\""},
      {"drops: { radius: 1 }\n", "scenes/x.yaml:1: drops: expected a list of drops, got a map"},
      {"domain:\n  min: [0, 0, 0]\n  max: [1, 0, 1]\n",
       "scenes/x.yaml:1: domain: min must be below max on every axis; on y min is 0 m and max is 0 "
       "m"},
      {"drops:\n  - { shape: cube }\n",
       "scenes/x.yaml:2: drops[0].shape: expected one of sphere | box, got \"cube\""},
      {"drops:\n  - { shape: box }\n",
       "scenes/x.yaml:2: drops[0]: shape: box needs size: [x, y, z] (m)"},
      {"drops:\n  - { shape: box, size: [1e-3, 1e-3, 1e-3], radius: 1e-3 }\n",
       "scenes/x.yaml:2: drops[0].radius: only applies to shape: sphere (a box has size:)"},
      {"surfaces:\n  - { mesh: a.stl, slope_deg: 10 }\n",
       "scenes/x.yaml:2: surfaces[0].slope_deg: only applies to slope surfaces (this one has "
       "mesh:)"},
      {"drops:\n  - { radius: 1e-4 }\n",
       "scenes/x.yaml:2: drops[0].radius: diameter 2e-04 m is smaller than fluid.particle_spacing "
       "0.00033 m, so "
       "no particle would be seeded; expected >= 0.00033 m"},
      {"drops:\n  - { shape: box, size: [1e-3, 1e-4, 1e-3] }\n",
       "scenes/x.yaml:2: drops[0].size: smallest edge 1e-04 m is smaller than "
       "fluid.particle_spacing 0.00033 m, "
       "so no particle would be seeded; expected >= 0.00033 m"},
      {"domain: { min: [0, 0, 0], max: [1, 1, 1] }\ndrops:\n  - position: [0.5, 0.5, 2]\n",
       "scenes/x.yaml:3: drops[0].position: lies outside the domain [0, 1] x [0, 1] x [0, 1] m, "
       "where "
       "particles are removed at once"},
  };
  for (const BadCase& c : cases) EXPECT_EQ(error_of(c.yaml), c.expected) << c.yaml;
}

TEST(SceneErrors, DropAtOrAboveEvaporationTemperatureIsRejected) {
  const std::string e =
      error_of("model:\n  evaporation_temperature: 30\ndrops:\n  - temperature: 30\n");
  EXPECT_NE(e.find("scenes/x.yaml:4: drops[0].temperature:"), std::string::npos) << e;
  EXPECT_NE(e.find("whole drop would evaporate"), std::string::npos) << e;
  // With the default drop the blame goes to the evaporation temperature that was written.
  const std::string d = error_of("name: a\nmodel: { evaporation_temperature: 10 }\n");
  EXPECT_NE(d.find("scenes/x.yaml:2: model.evaporation_temperature:"), std::string::npos) << d;
}

TEST(SceneErrors, EmptyFileAndSyntaxError) {
  for (const char* empty : {"", "\n\n", "# only a comment\n"}) {
    const std::string e = error_of(empty);
    EXPECT_NE(e.find("scenes/x.yaml:1: the scene file is empty"), std::string::npos) << e;
  }
  const std::string s = error_of("name: a\ndrops: [ {radius: 1e-3}\n");
  EXPECT_NE(s.find("scenes/x.yaml:"), std::string::npos) << s;
  EXPECT_NE(s.find("YAML syntax error"), std::string::npos) << s;
  EXPECT_NE(s.find(":3:"), std::string::npos) << s;
  const std::string t = error_of("name: a\ntime:\n  end: 1\n   bad: 2\n");
  EXPECT_NE(t.find("scenes/x.yaml:4: YAML syntax error"), std::string::npos) << t;
  EXPECT_EQ(error_of("- a\n- b\n"),
            "scenes/x.yaml:1: expected a YAML map of scene fields (name, time, domain, ...), got a "
            "list of 2");
}

TEST(SceneErrors, MissingFileNamesThePath) {
  const fs::path missing = fs::temp_directory_path() / "droplet-no-such-scene.yaml";
  try {
    load_scene(missing);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              missing.string() + ": cannot read scene file (No such file or directory)");
  }
  try {
    load_scene(fs::temp_directory_path());
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot read scene file (it is a directory)"),
              std::string::npos);
  }
}

TEST(SceneErrors, LoadedFileErrorsNameThatFile) {
  const fs::path dir = fs::temp_directory_path() / "droplet-test-scene";
  fs::create_directories(dir);
  const fs::path file = dir / "bad.yaml";
  std::ofstream(file) << "name: bad\nfluid:\n  cfl: 2\n";
  try {
    load_scene(file);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + ":3: fluid.cfl: must be in (0, 1], got 2");
  }
  fs::remove_all(dir);
}

TEST(SceneOverrides, SetNestedAndListFields) {
  const Scene s = parse_scene(kEverything, "/d/e.yaml",
                              {{"model.tension_c", "1e-4"},
                               {"time.end", "9"},
                               {"surfaces.0.slope_deg", "45"},
                               {"drops.1.position", "[0, 0, 1e-3]"},
                               {"model.neighbour_heat_rule", "paper"},
                               {"air.temperature", "50"}});
  EXPECT_EQ(s.model.tension.c, 1e-4);
  EXPECT_EQ(s.time.end, 9.0);
  EXPECT_EQ(s.surfaces[0].slope_deg, 45.0);
  EXPECT_EQ(s.drops[1].position, Vec3(0, 0, 1e-3));
  EXPECT_EQ(s.model.heat.neighbour_rule, NeighbourHeatRule::paper_one_sided);
  EXPECT_EQ(s.model.heat.air_temperature, 50.0);
  EXPECT_EQ(s.drops[0].radius, 1.5e-3);  // untouched
}

TEST(SceneOverrides, CreateMissingMapsAndReplaceWholeLists) {
  const Scene s = parse_scene(
      "name: a\n", "x.yaml", {{"fluid.cfl", "0.5"}, {"drops", "[{radius: 1e-3}, {radius: 3e-3}]"}});
  EXPECT_EQ(s.model.fluid.cfl, 0.5);
  ASSERT_EQ(s.drops.size(), 2u);
  EXPECT_EQ(s.drops[1].radius, 3e-3);
  const Scene d = default_scene({{"surfaces.0.conductivity_l", "0.2"}, {"name", "tuned"}});
  EXPECT_EQ(d.name, "tuned");
  EXPECT_EQ(d.surfaces[0].material.conductivity_l, 0.2);
  EXPECT_EQ(d.model.surfaces[0].conductivity_l, 0.2);
  const Scene later = parse_scene("name: a\n", "x.yaml", {{"time.end", "1"}, {"time.end", "2"}});
  EXPECT_EQ(later.time.end, 2.0);  // the last one wins
}

TEST(SceneOverrides, ErrorsNameTheOverride) {
  const char* one_surface = "name: a\nsurfaces:\n  - { slope_deg: 10 }\n";
  EXPECT_EQ(error_of(one_surface, {{"surfaces.3.slope_deg", "5"}}),
            "--set surfaces.3.slope_deg: there is no surfaces[3] (the scene has 1)");
  EXPECT_EQ(error_of(one_surface, {{"model.tension_cc", "1"}}),
            "--set model.tension_cc: unknown field (did you mean tension_c?)");
  EXPECT_EQ(error_of(one_surface, {{"modle.tension_c", "1"}}),
            "--set modle.tension_c: modle: unknown field (did you mean model?)");
  EXPECT_EQ(error_of(one_surface, {{"surfaces.0.slope_deg", "95"}}),
            "--set surfaces.0.slope_deg: must be in (-90, 90) deg, got 95");
  EXPECT_EQ(error_of(one_surface, {{"surfaces.0.slope_deg", ".nan"}}),
            "--set surfaces.0.slope_deg: must be a finite number, got .nan");
  EXPECT_EQ(error_of(one_surface, {{"surfaces", "[{restitution: 2}]"}}),
            "--set surfaces: surfaces[0].restitution: must be in [0, 1], got 2");
  EXPECT_EQ(error_of(one_surface, {{"surfaces.first.slope_deg", "5"}}),
            "--set surfaces.first.slope_deg: surfaces is a list; expected an index such as "
            "surfaces.0, got first");
  EXPECT_EQ(error_of(one_surface, {{"drops.0.radius", "1e-3"}}),
            "--set drops.0.radius: there is no drops[0] (the scene file has no drops list)");
  EXPECT_EQ(error_of(one_surface, {{"name.first", "x"}}),
            "--set name.first: name is a single value, not a map or list");
  EXPECT_EQ(error_of(one_surface, {{"time..end", "1"}}).rfind("--set time..end: empty name", 0),
            0u);
  EXPECT_EQ(
      error_of(one_surface, {{"time.end", "[1"}}).rfind("--set time.end: cannot read the value", 0),
      0u);
  // A bad value in the file is still reported against the file.
  EXPECT_EQ(error_of("name: a\ntime: { end: -1 }\n", {{"time.output_interval", "0.1"}}),
            "scenes/x.yaml:2: time.end: must be > 0 s, got -1");
}

TEST(SceneMeshPaths, RelativePathsResolveAgainstTheSceneFolder) {
  const char* yaml =
      "surfaces:\n  - { mesh: meshes/part.stl }\n  - { mesh: /abs/other.obj }\n  - { mesh: "
      "../up.ply }\n";
  const Scene s = parse_scene(yaml, "/data/scenes/cup.yaml");
  ASSERT_EQ(s.surfaces.size(), 3u);
  EXPECT_EQ(s.surfaces[0].kind, SurfaceSpec::Kind::mesh);
  EXPECT_EQ(s.surfaces[0].mesh, fs::path("/data/scenes/meshes/part.stl"));
  EXPECT_EQ(s.surfaces[1].mesh, fs::path("/abs/other.obj"));
  EXPECT_EQ(s.surfaces[2].mesh, fs::path("/data/up.ply"));
  // A relative scene name resolves from the working directory, and the result is absolute so
  // the file written by to_yaml works from anywhere.
  const Scene r = parse_scene(yaml, "scenes/cup.yaml");
  EXPECT_EQ(r.surfaces[0].mesh, (fs::current_path() / "scenes/meshes/part.stl").lexically_normal());
  EXPECT_TRUE(r.surfaces[0].mesh.is_absolute());
  const Scene again = parse_scene(to_yaml(r), "/somewhere/else.yaml");
  EXPECT_EQ(again.surfaces[0].mesh, r.surfaces[0].mesh);
}

TEST(SceneMeshImport, UnitsUpAxisPartsAndMaterials) {
  const Scene s = parse_scene(
      "surfaces:\n"
      "  - { mesh: a.stl, units: mm, up_axis: y, parts: [body, \"lid 2\"], materials: [steel] }\n"
      "  - { mesh: b.obj, units: in }\n"
      "  - { mesh: c.obj, units: cm }\n"
      "  - { mesh: d.obj, units: m }\n"
      "  - { mesh: e.obj, scale: 0.5 }\n",
      "/data/x.yaml");
  ASSERT_EQ(s.surfaces.size(), 5u);
  EXPECT_EQ(s.surfaces[0].scale, 0.001);
  EXPECT_EQ(s.surfaces[0].up_axis, SurfaceSpec::UpAxis::y);
  EXPECT_EQ(s.surfaces[0].parts, (std::vector<std::string>{"body", "lid 2"}));
  EXPECT_EQ(s.surfaces[0].materials, std::vector<std::string>{"steel"});
  EXPECT_EQ(s.surfaces[1].scale, 0.0254);
  EXPECT_EQ(s.surfaces[2].scale, 0.01);
  EXPECT_EQ(s.surfaces[3].scale, 1.0);
  EXPECT_EQ(s.surfaces[4].scale, 0.5);
  EXPECT_EQ(s.surfaces[4].up_axis, SurfaceSpec::UpAxis::z);  // the default: our frame
  EXPECT_TRUE(s.surfaces[4].parts.empty());
  // Written back (units as the scale they stand for) and read again: the same scene.
  const std::string yaml = to_yaml(s);
  EXPECT_NE(
      yaml.find("    up_axis: y\n    parts: [\"body\", \"lid 2\"]\n    materials: [\"steel\"]\n"),
      std::string::npos)
      << yaml;
  EXPECT_EQ(without_source(s), without_source(parse_scene(yaml, "/elsewhere/y.yaml")));
}

TEST(SceneMeshImport, ErrorsNameTheSurfaceTheFieldAndWhatIsExpected) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"surfaces:\n  - mesh: a.stl\n    scale: 0.001\n    units: mm\n",
       "scenes/x.yaml:4: surfaces[0].units: give either scale or units, not both (scale is on line "
       "3); expected one of them"},
      {"surfaces:\n  - { mesh: a.stl, units: km }\n",
       "scenes/x.yaml:2: surfaces[0].units: expected one of m | cm | mm | in, got \"km\""},
      {"surfaces:\n  - { mesh: a.stl, up_axis: x }\n",
       "scenes/x.yaml:2: surfaces[0].up_axis: expected one of y | z, got \"x\""},
      {"surfaces:\n  - { slope_deg: 10, units: mm }\n",
       "scenes/x.yaml:2: surfaces[0].units: only applies to mesh surfaces (ones with mesh:)"},
      {"surfaces:\n  - { slope_deg: 10, up_axis: y }\n",
       "scenes/x.yaml:2: surfaces[0].up_axis: only applies to mesh surfaces (ones with mesh:)"},
      {"surfaces:\n  - { mesh: a.stl, parts: body }\n",
       "scenes/x.yaml:2: surfaces[0].parts: expected a non-empty list of names of meshes (parts) "
       "of "
       "the file, e.g. [body, lid], got \"body\""},
      {"surfaces:\n  - { mesh: a.stl, materials: [] }\n",
       "scenes/x.yaml:2: surfaces[0].materials: expected a non-empty list of names of materials of "
       "the file, e.g. [body, lid], got a list of 0"},
      {"surfaces:\n  - { mesh: a.stl, materials: [a, [b]] }\n",
       "scenes/x.yaml:2: surfaces[0].materials[1]: expected a name of one of the materials of the "
       "file, got a list of 1"},
      {"surfaces:\n  - { mesh: a.stl, parts: [a, a] }\n",
       "scenes/x.yaml:2: surfaces[0].parts[1]: \"a\" is given twice"},
  };
  for (const auto& [yaml, expected] : cases) EXPECT_EQ(error_of(yaml), expected) << yaml;
  EXPECT_EQ(error_of("surfaces:\n  - { mesh: a.stl, units: mm }\n", {{"surfaces.0.scale", "2"}}),
            "scenes/x.yaml:2: surfaces[0].units: give either scale or units, not both (scale is "
            "--set surfaces.0.scale); expected one of them");
}

TEST(SceneSurfaces, TensionCPerSurfaceAndNotWithAContactAngle) {
  const Scene s =
      parse_scene("surfaces:\n  - { slope_deg: 0, tension_c: 1.5e-4 }\n  - { slope_deg: 10 }\n",
                  "/data/x.yaml");
  EXPECT_EQ(s.surfaces.at(0).material.tension_c, 1.5e-4);
  EXPECT_EQ(s.model.surfaces.at(0).tension_c, 1.5e-4);
  EXPECT_LT(s.model.surfaces.at(1).tension_c, 0.0);
  EXPECT_EQ(parse_scene(to_yaml(s), "/data/y.yaml").surfaces.at(0).material.tension_c, 1.5e-4);
  try {
    parse_scene("surfaces:\n  - { slope_deg: 0, tension_c: 1e-4, contact_angle_deg: 90 }\n",
                "scenes/x.yaml");
    ADD_FAILURE() << "expected a SceneError";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("contact_angle_deg and tension_c both set"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("scenes/x.yaml:2: surfaces[0]"), std::string::npos)
        << e.what();
  }
}

TEST(SceneMeshImport, MaterialOverridesStartFromTheSurfaceAndRoundTrip) {
  const Scene s = parse_scene(
      "surfaces:\n"
      "  - mesh: a.obj\n"
      "    temperature: 40\n"
      "    friction: 30\n"
      "    material_overrides:\n"
      "      ptfe: { friction: 0, tension_c: 2.0e-4 }\n"
      "      \"glass 2\": { temperature: 25, conductivity_l: 0.2, restitution: 0.5 }\n",
      "/data/x.yaml");
  const SurfaceSpec& su = s.surfaces.at(0);
  ASSERT_EQ(su.material_overrides.size(), 2u);
  EXPECT_EQ(su.material_overrides[0].name, "ptfe");
  EXPECT_EQ(su.material_overrides[0].material.temperature, 40.0);  // from the surface
  EXPECT_EQ(su.material_overrides[0].material.friction, 0.0);
  EXPECT_EQ(su.material_overrides[0].material.tension_c, 2.0e-4);
  EXPECT_LT(su.material.tension_c, 0.0);  // not set: the model's c
  EXPECT_EQ(su.material_overrides[1].name, "glass 2");
  EXPECT_EQ(su.material_overrides[1].material.temperature, 25.0);
  EXPECT_EQ(su.material_overrides[1].material.conductivity_l, 0.2);
  EXPECT_EQ(su.material_overrides[1].material.friction, 30.0);
  EXPECT_EQ(su.material_overrides[1].material.restitution, 0.5);
  EXPECT_EQ(s.model.surfaces.size(), 1u);  // split into collision surfaces only at load
  EXPECT_EQ(without_source(parse_scene(to_yaml(s), "/elsewhere/y.yaml")), without_source(s));
}

TEST(SceneMeshImport, MaterialOverrideErrorsNameTheMaterialAndField) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"surfaces:\n  - { slope_deg: 10, material_overrides: { a: { friction: 1 } } }\n",
       "scenes/x.yaml:2: surfaces[0].material_overrides: only applies to mesh surfaces (ones with "
       "mesh:)"},
      {"surfaces:\n  - { mesh: a.obj, material_overrides: [ptfe] }\n",
       "scenes/x.yaml:2: surfaces[0].material_overrides: expected a map from material names of the "
       "file to their surface parameters, e.g. { ptfe: { friction: 0 } }, got a list of 1"},
      {"surfaces:\n  - mesh: a.obj\n    material_overrides:\n      ptfe: { frction: 1 }\n",
       "scenes/x.yaml:4: surfaces[0].material_overrides.ptfe.frction: unknown field (did you mean "
       "friction?)"},
      {"surfaces:\n  - mesh: a.obj\n    material_overrides:\n      ptfe: { conductivity_l: 2 }\n",
       "scenes/x.yaml:4: surfaces[0].material_overrides.ptfe.conductivity_l: must be in [0, 1) "
       "1/s, got 2"},
      {"surfaces:\n  - mesh: a.obj\n    material_overrides:\n      ptfe: 3\n",
       "scenes/x.yaml:4: surfaces[0].material_overrides.ptfe: expected a map of temperature, "
       "conductivity_l, friction, restitution, tension_c, conductance, got \"3\""},
  };
  for (const auto& [yaml, expected] : cases) EXPECT_EQ(error_of(yaml), expected) << yaml;
}

TEST(SceneFiles, CommittedScenesParse) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "scenes")) {
    if (entry.path().extension() != ".yaml") continue;
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW({
      const Scene s = load_scene(entry.path());
      EXPECT_EQ(s.source, entry.path());
      EXPECT_FALSE(s.drops.empty());
    });
    ++count;
  }
  EXPECT_GE(count, 2);
}

TEST(SceneFiles, LayoutExampleInTheDocsParses) {
  std::ifstream in(kSource / "docs" / "scene-format.md");
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t start = doc.find("```yaml\n");
  ASSERT_NE(start, std::string::npos);
  const std::size_t end = doc.find("```", start + 8);
  const Scene s =
      parse_scene(doc.substr(start + 8, end - start - 8), kSource / "docs" / "scene-format.md");
  EXPECT_EQ(s.drops.size(), 2u);
  EXPECT_EQ(s.surfaces.size(), 2u);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(SceneFiles, SlopeYamlIsTheBuiltInDefault) {
  EXPECT_EQ(read_text(kSource / "scenes" / "slope.yaml"), default_scene_yaml());
  EXPECT_EQ(without_source(load_scene(kSource / "scenes" / "slope.yaml")),
            without_source(default_scene()));
}

// docs/scene-format.md's key tables are made from the key tables of scenes/scene.cpp, so a key
// cannot be added, renamed or given another range or default without its line in the docs.
TEST(SceneDocs, KeyTablesAreThoseOfTheSceneReader) {
  const fs::path doc_path = kSource / "docs" / "scene-format.md";
  const std::string doc = read_text(doc_path);
  ASSERT_FALSE(doc.empty()) << doc_path;
  const std::string made = with_key_tables(doc);
  if (made != doc) {
    const fs::path updated = fs::absolute("scene-format.md");
    std::ofstream(updated) << made;
    ADD_FAILURE() << doc_path.string() << ": its key tables differ from those of scenes/scene.cpp. "
                  << "The file with the tables made anew is " << updated.string()
                  << "; check it and copy it over (cp " << updated.string() << " "
                  << doc_path.string() << ").";
  }
  // Every section has its table, and each table has its keys' rows.
  for (const char* row : {"<!-- keys: top level -->", "<!-- keys: fluid -->",
                          "<!-- keys: surfaces -->", "| `tension_c` | N | `8e-5` | ≥ 0 |",
                          "| `units` | – | `m` | `m` \\| `cm` \\| `mm` \\| `in` | mesh |"}) {
    EXPECT_NE(made.find(row), std::string::npos) << row;
  }
  EXPECT_THROW(with_key_tables("# no tables\n"), std::invalid_argument);
}

TEST(SceneFiles, SessileIsLevelAtRestWithoutEvaporation) {
  const Scene s = load_scene(kSource / "scenes" / "sessile.yaml");
  ASSERT_EQ(s.surfaces.size(), 1u);
  ASSERT_EQ(s.drops.size(), 1u);
  EXPECT_EQ(s.surfaces[0].slope_deg, 0.0);
  EXPECT_EQ(s.drops[0].velocity, Vec3::Zero());
  EXPECT_EQ(s.model.heat.air_temperature, 20.0);
  EXPECT_EQ(s.surfaces[0].material.temperature, 20.0);
  EXPECT_EQ(s.model.heat.evaporation_temperature, 100.0);
  EXPECT_EQ(s.time.end, 1.0);
}

TEST(SceneCollision, BackendIsReadAndWrittenBack) {
  EXPECT_EQ(parse_scene("name: a\n", "x.yaml").collision.backend, CollisionBackend::bullet);
  EXPECT_EQ(default_scene().collision.backend, CollisionBackend::bullet);
  EXPECT_EQ(load_scene(kSource / "scenes" / "slope.yaml").collision.backend,
            CollisionBackend::bullet);
  EXPECT_EQ(parse_scene("collision:\n", "x.yaml").collision.backend, CollisionBackend::bullet);
  EXPECT_EQ(parse_scene("collision: { backend: bullet }\n", "x.yaml").collision.backend,
            CollisionBackend::bullet);

  const Scene s = parse_scene("name: a\ncollision: { backend: fcl }\n", "x.yaml");
  EXPECT_EQ(s.collision.backend, CollisionBackend::fcl);
  const std::string yaml = to_yaml(s);
  EXPECT_NE(yaml.find("\ncollision:\n  backend: fcl\n"), std::string::npos) << yaml;
  EXPECT_EQ(parse_scene(yaml, "y.yaml").collision.backend, CollisionBackend::fcl);
  EXPECT_NE(to_yaml(default_scene()).find("\ncollision:\n  backend: bullet\n"), std::string::npos);

  EXPECT_EQ(default_scene({{"collision.backend", "fcl"}}).collision.backend, CollisionBackend::fcl);
}

TEST(SceneCollision, UnknownBackendNamesLineAndAllowedValues) {
  EXPECT_EQ(error_of("name: a\ncollision:\n  backend: bulet\n"),
            "scenes/x.yaml:3: collision.backend: expected one of fcl | bullet, got \"bulet\"");
  EXPECT_EQ(error_of("name: a\ncollision: { backend: [fcl] }\n"),
            "scenes/x.yaml:2: collision.backend: expected one of fcl | bullet, got a list of 1");
  EXPECT_EQ(error_of("name: a\n\ncollision:\n  backnd: bullet\n"),
            "scenes/x.yaml:4: collision.backnd: unknown field (did you mean backend?)");
  EXPECT_EQ(error_of("collision: bullet\n"),
            "scenes/x.yaml:1: collision: expected a map with keys backend, got \"bullet\"");
  EXPECT_EQ(error_of("name: a\n", {{"collision.backend", "Bullet"}}),
            "--set collision.backend: expected one of fcl | bullet, got \"Bullet\"");
}

// ----- surfaces[i].contact_angle_deg (the calibrated contact angle, cli/calibrate.h) -----

TEST(SceneContactAngle, ReadAndWrittenBackOnlyWhenSet) {
  const Scene none = parse_scene("surfaces:\n  - { slope_deg: 0 }\n", "x.yaml");
  ASSERT_EQ(none.surfaces.size(), 1u);
  EXPECT_FALSE(none.surfaces[0].contact_angle_deg.has_value());  // absent = not set
  EXPECT_EQ(to_yaml(none).find("contact_angle_deg"), std::string::npos);

  const Scene s = parse_scene(
      "surfaces:\n  - { slope_deg: 0, contact_angle_deg: 72.5 }\n"
      "  - { mesh: a.stl, contact_angle_deg: 72.5 }\n  - { slope_deg: 10 }\n",
      "/d/x.yaml");
  ASSERT_EQ(s.surfaces.size(), 3u);
  EXPECT_EQ(s.surfaces[0].contact_angle_deg, 72.5);
  EXPECT_EQ(s.surfaces[1].contact_angle_deg, 72.5);  // mesh surfaces take it too
  EXPECT_FALSE(s.surfaces[2].contact_angle_deg.has_value());
  const std::string yaml = to_yaml(s);
  EXPECT_NE(yaml.find("\n    conductance: 0\n    contact_angle_deg: 72.5\n  - mesh:"),
            std::string::npos)
      << yaml;
  const Scene t = parse_scene(yaml, "/elsewhere/y.yaml");
  EXPECT_EQ(without_source(t), without_source(s));
  EXPECT_EQ(to_yaml(t), yaml);
  // Through --set, as `droplet run --set surfaces.0.contact_angle_deg=90` does.
  const Scene o = parse_scene("surfaces:\n  - { slope_deg: 0 }\n", "x.yaml",
                              {{"surfaces.0.contact_angle_deg", "90"}});
  EXPECT_EQ(o.surfaces[0].contact_angle_deg, 90.0);
  // Near the ends of the open range.
  EXPECT_EQ(parse_scene("surfaces: [ { contact_angle_deg: 0.5 } ]\n", "x.yaml")
                .surfaces[0]
                .contact_angle_deg,
            0.5);
  EXPECT_EQ(parse_scene("surfaces: [ { contact_angle_deg: 179.5 } ]\n", "x.yaml")
                .surfaces[0]
                .contact_angle_deg,
            179.5);
}

TEST(SceneContactAngle, OutOfRangeIsAnErrorNamingLineAndField) {
  const BadCase cases[] = {
      {"surfaces:\n  - slope_deg: 0\n    contact_angle_deg: 180\n",
       "scenes/x.yaml:3: surfaces[0].contact_angle_deg: must be in (0, 180) deg, got 180"},
      {"surfaces:\n  - { contact_angle_deg: 0 }\n",
       "scenes/x.yaml:2: surfaces[0].contact_angle_deg: must be in (0, 180) deg, got 0"},
      {"surfaces:\n  - { contact_angle_deg: -30 }\n",
       "scenes/x.yaml:2: surfaces[0].contact_angle_deg: must be in (0, 180) deg, got -30"},
      {"surfaces:\n  - { contact_angle_deg: wet }\n",
       "scenes/x.yaml:2: surfaces[0].contact_angle_deg: expected a number (deg), got \"wet\""},
      {"surfaces:\n  - { contact_angle_deg: .nan }\n",
       "scenes/x.yaml:2: surfaces[0].contact_angle_deg: must be a finite number, got .nan"},
      {"surfaces:\n  - { contact_angel_deg: 90 }\n",
       "scenes/x.yaml:2: surfaces[0].contact_angel_deg: unknown field (did you mean "
       "contact_angle_deg?)"},
  };
  for (const BadCase& c : cases) EXPECT_EQ(error_of(c.yaml), c.expected) << c.yaml;
  EXPECT_EQ(
      error_of("surfaces:\n  - { slope_deg: 0 }\n", {{"surfaces.0.contact_angle_deg", "200"}}),
      "--set surfaces.0.contact_angle_deg: must be in (0, 180) deg, got 200");
}

TEST(SceneContactAngle, DisagreeingSurfacesAreAnErrorNamingBothFields) {
  // Per-surface wettability is not modelled yet: one c for the whole scene.
  EXPECT_EQ(error_of("name: a\nsurfaces:\n  - slope_deg: 0\n    contact_angle_deg: 90\n"
                     "  - slope_deg: 10\n  - slope_deg: 20\n    contact_angle_deg: 60\n"),
            "scenes/x.yaml:7: surfaces[2].contact_angle_deg: 60 deg differs from "
            "surfaces[0].contact_angle_deg 90 deg (line 4); different contact angles per surface "
            "are not supported yet");
  // Agreeing ones, and ones that leave it unset, are fine.
  EXPECT_EQ(error_of("surfaces:\n  - { contact_angle_deg: 90 }\n  - { slope_deg: 5 }\n"
                     "  - { contact_angle_deg: 90.0 }\n"),
            "");
  // Through --set: the override is named instead of a line.
  const char* two = "surfaces:\n  - { contact_angle_deg: 90 }\n  - { slope_deg: 5 }\n";
  EXPECT_EQ(error_of(two, {{"surfaces.1.contact_angle_deg", "100"}}),
            "--set surfaces.1.contact_angle_deg: 100 deg differs from "
            "surfaces[0].contact_angle_deg 90 deg (line 2); different contact angles per surface "
            "are not supported yet");
  EXPECT_EQ(error_of("surfaces:\n  - { slope_deg: 0 }\n  - { contact_angle_deg: 90 }\n",
                     {{"surfaces.0.contact_angle_deg", "100"}}),
            "scenes/x.yaml:3: surfaces[1].contact_angle_deg: 90 deg differs from "
            "surfaces[0].contact_angle_deg 100 deg (--set surfaces.0.contact_angle_deg); "
            "different contact angles per surface are not supported yet");
}

// model.tension_form: physical reads each surface's contact_angle_deg as its own Young's angle:
// surfaces may differ, each material carries its angle, an unset one is 90 deg; gamma and the
// line friction are read, and the scene's YAML reads back the same.
TEST(SceneContactAngle, PhysicalFormTakesEachSurfacesAngleAsYoungs) {
  const Scene s = parse_scene(
      "model: { tension_form: physical, surface_tension: 0.05, line_friction: 0.02 }\n"
      "surfaces:\n  - { slope_deg: 0, contact_angle_deg: 60 }\n  - { slope_deg: 5 }\n"
      "  - { slope_deg: 10, contact_angle_deg: 120 }\n",
      "scenes/x.yaml");
  EXPECT_EQ(s.model.tension.form, TensionForm::physical);
  EXPECT_EQ(s.model.tension.surface_tension, 0.05);
  EXPECT_EQ(s.model.tension.line_friction, 0.02);
  ASSERT_EQ(s.model.surfaces.size(), 3u);
  EXPECT_EQ(s.model.surfaces[0].contact_angle_deg, 60.0);
  EXPECT_EQ(s.model.surfaces[1].contact_angle_deg, 90.0);
  EXPECT_EQ(s.model.surfaces[2].contact_angle_deg, 120.0);
  EXPECT_EQ(without_source(parse_scene(to_yaml(s), "scenes/x.yaml")), without_source(s));
  EXPECT_NE(error_of("surface_tension: 0.072\n"), "");  // a model key, not a top-level one
  EXPECT_EQ(error_of("model: { surface_tension: -1 }\n"),
            "scenes/x.yaml:1: model.surface_tension: must be >= 0 N/m, got -1");
}

}  // namespace
