// engine/state_io + Simulation::save_state / restore_state + cli/checkpoint: a simulation
// restored from a checkpoint steps on to the same bits as the one it was saved from, in every
// scene and option that keeps state of its own (Verlet lists or none, the conservative tension,
// the contact-line friction, evaporation erasing particles, particles leaving the domain, a
// mesh surface with FCL, an open surface swept): a member or a field left out of the checkpoint
// makes the two part ways, and this test fails.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli/checkpoint.h"
#include "engine/state_io.h"
#include "scenes/scene.h"
#include "setup/setup.h"

namespace {

namespace fs = std::filesystem;
using namespace droplet;

std::string state_of(const Simulation& sim) {
  std::ostringstream out;
  StateWriter w(out);
  sim.save_state(w);
  return out.str();
}

struct Case {
  const char* name;
  std::vector<std::string> sets;  // on top of the scene
  const char* scene = "";         // a scene file under scenes/, or the built-in default
  int steps_before = 150;
  int steps_after = 150;
};

std::vector<Case> cases() {
  return {
      {"default", {}},
      {"no_skin", {"fluid.neighbour_skin=0"}},
      // Compact lists: the restored run builds them again from the saved build positions.
      {"compact_lists", {"fluid.neighbour_lists=compact"}},
      {"conservative",
       {"model.tension_form=conservative", "fluid.wall_pressure=consistent",
        "model.tension_wall_adhesion=0.3", "model.tension_c=7e-4"}},
      {"contact_line",
       {"model.drag_contact_line_friction=0.5", "model.drag_pinning=0.01",
        "model.drag_contact_line_kr=1e-4"}},
      // Evaporating: particles are erased during the steps (the lists are made again).
      {"evaporating", {"model.heat_time_scale=3e4"}, "", 20, 150},
      // Leaving: the drop thrown at the edge of a small domain, particles removed as they go.
      {"leaving",
       {"drops.0.velocity=[0, 0.5, 0]", "domain.max=[0.045, 0.0012, 0.03]"},
       "",
       20,
       150},
      // Evaporating by diffusion with the physical heat: the vapour grid, its warm starts and
      // the steps since its last solve come back (the resume falls between two solves).
      {"diffusion",
       {"model.evaporation_form=diffusion", "model.heat_form=physical",
        "model.evaporation_time_scale=1e5", "model.vapour_refresh_steps=7"},
       "",
       30,
       60},
      {"mesh_fcl", {"collision.backend=fcl"}, "tilted_mesh.yaml", 100, 100},
      {"open_surface", {}, "grooved.yaml", 100, 100},
      // DFSPH: the factors and the gradient cache are made again after the restore.
      {"dfsph", {"fluid.solver=dfsph"}, "", 60, 60},
      {"dfsph_evaporating", {"fluid.solver=dfsph", "model.heat_time_scale=1e3"}, "", 20, 60},
  };
}

scenes::Scene scene_of(const Case& c) {
  std::vector<std::string> sets = c.sets;
  sets.push_back("threads=2");
  sets.push_back("fluid.particle_spacing=5e-4");  // a few hundred particles: fast
  const auto overrides = scenes::parse_overrides(sets);
  const fs::path source = fs::path(DROPLET_SOURCE_DIR) / "scenes" / c.scene;
  return std::string(c.scene).empty() ? scenes::default_scene(overrides)
                                      : scenes::load_scene(source, overrides);
}

class Resume : public ::testing::TestWithParam<Case> {};

TEST_P(Resume, RestoredSimulationStepsOnToTheSameBits) {
  const Case& c = GetParam();
  const scenes::Scene scene = scene_of(c);
  BuiltScene a = build_scene(scene);
  for (int i = 0; i < c.steps_before; ++i) a.simulation->step();
  const std::string saved = state_of(*a.simulation);

  BuiltScene b = build_scene(scene);  // freshly seeded: nothing of a's state but the checkpoint
  StateReader in(saved, "checkpoint");
  b.simulation->restore_state(in);
  EXPECT_TRUE(in.at_end());
  EXPECT_EQ(state_of(*b.simulation), saved);

  const std::size_t before = a.simulation->particles().size();  // some left to go on with
  for (int i = 0; i < c.steps_after; ++i) {
    a.simulation->step();
    b.simulation->step();
  }
  EXPECT_EQ(state_of(*b.simulation), state_of(*a.simulation)) << c.name << ": the two part ways";
  EXPECT_EQ(b.simulation->time(), a.simulation->time());
  EXPECT_EQ(b.simulation->steps(), c.steps_before + c.steps_after);
  EXPECT_GT(a.simulation->time(), 0.0);
  // The cases do what they are for.
  if (std::string(c.name).starts_with("dfsph")) {
    EXPECT_EQ(b.simulation->solver_counts().density_iterations,
              a.simulation->solver_counts().density_iterations);
    EXPECT_GT(a.simulation->solver_counts().density_solves, c.steps_before + c.steps_after - 1);
  }
  if (std::string(c.name) == "evaporating" || std::string(c.name) == "dfsph_evaporating") {
    EXPECT_GT(a.simulation->evaporated(), 0u);
  }
  if (std::string(c.name) == "leaving") {
    EXPECT_GT(a.simulation->left_domain(), 0u);
  }
  if (std::string(c.name) == "default") {
    EXPECT_GT(a.simulation->neighbour_builds(), 2);
  }
  if (std::string(c.name) == "compact_lists") {
    EXPECT_TRUE(b.simulation->neighbours().compact);
    EXPECT_GT(a.simulation->neighbour_builds(), 2);
  }
  EXPECT_GT(before, 0u);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Resume, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& param) {
                           return param.param.name;
                         });

