// Physics regression runs of the heat model (Hirayama et al. eqs. 4-7, Steps 1-8) in the whole
// simulation: heat bookkeeping of the symmetric and the paper's neighbour rule, where a drop
// starts to evaporate (free surface in warm air, base on a hot plate), and how its lifetime
// depends on the air temperature, the plate temperature and the plate's conductivity l.
// The per-step rules themselves are tested in test_hirayama_heat.cpp.
#include <gtest/gtest.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "scenes/scene.h"
#include "setup/setup.h"

namespace droplet {
namespace {

// A 1 mm drop at dx = R/5 (515 particles) on a 1 cm level plate. c = 4e-5 N holds it as a cap
// of about 55 degrees at this resolution (1e-5 spreads it into a film, 1e-4 makes it hop off
// the plate). The bullet backend gives the same contacts as fcl (test_simulation.cpp) and is
// about 15x faster at this size.
struct HeatCase {
  double air = 20.0;    // t_a
  double drop = 20.0;   // initial t_i
  double plate = 20.0;  // t_s
  double l = 0.1;       // conductivity_l of the plate
  double evaporation = 30.0;
  double time_scale = 1000.0;  // heat_time_scale
  const char* rule = "paper";  // neighbour_heat_rule
};

std::string num(double x) {
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

std::string heat_scene(const HeatCase& c) {
  return "name: heat\n"
         "threads: 1\n"
         "time: { end: 1.0, output_interval: 0.01 }\n"
         "domain: { min: [-0.01, -0.01, -0.005], max: [0.01, 0.01, 0.01] }\n"
         "fluid: { particle_spacing: 2.0e-4 }\n"
         "air: { temperature: " +
         num(c.air) +
         " }\n"
         "model: { tension_c: 4.0e-5, remove_net_tension: true,\n"
         "         evaporation_temperature: " +
         num(c.evaporation) +
         ",\n"
         "         heat_time_scale: " +
         num(c.time_scale) + ", neighbour_heat_rule: " + c.rule +
         " }\n"
         "collision: { backend: bullet }\n"
         "drops: [ { radius: 1.0e-3, position: [0, 0, 1.1e-3], temperature: " +
         num(c.drop) +
         " } ]\n"
         "surfaces:\n"
         "  - { slope_deg: 0, length: 0.01, width: 0.01, temperature: " +
         num(c.plate) + ", conductivity_l: " + num(c.l) + " }\n";
}

BuiltScene build(const HeatCase& c) {
  omp_set_num_threads(1);  // 515 particles: a second thread buys little, and ctest runs -j2
  return build_scene(scenes::parse_scene(heat_scene(c), "heat.yaml"));
}

// The drop lands on the plate and spreads for `duration` with every temperature held at the
// drop's initial one (reset after each step), so all runs start heating from the same settled
// cap with a contact patch, not from a sphere touching the plate at one point.
void settle_at_initial_temperature(Simulation& sim, double duration, double temperature) {
  while (sim.time() < duration) {
    sim.step();
    for (double& t : sim.particles_for_testing().temperature) t = temperature;
  }
  ASSERT_EQ(sim.evaporated(), 0u);
}

// Sum with Neumaier's compensation: error 2u |sum| + O(n u^2) instead of (n-1) u sum |x_i|.
double compensated_sum(const std::vector<double>& x) {
  double sum = 0.0, c = 0.0;
  for (double v : x) {
    const double t = sum + v;
    c += std::abs(sum) >= std::abs(v) ? (sum - t) + v : (v - t) + sum;
    sum = t;
  }
  return sum + c;
}

double sum_abs(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += std::abs(v);
  return s;
}

// --- a. Heat bookkeeping -------------------------------------------------------------------

struct Balance {
  double change = 0.0;         // sum of t_i at the end minus at the start (degC x particles)
  HeatFlow total;              // Simulation::heat_total()
  double bound = 0.0;          // rounding bound of change - (air + solid + between), see below
  double between_bound = 0.0;  // rounding bound of the symmetric rule's between_particles
  long steps = 0;
  std::size_t particles = 0;
};

// Runs `steps` steps from the unsettled start (nothing may evaporate) and returns the balance
// with a rounding bound (u = 2^-53, the unit roundoff). Per step and particle the
// engine computes q_a, q_s, q_n, then t <- t + ((q_a + q_s) + q_n) and HeatFlow sums q_a, q_s,
// q_n serially:
//   - the update t + q rounds once:               |e| <= u |t_new|
//   - the sum of the three q rounds twice:        |e| <= 2u (|q_a| + |q_s| + |q_n|)
//   - the HeatFlow sums over n particles and the running totals over the steps add at most
//     (n + steps) u sum |q| per term.
// |q_a| + |q_s| + |q_n| <= (k + l + 2k) s dt (t_max - t_min), as the sum of the neighbour
// weights is at most 2, so with Q that bound summed over steps and particles:
//   |change - (air + solid + between)|
//       <= u (sum_steps sum_i |t_i| + (2 + n + steps) Q) + 5u n max|t|
// where the last term covers the compensated sums of the start and end temperatures and their
// difference. Worst case, so it lies orders of magnitude above the drift actually seen.
// For the symmetric rule between_particles is zero in exact arithmetic (pair terms cancel);
// term (i, j) is exactly minus term (j, i) in floating point too; what remains is that each
// q_n,i = k s dt sum_j 2 (t_j - t_i) / (N_i + N_j) carries rounding
// <= (N_i + 4) u k s dt sum_j |2 (t_j - t_i) / (N_i + N_j)| <= (N_max + 4) u 2 k s dt dT_max,
// hence |between| <= sum_steps n (N_max + 4) u 2 k s dt dT_max plus the HeatFlow summation
// error above.
Balance run_balance(const HeatCase& c, long steps) {
  BuiltScene built = build(c);
  Simulation& sim = *built.simulation;
  const double u = std::numeric_limits<double>::epsilon() / 2.0;
  const double k = sim.model().heat.conductivity_k;
  const double t_lo = std::min({c.air, c.drop, c.plate}), t_hi = std::max({c.air, c.drop, c.plate});
  const double t_abs_max = std::max(std::abs(t_lo), std::abs(t_hi));
  const std::size_t n = sim.particles().size();
  Balance b;
  b.particles = n;
  const double start = compensated_sum(sim.particles().temperature);
  double sum_abs_t = 0.0, q_bound = 0.0, between_rounding = 0.0;
  for (long s = 0; s < steps; ++s) {
    sim.step();
    const double sdt = sim.model().heat.heat_time_scale * sim.last_time_step();
    sum_abs_t += sum_abs(sim.particles().temperature);
    // |q_a| + |q_s| + |q_n| per particle, over all particles of this step:
    q_bound += static_cast<double>(n) * (k + c.l + 2.0 * k) * sdt * (t_hi - t_lo);
    const auto& counts = sim.particles().neighbour_count;
    const double most = counts.empty() ? 0.0 : *std::max_element(counts.begin(), counts.end());
    between_rounding += static_cast<double>(n) * (most + 4.0) * u * 2.0 * k * sdt * (t_hi - t_lo);
  }
  EXPECT_EQ(sim.evaporated(), 0u);
  EXPECT_EQ(sim.particles().size(), n);
  const double end = compensated_sum(sim.particles().temperature);
  b.change = end - start;
  b.total = sim.heat_total();
  b.steps = steps;
  const double summing = (2.0 + static_cast<double>(n) + static_cast<double>(steps)) * q_bound;
  b.bound = u * (sum_abs_t + summing) + 5.0 * u * static_cast<double>(n) * t_abs_max;
  b.between_bound = between_rounding + u * summing;
  return b;
}

// Two cases, nothing evaporating, a cold drop (20 degC) in warm air (40 degC), so the drop has
// a gradient from its surface inwards:
//   cool plate: 10 degC, l = 0.3; heat comes in from the air and leaves to the plate;
//   warm plate: 40 degC, l = 0.05; the base case of the lifetime tables in docs/validation.md.
struct BalanceCase {
  const char* name;
  double plate, l;
};
constexpr BalanceCase kBalanceCases[] = {{"cool-plate", 10.0, 0.3}, {"warm-plate", 40.0, 0.05}};

HeatCase bookkeeping_case(const BalanceCase& b, const char* rule) {
  HeatCase c;
  c.air = 40.0;
  c.drop = 20.0;
  c.plate = b.plate;
  c.l = b.l;
  c.evaporation = 1000.0;
  c.time_scale = 500.0;
  c.rule = rule;
  return c;
}

// 600 steps: about 0.02 s, the drop lands and spreads; its particles warm by a few degC.
constexpr long kBalanceSteps = 600;

// One line per run, read by scripts/validate-heat.sh (degC x particles).
void print_balance(const char* rule, const BalanceCase& bc, const Balance& b) {
  const double external = b.total.from_air + b.total.from_solid;
  std::cout << "bookkeeping rule=" << rule << " case=" << bc.name << " steps=" << b.steps
            << " particles=" << b.particles << " change=" << num(b.change)
            << " air=" << num(b.total.from_air) << " solid=" << num(b.total.from_solid)
            << " between=" << num(b.total.between_particles)
            << " drift=" << num(b.change - external) << " bound=" << num(b.bound + b.between_bound)
            << "\n";
}

TEST(HeatPhysics, SymmetricRuleChangesTheDropsHeatExactlyByWhatAirAndSolidGave) {
  for (const BalanceCase& bc : kBalanceCases) {
    SCOPED_TRACE(bc.name);
    const Balance b = run_balance(bookkeeping_case(bc, "symmetric"), kBalanceSteps);
    print_balance("symmetric", bc, b);
    EXPECT_GT(b.total.from_air, 0.0);
    EXPECT_NE(b.total.from_solid, 0.0);  // the drop touched the plate
    const double external = b.total.from_air + b.total.from_solid;
    EXPECT_LE(std::abs(b.total.between_particles), b.between_bound);
    EXPECT_LE(std::abs(b.change - external), b.bound + b.between_bound);
    // The bound is far below the heat that moved, so the check has teeth.
    EXPECT_LT(b.bound + b.between_bound, 1e-6 * std::abs(b.total.from_air));
  }
}

TEST(HeatPhysics, PaperRuleCreatesHeatBetweenParticles) {
  // Step 4: i gains from warmer neighbours and they do not lose it, so a drop with a gradient
  // gains heat from nowhere; HeatFlow still accounts for every increment.
  for (const BalanceCase& bc : kBalanceCases) {
    SCOPED_TRACE(bc.name);
    const Balance b = run_balance(bookkeeping_case(bc, "paper"), kBalanceSteps);
    print_balance("paper", bc, b);
    const double external = b.total.from_air + b.total.from_solid;
    const double received = std::abs(b.total.from_air) + std::abs(b.total.from_solid);
    EXPECT_GT(b.total.between_particles, 0.0);
    // Not rounding: many orders above what the symmetric rule leaves.
    EXPECT_GT(b.total.between_particles, 0.01 * received);
    EXPECT_LE(std::abs(b.change - external - b.total.between_particles), b.bound);
  }
}

// --- b. Where evaporation starts -----------------------------------------------------------

struct Evaporated {
  std::uint32_t id;
  double air_count;    // N_i + wall share before the step
  bool in_contact;     // before the step
  double temperature;  // before the step
  double height;       // z before the step (the plate is at z = 0)
};

// Settles the drop, then steps until at least `k` particles have evaporated (or `max_time`)
// and returns those of the steps that made the first k, with their state before that step.
std::vector<Evaporated> first_evaporated(const HeatCase& c, std::size_t k, double max_time,
                                         int* threshold) {
  BuiltScene built = build(c);
  Simulation& sim = *built.simulation;
  *threshold = sim.constants().neighbour_threshold;
  settle_at_initial_temperature(sim, 0.015, c.drop);
  std::vector<Evaporated> gone;
  while (gone.size() < k && sim.time() < max_time) {
    const Particles& p = sim.particles();
    std::map<std::uint32_t, Evaporated> before;
    for (std::size_t i = 0; i < p.size(); ++i) {
      before[p.id[i]] = {p.id[i], p.neighbour_count[i] + p.wall_neighbours(i), p.in_contact[i] != 0,
                         p.temperature[i], p.position[i].z()};
    }
    sim.step();
    EXPECT_EQ(sim.left_domain(), 0u);
    const std::set<std::uint32_t> alive(sim.particles().id.begin(), sim.particles().id.end());
    for (const auto& [id, state] : before) {
      if (!alive.count(id)) gone.push_back(state);
    }
  }
  return gone;
}

void print(const char* what, const std::vector<Evaporated>& gone) {
  std::cout << what << ":\n";
  for (const Evaporated& e : gone) {
    std::cout << "  id " << e.id << "  N_a " << e.air_count << "  contact " << e.in_contact
              << "  t " << e.temperature << "  z " << e.height << "\n";
  }
}

constexpr std::size_t kFirst = 10;

TEST(HeatPhysics, DropInWarmAirOverNeutralPlateEvaporatesFromItsFreeSurface) {
  // The plate stays at the drop's initial temperature, so it only holds the base back.
  HeatCase c;
  c.air = 40.0;
  c.plate = 20.0;
  c.l = 0.1;
  c.time_scale = 2000.0;
  int threshold = 0;
  const auto gone = first_evaporated(c, kFirst, 0.1, &threshold);
  print("warm air, neutral plate", gone);
  ASSERT_GE(gone.size(), kFirst);
  for (const Evaporated& e : gone) {
    EXPECT_LT(e.air_count, threshold) << "particle " << e.id << " was not exposed to air";
    EXPECT_FALSE(e.in_contact) << "particle " << e.id << " touched the plate";
  }
}

TEST(HeatPhysics, DropOnHotPlateInCoolAirEvaporatesFromItsBase) {
  // The air is at the drop's temperature, below the evaporation threshold: it only cools.
  HeatCase c;
  c.air = 20.0;
  c.plate = 80.0;
  c.l = 0.5;
  int threshold = 0;
  const auto gone = first_evaporated(c, kFirst, 0.1, &threshold);
  print("hot plate, cool air", gone);
  ASSERT_GE(gone.size(), kFirst);
  for (const Evaporated& e : gone) {
    EXPECT_TRUE(e.in_contact) << "particle " << e.id << " at z " << e.height
                              << " was not touching the plate";
  }
}

// --- c. Lifetime ---------------------------------------------------------------------------

// The drop of `c` after landing with its temperatures held (the same for every case below: the
// heat parameters do not act while the temperatures are held).
Particles settled_drop(const HeatCase& c) {
  BuiltScene built = build(c);
  settle_at_initial_temperature(*built.simulation, 0.015, c.drop);
  return built.simulation->particles();
}

// Simulated time (s) until half the particles have evaporated, starting from the settled drop
// (same plate, so its cached contact candidates stay valid) at t = 0.
double half_life(const HeatCase& c, const Particles& settled) {
  BuiltScene built = build(c);
  Simulation& sim = *built.simulation;
  sim.particles_for_testing() = settled;
  const std::size_t n = sim.initial_count();
  EXPECT_EQ(n, settled.size());
  while (2 * sim.evaporated() < n && sim.time() < 1.0) sim.step();
  EXPECT_GE(2 * sim.evaporated(), n) << "half the drop did not evaporate within 1 s";
  EXPECT_EQ(sim.left_domain(), 0u);
  return sim.time();
}

TEST(HeatPhysics, LifetimeFallsWithWarmerAirWarmerPlateAndLargerL) {
  // l = 0.05 against k / N_a = 0.6 / 35 for an exposed particle: with ~60 particles on the
  // plate and ~400 exposed, air and plate bring comparable heat, so each change shows.
  HeatCase base;
  base.air = 40.0;
  base.plate = 40.0;
  base.l = 0.05;
  base.time_scale = 2000.0;
  HeatCase warmer_air = base, warmer_plate = base, larger_l = base;
  warmer_air.air = 50.0;
  warmer_plate.plate = 60.0;
  larger_l.l = 0.2;
  const Particles settled = settled_drop(base);
  const double t_base = half_life(base, settled);
  const double t_air = half_life(warmer_air, settled);
  const double t_plate = half_life(warmer_plate, settled);
  const double t_l = half_life(larger_l, settled);
  std::cout << "time to 50 % evaporated: base " << t_base << " s, air 50 " << t_air
            << " s, plate 60 " << t_plate << " s, l 0.2 " << t_l << " s\n";
  EXPECT_LT(t_air, t_base);
  EXPECT_LT(t_plate, t_base);
  EXPECT_LT(t_l, t_base);
}

}  // namespace
}  // namespace droplet
