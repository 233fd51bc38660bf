// Evaporation by vapour diffusion in the whole step (engine/diffusion_evaporation.h): a freshly
// seeded drop's rate against the exact sphere on a plane, the liquid's mass against the
// integrated flux, and the still-air wet bulb of the physical heat. One spacing (R/5) and a
// few hundred steps, so that the suite stays fast; the settled caps against Hu & Larson and
// Popov at three spacings are in scripts/validate-vapour.sh (docs/validation.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <limits>
#include <numbers>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "collision/contact.h"

#include "engine/diffusion_evaporation.h"
#include "engine/evaporation_reference.h"
#include "engine/measure.h"
#include "engine/vapour_properties.h"
#include "scenes/scene.h"
#include "setup/setup.h"

namespace droplet {
namespace {

constexpr double kRadius = 1.0e-3;   // m
constexpr double kSpacing = 2.0e-4;  // m: R/5, about 500 particles
constexpr double kAir = 25.0;        // degC, air, plate and drop
constexpr double kHumidity = 0.5;

// A 1 mm drop resting on a level plate, air, plate and drop at `air` degC (25 unless told),
// evaporating by diffusion. The plate is insulating (conductance 0, the default, written out).
std::string diffusion_scene(double time_scale, const std::string& heat_form, double end_time,
                            double air = kAir) {
  const double lift = kRadius + 0.5 * kSpacing;
  return "name: test\n"
         "threads: 1\n"
         "time: { end: " +
         std::to_string(end_time) +
         ", output_interval: 0.1 }\n"
         "domain: { min: [-0.02, -0.02, -0.01], max: [0.02, 0.02, 0.02] }\n"
         "fluid: { particle_spacing: " +
         std::to_string(kSpacing) +
         " }\n"
         "model: { tension_c: 1.0e-5, tension_threshold_ramp: 15, remove_net_tension: true,\n"
         "         evaporation_temperature: 100, evaporation_form: diffusion,\n"
         "         heat_form: " +
         heat_form + ", evaporation_time_scale: " + std::to_string(time_scale) +
         " }\n"
         "air: { temperature: " +
         std::to_string(air) + ", relative_humidity: " + std::to_string(kHumidity) +
         " }\n"
         "drops:\n"
         "  - { radius: " +
         std::to_string(kRadius) + ", position: [0, 0, " + std::to_string(lift) +
         "], temperature: " + std::to_string(air) +
         " }\n"
         "surfaces:\n"
         "  - { slope_deg: 0, length: 0.03, width: 0.03, conductance: 0, temperature: " +
         std::to_string(air) + " }\n";
}

BuiltScene build(double time_scale, const std::string& heat_form, double end_time,
                 double air = kAir) {
  return build_scene(scenes::parse_scene(diffusion_scene(time_scale, heat_form, end_time, air),
                                         "evaporating.yaml"));
}

double liquid_mass(const Particles& p) {
  return std::accumulate(p.mass.begin(), p.mass.end(), 0.0);
}

// A sphere of radius R touching a plane the vapour does not enter evaporates as half of the
// pair of touching spheres it makes with its mirror image: 4 pi R ln 2 D (c_s - c_inf)
// (the capacitance of two touching spheres, 8 pi eps R ln 2; Popov's cap at theta -> pi).
TEST(DiffusionEvaporation, ASphereRestingOnAPlateEvaporatesAtFourPiRLnTwo) {
  BuiltScene built = build(1.0, "paper", 0.001);
  Simulation& sim = *built.simulation;
  sim.step();
  const double dc = (1.0 - kHumidity) * water::saturation_concentration(kAir);
  const double r_eq =
      std::cbrt(3.0 * liquid_mass(sim.particles()) / (1000.0 * 4.0 * std::numbers::pi));
  const double want =
      4.0 * std::numbers::pi * r_eq * std::log(2.0) * water::vapour_diffusivity(kAir) * dc;
  // 10 %: a lattice ball at R/5 in free space is within 3 % of 4 pi R
  // (tests/test_vapour_field.cpp); the neck where sphere and plate meet, a cell or two wide at this
  // spacing, carries the rest of the budget (the flux there is small, the exact solution's field
  // vanishes at the contact).
  std::cout << "vapour-sim sphere-on-plate ratio=" << sim.evaporation_rate() / want << "\n";
  EXPECT_NEAR(sim.evaporation_rate() / want, 1.0, 0.10)
      << "rate " << sim.evaporation_rate() << " kg/s, 4 pi R ln 2 D dc " << want << " kg/s";
  EXPECT_NEAR(sim.physical_time(), sim.time(), 1e-15);
}

TEST(DiffusionEvaporation, TheLiquidsMassFollowsTheIntegratedFlux) {
  // S = 1e6: each step of about 4e-5 s stands for some 40 s, so that within 60 steps many
  // surface particles fall below half their mass and are removed.
  BuiltScene built = build(1.0e6, "paper", 1.0);
  Simulation& sim = *built.simulation;
  const double start_mass = liquid_mass(sim.particles());
  const std::size_t start_count = sim.particles().size();
  for (int s = 0; s < 60; ++s) sim.step();
  const double left = liquid_mass(sim.particles());
  std::cout << "vapour-sim mass removed=" << sim.evaporated() << " of " << start_count
            << " error=" << (left + sim.evaporated_mass() - start_mass) / start_mass << "\n";
  EXPECT_GT(sim.evaporated(), start_count / 20) << "too few particles removed to test anything";
  EXPECT_LT(left, start_mass);
  // Every kilogram is in a particle or gone as vapour: rounding only.
  EXPECT_NEAR(left + sim.evaporated_mass(), start_mass, 1e-12 * start_mass);
  EXPECT_NEAR(sim.physical_time(), 1.0e6 * sim.time(), 1e-9 * sim.physical_time());
  // Every particle left holds at least the removal fraction of its seeded mass.
  const double removal = sim.model().evaporation.removal_fraction * sim.constants().particle_mass;
  for (double m : sim.particles().mass) EXPECT_GE(m, removal);
}

// Insulating plate (conductance 0), still air: the drop cools until the heat the air conducts
// in pays for the latent heat, whatever the shape (heat and vapour share one geometry), at
// reference::still_air_wet_bulb. Thermal time m c / (4 pi R ln 2 (k_air + L D dc_sat/dT)), the
// ball on the plate linearised about the wet bulb: 25 s at 25 degC, 18 s at 35; S = 5e4 over
// 250 steps (about 0.01 s of flow) is some 400 s, 16 and 22 of them; the drop loses about a
// tenth of its mass meanwhile. The surface temperature
// is taken both over the particles the vapour leaves from and as series.csv's
// temp_surface_mean (the particles with N_i < N, io/output.cpp).
void expect_still_air_wet_bulb(double air) {
  BuiltScene built = build(5.0e4, "physical", 1.0, air);
  Simulation& sim = *built.simulation;
  for (int s = 0; s < 250; ++s) sim.step();
  const Particles& p = sim.particles();
  const int threshold = sim.constants().neighbour_threshold;
  double surface = 0.0, series = 0.0;
  int count = 0, series_count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.vapour_flux[i] > 0.0) surface += p.temperature[i], ++count;
    if (p.neighbour_count[i] < threshold) series += p.temperature[i], ++series_count;
  }
  ASSERT_GT(count, 0);
  ASSERT_GT(series_count, 0);
  surface /= count;
  series /= series_count;
  const double want = reference::still_air_wet_bulb(air, kHumidity);
  std::cout << "vapour-sim wet-bulb air=" << air << " surface=" << surface
            << " temp_surface_mean=" << series << " still_air=" << want
            << " physical_time=" << sim.physical_time() << " mass_left=" << liquid_mass(p) << "\n";
  // 1 K, the tolerance.
  EXPECT_NEAR(surface, want, 1.0) << "after " << sim.physical_time() << " s of physical time";
  EXPECT_NEAR(series, want, 1.0) << "after " << sim.physical_time() << " s of physical time";
  EXPECT_GT(sim.physical_heat_total().latent, 0.0);
  EXPECT_GT(sim.physical_heat_total().from_air, 0.0);
  EXPECT_EQ(sim.physical_heat_total().from_solid, 0.0);  // insulating
}

