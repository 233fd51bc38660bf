#include "setup/calibration.h"

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <ostream>
#include <sstream>

#include "engine/measure.h"
#include "engine/simulation.h"
#include "setup/setup.h"

namespace droplet {

namespace {

namespace fs = std::filesystem;
using scenes::Scene;

// Bumped whenever the settling scene or the measurement changes, so old cache entries are not
// taken for new ones.
constexpr int kMethodVersion = 2;  // 2: 1.2 s trials, median
constexpr double kGravity = 9.81;  // m/s^2, the reference of the automatic settling time

// Shortest text that reads back to the same double (as io/frame_io.h's format_number).
std::string num(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, result.ptr);
}

std::string fixed(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

// c is tried at 3 significant digits: short to print, exact to copy into a scene.
double round_significant(double x, int digits) {
  if (!(x > 0)) return x;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*e", digits - 1, x);
  return std::strtod(buf, nullptr);
}

double drop_radius(const scenes::DropSpec& d) {
  if (d.shape == scenes::DropSpec::Shape::sphere) return d.radius;
  const double volume = d.box_size.prod();
  return std::cbrt(3.0 * volume / (4.0 * std::numbers::pi));
}

CalibrationTrial run_trial(const Scene& settling, double c, int samples) {
  const auto start = std::chrono::steady_clock::now();
  CalibrationTrial t;
  t.c = c;
  Scene s = settling;
  s.model.tension.c = c;
  s.model.tension.c_per_length = 0.0;  // c in newtons is the variable
  BuiltScene built = build_scene(s);
  Simulation& sim = *built.simulation;
  t.particles = sim.particles().size();
  const MeasureSettings settings = measure_settings(sim.model(), sim.constants());
  const double end = s.time.end;
  const double interval = 0.5 * end / samples;
  std::vector<double> angles;
  double contact = 0.0;
  try {
    int k = 0;
    while (k < samples) {
      sim.step();
      // Samples at end/2 + (k + 1) * interval: the last one at the end.
      while (k < samples && sim.time() >= 0.5 * end + (k + 1) * interval * (1.0 - 1e-9)) {
        const DropMeasures d = measure_drop(sim.particles(), settings);
        ++t.samples;
        contact += static_cast<double>(d.contact_particles);
        if (std::isfinite(d.contact_angle_deg) && d.contact_particles > 0)
          angles.push_back(d.contact_angle_deg);
        ++k;
      }
    }
  } catch (const SimulationError& e) {
    t.outcome = CalibrationTrial::Outcome::blew_up;
    t.message = e.what();
  }
  t.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  t.angle_deg = std::numeric_limits<double>::quiet_NaN();
  t.angle_se = std::numeric_limits<double>::quiet_NaN();
  if (t.outcome == CalibrationTrial::Outcome::blew_up) return t;
  t.defined = static_cast<int>(angles.size());
  t.contact_particles = t.samples > 0 ? contact / t.samples : 0.0;
  if (t.contact_particles < 3.0) {
    // A drop on fewer than three particles is a drop lifting off: Abe's force has pulled the
    // wall layer in (docs/validation.md, ramp 0 above 1e-4 N). Its angle, where defined, is noise.
    t.outcome = CalibrationTrial::Outcome::lost_contact;
    return t;
  }
  if (2 * t.defined < t.samples) {
    t.outcome = CalibrationTrial::Outcome::no_fit;
    return t;
  }
  // The median, not the mean: a settling drop has short bursts in which the cap fit reads tens
  // of degrees off (a 1.2 s trial at c = 2.47e-5 N averaged 38.9 +- 8.2 deg where the frames of
  // a run of the same drop read 81-88 deg, docs/validation.md "Calibration").
  std::sort(angles.begin(), angles.end());
  const std::size_t m = angles.size();
  t.angle_deg = m % 2 ? angles[m / 2] : 0.5 * (angles[m / 2 - 1] + angles[m / 2]);
  // Its standard error from the median absolute deviation: 1.4826 MAD estimates the sd of
  // normal samples, and the median's s.e. is 1.2533 sd / sqrt(n). Samples are correlated (a few
  // ms apart), so this is a naive one.
  std::vector<double> deviation(m);
  for (std::size_t k = 0; k < m; ++k) deviation[k] = std::abs(angles[k] - t.angle_deg);
  std::sort(deviation.begin(), deviation.end());
  const double mad = m % 2 ? deviation[m / 2] : 0.5 * (deviation[m / 2 - 1] + deviation[m / 2]);
  t.angle_se = m > 1 ? 1.2533 * 1.4826 * mad / std::sqrt(static_cast<double>(m)) : 0.0;
  return t;
}

// How far (in log c) to step from a trial that has not bracketed the target yet: x3 (the
// bracketing step), or less when the target is near. The angle rises by about 35 deg per
// e-fold of c (docs/validation.md: 30-42 over 1e-5 .. 1e-4 N, ramp 0 and 15); the step aims
// 1.5 times as far as that predicts, so that it brackets the target rather than stopping short.
constexpr double kDegPerEFold = 35.0;

double expansion(const CalibrationTrial& t, double target) {
  if (t.outcome != CalibrationTrial::Outcome::ok) return std::log(3.0);
  const double predicted = 1.5 * std::abs(target - t.angle_deg) / kDegPerEFold;
  return std::clamp(predicted, std::log(1.1), std::log(3.0));
}

std::string describe(const CalibrationTrial& t) {
  std::ostringstream o;
  o << "c = " << num(t.c) << " N: ";
  switch (t.outcome) {
    case CalibrationTrial::Outcome::ok:
      o << "angle " << fixed(t.angle_deg, 1) << " +- " << fixed(t.angle_se, 1) << " deg";
      break;
    case CalibrationTrial::Outcome::lost_contact:
      o << "angle undefined (the drop lost contact with the plate: c too large)";
      break;
    case CalibrationTrial::Outcome::no_fit:
      o << "angle undefined (too flat for a cap fit in " << t.samples - t.defined << " of "
        << t.samples << " samples: c too small)";
      break;
    case CalibrationTrial::Outcome::blew_up:
      o << "angle undefined (the run blew up, taken as c too large: " << t.message << ")";
      break;
  }
  if (t.outcome != CalibrationTrial::Outcome::blew_up)
    o << ", " << fixed(t.contact_particles, 1) << " contact particles";
  o << ", " << fixed(t.wall_seconds, 1) << " s wall";
  return o.str();
}

// What the trials showed, for the message when the target is not reached.
std::string tried_range(const std::vector<CalibrationTrial>& trials) {
  double c_min = trials.front().c, c_max = c_min;
  const CalibrationTrial* lowest = nullptr;
  const CalibrationTrial* highest = nullptr;
  double c_too_large = std::numeric_limits<double>::infinity();
  for (const CalibrationTrial& t : trials) {
    c_min = std::min(c_min, t.c);
    c_max = std::max(c_max, t.c);
    if (t.outcome == CalibrationTrial::Outcome::ok) {
      if (!lowest || t.angle_deg < lowest->angle_deg) lowest = &t;
      if (!highest || t.angle_deg > highest->angle_deg) highest = &t;
    } else if (t.outcome != CalibrationTrial::Outcome::no_fit) {
      c_too_large = std::min(c_too_large, t.c);
    }
  }
  std::ostringstream o;
  o << "tried c = " << num(c_min) << " .. " << num(c_max) << " N";
  if (lowest) {
    o << "; the angles measured ran from " << fixed(lowest->angle_deg, 1)
      << " deg (c = " << num(lowest->c) << " N) to " << fixed(highest->angle_deg, 1)
      << " deg (c = " << num(highest->c) << " N)";
  } else {
    o << "; no trial gave a defined angle";
  }
  if (std::isfinite(c_too_large))
    o << "; from c = " << num(c_too_large) << " N on the drop lost contact or blew up";
  return o.str();
}

}  // namespace

Scene settling_scene(const Scene& base, const CalibrationOptions& options) {
  if (base.drops.empty()) {
    throw scenes::SceneError(
        (base.source.empty() ? std::string("<default scene>") : base.source.string()) +
        ": drops: the scene has no drop; a contact-angle calibration settles the first drop");
  }
  const double r = drop_radius(base.drops.front());
  const double dx = base.model.fluid.particle_spacing;
  const double g = base.model.fluid.gravity.norm();

  Scene s;  // every default, then what matters copied from base
  s.name = "contact-angle-calibration";
  s.threads = 1;  // passed to each trial's Simulation (build_scene); the process keeps its count
  s.stop_when_evaporated = true;
  s.collision = base.collision;
  s.model.fluid = base.model.fluid;
  s.model.fluid.gravity = Vec3(0.0, 0.0, -g);
  s.model.tension = base.model.tension;
  s.model.tension.c = 0.0;  // the variable
  s.model.tension.c_per_length = 0.0;
  s.model.drag = DragParams{};
  s.model.drag.k_r = 0.0;
  s.model.drag.contact_line_k = 0.0;
  s.model.heat = HeatParams{};
  s.model.heat.air_temperature = 20.0;
  s.model.heat.evaporation_temperature = 100.0;
  s.model.heat.conductivity_k = 0.0;
  // The geometry of scripts/validate-contact-angle.sh for its 1 mm drop, scaled with R: a plate
  // 30 R across (its triangles, 30 R / 8, are wider than the drop's footprint; a plate of 16 R
  // made the contact search ten times slower) in a domain of +-20 R.
  s.model.domain_min = Vec3(-20.0 * r, -20.0 * r, -10.0 * r);
  s.model.domain_max = Vec3(20.0 * r, 20.0 * r, 20.0 * r);

  double settle = options.settle_time;
  if (!(settle > 0)) {
    // Settling (landing, spreading, the oscillation dying out) takes about 0.1 s for the 1 mm
    // drop, but the contact line keeps creeping for about a second after (docs/validation.md,
    // "Calibration": 0.4 s trials read 6 deg above what a 4 s run settles to at 60 deg).
    // 1.2 s averages over 0.6-1.2 s, past most of the creep. Scaled with sqrt(R / g).
    const double g_eff = std::max(g, kGravity / 4.0);
    settle = round_significant(1.2 * std::sqrt(r / 1.0e-3 * kGravity / g_eff), 3);
  }
  s.time.end = settle;
  s.time.output_interval = 0.5 * settle / std::max(options.samples, 1);

  scenes::DropSpec drop;
  drop.shape = scenes::DropSpec::Shape::sphere;
  drop.radius = r;
  drop.position = Vec3(0.0, 0.0, r + 0.5 * dx);
  drop.velocity = Vec3::Zero();
  drop.temperature = 20.0;
  s.drops = {drop};

  const scenes::SurfaceSpec* source = nullptr;
  for (const scenes::SurfaceSpec& su : base.surfaces)
    if (su.contact_angle_deg && !source) source = &su;
  if (!source && !base.surfaces.empty()) source = &base.surfaces.front();
  scenes::SurfaceSpec plate;
  plate.kind = scenes::SurfaceSpec::Kind::slope;
  plate.slope_deg = 0.0;
  plate.length = plate.width = 30.0 * r;
  plate.position = Vec3::Zero();
  plate.rotation_deg = Vec3::Zero();
  plate.material = SurfaceMaterial{};
  plate.material.temperature = 20.0;
  plate.material.conductivity_l = 0.0;
  if (source) {
    plate.material.friction = source->material.friction;
    plate.material.restitution = source->material.restitution;
  }
  s.surfaces = {plate};
  s.model.surfaces = {plate.material};
  return s;
}

std::string calibration_key(const Scene& settling, double target_deg) {
  std::istringstream in(scenes::to_yaml(settling));
  std::string key = "calibration_method: " + std::to_string(kMethodVersion) + "\n";
  key += "target_deg: " + fixed(calibration_target(target_deg), 1) + "\n";
  std::string line;
  while (std::getline(in, line)) {
    // c is what is calibrated (tension_c, and tension_c_per_length, 0 in a settling scene).
    if (line.starts_with("  tension_c:") || line.starts_with("  tension_c_per_length:")) continue;
    // Where the run keeps checkpoints changes no result.
    if (line.starts_with("  checkpoint_interval:")) continue;
    key += line;
    key += '\n';
  }
  return key;
}

CalibrationResult calibrate_contact_angle(const Scene& base, double target_deg, std::ostream& log,
                                          const CalibrationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const Scene settling = settling_scene(base, options);
  CalibrationResult result;
  result.target_deg = calibration_target(target_deg);
  result.drop_radius = settling.drops.front().radius;
  result.particle_spacing = settling.model.fluid.particle_spacing;
  result.settle_time = settling.time.end;
  const double target = result.target_deg;
  if (!(target > 0.0 && target < 180.0))
    throw CalibrationError("the contact angle must be in (0, 180) deg, got " + num(target_deg));

  log << "calibration: a " << num(result.drop_radius) << " m drop at dx "
      << num(result.particle_spacing) << " m on a level plate, " << num(result.settle_time)
      << " s of settling per trial, angle averaged over the second half; target " << num(target)
      << " +- " << num(options.tolerance_deg) << " deg\n";
  log.flush();

  const double r_mm = result.drop_radius / 1.0e-3;
  CalibrationSearch search{
      target, options.c0 > 0 ? options.c0 : 3.0e-5 * r_mm * r_mm * r_mm, options, {}};
  while (true) {
    const CalibrationStep step = next_trial(search);
    if (step.kind == CalibrationStep::Kind::trial) {
      search.trials.push_back(run_trial(settling, step.c, options.samples));
      log << "trial " << search.trials.size() << ": " << describe(search.trials.back()) << "\n";
      log.flush();
      continue;
    }
    result.trials = search.trials;
    if (step.kind == CalibrationStep::Kind::failed)
      throw CalibrationError(
          "cannot calibrate c for " + num(target) + " deg: " + step.why +
          (search.trials.empty() ? "" : " (" + tried_range(search.trials) + ")"));
    const CalibrationTrial& best = search.trials[static_cast<std::size_t>(step.best)];
    if (step.kind == CalibrationStep::Kind::closest)
      log << "warning: not within " << num(options.tolerance_deg) << " deg after "
          << search.trials.size() << " trials; taking the closest, " << fixed(best.angle_deg, 1)
          << " deg at c = " << num(best.c) << " N\n";
    result.tension_c = best.c;
    result.angle_deg = best.angle_deg;
    result.angle_se = best.angle_se;
    result.wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }
}

double calibration_target(double deg) { return std::round(deg * 10.0) / 10.0; }

CalibrationStep next_trial(const CalibrationSearch& search) {
  const CalibrationOptions& options = search.options;
  const std::vector<CalibrationTrial>& trials = search.trials;
  const double target = search.target_deg;
  using Kind = CalibrationStep::Kind;
  auto fail = [](std::string why) {
    return CalibrationStep{Kind::failed, 0.0, -1, std::move(why)};
  };
  // The trials replayed in order: each one is the answer to the step before it, so the bracket
  // and the bracketing steps taken are those of a search that ran them one by one.
  double c = round_significant(search.first_c, 3);
  // The bracket: trials[lo] gives an angle below the target, trials[hi] one above it, or no
  // angle because c is too large (-1: none yet).
  int lo = -1, hi = -1;
  int up = 0, down = 0;
  for (int i = 0; i < static_cast<int>(trials.size()); ++i) {
    const CalibrationTrial& t = trials[static_cast<std::size_t>(i)];
    const bool ok = t.outcome == CalibrationTrial::Outcome::ok;
    if (ok && std::abs(t.angle_deg - target) < options.tolerance_deg)
      return CalibrationStep{Kind::done, t.c, i, {}};
    const bool below = ok ? t.angle_deg < target : t.outcome == CalibrationTrial::Outcome::no_fit;
    // The bracket only shrinks; a trial outside it (the angle not monotonic in c, near lift-off)
    // does not move it.
    const bool inside = (lo < 0 || t.c > trials[static_cast<std::size_t>(lo)].c) &&
                        (hi < 0 || t.c < trials[static_cast<std::size_t>(hi)].c);
    if (inside) (below ? lo : hi) = i;

    if (hi < 0) {
      if (up++ >= options.max_expansions)
        return fail("up to the largest c tried the angle stays below the target");
      const CalibrationTrial& l = trials[static_cast<std::size_t>(lo)];
      c = round_significant(l.c * std::exp(expansion(l, target)), 3);
    } else if (lo < 0) {
      if (down++ >= options.max_expansions)
        return fail("down to the smallest c tried the angle stays above the target");
      const CalibrationTrial& h = trials[static_cast<std::size_t>(hi)];
      c = round_significant(h.c / std::exp(expansion(h, target)), 3);
    } else {
      const CalibrationTrial& l = trials[static_cast<std::size_t>(lo)];
      const CalibrationTrial& h = trials[static_cast<std::size_t>(hi)];
      const double a = std::log(l.c), b = std::log(h.c);
      double x = 0.5 * (a + b);
      if (l.outcome == CalibrationTrial::Outcome::ok &&
          h.outcome == CalibrationTrial::Outcome::ok) {
        // The angle is close to linear in log c (docs/validation.md): interpolate, but keep to
        // the inner 70% of the bracket so that it shrinks by at least 15% every trial.
        const double f = (target - l.angle_deg) / (h.angle_deg - l.angle_deg);
        x = a + std::clamp(f, 0.15, 0.85) * (b - a);
      }
      // An end without an angle (lost contact, blew up, too flat) is where the model stops
      // giving one. If the angle would have to change more than twice as fast as it does to
      // reach the target before that end, the target lies beyond what the model gives.
      const double reach = 2.0 * kDegPerEFold * (b - a);
      if (l.outcome == CalibrationTrial::Outcome::ok &&
          h.outcome != CalibrationTrial::Outcome::ok && target - l.angle_deg > reach) {
        return fail("the angle does not get near the target before the drop loses contact (c = " +
                    num(h.c) + " N)");
      }
      if (h.outcome == CalibrationTrial::Outcome::ok &&
          l.outcome != CalibrationTrial::Outcome::ok && h.angle_deg - target > reach) {
        return fail(
            "the angle does not get near the target before the drop is too flat to fit a "
            "cap (c = " +
            num(l.c) + " N)");
      }
      const double next = round_significant(std::exp(x), 3);
      if (next <= l.c || next >= h.c || h.c / l.c < 1.02) {
        return fail(h.outcome == CalibrationTrial::Outcome::ok
                        ? "the angle jumps across the target between c = " + num(l.c) + " and " +
                              num(h.c) + " N"
                        : "the largest angle before the drop loses contact is below the target");
      }
      c = next;
    }
  }
  if (static_cast<int>(trials.size()) < options.max_trials)
    return CalibrationStep{Kind::trial, c, -1, {}};
  // Trials used up: the best one, if close enough.
  int best = -1;
  for (int i = 0; i < static_cast<int>(trials.size()); ++i) {
    const CalibrationTrial& t = trials[static_cast<std::size_t>(i)];
    if (t.outcome != CalibrationTrial::Outcome::ok) continue;
    if (best < 0 || std::abs(t.angle_deg - target) <
                        std::abs(trials[static_cast<std::size_t>(best)].angle_deg - target))
      best = i;
  }
  if (best >= 0 &&
      std::abs(trials[static_cast<std::size_t>(best)].angle_deg - target) <= options.accept_deg)
    return CalibrationStep{Kind::closest, trials[static_cast<std::size_t>(best)].c, best, {}};
  return fail("not within " + num(options.accept_deg) + " deg after " +
              std::to_string(trials.size()) + " trials");
}

// ----- the cache -----

std::optional<CalibrationCache> CalibrationCache::open_default(std::string& why) {
  std::vector<fs::path> folders;
  std::vector<std::string> tried;
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg) {
    if (fs::path(xdg).is_absolute()) {
      folders.push_back(fs::path(xdg) / "droplet");
    } else {
      tried.push_back("XDG_CACHE_HOME=" + std::string(xdg) + " is not an absolute path");
    }
  }
  const char* home = std::getenv("HOME");
  if (home && *home) folders.push_back(fs::path(home) / ".cache" / "droplet");
  if (folders.empty() && tried.empty()) tried.push_back("neither XDG_CACHE_HOME nor HOME is set");
  for (const fs::path& folder : folders) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (!ec && fs::is_directory(folder, ec) && access(folder.c_str(), W_OK | X_OK) == 0)
      return CalibrationCache(folder / "calibration.yaml");
    tried.push_back(folder.string() + " is not writable");
  }
  why.clear();
  for (const std::string& t : tried) why += (why.empty() ? "" : "; ") + t;
  return std::nullopt;
}

