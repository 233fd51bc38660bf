#include "cli/bench.h"

#include <malloc.h>
#include <omp.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "engine/simulation.h"
#include "setup/setup.h"

namespace droplet {

namespace {

constexpr int kBadInput = 1;  // as main.cpp
constexpr int kBlewUp = 3;

constexpr double kSlopeSpacing = 3.3e-4;  // m, as the default scene
constexpr double kDamSpacing = 1.0e-3;    // m

// Shortest round-trip text of a double, for the YAML.
std::string num(double x) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, x).ptr;
  return std::string(text, end);
}

std::string vec(double x, double y, double z) {
  return "[" + num(x) + ", " + num(y) + ", " + num(z) + "]";
}

// A slope plate (generated surface) as a YAML list item.
std::string plate(double slope_deg, double length, double width, double x, double y, double z,
                  const std::string& rotation_deg, double temperature, double conductivity_l) {
  return "  - slope_deg: " + num(slope_deg) + "\n    length: " + num(length) +
         "\n    width: " + num(width) + "\n    position: " + vec(x, y, z) +
         "\n    rotation_deg: " + rotation_deg + "\n    temperature: " + num(temperature) +
         "\n    conductivity_l: " + num(conductivity_l) + "\n";
}

std::string slope_yaml(long particles) {
  const double dx = kSlopeSpacing;
  // A sphere of radius r on the dx lattice holds about (4/3) pi r^3 / dx^3 sites.
  const double r = dx * std::cbrt(3.0 * static_cast<double>(particles) / (4.0 * std::numbers::pi));
  const double length = std::max(0.08, 12.0 * r), width = std::max(0.03, 4.0 * r);
  const double a = 30.0 * std::numbers::pi / 180.0;
  // A quarter of the plate up-slope from its centre, radius + dx/2 above it along the normal.
  const double up = 0.25 * length, lift = r + 0.5 * dx;
  const double cx = -up * std::cos(a) + lift * std::sin(a),
               cz = up * std::sin(a) + lift * std::cos(a);
  const double half = 0.5 * length + 2.0 * r + 0.01;  // a cube around plate and drop
  std::ostringstream y;
  y << "name: bench-slope\n"
    << "time: {end: 1.0, output_interval: 1.0}\n"
    << "domain: {min: " << vec(-half, -half, -half) << ", max: " << vec(half, half, half) << "}\n"
    << "fluid: {particle_spacing: " << num(dx) << "}\n"
    << "air: {temperature: 25.0}\n"
    << "model:\n"
    << "  tension_c: 8.0e-5\n"
    << "  remove_net_tension: true\n"
    << "  tension_threshold_ramp: 15\n"
    << "  drag_kr: 7.0e-7\n"
    << "  conductivity_k: 0.601\n"
    << "  heat_time_scale: 1.0\n"
    // Nothing can evaporate: no particle gets warmer than the air and the plate (25 degC).
    << "  evaporation_temperature: 99.0\n"
    << "collision: {backend: bullet}\n"
    << "drops:\n"
    << "  - shape: sphere\n"
    << "    position: " << vec(cx, 0.0, cz) << "\n"
    << "    radius: " << num(r) << "\n"
    << "    temperature: 20.0\n"
    << "surfaces:\n"
    << plate(30.0, length, width, 0, 0, 0, vec(0, 0, 0), 25.0, 0.05);
  return y.str();
}