TEST(DiffusionEvaporation, PhysicalHeatSettlesAtTheStillAirWetBulb) {
  expect_still_air_wet_bulb(kAir);
}

// The case, 35 degC and 50 %: 25.5 degC in still air (tools/wet_bulb: the adiabatic
// saturation temperature is 26.1, Stull's fit 26.6; docs/validation.md, "Evaporative cooling").
TEST(DiffusionEvaporation, PhysicalHeatSettlesAtTheStillAirWetBulbAt35DegreesAnd50Percent) {
  expect_still_air_wet_bulb(35.0);
}

// The field is due again when one particle's own surface concentration has moved by the
// refresh change (2 % of c_sat - c_inf), not only the mean's: between solves each particle
// keeps its flux and air heat in watts, and one that warms on its own (a satellite drop) ran
// away at 35 degC, from 25.5 to 132 degC, before the velocity blew up (docs/validation.md,
// "Evaporative cooling"). At the wet bulb of 35 degC and 50 %, 2 % of c_sat - c_inf is 0.05 K
// of one particle; 0.2 K on one of about 500 particles moves the mean by 4e-4 K, far below.
TEST(DiffusionEvaporation, OneParticleWarmingOrCoolingOnItsOwnMakesTheFieldDue) {
  BuiltScene built = build(5.0e4, "physical", 1.0, 35.0);
  const Simulation& sim = *built.simulation;
  DiffusionEvaporation vapour(sim.model(), sim.constants());
  Particles p = sim.particles();
  for (double& t : p.temperature) t = reference::still_air_wet_bulb(35.0, kHumidity);
  EXPECT_TRUE(vapour.solve_due(sim.model(), p));  // never solved
  vapour.solve(sim.model(), sim.constants(), sim.solids(), p);
  EXPECT_FALSE(vapour.solve_due(sim.model(), p));
  const std::size_t one = p.size() / 2;
  for (double step : {0.2, -0.2}) {
    Particles moved = p;
    moved.temperature[one] += step;
    EXPECT_TRUE(vapour.solve_due(sim.model(), moved)) << step;
  }
  // Every particle by a hundredth of that: the mean moves by 0.002 K, no solve.
  Particles all = p;
  for (double& t : all.temperature) t += 0.002;
  EXPECT_FALSE(vapour.solve_due(sim.model(), all));
}

