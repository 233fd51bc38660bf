// End-to-end: the inputs of issue 18 that hung, allocated gigabytes, crashed or exited 0 after a
// blow-up are refused before the work, or stopped with exit code 3, with a message naming the
// field, its value and what is expected (or the override).
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/cli_process.h"

namespace {

namespace fs = std::filesystem;
using namespace droplet::cli_test;

class CliGuards : public CliTest {
 protected:
  Result run(const std::vector<std::string>& sets) {
    std::vector<std::string> args = {"run", "-q", "-o", (dir_ / "out").string(), "--overwrite"};
    for (const std::string& s : sets) {
      args.push_back("--set");
      args.push_back(s);
    }
    return droplet(args);
  }
  static bool has(const Result& r, const std::string& text) {
    return r.err.find(text) != std::string::npos;
  }
};

TEST_F(CliGuards, TooManyParticlesIsRefusedBeforeAllocatingNamingTheOverride) {
  // 3.4e10 particles: allocated 2.5 GB for 50 s before std::bad_alloc.
  const Result r = run({"fluid.particle_spacing=1e-6"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(
      has(r, "drops would seed about 3.36e+10 particles at fluid.particle_spacing = 1e-06 m"))
      << r;
  EXPECT_TRUE(has(r, "--max-particles")) << r;
  // The override lowers the limit too: the default drop seeds 925.
  const Result lowered = droplet({"run", "-q", "-o", (dir_ / "low").string(), "--max-particles",
                                  "500", "--set", "time.end=0.01"});
  EXPECT_EQ(lowered.exit_code, 1) << lowered;
  EXPECT_NE(lowered.err.find("the limit is 500 particles (--max-particles)"), std::string::npos)
      << lowered;
}

TEST_F(CliGuards, HugeRadiusIsRefusedWithoutUndefinedBehaviour) {
  // Was a negation of INT_MIN in seeding.cpp (UBSan).
  const Result r = run({"drops.0.radius=1e308"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r, "drops would seed about inf particles")) << r;
  EXPECT_TRUE(has(r, "drops[0].radius = 1e+308 m")) << r;
}

TEST_F(CliGuards, TooManyFramesIsRefused) {
  const Result r = run({"time.output_interval=1e-300"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r,
                  "time.output_interval = 1e-300 s gives 4e+300 frames over time.end = 4 s; "
                  "at most 100000 frames are written; expected time.output_interval >= 4e-05 s"))
      << r;
}

TEST_F(CliGuards, TimeStepsThatWouldNeverEndAreRefusedNamingTheLimit) {
  Result r = run({"fluid.sound_speed=1e308"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(
      has(r, "set by the sound limit (c0 = 1e+308 m/s, fluid.sound_speed; fluid.cfl = 0.25)"))
      << r;

  r = run({"fluid.kinematic_viscosity=1e3"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r, "set by the viscous limit (fluid.kinematic_viscosity = 1000 m^2/s")) << r;
  EXPECT_TRUE(has(r,
                  "so one frame (time.output_interval = 0.05 s) takes 2.17343e+09 steps, more "
                  "than 1e+06"))
      << r;

  // Gravity and density out of all reason make the automatic sound speed infinite.
  for (const std::string set : {"fluid.gravity=[0, 0, 1e308]", "fluid.rest_density=1e-308"}) {
    r = run({set});
    EXPECT_EQ(r.exit_code, 1) << set << "\n" << r;
    EXPECT_TRUE(has(r, "c0 = inf m/s, fluid.sound_speed = 0: automatic, from |fluid.gravity|"))
        << r;
  }
}

TEST_F(CliGuards, SceneFileThatIsAFifoIsRefusedNotWaitedOn) {
  const fs::path fifo = dir_ / "scene.yaml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const Result r = droplet({"run", fifo.string(), "-q", "-o", (dir_ / "out").string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r, fifo.string() + ": cannot read scene file (not a regular file")) << r;
}

TEST_F(CliGuards, MeasureOfAFrameThatIsAFifoIsRefused) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(run({"time.end=0.01"}).exit_code, 0);
  const fs::path frame = out / "frames" / "frame_00001.vtp";
  fs::remove(frame);
  ASSERT_EQ(mkfifo(frame.c_str(), 0600), 0);
  const Result m = droplet({"measure", out.string()});
  EXPECT_EQ(m.exit_code, 1) << m;
  EXPECT_NE(m.err.find(frame.string() + ": is not a regular file"), std::string::npos) << m;
}

TEST_F(CliGuards, IndexTooLargeNamesTheKeyNotStoul) {
  const Result r = run({"surfaces.99999999999999999999.slope_deg=3"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_EQ(r.err,
            "error: --set surfaces.99999999999999999999.slope_deg: there is no "
            "surfaces[99999999999999999999] (the scene has 1)\n")
      << r;
}

TEST_F(CliGuards, NulInANameDoesNotCutTheMessage) {
  const fs::path scene = dir_ / "s.yaml";
  write_text(scene, "time: {end: 0.01}\nsurfaces:\n  - mesh: " +
                        (kSource / "meshes" / "grooved_plate.obj").string() +
                        "\n    parts: [\"x\\0y\"]\n");
  const Result r = droplet({"run", scene.string(), "-q", "-o", (dir_ / "out").string()});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r, "has no mesh (part) named \"x\\x00y\"; expected one of: ")) << r;
}

TEST_F(CliGuards, HugeSlopePlateIsRefusedNamingTheRange) {
  const Result r = run({"surfaces.0.length=1e30"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_TRUE(has(r,
                  "<default scene>: surfaces[0]: the plate of length, width, position: vertex 0 "
                  "is at ("))
      << r;
  EXPECT_TRUE(has(r, "beyond +-1000000 m")) << r;
}

}  // namespace