// The built-in default scene's 2 mm drop and model on a level plate, at the spacing that gives
// about `particles` particles.
std::string drop_yaml(long particles) {
  const double r = 2.0e-3;
  const double dx = r * std::cbrt(4.0 * std::numbers::pi / (3.0 * static_cast<double>(particles)));
  std::ostringstream y;
  y << "name: bench-drop\n"
    << "time: {end: 1.0, output_interval: 1.0}\n"
    << "domain: {min: [-0.025, -0.025, -0.01], max: [0.025, 0.025, 0.02]}\n"
    << "fluid: {particle_spacing: " << num(dx) << "}\n"
    << "air: {temperature: 35.0}\n"
    << "model:\n"
    << "  tension_c: 8.0e-5\n"
    << "  remove_net_tension: true\n"
    << "  tension_threshold_ramp: 15\n"
    << "  drag_kr: 7.0e-7\n"
    << "  evaporation_temperature: 30.0\n"
    << "  heat_time_scale: 30.0\n"
    << "collision: {backend: bullet}\n"
    << "drops:\n"
    << "  - shape: sphere\n"
    << "    position: " << vec(0.0, 0.0, r + 0.5 * dx) << "\n"
    << "    radius: " << num(r) << "\n"
    << "    temperature: 20.0\n"
    << "surfaces:\n"
    << plate(0.0, 0.03, 0.03, 0, 0, 0, vec(0, 0, 0), 35.0, 0.05);
  return y.str();
}

std::string dambreak_yaml(long particles) {
  const double dx = kDamSpacing;
  // A column of k x k x 2k lattice sites (2 k^3 particles), one dx clear of the walls.
  const long k = std::max(1L, std::lround(std::cbrt(0.5 * static_cast<double>(particles))));
  // Sizes half a spacing over k and 2k dx, so that seeding's floor(size / dx) has no round-off.
  const double a = (static_cast<double>(k) + 0.5) * dx;
  const double height = (2.0 * static_cast<double>(k) + 0.5) * dx;
  const double lx = 4.0 * a, ly = a + dx, lz = 2.5 * a;  // tank interior, open at the top
  const double over = 4.0 * dx;  // plates reach past the corners, so no particle slips out there
  std::ostringstream y;
  y << "name: bench-dambreak\n"
    << "time: {end: 1.0, output_interval: 1.0}\n"
    << "domain: {min: " << vec(-0.5 * lx, -0.5 * lx, -0.5 * lx)
    << ", max: " << vec(1.5 * lx, 1.5 * lx, 1.5 * lx) << "}\n"
    << "fluid: {particle_spacing: " << num(dx) << "}\n"
    << "air: {temperature: 20.0}\n"
    << "model:\n"
    << "  tension_c: 0.0\n"
    << "  drag_kr: 0.0\n"
    // Heat off: no conductivity between particles, and air, walls and water at one temperature.
    << "  conductivity_k: 0.0\n"
    << "collision: {backend: bullet}\n"
    << "drops:\n"
    << "  - shape: box\n"
    << "    position: " << vec(0.5 * dx + 0.5 * a, 0.5 * ly, 0.5 * dx + 0.5 * height) << "\n"
    << "    size: " << vec(a, a, height) << "\n"
    << "    temperature: 20.0\n"
    << "surfaces:\n"
    // Level plates turned upright (slope_deg stops short of 90): about y by +-90 deg the
    // normal +z becomes +-x (length vertical), about x by -+90 deg it becomes +-y (width
    // vertical). Floor (normal +z); walls at x = 0 (+x), x = lx (-x), y = 0 (+y), y = ly (-y).
    << plate(0.0, lx + 2 * over, ly + 2 * over, 0.5 * lx, 0.5 * ly, 0.0, vec(0, 0, 0), 20.0, 0.05)
    << plate(0.0, lz + over, ly + 2 * over, 0.0, 0.5 * ly, 0.5 * (lz - over), vec(0, 90, 0), 20.0,
             0.05)
    << plate(0.0, lz + over, ly + 2 * over, lx, 0.5 * ly, 0.5 * (lz - over), vec(0, -90, 0), 20.0,
             0.05)
    << plate(0.0, lx + 2 * over, lz + over, 0.5 * lx, 0.0, 0.5 * (lz - over), vec(-90, 0, 0), 20.0,
             0.05)
    << plate(0.0, lx + 2 * over, lz + over, 0.5 * lx, ly, 0.5 * (lz - over), vec(90, 0, 0), 20.0,
             0.05);
  return y.str();
}

// Resident set now and its peak so far, bytes, from /proc/self/status (VmRSS, VmHWM).
struct Memory {
  long rss = -1, peak = -1;
};