// A drop's whole life against the diffusion-limited rate of the shape it has: at each sample
// the cap of the liquid's volume and the fitted contact angle evaporates at Popov's exact total
// (Hu & Larson's fit within 2.3 % of it below 90 deg), so the reference lifetime is the sum of
// the mass lost over that rate. `time_scale` S; the drop is seeded as a sphere and spreads
// while it evaporates (the paper's tension, c per length fixed), which the reference follows.
struct Lifetime {
  double measured = 0.0;   // s, physical: until 90 % of the mass has gone
  double reference = 0.0;  // s, physical: sum of the mass lost / Popov's rate of that shape
  double mean_angle_deg = 0.0;
  int samples = 0;
};

Lifetime lifetime(double radius, double spacing, double time_scale) {
  const double lift = radius + 0.5 * spacing;
  const std::string yaml =
      "name: lifetime\nthreads: 1\ntime: { end: 100, output_interval: 1 }\n"
      "domain: { min: [-0.01, -0.01, -0.005], max: [0.01, 0.01, 0.01] }\n"
      "fluid: { particle_spacing: " +
      std::to_string(spacing) +
      " }\n"
      "model: { tension_c_per_length: 0.05, tension_threshold_ramp: 15, remove_net_tension: true,\n"
      "         evaporation_temperature: 100, evaporation_form: diffusion, heat_form: paper,\n"
      "         evaporation_time_scale: " +
      std::to_string(time_scale) +
      " }\n"
      "air: { temperature: 25, relative_humidity: 0.5 }\n"
      "drops: [ { radius: " +
      std::to_string(radius) + ", position: [0, 0, " + std::to_string(lift) +
      "], temperature: 25 } ]\n"
      "surfaces: [ { slope_deg: 0, length: 0.01, width: 0.01, temperature: 25 } ]\n";
  BuiltScene built = build_scene(scenes::parse_scene(yaml, "lifetime.yaml"));
  Simulation& sim = *built.simulation;
  const MeasureSettings settings = measure_settings(sim.model(), sim.constants());
  const double rho = sim.model().fluid.rest_density;
  const double unit = water::vapour_diffusivity(kAir) * (1.0 - kHumidity) *
                      water::saturation_concentration(kAir);  // D dc, kg/(m s)
  const double start = liquid_mass(sim.particles());
  Lifetime out;
  double mass = start, time = 0.0, angle_sum = 0.0, angle = 180.0;
  while (mass > 0.1 * start) {
    const DropMeasures m = measure_drop(sim.particles(), settings);
    // The fit reads 180 deg for a ball on the plate (freshly seeded, or balled up when small):
    // then the sphere touching the plane, 4 pi R ln 2; a failed fit keeps the last angle.
    if (std::isfinite(m.contact_angle_deg)) angle = m.contact_angle_deg;
    const double theta = angle * std::numbers::pi / 180.0;
    const double rate =
        angle >= 179.0 ? unit * 4.0 * std::numbers::pi *
                             std::cbrt(3.0 * mass / (4.0 * std::numbers::pi * rho)) * std::log(2.0)
                       : unit * reference::popov_cap_flux(
                                    reference::cap_contact_radius(mass / rho, theta), theta);
    for (int s = 0; s < 20 && sim.particles().size() > 0; ++s) sim.step();
    const double now = liquid_mass(sim.particles());
    out.reference += (mass - now) / rate;
    mass = now, time = sim.physical_time();
    angle_sum += angle, ++out.samples;
  }
  out.measured = time;
  out.mean_angle_deg = angle_sum / out.samples;
  std::cout << "vapour-sim lifetime radius=" << radius << " dx=" << spacing << " S=" << time_scale
            << " measured=" << out.measured << " reference=" << out.reference
            << " ratio=" << out.measured / out.reference << " mean_angle=" << out.mean_angle_deg
            << " samples=" << out.samples << " steps=" << sim.steps() << "\n";
  return out;
}

