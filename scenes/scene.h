// A scene: the model parameters plus what to put where and how long to run.
// Read from YAML (docs/scene-format.md); every field has a default.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "engine/model.h"

namespace droplet::scenes {

// A drop to seed: a sphere (radius > 0) or an axis-aligned box (box_size set).
struct DropSpec {
  enum class Shape { sphere, box };
  Shape shape = Shape::sphere;
  Vec3 position{0.0, 0.0, 0.0};  // m, sphere centre or box centre
  double radius = 2.0e-3;        // m, sphere only
  Vec3 box_size{0.0, 0.0, 0.0};  // m, box only (full edge lengths)
  Vec3 velocity{0.0, 0.0, 0.0};  // m/s, initial
  double temperature = 20.0;     // degC, initial particle temperature
  bool operator==(const DropSpec&) const = default;
};

// A solid surface: a mesh file, or a generated slope plate.
struct SurfaceSpec {
  enum class Kind { mesh, slope };
  Kind kind = Kind::slope;
  std::filesystem::path mesh;  // mesh file (resolved against the scene file's folder)
  double slope_deg = 30.0;     // deg, slope only
  double length = 0.06;        // m, slope only: extent down the slope
  double width = 0.03;         // m, slope only: extent across the slope
  double scale = 1.0;          // metres per file unit, mesh only: `scale`, or `units`
                               // (m 1, cm 0.01, mm 0.001, in 0.0254)
  enum class UpAxis { y, z };
  UpAxis up_axis = UpAxis::z;          // mesh only: the file's up; y is turned to our z first
  std::vector<std::string> parts;      // mesh only: assimp mesh names to use; empty = all
  std::vector<std::string> materials;  // mesh only: material names to use; empty = all
  Vec3 position{0.0, 0.0, 0.0};        // m, translation (slope: centre of the plate)
  Vec3 rotation_deg{0.0, 0.0, 0.0};    // deg, about x, y, z
  SurfaceMaterial material;            // temperature, conductivity_l, friction, restitution
  // Mesh only: materials of the file (by name) with surface parameters of their own; each
  // starts as a copy of `material`. At load the file is split into one collision surface for
  // the triangles of the other materials plus one per entry here (setup/setup.h).
  struct MaterialOverride {
    std::string name;
    SurfaceMaterial material;
    bool operator==(const MaterialOverride&) const = default;
  };
  std::vector<MaterialOverride> material_overrides;
  // deg, in (0, 180): the static contact angle wanted on this surface; the program replaces
  // model.tension_c by the c calibrated for it (setup/calibration.h). Unset = use tension_c.
  // For now every surface that sets it must give the same angle.
  std::optional<double> contact_angle_deg;
  bool operator==(const SurfaceSpec&) const = default;
};

// Which library finds the triangles near a particle (collision/contact.h). Both give the same
// contacts, distances and normals (they share the exact closest-point code); they differ in speed.
enum class CollisionBackend { fcl, bullet };

struct CollisionSpec {
  // Bullet by default: the same bits as FCL, 10-20x faster (docs/collision.md).
  CollisionBackend backend = CollisionBackend::bullet;
  bool operator==(const CollisionSpec&) const = default;
};

// How the particle frames are written (io/output.h; docs/scene-format.md, `output`).
enum class FrameFormat { binary, ascii };
enum class FramePrecision { float32, float64 };

struct OutputSpec {
  // binary: VTK XML with appended, zlib-compressed arrays; ascii: VTK XML text, the doubles'
  // shortest round-trip digits (docs/scene-format.md gives the bytes a particle of each).
  FrameFormat frames = FrameFormat::binary;
  // The floating-point arrays of binary frames: float32 (about 7 digits: 3e-9 m in a position
  // of the default scene's domain) or float64 (the doubles: `droplet measure` then gives
  // series.csv's values to the bit). Ascii frames always hold the doubles.
  FramePrecision precision = FramePrecision::float32;
  bool operator==(const OutputSpec&) const = default;
};

struct TimeSpec {
  double end = 4.0;               // s, simulated time to stop at
  double output_interval = 0.05;  // s, simulated time between output frames
  // s, simulated time between checkpoints (OUTDIR/checkpoint.bin, `droplet resume`); 0 = only
  // at the end and on Ctrl-C / SIGTERM. Five frames of the default scene, about 10 s of its wall
  // time: a killed run loses little, and writing one (about 700 bytes a particle) costs little.
  double checkpoint_interval = 0.25;
  bool operator==(const TimeSpec&) const = default;
};

struct Scene {
  std::string name = "scene";
  Model model;  // model.surfaces is filled from surfaces[i].material
  std::vector<DropSpec> drops;
  std::vector<SurfaceSpec> surfaces;
  CollisionSpec collision;
  TimeSpec time;
  OutputSpec output;
  int threads = 0;                   // 0 = all hardware threads
  bool stop_when_evaporated = true;  // end the run early once no particle is left
  std::filesystem::path source;      // file it was read from ("" for the built-in default)
  // Every field, `source` too (a test that compares a scene read back clears it first).
  bool operator==(const Scene&) const = default;
};

// A problem with a scene; what() names the file, the line and the field, and what is expected.
struct SceneError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One `--set key=value` override: key is a dotted path (`surfaces.0.slope_deg`), value is YAML.
using Override = std::pair<std::string, std::string>;

// The `--set key=value` arguments as overrides; one without `=` throws SceneError naming it.
std::vector<Override> parse_overrides(const std::vector<std::string>& sets);

// Parses YAML text. `source_name` is used in error messages and to resolve relative mesh
// paths (its parent folder). Unknown keys, wrong types and out-of-range values throw SceneError.
Scene parse_scene(const std::string& yaml_text, const std::filesystem::path& source_name,
                  const std::vector<Override>& overrides = {});

// Reads and parses a scene file; a missing or unreadable file throws SceneError naming it.
Scene load_scene(const std::filesystem::path& path, const std::vector<Override>& overrides = {});

// The built-in default: a drop on a 30 degree slope in warmer air that slides and evaporates.
Scene default_scene(const std::vector<Override>& overrides = {});
const std::string& default_scene_yaml();

// Writes the scene with every default filled in, as YAML that parse_scene reads back.
std::string to_yaml(const Scene& scene);

// The scene file's name of a solver (fluid.solver), from the one list of enum names.
const char* pressure_solver_name(PressureSolver solver);

// `doc` (docs/scene-format.md) with its key tables made anew from the key tables of
// scenes/scene.cpp: the text between a line `<!-- keys: SECTION -->` and the next
// `<!-- /keys -->` becomes the table of SECTION ("top level", "time", ..., "surfaces").
// A section without its two lines throws std::invalid_argument naming them.
std::string with_key_tables(const std::string& doc);

}  // namespace droplet::scenes