std::vector<CalibrationCache::Entry> CalibrationCache::read(std::string& warning) const {
  std::vector<Entry> entries;
  std::error_code ec;
  if (!fs::exists(file_, ec)) return entries;
  try {
    const YAML::Node root = YAML::LoadFile(file_.string());
    if (root.IsNull()) return entries;
    const YAML::Node list = root["entries"];
    if (!root.IsMap() || !list.IsSequence()) throw std::runtime_error("no list of entries");
    for (const YAML::Node& n : list) {
      Entry e;
      e.key = n["key"].as<std::string>();
      e.target_deg = n["target_deg"].as<double>();
      e.tension_c = n["tension_c"].as<double>();
      e.angle_deg = n["angle_deg"].as<double>();
      e.angle_se = n["angle_se"].as<double>();
      e.drop_radius = n["drop_radius"].as<double>();
      e.particle_spacing = n["particle_spacing"].as<double>();
      entries.push_back(std::move(e));
    }
  } catch (const std::exception& e) {
    warning =
        file_.string() + ": ignoring the calibration cache, it cannot be read (" + e.what() + ")";
    entries.clear();
  }
  return entries;
}

std::optional<CalibrationCache::Entry> CalibrationCache::find(const std::string& key,
                                                              std::string& warning) const {
  for (Entry& e : read(warning))
    if (e.key == key) return std::move(e);
  return std::nullopt;
}