TEST(DiffusionEvaporation, ADropsLifeFollowsTheDiffusionLimitedRateOfItsShape) {
  // 0.5 mm at R/5, about 500 particles; S = 2e4: some 0.024 s of flow for the 90 %.
  const Lifetime fast = lifetime(0.5e-3, 1.0e-4, 2.0e4);
  EXPECT_NEAR(fast.measured / fast.reference, 1.0, 0.15);  // the 15 %
  // Independence of S: half of it, the drop has twice the flow time to spread (a mean angle of
  // 108 instead of 132 deg); its life in physical time stays within the 5 %.
  const Lifetime slow = lifetime(0.5e-3, 1.0e-4, 1.0e4);
  EXPECT_NEAR(slow.measured / slow.reference, 1.0, 0.15);
  EXPECT_NEAR(slow.measured / fast.measured, 1.0, 0.05);
}

// scripts/validate-lifetime.sh: LIFETIME_CASES="radius,spacing,S;..." (m, m, -), one
// "vapour-sim lifetime" line per case.
TEST(DiffusionEvaporation, DISABLED_LifetimeSweep) {
  const char* cases = std::getenv("LIFETIME_CASES");
  ASSERT_NE(cases, nullptr) << "set LIFETIME_CASES";
  std::stringstream list(cases);
  std::string item;
  while (std::getline(list, item, ';')) {
    double radius = 0, spacing = 0, time_scale = 0;
    ASSERT_EQ(std::sscanf(item.c_str(), "%lf,%lf,%lf", &radius, &spacing, &time_scale), 3) << item;
    lifetime(radius, spacing, time_scale);
  }
}

// A cap holding an angle of its own: the physical tension (gamma = 0.072 N/m, Young's angle
// theta_e on the plate, docs/model.md 3b), no gravity (Hu & Larson's and Popov's totals are for
// spherical caps; a 5 uL drop at 30 deg would have a Bond number of 0.7), everything at 25 degC
// and 50 % RH. The sphere is seeded dx/2 above the plate and settles for `settle` s of flow
// without evaporation (the paper's threshold form, nothing reaching 100 degC); its particles
// then start a second simulation that evaporates by diffusion, S times faster than the flow,
// until 90 % of the settled mass has gone.
std::string cap_scene(double volume, double theta_e_deg, double spacing, bool evaporating,
                      double time_scale, double removal_fraction) {
  const double r0 = std::cbrt(3.0 * volume / (4.0 * std::numbers::pi));
  return "name: cap-life\nthreads: 1\ntime: { end: 100, output_interval: 1 }\n"
         "domain: { min: [-0.02, -0.02, -0.005], max: [0.02, 0.02, 0.01] }\n"
         "fluid: { particle_spacing: " +
         std::to_string(spacing) +
         ", gravity: [0, 0, 0], wall_pressure: consistent }\n"
         "model: { tension_form: physical, physical_force: pairwise, surface_tension: 0.072,\n"
         "         evaporation_temperature: 100" +
         (evaporating
              ? ", evaporation_form: diffusion, heat_form: paper, evaporation_time_scale: " +
                    std::to_string(time_scale) +
                    ", evaporation_removal_fraction: " + std::to_string(removal_fraction)
              : std::string()) +
         " }\n"
         "air: { temperature: 25, relative_humidity: 0.5 }\n"
         "drops: [ { radius: " +
         std::to_string(r0 * 1.00001) + ", position: [0, 0, " + std::to_string(r0 + 0.5 * spacing) +
         "], temperature: 25 } ]\n"
         "surfaces: [ { slope_deg: 0, length: 0.04, width: 0.04, temperature: 25, "
         "contact_angle_deg: " +
         std::to_string(theta_e_deg) + " } ]\n";
}