Memory read_memory() {
  Memory m;
  std::ifstream status("/proc/self/status");
  std::string key;
  long kb = 0;
  while (status >> key) {
    if (key == "VmRSS:" && status >> kb) m.rss = kb * 1024;
    if (key == "VmHWM:" && status >> kb) m.peak = kb * 1024;
  }
  return m;
}

// Writing 5 to /proc/self/clear_refs sets VmHWM back to the current resident set (Linux >= 4.0).
bool reset_peak_memory() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.flush();
  return clear.good();
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

const char* scene_name(BenchScene s) {
  switch (s) {
    case BenchScene::slope:
      return "slope";
    case BenchScene::dambreak:
      return "dambreak";
    case BenchScene::drop:
      return "drop";
  }
  return "?";
}

// "sound 3, force 2": the steps each limit set, those that set any.
std::string limit_text(const BenchResult& r) {
  std::string text;
  for (std::size_t l = 0; l < kTimeStepLimits; ++l) {
    if (r.limit_steps[l] == 0) continue;
    if (!text.empty()) text += ", ";
    text += std::string(time_step_limit_name(static_cast<TimeStepLimit>(l))) + " " +
            std::to_string(r.limit_steps[l]);
  }
  return text;
}

void print_text(const BenchResult& r, std::ostream& out) {
  const BenchStageSeconds& s = r.stages;
  out << std::setprecision(4) << "bench " << r.scene << ": " << r.particles << " particles ("
      << r.requested_particles << " asked), " << r.triangles << " triangles, " << r.threads
      << " threads, " << r.steps << " steps after " << r.warmup << " warm-up\n"
      << "  wall " << r.wall_seconds << " s, " << r.wall_seconds / r.steps * 1e3 << " ms/step, "
      << r.particle_steps_per_second / 1e6 << " M particle-steps/s"
      << " (set-up " << r.setup_seconds << " s, simulated " << r.simulated_seconds << " s, "
      << r.neighbour_builds << " neighbour builds)\n"
      << "  time step " << r.simulated_seconds / r.steps << " s on average, set by "
      << r.time_step_limit << " (" << limit_text(r) << "); solver " << r.solver;
  if (r.solver == "dfsph") {
    out << ", " << r.density_iterations << " density and " << r.divergence_iterations
        << " divergence iterations per step";
  }
  out << "\n"
      << "  stage seconds:";
  for (const StageProfile::Stage& stage : StageProfile::stages)
    out << " " << stage.name << " " << s.steps.*stage.seconds << ",";
  out << " output " << s.output << ", other " << s.other << "\n"
      << "  peak memory " << static_cast<double>(r.peak_bytes) / 1048576.0 << " MiB above a "
      << static_cast<double>(r.baseline_bytes) / 1048576.0
      << " MiB baseline = " << r.peak_bytes_per_particle << " bytes/particle (" << r.peak_method
      << ")\n";
  if (r.particles_end != r.particles) {
    out << "  note: " << r.particles - r.particles_end
        << " particles evaporated or left the domain during the run\n";
  }
}

void print_json(const BenchResult& r, std::ostream& out) {
  const BenchStageSeconds& s = r.stages;
  nlohmann::ordered_json j;
  j["scene"] = r.scene;
  j["requested_particles"] = r.requested_particles;
  j["particles"] = r.particles;
  j["particles_end"] = r.particles_end;
  j["triangles"] = r.triangles;
  j["threads"] = r.threads;
  j["steps"] = r.steps;
  j["warmup"] = r.warmup;
  j["until"] = r.until;
  j["wall_seconds"] = r.wall_seconds;
  j["seconds_per_step"] = r.wall_seconds / r.steps;
  j["particle_steps_per_second"] = r.particle_steps_per_second;
  j["simulated_seconds"] = r.simulated_seconds;
  j["setup_seconds"] = r.setup_seconds;
  j["neighbour_builds"] = r.neighbour_builds;
  j["mean_time_step"] = r.simulated_seconds / r.steps;
  j["time_step_limit"] = r.time_step_limit;
  nlohmann::ordered_json limits = nlohmann::ordered_json::object();
  for (std::size_t l = 0; l < kTimeStepLimits; ++l)
    limits[time_step_limit_name(static_cast<TimeStepLimit>(l))] = r.limit_steps[l];
  j["time_step_limit_steps"] = limits;
  j["solver"] = r.solver;
  j["density_iterations_per_step"] = r.density_iterations;
  j["divergence_iterations_per_step"] = r.divergence_iterations;
  j["baseline_bytes"] = r.baseline_bytes;
  j["peak_bytes"] = r.peak_bytes;
  j["peak_bytes_per_particle"] = r.peak_bytes_per_particle;
  j["peak_method"] = r.peak_method;
  nlohmann::ordered_json stages = nlohmann::ordered_json::object();
  for (const StageProfile::Stage& stage : StageProfile::stages)
    stages[stage.name] = s.steps.*stage.seconds;
  stages["output"] = s.output;
  stages["other"] = s.other;
  j["stage_seconds"] = stages;
  out << j.dump() << "\n";
}

}  // namespace

