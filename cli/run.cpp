#include "cli/run.h"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/checkpoint.h"
#include "cli/inspect.h"
#include "engine/time_step.h"
#include "io/atomic_file.h"
#include "io/output_folder.h"
#include "setup/calibration.h"
#include "setup/setup.h"

namespace droplet {

namespace {

std::string clock_text(double seconds) {
  const long s = static_cast<long>(seconds + 0.5);
  char text[32];
  std::snprintf(text, sizeof text, "%ld:%02ld", s / 60, s % 60);
  return text;
}

// A one-line progress bar on stderr: redrawn in place on a terminal, every 10% otherwise.
class Progress {
 public:
  Progress(bool enabled, double end_time) : enabled_(enabled), end_(end_time), tty_(isatty(2)) {}

  void update(const Simulation& sim, double wall_seconds, bool force = false) {
    if (!enabled_) return;
    const double fraction = std::min(sim.time() / end_, 1.0);
    if (tty_) {
      if (!force && wall_seconds - last_draw_ < 0.2) return;
    } else {
      if (!force && fraction < next_fraction_) return;
      next_fraction_ = fraction + 0.1;
    }
    last_draw_ = wall_seconds;
    const int width = 30;
    const int filled = static_cast<int>(fraction * width);
    const double remaining = fraction > 0 ? wall_seconds * (1.0 - fraction) / fraction : 0.0;
    std::fprintf(stderr, "%s[%.*s%*s] t = %.3f / %.3f s  particles %zu / %zu  eta %s%s",
                 tty_ ? "\r" : "", filled, "##############################", width - filled, "",
                 sim.time(), end_, sim.particles().size(), sim.initial_count(),
                 clock_text(remaining).c_str(), tty_ ? "   " : "\n");
    std::fflush(stderr);
  }
  void finish() {
    if (enabled_ && tty_) std::fputc('\n', stderr);
  }