struct CapLife {
  double measured = 0.0;         // s, physical, from the settled drop to 90 % of its mass gone
  double reference_cap = 0.0;    // s: the mass lost over the rate of the cap fit's angle
  double reference_line = 0.0;   // s: the same over the rate of footprint_radius, line_angle_deg
  double reference_popov = 0.0;  // s: as reference_cap, at Popov's exact total for every angle
  double closed_form = 0.0;      // s: constant-angle lifetime at the mean cap fit angle
  double mean_angle_deg = 0.0, first_angle_deg = 0.0, last_angle_deg = 0.0;  // cap fit
  double mean_line_deg = 0.0, first_line_deg = 0.0, last_line_deg = 0.0;     // at the line
  double first_footprint = 0.0, last_footprint = 0.0;                        // m
  int samples = 0;
  double stalled_at = 0.0;  // fraction of the mass left when it stopped evaporating; 0: it did not
};

// The total flux (D dc = 1) of a cap of contact radius a and angle theta: Hu & Larson's fit
// where the row's Young angle is within its range (theta_e <= 90 deg), Popov's exact total
// otherwise.
double cap_total(double a, double theta, bool hu_larson) {
  return hu_larson ? reference::hu_larson_cap_flux(a, theta) : reference::popov_cap_flux(a, theta);
}