std::string bench_scene_yaml(BenchScene scene, long particles) {
  switch (scene) {
    case BenchScene::slope:
      return slope_yaml(particles);
    case BenchScene::dambreak:
      return dambreak_yaml(particles);
    case BenchScene::drop:
      return drop_yaml(particles);
  }
  return {};
}

BenchResult run_bench(BenchScene scene, long particles, int threads, const BenchOptions& options) {
  BenchResult r;
  r.scene = scene_name(scene);
  r.requested_particles = particles;
  r.threads = threads;
  const bool until = options.until > 0.0;
  r.steps = options.steps;
  r.warmup = until ? 0 : options.warmup;
  r.until = options.until;

  // The baseline: what the process holds before the scene exists (code, libraries, the
  // previous run's memory handed back by malloc_trim). The peak is then set back to it.
  malloc_trim(0);
  const bool reset = reset_peak_memory();
  const Memory before = read_memory();
  r.baseline_bytes = before.rss;

  const auto setup_start = std::chrono::steady_clock::now();
  scenes::Scene s = scenes::parse_scene(bench_scene_yaml(scene, particles),
                                        std::string("<bench ") + r.scene + ">",
                                        scenes::parse_overrides(options.sets));
  s.threads = threads;  // passed to the Simulation, not set for the process
  BuiltScene built = build_scene(s, options.plate_cells);
  Simulation& sim = *built.simulation;
  for (const auto& mesh : built.surfaces) r.triangles += static_cast<long>(mesh.triangles.size());
  r.particles = static_cast<long>(sim.particles().size());
  r.solver = scenes::pressure_solver_name(s.model.fluid.solver);
  for (int i = 0; i < r.warmup; ++i) sim.step();
  r.setup_seconds = seconds_since(setup_start);

  const StageProfile p0 = sim.profile();
  const double t0 = sim.time();
  const long builds_before = sim.neighbour_builds();
  const std::array<long, kTimeStepLimits> limits_before = sim.time_step_limit_counts();
  const DfsphCounts solver_before = sim.solver_counts();
  const auto start = std::chrono::steady_clock::now();
  long particle_steps = 0;
  if (until) {
    r.steps = 0;
    while (sim.time() < options.until && sim.particles().size() > 0) {
      particle_steps += static_cast<long>(sim.particles().size());
      sim.step();
      ++r.steps;
    }
  } else {
    for (int i = 0; i < options.steps; ++i) {
      particle_steps += static_cast<long>(sim.particles().size());
      sim.step();
    }
  }
  r.wall_seconds = seconds_since(start);
  r.neighbour_builds = sim.neighbour_builds() - builds_before;
  std::size_t most = 0;
  for (std::size_t l = 0; l < kTimeStepLimits; ++l) {
    r.limit_steps[l] = sim.time_step_limit_counts()[l] - limits_before[l];
    if (r.limit_steps[l] > r.limit_steps[most]) most = l;
  }
  r.time_step_limit = time_step_limit_name(static_cast<TimeStepLimit>(most));
  const DfsphCounts& solver_after = sim.solver_counts();
  r.density_iterations =
      static_cast<double>(solver_after.density_iterations - solver_before.density_iterations) /
      std::max(1, r.steps);
  r.divergence_iterations = static_cast<double>(solver_after.divergence_iterations -
                                                solver_before.divergence_iterations) /
                            std::max(1, r.steps);
  const StageProfile& p1 = sim.profile();
  r.simulated_seconds = sim.time() - t0;
  r.particles_end = static_cast<long>(sim.particles().size());
  r.particle_steps_per_second = static_cast<double>(particle_steps) / r.wall_seconds;

  BenchStageSeconds& st = r.stages;
  st.steps = p1.since(p0);
  st.output = 0.0;
  st.other = std::max(0.0, r.wall_seconds - (p1.total() - p0.total()));

  const Memory after = read_memory();
  r.peak_bytes = std::max(0L, after.peak - r.baseline_bytes);
  r.peak_bytes_per_particle =
      r.particles > 0 ? static_cast<double>(r.peak_bytes) / static_cast<double>(r.particles) : 0.0;
  r.peak_method = reset ? "VmHWM after clear_refs reset, minus VmRSS before the scene"
                        : "VmHWM minus VmRSS before the scene (peak not reset: may include "
                          "earlier runs)";
  return r;
}

