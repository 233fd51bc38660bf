// End to end: `droplet inspect MESH` and the per-surface lines of `droplet run`, through the
// real executable (DROPLET_BINARY).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "scenes/scene.h"
#include "setup/setup.h"
#include "tests/cli_process.h"

namespace {

namespace fs = std::filesystem;
using namespace droplet::cli_test;

class Inspect : public CliTest {
 protected:
  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }
  bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
  }
};

// A 40 x 20 (file units) plate at z = 0 of two quads: "left" in material "steel", "right" in
// "rubber", written as OBJ with its .mtl.
fs::path two_material_plate(
    const Inspect& t,
    const std::function<fs::path(const std::string&, const std::string&)>& write) {
  (void)t;
  write("plate.mtl", "newmtl steel\nKd 0.6 0.6 0.6\nnewmtl rubber\nKd 0.1 0.1 0.1\n");
  return write("plate.obj",
               "mtllib plate.mtl\n"
               "v -20 -10 0\nv 0 -10 0\nv 0 10 0\nv -20 10 0\nv 20 -10 0\nv 20 10 0\n"
               "o left\nusemtl steel\nf 1 2 3 4\n"
               "o right\nusemtl rubber\nf 2 5 6 3\n");
}

TEST_F(Inspect, PrintsPartsMaterialsTrianglesBoundsAndHoles) {
  const fs::path obj = two_material_plate(
      *this, [this](const std::string& n, const std::string& s) { return write(n, s); });
  const Result r = droplet({"inspect", obj.string(), "--units", "mm"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(has(r.out, "parts (assimp meshes): 2\n")) << r;
  EXPECT_TRUE(has(r.out, "\"left\", material \"steel\": 2 triangles\n")) << r;
  EXPECT_TRUE(has(r.out, "\"right\", material \"rubber\": 2 triangles\n")) << r;
  EXPECT_TRUE(has(r.out, "materials: \"steel\", \"rubber\"\n")) << r;
  // 8 file vertices (each object has its own copy of the shared edge), welded to 6.
  EXPECT_TRUE(has(r.out, "triangles: 4 (dropped 0 without area), vertices: 6 (welded 2 duplicates"))
      << r;
  EXPECT_TRUE(
      has(r.out, "bounding box: [-0.02, -0.01, 0] .. [0.02, 0.01, 0] m, size [0.04, 0.02, 0] m\n"))
      << r;
  EXPECT_TRUE(has(r.out, "holes: 1 boundary loop (6 boundary edges;")) << r;
  EXPECT_TRUE(has(r.out, "non-manifold edges: 0")) << r;
  EXPECT_TRUE(r.err.empty()) << r;
}

TEST_F(Inspect, UpAxisYTurnsTheFileToZUp) {
  const fs::path obj = two_material_plate(
      *this, [this](const std::string& n, const std::string& s) { return write(n, s); });
  // (x, y, z) -> (x, -z, y): the plate in the file's xy plane stands up in our xz plane.
  const Result r = droplet({"inspect", obj.string(), "--up-axis", "y"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(has(r.out, "bounding box: [-20, 0, -10] .. [20, 0, 10] m")) << r;
}

TEST_F(Inspect, BadFilesExitWithOneAndNameTheFile) {
  // (A PLY header cut off before end_header makes assimp hang: test_mesh_io checks that with a
  // short timeout, as the 30 s default would slow this test down.)
  const fs::path garbage = write(
      "garbage.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n");
  Result r = droplet({"inspect", garbage.string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_EQ(r.err.rfind("error: " + garbage.string() + ": ", 0), 0u) << r;
  EXPECT_TRUE(r.out.empty()) << r;

  // assimp aborts on this one; the import runs in a child process, droplet reports it.
  const fs::path aborts = kSource / "tests" / "data" / "missing_model.3mf";
  r = droplet({"inspect", aborts.string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(
      has(r.err, "error: " + aborts.string() + ": the importer (assimp) crashed (SIGABRT) reading"))
      << r;

  r = droplet({"inspect", (dir_ / "nowhere.stl").string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r.err, (dir_ / "nowhere.stl").string() + ": file not found")) << r;

  r = droplet({"inspect", write("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n").string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r.err, "vertex 2 has a non-finite coordinate")) << r;

  r = droplet({"inspect", write("empty.stl", "").string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r.err, "empty.stl: assimp could not read it")) << r;

  r = droplet({"inspect", garbage.string(), "--units", "km"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r.err, "--units: expected one of m | cm | mm | in, got \"km\"")) << r;
}

TEST_F(Inspect, RunPrintsWhatWasCleanedAndWarnsAboutAMeshInTheWrongUnits) {
  const fs::path obj = two_material_plate(
      *this, [this](const std::string& n, const std::string& s) { return write(n, s); });
  // No units: the 40 mm plate is read as 40 m, far larger than the 0.1 m domain.
  const fs::path scene = write(
      "s.yaml", "name: s\ndrops: []\ntime: { end: 0.001 }\nsurfaces:\n  - { mesh: plate.obj }\n");
  Result r =
      droplet({"run", scene.string(), "-q", "-o", (dir_ / "out").string(), "--set", "threads=1"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(has(r.out, "surface 0 (plate): 4 triangles, bounds [-20, -10, 0] .. [20, 10, 0] m\n"))
      << r;
  EXPECT_TRUE(has(r.out,
                  "  cleaned: welded 2 duplicate vertices, dropped 0 triangles without area; 1 "
                  "boundary loop (6 edges), 0 non-manifold edges\n"))
      << r;
  EXPECT_TRUE(has(r.out, "  parts: \"left\" (\"steel\", 2) \"right\" (\"rubber\", 2)\n")) << r;
  EXPECT_TRUE(has(r.out,
                  "warning: surface 0 (plate) is 40 m across, 400 times the domain (0.1 m): is the "
                  "file in mm or cm? set units: mm"))
      << r;

  // With units: mm and one part: no warning.
  r = droplet({"run", scene.string(), "-q", "--overwrite", "-o", (dir_ / "out").string(), "--set",
               "threads=1", "--set", "surfaces.0={mesh: plate.obj, units: mm, parts: [right]}"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(
      has(r.out, "surface 0 (plate): 2 triangles, bounds [0, -0.01, 0] .. [0.02, 0.01, 0] m\n"))
      << r;
  EXPECT_FALSE(has(r.out, "warning:")) << r;
}

TEST_F(Inspect, RunNamesTheSceneTheFieldAndTheNamesTheFileHas) {
  two_material_plate(*this,
                     [this](const std::string& n, const std::string& s) { return write(n, s); });
  const fs::path scene = write(
      "s.yaml", "drops: []\nsurfaces:\n  - { mesh: plate.obj, units: mm, materials: [glass] }\n");
  const Result r =
      droplet({"run", scene.string(), "-q", "-o", (dir_ / "out").string(), "--set", "threads=1"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(
      has(r.err, "error: " + scene.string() +
                     ": surfaces[0].materials: " + (dir_ / "plate.obj").string() +
                     ": has no material named \"glass\"; expected one of: \"steel\", \"rubber\"\n"))
      << r;
}

TEST_F(Inspect, MaterialOverridesSplitTheFileIntoSurfacesOfTheirOwn) {
  two_material_plate(*this,
                     [this](const std::string& n, const std::string& s) { return write(n, s); });
  const fs::path scene =
      write("s.yaml",
            "drops: []\nsurfaces:\n  - mesh: plate.obj\n    units: mm\n    friction: 5\n"
            "    material_overrides: { rubber: { friction: 50 } }\n");
  Result r =
      droplet({"run", scene.string(), "-q", "-o", (dir_ / "out").string(), "--set", "threads=1"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(
      has(r.out, "surface 0 (plate): 2 triangles, bounds [-0.02, -0.01, 0] .. [0, 0.01, 0] m\n"))
      << r;
  EXPECT_TRUE(has(
      r.out, "surface 1 (plate:rubber): 2 triangles, bounds [0, -0.01, 0] .. [0.02, 0.01, 0] m\n"))
      << r;
  // In process: each surface has its own material in the simulation's model.
  const droplet::scenes::Scene parsed = droplet::scenes::load_scene(scene);
  const droplet::BuiltScene built = droplet::build_scene(parsed);
  ASSERT_EQ(built.surfaces.size(), 2u);
  EXPECT_EQ(built.surface_spec, (std::vector<std::size_t>{0, 0}));
  ASSERT_EQ(built.simulation->model().surfaces.size(), 2u);
  EXPECT_EQ(built.simulation->model().surfaces[0].friction, 5.0);
  EXPECT_EQ(built.simulation->model().surfaces[1].friction, 50.0);

  // A material the file does not have.
  r = droplet({"run", scene.string(), "-q", "--overwrite", "-o", (dir_ / "out").string(), "--set",
               "threads=1", "--set", "surfaces.0.material_overrides={glass: {friction: 1}}"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(
      r.err, scene.string() + ": surfaces[0].material_overrides: " + (dir_ / "plate.obj").string() +
                 ": has no material named \"glass\"; expected one of: \"steel\", \"rubber\"\n"))
      << r;
}

// ----- the committed meshes and scenes of imported surfaces (scripts/make-meshes.py) -----

TEST_F(Inspect, CommittedCadPartIsAClosedSolidInMillimetres) {
  const Result r =
      droplet({"inspect", (kSource / "meshes" / "cad_part.stl").string(), "--units", "mm"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(has(r.out, "triangles: 3376 (dropped 0 without area), vertices: 1690")) << r;
  // x from -30 mm to 18.2 mm, 30 mm wide, 18 mm high: in metres once units: mm is applied.
  EXPECT_TRUE(
      has(r.out, "bounding box: [-0.03, -0.015, -0.000143594] .. [0.0182487, 0.015, 0.018] m"))
      << r;
  EXPECT_TRUE(has(r.out, "holes: 0 boundary loops (0 boundary edges;")) << r;
  EXPECT_TRUE(has(r.out, "non-manifold edges: 0")) << r;
}

TEST_F(Inspect, CommittedSheetsHaveOneRimAndTheirParts) {
  Result r =
      droplet({"inspect", (kSource / "meshes" / "grooved_plate.obj").string(), "--units", "mm"});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(has(r.out, "triangles: 1020 (dropped 0")) << r;
  EXPECT_TRUE(has(r.out, "bounding box: [-0.015, -0.01, -0.0003] .. [0.015, 0.01, 0] m"))
      << r;  // deepest groove 0.3 mm
  EXPECT_TRUE(has(r.out, "holes: 1 boundary loop")) << r;
  r = droplet({"inspect", (kSource / "meshes" / "bumpy.ply").string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(has(r.out, "triangles: 7200 (dropped 0 without area), vertices: 3721")) << r;
  EXPECT_TRUE(has(r.out, "holes: 1 boundary loop (240 boundary edges;")) << r;
  r = droplet({"inspect", (kSource / "meshes" / "two_materials.obj").string()});
  ASSERT_EQ(r.exit_code, 0) << r;
  EXPECT_TRUE(has(r.out, "\"steel_half\", material \"steel\": 32 triangles")) << r;
  EXPECT_TRUE(has(r.out, "\"ptfe_half\", material \"ptfe\": 32 triangles")) << r;
}

// Each scene of an imported surface runs (a few steps: the full runs take 7-45 s on 2 cores,
// measured) and prints its surfaces.
TEST_F(Inspect, CommittedImportScenesRun) {
  for (const char* name : {"cad_part", "grooved", "two_materials", "evaporating_cad"}) {
    const fs::path scene = kSource / "scenes" / (std::string(name) + ".yaml");
    const Result r = droplet({"run", scene.string(), "-q", "-o", (dir_ / name).string(), "--set",
                              "threads=1", "--set", "time.end=0.002"});
    ASSERT_EQ(r.exit_code, 0) << r;
    EXPECT_TRUE(has(r.out, "  cleaned: welded ")) << r;
    EXPECT_FALSE(has(r.out, "warning:")) << r;
    EXPECT_TRUE(has(r.out, "final: particles ")) << r;
    EXPECT_FALSE(has(r.out, "final: particles 0,")) << r;  // still on the surface after 2 ms
  }
}

}  // namespace