CapLife cap_life(double volume, double theta_e_deg, double r0_over_dx, double time_scale,
                 double removal_fraction = 0.5, double settle_capillary_times = 10.0) {
  const double r0 = std::cbrt(3.0 * volume / (4.0 * std::numbers::pi));
  const double spacing = r0 / r0_over_dx;
  const bool hu_larson = theta_e_deg <= 90.0;
  // Settle: ten capillary times sqrt(rho R0^3 / gamma) (1.3 ms at 0.5 uL, 4 ms at 5 uL).
  const double settle = settle_capillary_times * std::sqrt(1000.0 * r0 * r0 * r0 / 0.072);
  BuiltScene still = build_scene(scenes::parse_scene(
      cap_scene(volume, theta_e_deg, spacing, false, 1.0, removal_fraction), "cap.yaml"));
  while (still.simulation->time() < settle) still.simulation->step();
  std::cerr << "cap-life settled: " << still.simulation->steps() << " steps to " << settle
            << " s\n";
  BuiltScene wet = build_scene(scenes::parse_scene(
      cap_scene(volume, theta_e_deg, spacing, true, time_scale, removal_fraction), "cap.yaml"));
  Particles settled = still.simulation->particles();
  settled.use(arrays_used(wet.simulation->model()));
  Simulation sim(wet.simulation->model(), collision::make_fcl_backend(wet.surfaces),
                 std::move(settled), 2.0 * r0, 1);
  const MeasureSettings settings = measure_settings(sim.model(), sim.constants());
  const double rho = sim.model().fluid.rest_density;
  const double unit = water::vapour_diffusivity(kAir) * (1.0 - kHumidity) *
                      water::saturation_concentration(kAir);  // D dc, kg/(m s)
  const double start = liquid_mass(sim.particles());
  const std::size_t settled_count = sim.particles().size();
  CapLife out;
  double mass = start, time = 0.0, angle = 180.0, line = 90.0, footprint = 0.0;
  double angle_sum = 0.0, line_sum = 0.0;
  std::vector<double> angles, lines, footprints;
  int still_samples = 0;   // in a row without mass lost
  double last_loss = 0.0;  // s, physical: when mass was last lost
  while (mass > 0.1 * start) {
    const DropMeasures m = measure_drop(sim.particles(), settings);
    // A failed fit or line measure keeps the last value.
    if (std::isfinite(m.contact_angle_deg)) angle = m.contact_angle_deg;
    if (std::isfinite(m.line_angle_deg)) line = m.line_angle_deg;
    if (std::isfinite(m.footprint_radius)) footprint = m.footprint_radius;
    const double theta = angle * std::numbers::pi / 180.0;
    const double theta_line = line * std::numbers::pi / 180.0;
    // The fit reads 180 deg for a ball on the plate (balled up when small): then the sphere
    // touching the plane, 4 pi R ln 2, as in lifetime() above.
    const double ball = 4.0 * std::numbers::pi *
                        std::cbrt(3.0 * mass / (4.0 * std::numbers::pi * rho)) * std::log(2.0);
    auto rate_of_volume = [&](bool fit) {
      return unit * (angle >= 179.0
                         ? ball
                         : cap_total(reference::cap_contact_radius(mass / rho, theta), theta, fit));
    };
    const double rate_cap = rate_of_volume(hu_larson);
    const double rate_line = unit * cap_total(footprint, theta_line, hu_larson);
    const double rate_popov = rate_of_volume(false);
    for (int s = 0; s < 20 && sim.particles().size() > 0; ++s) sim.step();
    const double now = liquid_mass(sim.particles());
    // A drop that stops evaporating (as thin ones did before the grid made their particles'
    // own cells liquid, docs/model.md 5b): stop after 100 samples without mass lost.
    still_samples = now < mass ? 0 : still_samples + 1;
    if (still_samples == 0) last_loss = sim.physical_time();
    if (still_samples >= 100) {
      out.stalled_at = now / start;
      break;
    }
    out.reference_cap += (mass - now) / rate_cap;
    out.reference_line += (mass - now) / rate_line;
    out.reference_popov += (mass - now) / rate_popov;
    mass = now, time = sim.physical_time();
    angle_sum += angle, line_sum += line, ++out.samples;
    angles.push_back(angle), lines.push_back(line), footprints.push_back(footprint);
    if (out.samples % 200 == 0)
      std::cerr << "cap-life sample " << out.samples << ": mass " << mass / start << " angle "
                << angle << " steps " << sim.steps() << " particles " << sim.particles().size()
                << "\n";
  }
  // A stalled drop: its life up to the last mass lost, against the references to there.
  out.measured = out.stalled_at > 0.0 ? last_loss : time;
  out.mean_angle_deg = angle_sum / out.samples;
  out.mean_line_deg = line_sum / out.samples;
  // Start and end: the means over the first and last tenth of the samples.
  const std::size_t tenth = std::max<std::size_t>(1, angles.size() / 10);
  auto mean_of = [](const std::vector<double>& v, std::size_t from, std::size_t to) {
    return std::accumulate(v.begin() + from, v.begin() + to, 0.0) / (to - from);
  };
  out.first_angle_deg = mean_of(angles, 0, tenth);
  out.last_angle_deg = mean_of(angles, angles.size() - tenth, angles.size());
  out.first_line_deg = mean_of(lines, 0, tenth);
  out.last_line_deg = mean_of(lines, lines.size() - tenth, lines.size());
  out.first_footprint = mean_of(footprints, 0, tenth);
  out.last_footprint = mean_of(footprints, footprints.size() - tenth, footprints.size());
  const double mean_theta = out.mean_angle_deg * std::numbers::pi / 180.0;
  out.closed_form = reference::constant_angle_time(
      start / rho, mass / rho, mean_theta, cap_total(1.0, mean_theta, hu_larson), rho, unit);
  std::cout << "vapour-sim cap-life volume=" << volume << " theta_e=" << theta_e_deg
            << " r0_dx=" << r0_over_dx << " S=" << time_scale << " removal=" << removal_fraction
            << " settle=" << settle_capillary_times << " particles=" << settled_count
            << " measured=" << out.measured << " ref_cap=" << out.reference_cap
            << " ref_line=" << out.reference_line << " closed=" << out.closed_form
            << " ratio_cap=" << out.measured / out.reference_cap
            << " ratio_line=" << out.measured / out.reference_line
            << " ratio_popov=" << out.measured / out.reference_popov
            << " ratio_closed=" << out.measured / out.closed_form
            << " mean_angle=" << out.mean_angle_deg << " first_angle=" << out.first_angle_deg
            << " last_angle=" << out.last_angle_deg << " mean_line=" << out.mean_line_deg
            << " first_line=" << out.first_line_deg << " last_line=" << out.last_line_deg
            << " first_footprint=" << out.first_footprint
            << " last_footprint=" << out.last_footprint << " samples=" << out.samples
            << " steps=" << sim.steps() << " stalled_at=" << out.stalled_at << "\n";
  return out;
}