void CalibrationCache::store(const Entry& entry) {
  std::string warning;  // an unreadable file is replaced
  std::vector<Entry> entries = read(warning);
  std::erase_if(entries, [&](const Entry& e) { return e.key == entry.key; });
  entries.push_back(entry);

  YAML::Emitter out;
  out << YAML::Comment(
      "droplet calibration cache: Abe's c (model.tension_c) found by settling runs for a "
      "contact angle (droplet calibrate, surfaces[i].contact_angle_deg). Safe to delete.");
  out << YAML::Newline << YAML::BeginMap;
  out << YAML::Key << "version" << YAML::Value << kMethodVersion;
  out << YAML::Key << "entries" << YAML::Value << YAML::BeginSeq;
  for (const Entry& e : entries) {
    out << YAML::BeginMap;
    out << YAML::Key << "target_deg" << YAML::Value << num(e.target_deg);
    out << YAML::Key << "tension_c" << YAML::Value << num(e.tension_c);
    out << YAML::Key << "angle_deg" << YAML::Value << num(e.angle_deg);
    out << YAML::Key << "angle_se" << YAML::Value << num(e.angle_se);
    out << YAML::Key << "drop_radius" << YAML::Value << num(e.drop_radius);
    out << YAML::Key << "particle_spacing" << YAML::Value << num(e.particle_spacing);
    out << YAML::Key << "key" << YAML::Value << YAML::Literal << e.key;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  if (!out.good()) throw std::runtime_error(file_.string() + ": " + out.GetLastError());

  const fs::path temp = file_.string() + ".tmp" + std::to_string(getpid());
  {
    std::ofstream f(temp, std::ios::binary | std::ios::trunc);
    f << out.c_str() << "\n";
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(temp, ec);
      throw std::runtime_error(temp.string() + ": cannot write the calibration cache");
    }
  }
  std::error_code ec;
  fs::rename(temp, file_, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw std::runtime_error(file_.string() + ": cannot replace the calibration cache (" +
                             ec.message() + ")");
  }
}

