// Calibration: the Abe constant c (model.tension_c) that gives a wanted static contact angle.
//
// The angle a given c gives depends on the drop's size, the particle spacing and the other
// tension settings, so it is found by simulation: a settling run of the scene's own drop on a
// level plate (settling_scene below), repeated for different c until the measured angle is
// within `tolerance_deg` of the target. Which c comes next is next_trial's answer to the trials
// so far, a pure function (tested without SPH). `droplet calibrate` (cli/calibrate.h) prints
// the trials; a scene that sets surfaces[i].contact_angle_deg gets its c from
// resolve_calibration, which keeps every result in a cache file (CalibrationCache) so the
// calibration runs once per scene setup, not every run.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenes/scene.h"
#include "setup/setup.h"

namespace droplet {

// The target cannot be reached (outside what the model gives for this drop), or the trials
// ran out before it was; what() says which range of c was tried and what angles it gave.
struct CalibrationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CalibrationOptions {
  double tolerance_deg = 2.0;  // stop when |angle - target| < this
  double accept_deg = 5.0;     // trials used up: the best one is still accepted within this
  int max_trials = 8;          // settling runs in all, bracketing included
  int max_expansions = 4;    // steps (x1.1 .. x3) to bracket the target: at most c0 / 81 .. c0 * 81
  double c0 = 0.0;           // N, first c tried; 0 = 3e-5 N * (radius / 1 mm)^3
  double settle_time = 0.0;  // s, simulated per trial; 0 = 1.2 s * sqrt(R / 1 mm * 9.81 / g)
  int samples = 20;          // measurements over the second half of each trial
};

// One settling run.
struct CalibrationTrial {
  enum class Outcome {
    ok,            // angle measured
    lost_contact,  // the drop (nearly) left the plate: c too large
    no_fit,        // touching, but too flat for a spherical-cap fit: c too small
    blew_up,       // SimulationError: taken as c too large
  };
  double c = 0.0;  // N
  Outcome outcome = Outcome::ok;
  double angle_deg = 0.0;          // median of the defined samples (NaN unless ok)
  double angle_se = 0.0;           // deg, naive standard error of that median (from the MAD)
  double contact_particles = 0.0;  // mean over the samples
  int samples = 0, defined = 0;    // measurements taken, with a defined angle
  std::size_t particles = 0;
  double wall_seconds = 0.0;
  std::string message;  // the SimulationError, when it blew up
};

struct CalibrationResult {
  double target_deg = 0.0;  // as asked, rounded to 0.1 deg
  double tension_c = 0.0;   // N, the chosen c
  double angle_deg = 0.0;   // measured with it
  double angle_se = 0.0;
  double drop_radius = 0.0;              // m, of the settling drop
  double particle_spacing = 0.0;         // m
  double settle_time = 0.0;              // s per trial
  std::vector<CalibrationTrial> trials;  // empty when it came from the cache
  bool from_cache = false;
  double wall_seconds = 0.0;
};

// The scene a calibration runs, built from `base`: its first drop (a box as the sphere of the
// same volume) resting dx/2 above a level plate 30 radii across, in a domain of +-20 radii
// (z from -10 to +20 radii); `base`'s fluid block with gravity turned straight down (its
// magnitude kept), its tension settings (threshold, ramp, remove_net_tension; c is the variable)
// and collision backend, and the friction and restitution of its first surface that sets
// contact_angle_deg (else its first surface). No heat: air, drop and plate at 20 degC,
// evaporation at 100 degC, k = l = 0; no drag; one thread. Throws scenes::SceneError when
// `base` has no drop.
scenes::Scene settling_scene(const scenes::Scene& base, const CalibrationOptions& options = {});

// The canonical text of every input that decides the result: to_yaml of the settling scene
// without its tension_c line, the method version and the target rounded to 0.1 deg.
std::string calibration_key(const scenes::Scene& settling, double target_deg);

// Where a search for c stands: the target, the first c to try and the trials run so far, in the
// order they were run (each with the c next_trial asked for).
struct CalibrationSearch {
  double target_deg = 0.0;  // rounded to 0.1 deg (calibration_target)
  double first_c = 0.0;     // N, rounded to 3 significant digits for the first trial
  CalibrationOptions options;
  std::vector<CalibrationTrial> trials;
};

// What to do next: run a trial at c, stop at trials[best] (within tolerance_deg; or `closest`:
// the trials used up, the closest within accept_deg), or give up (why).
struct CalibrationStep {
  enum class Kind { trial, done, closest, failed };
  Kind kind = Kind::trial;
  double c = 0.0;  // N: the c to try (trial) or the chosen one (done, closest)
  int best = -1;   // index in trials (done, closest)
  std::string why;
};

// The search step, from the trials alone (no simulation): the first c, then a bracket of the
// target (trials below it and above it or without an angle because c is too large), widened by
// steps of x1.1 .. x3 and narrowed by interpolation in log c. calibrate_contact_angle runs it.
CalibrationStep next_trial(const CalibrationSearch& search);

// A contact angle as the calibration takes it: rounded to 0.1 deg.
double calibration_target(double deg);

// Finds c by settling runs (each printed on `log`). Throws CalibrationError when the target
// cannot be reached, scenes::SceneError / collision::MeshError for a bad scene.
CalibrationResult calibrate_contact_angle(const scenes::Scene& base, double target_deg,
                                          std::ostream& log,
                                          const CalibrationOptions& options = {});

// The cache file: YAML, a list of entries keyed by calibration_key. Reading a missing file
// gives nothing; an unreadable or malformed one is reported through `warning` and ignored.
// store() rewrites the file atomically (a temporary file in the same folder, then rename).
class CalibrationCache {
 public:
  struct Entry {
    std::string key;
    double target_deg = 0, tension_c = 0, angle_deg = 0, angle_se = 0;
    double drop_radius = 0, particle_spacing = 0;
  };