// The sweep's 0.5 uL row at 90 deg and R0/dx 5, cheaper: S = 4e4 (S t_c / t_life = 0.1) and
// five capillary times to settle; about 12000 steps of 515 particles.
TEST(DiffusionEvaporation, APhysicalCapsLifeFollowsHuAndLarson) {
  const CapLife life = cap_life(0.5e-9, 90.0, 5.0, 4.0e4, 0.5, 5.0);
  EXPECT_EQ(life.stalled_at, 0.0) << "stopped evaporating";
  EXPECT_NEAR(life.measured / life.reference_cap, 1.0, 0.15);  // the 15 %
  EXPECT_NEAR(life.measured / life.closed_form, 1.0, 0.15);
}

// A thin cap: the sweep's 0.5 uL row at 45 deg and R0/dx 5, cheaper as above. Three to four
// particles thick at its top when settled and one or two towards its end, it stopped evaporating
// with 22 % of its mass left until its particles' own cells were made liquid where the colour
// reaches 1/2 nowhere near them (docs/model.md 5b, thin patches).
TEST(DiffusionEvaporation, AThinPhysicalCapEvaporatesToTheEndAtHuAndLarsonsRate) {
  const CapLife life = cap_life(0.5e-9, 45.0, 5.0, 4.0e4, 0.5, 5.0);
  EXPECT_EQ(life.stalled_at, 0.0) << "stopped evaporating";
  EXPECT_NEAR(life.measured / life.reference_cap, 1.0, 0.15);  // the 15 %
  EXPECT_NEAR(life.measured / life.closed_form, 1.0, 0.15);
}

// scripts/validate-hu-larson.sh: CAP_LIFE_CASES="volume,theta_e,R0/dx,S[,removal[,settle]];..."
// (m^3, deg, -, -, model.evaporation_removal_fraction: 0.5 when not given, capillary times to
// settle: 10 when not given), one "vapour-sim cap-life" line per case.
TEST(DiffusionEvaporation, DISABLED_CapLifeSweep) {
  const char* cases = std::getenv("CAP_LIFE_CASES");
  ASSERT_NE(cases, nullptr) << "set CAP_LIFE_CASES";
  std::stringstream list(cases);
  std::string item;
  while (std::getline(list, item, ';')) {
    double volume = 0, theta = 0, resolution = 0, time_scale = 0, removal = 0.5, settle = 10;
    ASSERT_GE(std::sscanf(item.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &volume, &theta, &resolution,
                          &time_scale, &removal, &settle),
              4)
        << item;
    cap_life(volume, theta, resolution, time_scale, removal, settle);
  }
}

// Confinement: the rate of a drop seeded into the corner where a groove's floor meets its wall
// (meshes/grooved_plate.obj: the groove at x = 3 mm, 1 mm wide and 0.3 mm deep, vertical
// walls), against the same lattice sphere cut in half by the flat part of the plate (x = -12
// mm), each at its first step (the shape as seeded, a quarter and a half ball; Young's angle 90
// deg on both faces, so both are the equilibrium cap). Rate at equal volume: the flux of similar
// shapes grows as V^(1/3). Two no-flux planes at right angles mirror a quarter ball into a whole
// one, one plane a half ball: the vapour sees a ball of 4 V and of 2 V, and the drop's share of
// their 4 pi R flux is a quarter and a half, so at equal volume the corner's rate is
// (1/4) 4^(1/3) / ((1/2) 2^(1/3)) = 2^(1/3) / 2 = 0.630 of the plate's where its walls are
// much larger than the drop: the corner takes away half of the air the plate leaves it. The
// groove's walls are only 0.3 mm tall and its far wall 1 mm away, so the ratio lies between
// that and 1, nearer 0.63 for a drop small against the walls.
struct SeededRate {
  double rate = 0.0;  // kg/s
  double mass = 0.0;  // kg
  std::size_t particles = 0;
};

// A number as the scene reads it back bit for bit (std::to_string keeps 6 decimals: 1e-6 m).
std::string exact(double x) {
  std::ostringstream out;
  out << std::setprecision(17) << x;
  return out.str();
}