 private:
  bool enabled_;
  double end_;
  bool tty_;
  double last_draw_ = -1.0;
  double next_fraction_ = 0.0;
};

// Bounds on the work a scene asks for, checked before it is done: a run that would not end
// (time.output_interval = 1e-300, fluid.sound_speed = 1e308) is refused, not left to hang.
constexpr double kMaxFrames = 100000;      // frame_NNNNN.vtp has five digits
constexpr double kMaxStepsPerFrame = 1e6;  // the default scene takes about 1000
constexpr double kMaxSteps = 1e9;

std::string source_of(const scenes::Scene& scene) {
  return scene.source.empty() ? std::string("<default scene>") : scene.source.string();
}

void check_frame_count(const scenes::Scene& scene) {
  const double frames = scene.time.end / scene.time.output_interval;
  if (frames <= kMaxFrames) return;
  std::ostringstream text;
  text << source_of(scene) << ": time.output_interval = " << scene.time.output_interval
       << " s gives " << frames << " frames over time.end = " << scene.time.end << " s; at most "
       << kMaxFrames
       << " frames are written; expected time.output_interval >= " << scene.time.end / kMaxFrames
       << " s";
  throw scenes::SceneError(text.str());
}

// "2e-11 s, set by the viscous limit (fluid.kinematic_viscosity = 1000 m^2/s, ...)": the step
// for the state as it is, and the scene keys behind the limit that sets it (engine/time_step.h).
std::string describe_time_step(const Simulation& sim) {
  const Model& m = sim.model();
  const TimeStepChoice choice =
      stable_time_step(m, sim.constants(), sim.particles(), sim.capillary_time_step());
  std::ostringstream text;
  text << choice.dt << " s, set by the " << time_step_limit_name(choice.limit) << " limit (";
  const double c0 = sim.constants().sound_speed;
  auto sound = [&] {
    text << "c0 = " << c0 << " m/s, ";
    if (m.fluid.sound_speed > 0) {
      text << "fluid.sound_speed";
    } else {
      text << "fluid.sound_speed = 0: automatic, from |fluid.gravity| = " << m.fluid.gravity.norm()
           << " m/s^2, model.tension_c = " << m.tension.c
           << " N, fluid.rest_density = " << m.fluid.rest_density << " kg/m^3 and the drop size";
    }
  };
  switch (choice.limit) {
    case TimeStepLimit::sound:
      sound();
      text << "; fluid.cfl = " << m.fluid.cfl;
      break;
    case TimeStepLimit::flow:
      text << "the fastest particle; fluid.cfl = " << m.fluid.cfl;
      break;
    case TimeStepLimit::force:
      text << "the largest acceleration: fluid.gravity, model.tension_c, pressure";
      break;
    case TimeStepLimit::viscous:
      text << "fluid.kinematic_viscosity = " << m.fluid.kinematic_viscosity
           << " m^2/s, fluid.viscosity_alpha = " << m.fluid.viscosity_alpha << " with ";
      sound();
      break;
    case TimeStepLimit::capillary:
      text << "surface tension " << sim.surface_tension()
           << " N/m from model.tension_c = " << m.tension.c << " N";
      break;
    case TimeStepLimit::maximum:
      text << "fluid.max_time_step = " << m.fluid.max_time_step << " s";
      break;
  }
  text << ")";
  return text.str();
}

void check_step_count(const scenes::Scene& scene, const Simulation& sim) {
  const double dt =
      stable_time_step(sim.model(), sim.constants(), sim.particles(), sim.capillary_time_step()).dt;
  const double per_frame = std::min(scene.time.output_interval, scene.time.end) / dt;
  const double total = scene.time.end / dt;
  if (per_frame <= kMaxStepsPerFrame && total <= kMaxSteps) return;
  std::ostringstream text;
  text << source_of(scene) << ": the first time step is " << describe_time_step(sim) << "; so ";
  if (per_frame > kMaxStepsPerFrame) {
    text << "one frame (time.output_interval = " << scene.time.output_interval << " s) takes "
         << per_frame << " steps, more than " << kMaxStepsPerFrame;
  } else {
    text << "time.end = " << scene.time.end << " s takes " << total << " steps, more than "
         << kMaxSteps;
  }
  text << "; the run would not end (expected a fluid that gives a larger step, or a shorter run)";
  throw scenes::SceneError(text.str());
}

// SIGINT and SIGTERM while a run is stepping: the step finishes, a checkpoint is written and
// the run stops with Interrupted. A signal handler can only set a flag of this type, and only a
// global one; a second signal ends the process at once (SA_RESETHAND), which loses nothing
// either: every file is replaced whole.
volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int signal) { g_stop_signal = signal; }

class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;  // no SA_RESTART: a blocking call returns, and is retried
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {
  }, old_term_{};
};

// What run and resume share: from a built scene, an output and the loop's place to the end.
class RunLoop {
 public:
  RunLoop(const scenes::Scene& scene, BuiltScene& built, RunOutput& output, RunLoopState loop,
          const RunOptions& options, std::ostream& log)
      : scene_(scene),
        built_(built),
        sim_(*built.simulation),
        output_(output),
        loop_(loop),
        options_(options),
        log_(log),
        start_(std::chrono::steady_clock::now()) {
    if (options.images) imager_.emplace(scene, built.surfaces, options.output_dir, *options.images);
  }

  double wall() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  void write_frame() {
    output_.write_frame(sim_);
    if (imager_) imager_->write(sim_, output_.frames() - 1);
  }

  void write_checkpoint_now() {
    Checkpoint c;
    c.program = program_identity();
    c.scene_yaml = scenes::to_yaml(scene_);
    c.surfaces_hash = surfaces_hash(built_.surfaces);
    c.loop = loop_;
    c.output = output_.state();
    write_checkpoint(output_.dir() / kCheckpointFile, c, sim_);
  }

