// End-to-end tests of `droplet bench` (cli/bench.cpp): the real executable (DROPLET_BINARY) on
// tiny scenes for a few steps. Only the output's shape and consistency are checked, never how
// fast it was: speed lives in the benchmarks (docs/performance.md).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli_process.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using namespace droplet::cli_test;

class CliBench : public CliTest {
 protected:
  Result bench(const std::vector<std::string>& args) {
    std::vector<std::string> all = {"bench"};
    all.insert(all.end(), args.begin(), args.end());
    return droplet(all);
  }

  // One parsed JSON object per line of stdout.
  static std::vector<json> lines(const std::string& out) {
    std::vector<json> runs;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
      if (!line.empty()) runs.push_back(json::parse(line));  // throws on bad JSON: test fails
    }
    return runs;
  }
};

const char* kStages[] = {"contact",  "neighbours",  "density", "tension",   "forces",
                         "heat",     "evaporation", "vapour",  "integrate", "drag",
                         "pressure", "time_step",   "checks",  "output",    "other"};

void check_run(const json& run, const std::string& scene, int threads, int steps) {
  SCOPED_TRACE(run.dump());
  EXPECT_EQ(run.at("scene"), scene);
  EXPECT_EQ(run.at("threads").get<int>(), threads);
  EXPECT_EQ(run.at("steps").get<int>(), steps);
  EXPECT_GT(run.at("particles").get<long>(), 0);
  EXPECT_GT(run.at("triangles").get<long>(), 0);
  EXPECT_GT(run.at("particle_steps_per_second").get<double>(), 0.0);
  EXPECT_GT(run.at("peak_bytes_per_particle").get<double>(), 0.0);
  EXPECT_GT(run.at("simulated_seconds").get<double>(), 0.0);
  const double wall = run.at("wall_seconds").get<double>();
  EXPECT_GT(wall, 0.0);
  // particle-steps per second is particles x steps / wall while nothing is erased.
  EXPECT_EQ(run.at("particles_end"), run.at("particles"));
  EXPECT_NEAR(run.at("particle_steps_per_second").get<double>() * wall,
              run.at("particles").get<double>() * steps,
              1e-6 * run.at("particles").get<double>() * steps);
  const json& stages = run.at("stage_seconds");
  double sum = 0.0;
  for (const char* stage : kStages) {
    ASSERT_TRUE(stages.contains(stage)) << stage;
    const double s = stages.at(stage).get<double>();
    EXPECT_GE(s, 0.0) << stage;
    sum += s;
  }
  EXPECT_EQ(stages.at("output").get<double>(), 0.0);  // the benchmark writes nothing
  // Every stage that does work took some time.
  for (const char* stage : {"neighbours", "density", "forces", "contact", "integrate"}) {
    EXPECT_GT(stages.at(stage).get<double>(), 0.0) << stage;
  }
  EXPECT_LE(sum, wall * (1.0 + 1e-9));
  // Every timed step was set by one named limit, and the most frequent one is named.
  const json& limits = run.at("time_step_limit_steps");
  long limited = 0, most = -1;
  for (const auto& [name, count] : limits.items()) {
    limited += count.get<long>();
    most = std::max(most, count.get<long>());
  }
  EXPECT_EQ(limited, steps);
  EXPECT_EQ(limits.at(run.at("time_step_limit").get<std::string>()).get<long>(), most);
  EXPECT_NEAR(run.at("mean_time_step").get<double>() * steps,
              run.at("simulated_seconds").get<double>(), 1e-12);
}

