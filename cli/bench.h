// `droplet bench`: standard scenes run for a fixed number of steps after a warm-up, timed per
// stage, with peak memory per particle (docs/performance.md). Kept out of main.cpp so that the
// CLI11 wiring and the scenes of the benchmark live in one place.
//
//   slope     the full droplet model (Abe tension with the net force removed and a ramp of 15,
//             Sato drag, heat and evaporation on but unable to evaporate anything: air and
//             plate at 25 degC, evaporation at 99 degC), a sphere of N particles resting on a
//             30 degree slope plate, Bullet contact
//   dambreak  a 1 x 1 x 2 column of water at one end of an open-topped tank (floor and four
//             walls, each a plate) 4 columns long: tension, drag and heat transfer off
//   drop      the built-in default drop (2 mm, its whole model) seeded resting on a level
//             plate; the particle count sets the spacing (25k particles: dx = 0.11 mm), for
//             the time to solution (`--until`, issue "Time to solution")
#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "engine/simulation.h"
#include "engine/time_step.h"
#include "scenes/scene.h"

namespace droplet {

enum class BenchScene { slope, dambreak, drop };

struct BenchOptions {
  std::vector<long> particles{20000};  // requested particle counts, run in this order
  std::vector<int> threads{0};         // OpenMP threads per run; 0 = all (OMP_NUM_THREADS)
  int steps = 50;                      // timed steps
  int warmup = 5;                      // steps run before timing starts
  // s of simulated time: > 0 runs from t = 0 until this time instead of warm-up and steps
  // (the time to solution: wall seconds to get there)
  double until = 0.0;
  BenchScene scene = BenchScene::slope;
  int plate_cells = 8;            // cells per side of each plate: 2 c^2 triangles
  bool json = false;              // one JSON object per run instead of text
  bool print_scene = false;       // print the scene YAML of each particle count, run nothing
  std::vector<std::string> sets;  // `--set key=value` overrides of the scene's fields
};

// The scene of a benchmark run with about `particles` particles, as YAML that parse_scene
// reads (built in code so that the benchmark needs no file).
std::string bench_scene_yaml(BenchScene scene, long particles);

// Wall-clock seconds of the timed steps, per stage (engine/simulation.h StageProfile); output
// is 0 (the benchmark writes nothing) and other = wall - the stages (time step, domain check,
// state check).
struct BenchStageSeconds {
  StageProfile steps;  // StageProfile::stages
  double output = 0, other = 0;
};

struct BenchResult {
  std::string scene;
  long requested_particles = 0;
  long particles = 0;      // seeded
  long particles_end = 0;  // after the timed steps (evaporated or left the domain: gone)
  long triangles = 0;      // of all surfaces
  int threads = 0;
  int steps = 0, warmup = 0;
  double until = 0;         // s, BenchOptions::until (0: fixed steps)
  double wall_seconds = 0;  // the timed steps only
  double simulated_seconds = 0;
  double particle_steps_per_second = 0;
  double setup_seconds = 0;   // building the scene (seeding, BVH, first force pass)
  long neighbour_builds = 0;  // neighbour list builds in the timed steps (fluid.neighbour_skin)
  BenchStageSeconds stages;
  // Time steps of the timed steps set by each limit (TimeStepLimit), and the one that set most.
  std::array<long, kTimeStepLimits> limit_steps{};
  std::string time_step_limit;
  std::string solver;  // fluid.solver
  // DFSPH iterations per timed step: constant-density and divergence solves (0 for WCSPH)
  double density_iterations = 0, divergence_iterations = 0;
  long baseline_bytes = 0;  // resident set before the scene was built
  long peak_bytes = 0;      // peak resident set during build and run, minus the baseline
  double peak_bytes_per_particle = 0;
  std::string peak_method;  // how the peak was measured
};

// Builds the scene, runs warm-up then timed steps. Throws what build_scene and step() throw.
BenchResult run_bench(BenchScene scene, long particles, int threads, const BenchOptions& options);

// The `bench` subcommand.
class BenchCommand {
 public:
  explicit BenchCommand(CLI::App& app);
  // After parsing: the exit code of `bench` if it was given (0 done, 1 bad input, 3 blew up).
  std::optional<int> dispatch() const;

 private:
  CLI::App* bench_ = nullptr;
  BenchOptions options_;
  std::string scene_name_ = "slope";
};

}  // namespace droplet