  RunResult run() {
    StopSignals signals;
    const scenes::TimeSpec& time = scene_.time;
    Progress progress(options_.progress, time.end);
    while (sim_.time() < time.end) {
      if (scene_.stop_when_evaporated && sim_.particles().size() == 0) break;
      sim_.step();
      loop_.last_step_written = false;
      if (++loop_.steps_since_frame > kMaxStepsPerFrame) {
        std::ostringstream text;
        text << "the time step collapsed at t = " << sim_.time()
             << " s: " << loop_.steps_since_frame
             << " steps since the last frame (time.output_interval = " << time.output_interval
             << " s), the step now " << describe_time_step(sim_);
        throw SimulationError(text.str());
      }
      // Frame k at k * interval: no drift from summing.
      if (sim_.time() >= loop_.frame_index * time.output_interval) {
        write_frame();
        loop_.last_step_written = true;
        loop_.steps_since_frame = 0;
        while (loop_.frame_index * time.output_interval <= sim_.time()) ++loop_.frame_index;
      }
      if (time.checkpoint_interval > 0 &&
          sim_.time() >= loop_.checkpoint_index * time.checkpoint_interval) {
        while (loop_.checkpoint_index * time.checkpoint_interval <= sim_.time())
          ++loop_.checkpoint_index;
        write_checkpoint_now();
      }
      if (g_stop_signal != 0) {
        write_checkpoint_now();
        progress.finish();
        throw Interrupted(g_stop_signal, sim_.time(), sim_.steps());
      }
      progress.update(sim_, wall());
    }
    // Before the last frame: a resume with a later time.end goes on from here as if the run had
    // never ended (that frame, between two of the longer run's, is then removed).
    write_checkpoint_now();
    if (!loop_.last_step_written) write_frame();  // the final state fell between two frames
    progress.update(sim_, wall(), true);
    progress.finish();

    RunResult result;
    result.final_frame = summarize(sim_);
    result.steps = sim_.steps();
    result.neighbour_builds = sim_.neighbour_builds();
    result.frames = output_.frames();
    result.wall_seconds = wall();
    result.profile = sim_.profile();
    result.limit_counts = sim_.time_step_limit_counts();
    result.solver = sim_.solver_counts();
    if (sim_.diffusion()) result.vapour = sim_.diffusion()->last_solve();
    if (imager_) {
      result.images = imager_->images();
      result.image_seconds = imager_->seconds();
      log_ << "images: " << result.images << " in " << result.image_seconds << " s wall ("
           << 100.0 * result.image_seconds / result.wall_seconds << "% of the run), "
           << (options_.output_dir / "images").string() << "/\n";
    }
    return result;
  }

 private:
  const scenes::Scene& scene_;
  BuiltScene& built_;
  Simulation& sim_;
  RunOutput& output_;
  RunLoopState loop_;
  const RunOptions& options_;
  std::ostream& log_;
  std::chrono::steady_clock::time_point start_;
  std::optional<FrameImager> imager_;
};

void describe_run(const scenes::Scene& scene, const BuiltScene& built, std::ostream& log) {
  const Simulation& sim = *built.simulation;
  describe_surfaces(built, scene, log);  // triangles, bounds, clean-up, warnings
  for (const std::string& warning : built.warnings) log << "warning: " << warning << "\n";
  log << "particles: " << sim.particles().size() << ", spacing "
      << scene.model.fluid.particle_spacing << " m, sound speed " << sim.constants().sound_speed
      << " m/s, neighbour threshold N = " << sim.constants().neighbour_threshold << ", threads "
      << (sim.threads() > 0 ? sim.threads() : omp_get_max_threads()) << "\n";
  if (sim.surface_tension() > 0.0) {
    log << "tension: equivalent surface tension " << sim.surface_tension()
        << " N/m, capillary time-step limit " << sim.capillary_time_step() << " s\n";
  }
}

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

Interrupted::Interrupted(int signal_number, double time, long steps)
    : std::runtime_error([&] {
        std::ostringstream text;
        text << "stopped by " << (signal_number == SIGINT ? "SIGINT" : "SIGTERM")
             << " at t = " << time << " s (step " << steps
             << ") after the step; checkpoint written";
        return text.str();
      }()),
      signal(signal_number) {}