TEST_F(CliBench, SlopeJsonHasEveryFieldForEachParticleCount) {
  const Result r = bench(
      {"--particles", "300", "600", "--steps", "3", "--warmup", "1", "--threads", "1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r;
  const std::vector<json> runs = lines(r.out);
  ASSERT_EQ(runs.size(), 2u) << r;
  for (const json& run : runs) check_run(run, "slope", 1, 3);
  // About the particles asked for (a sphere on the lattice is not exact).
  EXPECT_NEAR(runs[0].at("particles").get<double>(), 300.0, 60.0);
  EXPECT_NEAR(runs[1].at("particles").get<double>(), 600.0, 90.0);
  EXPECT_EQ(runs[0].at("triangles").get<long>(), 128);
}

TEST_F(CliBench, DambreakRunsWithTwoThreadCountsAndFinerPlates) {
  const Result r = bench({"--scene", "dambreak", "--particles", "250", "--steps", "3", "--threads",
                          "1", "2", "--plate-cells", "4", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r;
  const std::vector<json> runs = lines(r.out);
  ASSERT_EQ(runs.size(), 2u) << r;
  check_run(runs[0], "dambreak", 1, 3);
  check_run(runs[1], "dambreak", 2, 3);
  EXPECT_EQ(runs[0].at("particles").get<long>(), 250);            // 5 x 5 x 10 sites
  EXPECT_EQ(runs[0].at("triangles").get<long>(), 5 * 2 * 4 * 4);  // floor and four walls
  // Without tension or heat, those stages have nothing to add, but the sums still match.
  EXPECT_EQ(runs[0].at("particles"), runs[1].at("particles"));
}

TEST_F(CliBench, TextOutputNamesEveryStage) {
  const Result r = bench({"--particles", "200", "--steps", "2", "--warmup", "0"});
  ASSERT_EQ(r.exit_code, 0) << r;
  for (const char* word : {"particle-steps/s", "neighbours", "density", "tension", "forces",
                           "contact", "heat", "integrate", "output", "bytes/particle"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word << "\n" << r;
  }
}

// --set changes the bench scene: without a skin the lists are built every step; with the
// default skin, at most every step (the drop hardly moves in 6 steps: typically none).
TEST_F(CliBench, SetChangesTheSceneAndTheListBuildsAreCounted) {
  const Result lean = bench({"--particles", "300", "--steps", "6", "--warmup", "1", "--json",
                             "--set", "fluid.neighbour_skin=0"});
  ASSERT_EQ(lean.exit_code, 0) << lean;
  const std::vector<json> a = lines(lean.out);
  ASSERT_EQ(a.size(), 1u) << lean;
  EXPECT_EQ(a[0].at("neighbour_builds").get<long>(), 6);
  const Result verlet = bench({"--particles", "300", "--steps", "6", "--warmup", "1", "--json"});
  ASSERT_EQ(verlet.exit_code, 0) << verlet;
  const std::vector<json> b = lines(verlet.out);
  ASSERT_EQ(b.size(), 1u) << verlet;
  EXPECT_LT(b[0].at("neighbour_builds").get<long>(), 6);
  // A bad override names the field and what is expected.
  const Result bad =
      bench({"--particles", "300", "--steps", "1", "--set", "fluid.neighbour_skin=2"});
  EXPECT_EQ(bad.exit_code, 1) << bad;
  EXPECT_NE(bad.err.find("fluid.neighbour_skin: must be in [0, 1], got 2"), std::string::npos)
      << bad;
  const Result malformed = bench({"--particles", "300", "--steps", "1", "--set", "fluid.cfl"});
  EXPECT_EQ(malformed.exit_code, 1) << malformed;
  EXPECT_NE(malformed.err.find("expected key=value"), std::string::npos) << malformed;
}

TEST_F(CliBench, BadArgumentsFailWithAMessage) {
  const std::vector<std::vector<std::string>> bad = {
      {"--particles", "0"}, {"--particles", "-5"}, {"--particles", "ten"}, {"--steps", "0"},
      {"--threads", "-1"},  {"--scene", "teapot"}, {"--plate-cells", "0"}, {"--warmup", "-2"},
  };
  for (const auto& args : bad) {
    const Result r = bench(args);
    EXPECT_TRUE(r.exit_code == 1 || r.exit_code == 2) << r;
    EXPECT_FALSE(r.err.empty()) << r;
    EXPECT_TRUE(r.out.empty()) << r;  // nothing was run
  }
}

}  // namespace
