// Physics regression runs of Sato's contact-angle drag (docs/model.md section 4) in the whole
// simulation, the core claim of issue 3, check 4: on a slope, a drop without drag slides faster
// than one held by the drag, and the held drop's time-averaged advancing angle exceeds its
// receding angle. The per-particle update itself is tested in test_sato_drag.cpp; the tables
// behind the numbers below are in docs/validation.md ("Dynamic contact angle (Sato drag)"),
// made by scripts/validate-sato.sh.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/measure.h"
#include "scenes/scene.h"
#include "setup/setup.h"

namespace droplet {
namespace {

constexpr double kSlopeDeg = 30.0;
constexpr double kPi = 3.14159265358979323846;

std::string num(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

// The validation case (scripts/validate-sato.sh) at a coarser spacing: a 1 mm drop at
// dx = 0.25 mm (R/4, 257 particles) starting at rest as a sphere touching a 30 degree plate,
// 4 cm up-slope from its centre; c = 3e-5 N with threshold ramp 15 (a static cap of about 90
// degrees on a level plate), net tension removed, nothing heats or evaporates.
std::string slope_scene(double drag_kr, double drag_contact_line_kr, double pinning = -1.0) {
  const double a = kSlopeDeg * kPi / 180.0, radius = 1.0e-3, dx = 2.5e-4;
  // The pinning runs (pinning >= 0): a settled start (gravity ramped up over 0.2 s) on a plate
  // 30 cm long, the drop 14 cm up-slope, so that even a free drop stays on it for 0.4 s.
  const bool pin = pinning >= 0.0;
  const double up = pin ? 0.14 : 0.04, lift = radius + dx / 2;
  const double x = -up * std::cos(a) + lift * std::sin(a),
               z = up * std::sin(a) + lift * std::cos(a);
  return "name: sato\n"
         "threads: 1\n"
         "time: { end: 10.0, output_interval: 1.0 }\n"
         "domain: " +
         std::string(pin ? "{ min: [-0.16, -0.02, -0.16], max: [0.16, 0.02, 0.16] }"
                         : "{ min: [-0.06, -0.02, -0.06], max: [0.06, 0.02, 0.06] }") +
         "\n"
         "fluid: { particle_spacing: " +
         num(dx) + (pin ? ", gravity_ramp_time: 0.2" : "") +
         " }\n"
         "air: { temperature: 20 }\n"
         "model: { tension_c: 3.0e-5, tension_threshold_ramp: 15, remove_net_tension: true,\n"
         "         drag_kr: " +
         num(drag_kr) + ", drag_contact_line_kr: " + num(drag_contact_line_kr) +
         ", drag_pinning: " + num(pin ? pinning : 0.0) +
         ", evaporation_temperature: 100 }\n"
         "collision: { backend: bullet }\n"
         "drops: [ { radius: " +
         num(radius) + ", position: [" + num(x) + ", 0, " + num(z) +
         "], temperature: 20 } ]\n"
         "surfaces: [ { slope_deg: " +
         num(kSlopeDeg) + ", length: " + (pin ? "0.30" : "0.10") +
         ", width: 0.03, "
         "temperature: 20 } ]\n";
}

struct SlopeRun {
  double speed = 0.0;      // m/s, mean down-slope centroid velocity over [t_end/2, t_end]
  double advancing = 0.0;  // deg, mean over the same samples
  double receding = 0.0;
  double hysteresis = 0.0;       // mean of advancing - receding
  double hysteresis_se = 0.0;    // deg, block standard error (8 blocks)
  int samples = 0;               // samples with both angles defined
  std::size_t particles = 0;     // at the end
  std::size_t largest_drop = 0;  // particles of the largest drop at the end
};

// Runs to t_end, sampling every 5 ms in the second half.
SlopeRun run_slope(double drag_kr, double drag_contact_line_kr, double t_end, double pinning = -1.0,
                   double t_start = -1.0) {
  omp_set_num_threads(1);
  BuiltScene built = build_scene(
      scenes::parse_scene(slope_scene(drag_kr, drag_contact_line_kr, pinning), "sato.yaml"));
  Simulation& sim = *built.simulation;
  const MeasureSettings settings = measure_settings(sim.model(), sim.constants());
  const double a = kSlopeDeg * kPi / 180.0;
  const Vec3 down(std::cos(a), 0.0, -std::sin(a));
  SlopeRun r;
  std::vector<double> hyst;
  double speed_sum = 0.0;
  int speed_samples = 0;
  double next_sample = t_start >= 0.0 ? t_start : t_end / 2;
  while (sim.time() < t_end) {
    sim.step();
    if (sim.time() < next_sample) continue;
    next_sample += 0.005;
    const Particles& p = sim.particles();
    if (p.size() == 0) break;
    Vec3 v = Vec3::Zero();
    for (const Vec3& vi : p.velocity) v += vi;
    speed_sum += v.dot(down) / static_cast<double>(p.size());
    ++speed_samples;
    const DropMeasures m = measure_drop(p, settings);
    if (std::isnan(m.advancing_deg) || std::isnan(m.receding_deg)) continue;
    r.advancing += m.advancing_deg;
    r.receding += m.receding_deg;
    hyst.push_back(m.advancing_deg - m.receding_deg);
  }
  r.particles = sim.particles().size();
  if (r.particles > 0) r.largest_drop = measure_drop(sim.particles(), settings).particles;
  r.samples = static_cast<int>(hyst.size());
  if (speed_samples > 0) r.speed = speed_sum / speed_samples;
  if (r.samples > 0) {
    r.advancing /= r.samples;
    r.receding /= r.samples;
    for (double h : hyst) r.hysteresis += h;
    r.hysteresis /= r.samples;
  }
  constexpr int kBlocks = 8;
  if (r.samples >= 2 * kBlocks) {
    double s = 0.0, ss = 0.0;
    for (int b = 0; b < kBlocks; ++b) {
      const int lo = b * r.samples / kBlocks, hi = (b + 1) * r.samples / kBlocks;
      double mean = 0.0;
      for (int k = lo; k < hi; ++k) mean += hyst[k];
      mean /= hi - lo;
      s += mean;
      ss += mean * mean;
    }
    const double mean = s / kBlocks;
    r.hysteresis_se = std::sqrt(std::max(0.0, ss / kBlocks - mean * mean) / (kBlocks - 1));
  }
  std::cout << "drag_kr " << drag_kr << " N, drag_contact_line_kr " << drag_contact_line_kr
            << " N/m, drag_pinning " << pinning << " N/m: speed " << 1e3 * r.speed
            << " mm/s, advancing " << r.advancing << ", receding " << r.receding << ", hysteresis "
            << r.hysteresis << " +- " << r.hysteresis_se << " deg over " << r.samples
            << " samples, " << r.particles << " particles left, " << r.largest_drop
            << " in the largest drop\n";
  return r;
}

// Without drag the drop slides freely (about 4 m/s^2 down the slope); run once, shared.
const SlopeRun& free_run() {
  static const SlopeRun r = run_slope(0.0, 0.0, 0.15);
  return r;
}

// The pinning runs: from 0.26 s (gravity at full strength since 0.2 s) to 0.42 s, before a free
// drop reaches the end of the 30 cm plate (0.44 s); run once each, shared.
const SlopeRun& pinned_run(double pinning) {
  static std::map<double, SlopeRun> runs;
  auto it = runs.find(pinning);
  if (it == runs.end()) it = runs.emplace(pinning, run_slope(0.0, 0.0, 0.42, pinning, 0.26)).first;
  return it->second;
}

}  // namespace

// The paper's k_r (on every particle that feels tension). At dx = 0.25 mm, k_r = 2.5e-7 N creeps:
// its total drag grows with the number of tension particles, ~(R/dx)^2, so this is the drag of
// about 1.6e-7 N at dx = 0.2 mm, which creeps at 3 mm/s in the sweep of docs/validation.md
// (1e-7 slides off the plate there, 3e-7 freezes the drop as it lands).
// Measured by this test (second halves, samples every 5 ms, s.e. from 8 blocks):
//   k_r = 0:      552 mm/s (free sliding: g sin 30 = 4.9 m/s^2 for ~0.11 s), hysteresis -0.7 +- 0.6
//   k_r = 2.5e-7: 3.8 mm/s, advancing 103.6, receding 83.9, hysteresis 19.7 +- 1.0 deg
// and the same scene through the CLI (scripts/validate-sato.sh, SPACING=2.5e-4): 4.3 mm/s,
// hysteresis 19.2 +- 1.4 (the CLI's output frames change the time steps slightly). Margins:
// free > 0.1 m/s and > 10x held (measured 145x); held < 20 mm/s (the script's creep/slide
// boundary, 5x the measured creep); hysteresis > 8 deg (11 deg = 8 s.e. below both measurements)
// and > 10 deg above the free drop's (measured 20.4, s.e. of the difference about 1.2).
TEST(SatoPhysics, PaperDragSlowsTheDropAndAdvancingExceedsReceding) {
  const SlopeRun& free = free_run();
  const SlopeRun held = run_slope(2.5e-7, 0.0, 0.4);
  EXPECT_GT(free.speed, 0.1);
  EXPECT_LT(held.speed, 0.02);
  EXPECT_GT(free.speed, 10.0 * held.speed);
  ASSERT_GE(held.samples, 30);
  EXPECT_GT(held.advancing, held.receding);
  EXPECT_GT(held.hysteresis, 8.0);
  EXPECT_GT(held.hysteresis, free.hysteresis + 10.0);
}

// The contact-line form (N per metre of line, only on particles touching the solid and exposed).
// At 1 N/m the drop is caught as it lands and stays (at dx = 0.2 mm, 1 N/m also ends pinned on
// the 30 degree slope). Measured by this test: 0.19 mm/s, advancing 67.7, receding 51.9,
// hysteresis 15.8 +- 1.0 deg; the same scene through the CLI: -0.2 mm/s, hysteresis 8.9 +- 1.2.
// The two differ by much more than their s.e.: a pinned drop keeps the footprint it was caught
// in, and small changes of the time steps change that footprint, so the block s.e. of one run
// understates the spread between runs. Margins: |speed| < 5 mm/s (both runs below 0.2 mm/s;
// the drag's regularisation speed is 1 mm/s); hysteresis > 4 deg (4 s.e. below the lower run).
TEST(SatoPhysics, ContactLineDragPinsTheDropWithHysteresis) {
  const SlopeRun& free = free_run();
  const SlopeRun held = run_slope(0.0, 1.0, 0.4);
  EXPECT_GT(free.speed, 10.0 * std::abs(held.speed) + 0.1);
  EXPECT_LT(std::abs(held.speed), 0.005);
  ASSERT_GE(held.samples, 30);
  EXPECT_GT(held.advancing, held.receding);
  EXPECT_GT(held.hysteresis, 4.0);
}

// Contact-line pinning (model.drag_pinning, N/m): a static threshold per unit length of line on
// the contact-line band. On the 30 degree slope from a settled start the hysteresis grows and
// the speed falls as it grows (docs/validation.md, table g, at dx = 0.2 mm: 0, 2e-3, 4e-3, 6e-3
// N/m give -1.4, 14.6, 35.5, 46.5 deg). Here at dx = 0.25 mm (257 particles), from 0.26 to
// 0.42 s, pinning 0, 1e-3 and 2e-3 N/m, all three still sliding. Measured by this test:
//   0:     1177 mm/s, advancing  99.1, receding 91.1, hysteresis  7.9 +- 2.0 deg
//   1e-3:   847 mm/s, advancing 102.3, receding 90.0, hysteresis 12.3 +- 3.5 deg
//   2e-3:   604 mm/s, advancing 100.4, receding 79.7, hysteresis 20.7 +- 2.1 deg
// (the CLI, the scene of scripts/validate-sato.sh g at dx = 2.5e-4, 0.5 s: 5.3 +- 1.4,
// 14.8 +- 2.0, 32.0 +- 5.6; this test on the branch merged with the engine's later speed work,
// whose floating-point bits differ: -2.9 +- 1.3, 9.2 +- 3.0, 31.1 +- 1.7. So runs whose bits
// differ spread by several block s.e.) Margins: the hysteresis at 2e-3 exceeds the free drop's by
// more than 3 s.e. of the difference (measured 4.6); the 0 -> 1e-3 step (4.4 deg, 1.1 s.e.) is not
// resolved by one short run at this spacing and is not asserted. The speeds fall by 28% per step
// (1e-3 N/m on the 4-5 mm of line round the base is 4-5e-6 N, a fifth of the drop's down-slope
// weight, 2.0e-5 N); asserted: each at least 10% below the last, and still > 0.1 m/s. Every run
// stays one drop (the largest holds >= 95% of the particles).
TEST(SatoPhysics, PinningGrowsTheHysteresisAndSlowsTheDrop) {
  const SlopeRun& free = pinned_run(0.0);
  const SlopeRun& weak = pinned_run(1e-3);
  const SlopeRun& strong = pinned_run(2e-3);
  for (const SlopeRun* r : {&free, &weak, &strong}) {
    ASSERT_GE(r->samples, 24);
    EXPECT_GE(r->largest_drop, r->particles * 95 / 100);
  }
  const double se = std::hypot(free.hysteresis_se, strong.hysteresis_se);
  EXPECT_GT(strong.hysteresis, free.hysteresis + 3.0 * se);
  EXPECT_GT(strong.advancing, strong.receding);
  EXPECT_LT(weak.speed, 0.9 * free.speed);
  EXPECT_LT(strong.speed, 0.9 * weak.speed);
  EXPECT_GT(strong.speed, 0.1);
}

}  // namespace droplet