// ----- what the commands do -----

std::optional<double> scene_contact_angle(const Scene& scene) {
  for (const scenes::SurfaceSpec& s : scene.surfaces)
    if (s.contact_angle_deg) return s.contact_angle_deg;
  return std::nullopt;
}

namespace {

CalibrationCache::Entry entry_of(const std::string& key, const CalibrationResult& r) {
  return {key,        r.target_deg,  r.tension_c,       r.angle_deg,
          r.angle_se, r.drop_radius, r.particle_spacing};
}

}  // namespace

CalibrationResult cached_result(const CalibrationCache::Entry& e, double settle_time) {
  CalibrationResult r;
  r.target_deg = e.target_deg;
  r.tension_c = e.tension_c;
  r.angle_deg = e.angle_deg;
  r.angle_se = e.angle_se;
  r.drop_radius = e.drop_radius;
  r.particle_spacing = e.particle_spacing;
  r.settle_time = settle_time;
  r.from_cache = true;
  return r;
}

std::optional<CalibrationCache::Entry> look_up_calibration(std::optional<CalibrationCache>& cache,
                                                           const std::string& key,
                                                           std::ostream& log) {
  std::string why;
  cache = CalibrationCache::open_default(why);
  if (!cache) {
    log << "warning: no calibration cache (" << why << "); calibrating without one\n";
    return std::nullopt;
  }
  std::string warning;
  std::optional<CalibrationCache::Entry> e = cache->find(key, warning);
  if (!warning.empty()) log << "warning: " << warning << "\n";
  return e;
}