BenchCommand::BenchCommand(CLI::App& app) {
  bench_ = app.add_subcommand(
      "bench",
      "Time standard scenes: particle-steps per second, seconds per stage, peak memory per "
      "particle (docs/performance.md)");
  bench_
      ->add_option("--particles", options_.particles,
                   "Particle counts, run in sequence (e.g. 10000 50000 200000 1000000)")
      ->check(CLI::Range(1L, 50000000L));
  bench_
      ->add_option("--threads", options_.threads,
                   "OpenMP threads, one run each (0 = all, as OMP_NUM_THREADS)")
      ->check(CLI::Range(0, 1024));
  bench_->add_option("--steps", options_.steps, "Timed steps")->check(CLI::Range(1, 100000000));
  bench_->add_option("--warmup", options_.warmup, "Steps before timing starts")
      ->check(CLI::Range(0, 100000000));
  bench_
      ->add_option("--until", options_.until,
                   "Run from t = 0 until this simulated time (s) instead of --warmup and --steps: "
                   "the wall time to a solution")
      ->check(CLI::PositiveNumber);
  bench_
      ->add_option("--scene", scene_name_,
                   "slope: full droplet model on a 30 deg plate; dambreak: plain water column "
                   "in a tank; drop: the default 2 mm drop on a level plate, the spacing set by "
                   "--particles (25000: 0.11 mm)")
      ->check(CLI::IsMember({"slope", "dambreak", "drop"}));
  bench_
      ->add_option("--plate-cells", options_.plate_cells,
                   "Cells per side of each plate, 2 c^2 triangles (default 8: 128)")
      ->check(CLI::Range(1, 2000));
  bench_
      ->add_option("--set", options_.sets,
                   "Override a field of the bench scene: key=value, e.g. fluid.neighbour_skin=0.1")
      ->take_all();
  bench_->add_flag("--json", options_.json, "One JSON object per run (one line each)");
  bench_->add_flag("--print-scene", options_.print_scene,
                   "Print the scene as YAML (for droplet run) instead of running it");
}

std::optional<int> BenchCommand::dispatch() const {
  if (!*bench_) return std::nullopt;
  const BenchScene scene = scene_name_ == "dambreak" ? BenchScene::dambreak
                           : scene_name_ == "drop"   ? BenchScene::drop
                                                     : BenchScene::slope;
  const int all_threads = omp_get_max_threads();
  try {
    for (const long n : options_.particles) {
      if (options_.print_scene) {
        std::cout << bench_scene_yaml(scene, n);
        continue;
      }
      for (const int t : options_.threads) {
        const BenchResult r = run_bench(scene, n, t > 0 ? t : all_threads, options_);
        if (options_.json) {
          print_json(r, std::cout);
        } else {
          print_text(r, std::cout);
        }
        std::cout.flush();
      }
    }
  } catch (const SimulationError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBlewUp;
  } catch (const std::exception& e) {  // SceneError, MeshError, bad_alloc
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  }
  return 0;
}

}  // namespace droplet