// The comparison above sees one bit: the same two simulations, one velocity changed by the
// smallest step a double has, part ways.
TEST(ResumeCheck, OneUlpOfOneVelocityShows) {
  const scenes::Scene scene = scene_of(cases()[0]);
  BuiltScene a = build_scene(scene), b = build_scene(scene);
  for (int i = 0; i < 20; ++i) a.simulation->step(), b.simulation->step();
  ASSERT_EQ(state_of(*a.simulation), state_of(*b.simulation));
  Vec3& v = b.simulation->particles_for_testing().velocity[7];
  v.x() = std::nextafter(v.x(), 1.0);
  for (int i = 0; i < 20; ++i) a.simulation->step(), b.simulation->step();
  EXPECT_NE(state_of(*a.simulation), state_of(*b.simulation));
}

TEST(ResumeCheck, DamagedOrForeignStateIsAnErrorNotGarbage) {
  const scenes::Scene scene = scene_of(cases()[0]);
  BuiltScene a = build_scene(scene);
  const std::string saved = state_of(*a.simulation);
  // Cut short anywhere: an error naming what.
  for (const std::size_t length :
       {std::size_t{0}, std::size_t{5}, saved.size() / 2, saved.size() - 1}) {
    BuiltScene b = build_scene(scene);
    StateReader in(std::string_view(saved).substr(0, length), "cp");
    EXPECT_THROW(b.simulation->restore_state(in), StateError) << length;
  }
  // An array of another element size (a field whose type changed).
  std::string changed = saved;
  changed[8] = 25;  // the first array's element size (temperature, a double: 8) -> 25
  BuiltScene b = build_scene(scene);
  StateReader in(changed, "cp");
  try {
    b.simulation->restore_state(in);
    ADD_FAILURE() << "no error";
  } catch (const StateError& e) {
    EXPECT_NE(
        std::string(e.what()).find("cp: an array of elements of 25 bytes where this program has 8"),
        std::string::npos)
        << e.what();
  }
}

TEST(ResumeCheck, CheckpointFileReadsBackWhatWasWritten) {
  const fs::path dir =
      fs::temp_directory_path() / ("droplet-test-checkpoint-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const scenes::Scene scene = scene_of(cases()[0]);
  BuiltScene a = build_scene(scene);
  for (int i = 0; i < 10; ++i) a.simulation->step();
  Checkpoint c;
  c.program = program_identity();
  c.scene_yaml = scenes::to_yaml(scene);
  c.surfaces_hash = surfaces_hash(a.surfaces);
  c.loop = {3, false, 17, 2};
  c.output.frame_files = {{0.0, "frames/frame_00000.vtp"}, {0.01, "frames/frame_00001.vtp"}};
  c.output.series = "time\n0\n0.01\n";
  write_checkpoint(dir / "checkpoint.bin", c, *a.simulation);
  const Checkpoint r = read_checkpoint(dir / "checkpoint.bin");
  EXPECT_EQ(r.program, c.program);
  EXPECT_TRUE(r.program.starts_with("droplet ")) << r.program;
  EXPECT_EQ(r.scene_yaml, c.scene_yaml);
  EXPECT_EQ(r.surfaces_hash, c.surfaces_hash);
  EXPECT_EQ(r.loop.frame_index, 3);
  EXPECT_FALSE(r.loop.last_step_written);
  EXPECT_EQ(r.loop.steps_since_frame, 17);
  EXPECT_EQ(r.loop.checkpoint_index, 2);
  EXPECT_EQ(r.output.frame_files, c.output.frame_files);
  EXPECT_EQ(r.output.series, c.output.series);
  EXPECT_EQ(r.simulation, state_of(*a.simulation));
  // Not a checkpoint, or none: the message names the file.
  std::ofstream(dir / "other.bin") << "hello";
  EXPECT_THROW(read_checkpoint(dir / "other.bin"), CheckpointError);
  EXPECT_THROW(read_checkpoint(dir / "none.bin"), CheckpointError);
  fs::remove_all(dir);
}

}  // namespace