void store_calibration(std::optional<CalibrationCache>& cache, const std::string& key,
                       const CalibrationResult& r, std::ostream& log) {
  if (!cache) return;
  try {
    cache->store(entry_of(key, r));
    log << "stored in the calibration cache " << cache->path().string() << "\n";
  } catch (const std::exception& e) {
    log << "warning: " << e.what() << "; continuing without storing the calibration\n";
  }
}

std::optional<CalibrationResult> resolve_calibration(Scene& scene, std::ostream& log,
                                                     const CalibrationOptions& options) {
  const std::optional<double> angle = scene_contact_angle(scene);
  if (!angle) return std::nullopt;
  // The physical form takes the angle as Young's, directly: there is no c to calibrate.
  if (scene.model.tension.form == TensionForm::physical) return std::nullopt;
  const Scene settling = settling_scene(scene, options);
  const double target = calibration_target(*angle);
  const std::string key = calibration_key(settling, target);
  std::optional<CalibrationCache> cache;
  if (const auto e = look_up_calibration(cache, key, log)) {
    scene.model.tension.c = e->tension_c;
    scene.model.tension.c_per_length = 0.0;  // contact_angle_deg wins over both
    log << "contact angle " << num(target) << " deg: model.tension_c = " << num(e->tension_c)
        << " N (calibrated before, measured " << fixed(e->angle_deg, 1) << " deg; from the cache "
        << cache->path().string() << ")\n";
    return cached_result(*e, settling.time.end);
  }
  log << "calibrating c for " << num(target) << " deg (first run; "
      << (cache ? "cached in " + cache->path().string() : std::string("not cached")) << ")\n";
  CalibrationResult r = calibrate_contact_angle(scene, target, log, options);
  store_calibration(cache, key, r, log);
  scene.model.tension.c = r.tension_c;
  scene.model.tension.c_per_length = 0.0;
  log << "contact angle " << num(target) << " deg: model.tension_c = " << num(r.tension_c)
      << " N (measured " << fixed(r.angle_deg, 1) << " +- " << fixed(r.angle_se, 1) << " deg, "
      << r.trials.size() << " trials in " << fixed(r.wall_seconds, 1) << " s)\n";
  return r;
}

BuiltScene prepare_simulation(Scene& scene, std::ostream& log, int default_threads,
                              std::size_t max_particles) {
  resolve_calibration(scene, log);
  return build_scene(scene, kSlopePlateCells, max_particles, default_threads);
}

}  // namespace droplet