RunResult run_scene(scenes::Scene scene, const RunOptions& options, std::ostream& log) {
  check_output_folder(options.output_dir, options.overwrite);  // before the work of a build
  check_frame_count(scene);
  // surfaces[i].contact_angle_deg: c from the cache or calibrated now; the threads; the build.
  BuiltScene built = prepare_simulation(scene, log, 0, options.max_particles);
  check_step_count(scene, *built.simulation);
  describe_run(scene, built, log);

  RunOutput output(options.output_dir, scene, built.surfaces, options.overwrite);
  // What was printed so far before the first progress line: stdout is buffered, stderr is not,
  // so with both sent to one file the header came after the progress bar.
  log.flush();
  RunLoop loop(scene, built, output, RunLoopState{}, options, log);
  loop.write_frame();
  loop.write_checkpoint_now();  // so that a run killed at any time can be resumed
  return loop.run();
}

RunResult resume_run(const std::vector<scenes::Override>& overrides, const RunOptions& options,
                     std::ostream& log) {
  const std::filesystem::path& dir = options.output_dir;
  const std::filesystem::path file = dir / kCheckpointFile;
  const Checkpoint checkpoint = read_checkpoint(file);
  if (checkpoint.program != program_identity())
    throw CheckpointError(file.string() + ": written by " + checkpoint.program + ", this is " +
                          program_identity() +
                          "; a resumed run goes on bit for bit only with the program that began "
                          "it: run the scene again with this one (droplet run " +
                          (dir / "scene.yaml").string() + " -o NEW_FOLDER)");
  const std::filesystem::path scene_file = dir / "scene.yaml";
  if (read_text_file(scene_file) != checkpoint.scene_yaml)
    throw CheckpointError(scene_file.string() + ": differs from the scene in " + file.string() +
                          " (edited after the run began?); a resumed run goes on with the scene it "
                          "began with: put it back, or start a new run (droplet run " +
                          scene_file.string() + " -o NEW_FOLDER)");
  for (const scenes::Override& o : overrides)
    if (o.first != "time.end")
      throw scenes::SceneError(
          "--set " + o.first +
          ": resume changes only time.end (any other change would not continue "
          "the same run); start a new run for it");
  scenes::Scene scene = scenes::parse_scene(checkpoint.scene_yaml, scene_file, overrides);
  check_frame_count(scene);

  BuiltScene built = build_scene(scene, kSlopePlateCells, options.max_particles);
  if (surfaces_hash(built.surfaces) != checkpoint.surfaces_hash)
    throw CheckpointError(file.string() +
                          ": the surfaces built now differ from those of the run "
                          "(a mesh file changed since?); a resumed run needs the same ones");
  Simulation& sim = *built.simulation;
  try {
    StateReader state(checkpoint.simulation, file.string() + ": simulation state");
    sim.restore_state(state);
    if (!state.at_end()) state.fail("more bytes than this program's state");
  } catch (const StateError& e) {
    throw CheckpointError(e.what());
  }
  if (!overrides.empty() && scene.time.end < sim.time()) {
    std::ostringstream text;
    text << "--set time.end=" << scene.time.end << ": the checkpoint is at t = " << sim.time()
         << " s already; expected time.end >= " << sim.time() << " s";
    throw scenes::SceneError(text.str());
  }
  describe_run(scene, built, log);
  log << "resuming from " << file.string() << ": t = " << sim.time() << " s, step " << sim.steps()
      << ", " << checkpoint.output.frame_files.size() << " frames written\n";

  RunOutput output(dir, checkpoint.output, scene.output);
  write_file_atomically(scene_file, scenes::to_yaml(scene));  // the time.end it now runs to
  RunLoop loop(scene, built, output, checkpoint.loop, options, log);
  loop.write_checkpoint_now();  // with the new scene.yaml, so that the two agree again
  return loop.run();
}

}  // namespace droplet
