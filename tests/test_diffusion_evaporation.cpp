// Evaporation by vapour diffusion in the whole step (engine/diffusion_evaporation.h): a freshly
// seeded drop's rate against the exact sphere on a plane, the liquid's mass against the
// integrated flux, and the still-air wet bulb of the physical heat. One spacing (R/5) and a
// few hundred steps, so that the suite stays fast; the settled caps against Hu & Larson and
// Popov at three spacings are in scripts/validate-vapour.sh (docs/validation.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <numeric>
#include <sstream>
#include <string>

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

// A 1 mm drop resting on a level plate, everything at 25 degC, evaporating by diffusion.
std::string diffusion_scene(double time_scale, const std::string& heat_form, double end_time) {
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
         std::to_string(kAir) + ", relative_humidity: " + std::to_string(kHumidity) +
         " }\n"
         "drops:\n"
         "  - { radius: " +
         std::to_string(kRadius) + ", position: [0, 0, " + std::to_string(lift) +
         "], temperature: " + std::to_string(kAir) +
         " }\n"
         "surfaces:\n"
         "  - { slope_deg: 0, length: 0.03, width: 0.03, temperature: " +
         std::to_string(kAir) + " }\n";
}

BuiltScene build(double time_scale, const std::string& heat_form, double end_time) {
  return build_scene(
      scenes::parse_scene(diffusion_scene(time_scale, heat_form, end_time), "evaporating.yaml"));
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

TEST(DiffusionEvaporation, PhysicalHeatSettlesAtTheStillAirWetBulb) {
  // Insulating plate (conductance 0), still air: the drop cools until the heat the air conducts
  // in pays for the latent heat, whatever the shape (heat and vapour share one geometry).
  // Thermal time m c / (4 pi R ln 2 k_air) ~ 100 s; S = 5e4 over 250 steps (about 0.01 s) is
  // some 500 s, five of them; the drop loses about a fifth of its mass meanwhile.
  BuiltScene built = build(5.0e4, "physical", 1.0);
  Simulation& sim = *built.simulation;
  for (int s = 0; s < 250; ++s) sim.step();
  const Particles& p = sim.particles();
  double surface = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.vapour_flux[i] > 0.0) surface += p.temperature[i], ++count;
  }
  ASSERT_GT(count, 0);
  surface /= count;
  std::cout << "vapour-sim wet-bulb surface=" << surface
            << " still_air=" << reference::still_air_wet_bulb(kAir, kHumidity)
            << " physical_time=" << sim.physical_time() << " mass_left=" << liquid_mass(p) << "\n";
  // 1 K, the tolerance.
  EXPECT_NEAR(surface, reference::still_air_wet_bulb(kAir, kHumidity), 1.0)
      << "after " << sim.physical_time() << " s of physical time";
  EXPECT_GT(sim.physical_heat_total().latent, 0.0);
  EXPECT_GT(sim.physical_heat_total().from_air, 0.0);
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