  explicit CalibrationCache(std::filesystem::path file) : file_(std::move(file)) {}
  // $XDG_CACHE_HOME/droplet/calibration.yaml (an absolute XDG_CACHE_HOME only, as the XDG spec
  // says), else $HOME/.cache/droplet/calibration.yaml: the first whose folder exists or can be
  // made and is writable. None: nullopt, and `why` says what was tried.
  static std::optional<CalibrationCache> open_default(std::string& why);

  const std::filesystem::path& path() const { return file_; }
  std::optional<Entry> find(const std::string& key, std::string& warning) const;
  void store(const Entry& entry);  // throws std::runtime_error naming the file

 private:
  std::vector<Entry> read(std::string& warning) const;
  std::filesystem::path file_;
};

// The angle the scene asks for: the first surfaces[i].contact_angle_deg (the reader has checked
// that all that are set agree), or nullopt.
std::optional<double> scene_contact_angle(const scenes::Scene& scene);

// The cache entry for `key` in the default cache (CalibrationCache::open_default), which is left
// in `cache` (nullopt when there is none: said on `log`, as an unreadable file is).
std::optional<CalibrationCache::Entry> look_up_calibration(std::optional<CalibrationCache>& cache,
                                                           const std::string& key,
                                                           std::ostream& log);
// Stores `result` under `key` when there is a cache (said on `log`; a failure is a warning).
void store_calibration(std::optional<CalibrationCache>& cache, const std::string& key,
                       const CalibrationResult& result, std::ostream& log);
// The result an entry stands for (from_cache, no trials).
CalibrationResult cached_result(const CalibrationCache::Entry& entry, double settle_time);

// For a scene that sets a contact angle: replaces scene.model.tension.c by the calibrated c,
// from the cache, else by calibrating now (saying so on `log`) and storing the result. A scene
// without one is left alone (nullopt). Throws as calibrate_contact_angle.
std::optional<CalibrationResult> resolve_calibration(scenes::Scene& scene, std::ostream& log,
                                                     const CalibrationOptions& options = {});

// What a run does before its first step, written once for `droplet run` (cli/run.cpp) and the
// Python module (python/): the calibrated c where the scene sets a contact angle
// (resolve_calibration; `scene` is left holding it, as the run's scene.yaml writes it), then
// build_scene, whose Simulation gets the thread count (scene.threads; with threads: 0,
// `default_threads`, or OpenMP's own count when that is 0 too). Throws as both do.
BuiltScene prepare_simulation(scenes::Scene& scene, std::ostream& log, int default_threads = 0,
                              std::size_t max_particles = 0);

}  // namespace droplet