// The lattice sphere of `radius` around `centre`, less its sites below `floor` (z) and, where
// `wall` is finite, those at x below it, in the plate's scene.
SeededRate seeded_rate(const Vec3& centre, double radius, double spacing, double floor,
                       double wall) {
  const std::string yaml =
      "name: confined\nthreads: 1\ntime: { end: 1, output_interval: 1 }\n"
      "domain: { min: [-0.016, -0.011, -0.005], max: [0.016, 0.011, 0.01] }\n"
      "fluid: { particle_spacing: " +
      exact(spacing) +
      ", gravity: [0, 0, 0], wall_pressure: consistent }\n"
      "model: { tension_form: physical, evaporation_temperature: 100, evaporation_form: "
      "diffusion }\n"
      "air: { temperature: 25, relative_humidity: 0.5 }\n"
      "drops: [ { radius: " +
      exact(radius) + ", position: [" + exact(centre.x()) + ", " + exact(centre.y()) + ", " +
      exact(centre.z()) +
      "], temperature: 25 } ]\n"
      "surfaces: [ { mesh: " +
      std::string(DROPLET_SOURCE_DIR) +
      "/meshes/grooved_plate.obj, units: mm, temperature: 25, contact_angle_deg: 90 } ]\n";
  BuiltScene built = build_scene(scenes::parse_scene(yaml, "confined.yaml"));
  // The seeding keeps the sites behind an open sheet (and warns): cut them here.
  Particles cut = built.simulation->particles();
  std::vector<std::uint8_t> behind(cut.size(), 0);
  for (std::size_t i = 0; i < cut.size(); ++i)
    behind[i] = cut.position[i].z() < floor || cut.position[i].x() < wall;
  cut.erase_if(behind);
  Simulation sim(built.simulation->model(), collision::make_fcl_backend(built.surfaces),
                 std::move(cut), 2.0 * radius, 1);
  SeededRate out;
  out.mass = liquid_mass(sim.particles());
  out.particles = sim.particles().size();
  sim.step();
  out.rate = sim.evaporation_rate();
  return out;
}

// The corner's rate over the plate's at equal volume, for a drop of `radius` at R/`per_radius`.
double corner_ratio(double radius, int per_radius) {
  const double dx = radius / per_radius, off = 0.5001 * dx;  // the lattice's first layer at dx/2
  const double none = -std::numeric_limits<double>::infinity();
  const SeededRate corner =
      seeded_rate(Vec3(2.5e-3 + off, 0, -0.3e-3 + off), radius, dx, -0.3e-3, 2.5e-3);
  const SeededRate flat = seeded_rate(Vec3(-12e-3, 0, off), radius, dx, 0.0, none);
  const double ratio =
      corner.rate / flat.rate * std::cbrt(flat.mass / corner.mass);  // at equal volume
  std::cout << "vapour-sim confined radius=" << radius << " per_radius=" << per_radius
            << " corner_particles=" << corner.particles << " flat_particles=" << flat.particles
            << " corner_rate=" << corner.rate << " flat_rate=" << flat.rate << " ratio=" << ratio
            << " images=" << std::cbrt(2.0) / 2.0 << "\n";
  return ratio;
}

TEST(DiffusionEvaporation, ADropInAGroovesCornerEvaporatesMoreSlowly) {
  const double ratio = corner_ratio(0.1e-3, 5);
  EXPECT_LT(ratio, 1.0);
  EXPECT_GT(ratio, std::cbrt(2.0) / 2.0 * 0.95);
}

// scripts/validate-hu-larson.sh: CONFINED_CASES="radius,per_radius;..." (m, -).
TEST(DiffusionEvaporation, DISABLED_ConfinedSweep) {
  const char* cases = std::getenv("CONFINED_CASES");
  ASSERT_NE(cases, nullptr) << "set CONFINED_CASES";
  std::stringstream list(cases);
  std::string item;
  while (std::getline(list, item, ';')) {
    double radius = 0;
    int per_radius = 0;
    ASSERT_EQ(std::sscanf(item.c_str(), "%lf,%d", &radius, &per_radius), 2) << item;
    corner_ratio(radius, per_radius);
  }
}

TEST(DiffusionEvaporation, PhysicalHeatNeedsTheDiffusionForm) {
  const std::string yaml = "model: { heat_form: physical }\n";
  try {
    scenes::parse_scene(yaml, "bad.yaml");
    FAIL() << "accepted heat_form: physical with evaporation_form: threshold";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("evaporation_form: diffusion"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace droplet
