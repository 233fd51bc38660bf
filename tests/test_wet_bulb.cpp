// tools/wet_bulb.h: each form of the psychrometric relation balances at its root, saturated air
// gives the air's temperature, Stull's fit reproduces his worked example and lies within its
// stated error of the adiabatic saturation temperature, the psychrometer reads near that, and
// still air (Lewis number below 1) stands colder than both.
#include <gtest/gtest.h>

#include "engine/vapour_properties.h"
#include "tools/wet_bulb.h"

namespace droplet {
namespace {

namespace wb = wet_bulb;

double mixing_ratio(double e) { return wb::kMassRatio * e / (wb::kStandardPressure - e); }

TEST(WetBulb, EachFormBalancesAtItsRoot) {
  for (double air : {20.0, 35.0}) {
    const double h = 0.5, e = h * water::saturation_pressure(air);
    // Adiabatic saturation: sensible heat of the moist air = latent heat of what it takes up.
    const double ta = wb::adiabatic_saturation(air, h);
    const double w = mixing_ratio(e), ws = mixing_ratio(water::saturation_pressure(ta));
    EXPECT_NEAR(
        (wb::kDryAirHeat + w * wb::kVapourHeat) * (air - ta) / (water::latent_heat(ta) * (ws - w)),
        1.0, 1e-9)
        << air;
    // Psychrometer: the vapour pressure it reads is the air's.
    const double tp = wb::ventilated_psychrometer(air, h);
    EXPECT_NEAR(water::saturation_pressure(tp) -
                    6.53e-4 * (1.0 + 9.44e-4 * tp) * wb::kStandardPressure * (air - tp),
                e, 1e-9 * e)
        << air;
    // Still air: the conducted heat = the latent heat of the diffusing vapour.
    const double ts = wb::still_air(air, h);
    EXPECT_NEAR(
        water::air_conductivity(air) * (air - ts) /
            (water::latent_heat(ts) * water::vapour_diffusivity(air) *
             (water::saturation_concentration(ts) - h * water::saturation_concentration(air))),
        1.0, 1e-9)
        << air;
  }
}

TEST(WetBulb, SaturatedAirGivesTheAirsTemperature) {
  for (double air : {10.0, 35.0}) {
    EXPECT_NEAR(wb::still_air(air, 1.0), air, 1e-9);
    EXPECT_NEAR(wb::adiabatic_saturation(air, 1.0), air, 1e-9);
    EXPECT_NEAR(wb::ventilated_psychrometer(air, 1.0), air, 1e-9);
  }
}

TEST(WetBulb, StullsFitGivesHisExampleAndLiesWithinItsErrorOfAdiabaticSaturation) {
  // Stull (2011), the worked example after eq. 1: T = 20 degC, RH = 50 % -> 13.7 degC.
  EXPECT_NEAR(wb::stull(20.0, 0.5), 13.7, 0.05);
  // His fit is within -1 K to +0.65 K of the chart (the adiabatic saturation temperature at
  // 101.325 kPa) over his range.
  for (double air : {20.0, 35.0})
    for (double h : {0.3, 0.5, 0.8}) {
      const double error = wb::stull(air, h) - wb::adiabatic_saturation(air, h);
      EXPECT_GT(error, -1.0) << air << " " << h;
      EXPECT_LT(error, 0.65) << air << " " << h;
    }
}

TEST(WetBulb, PsychrometerReadsNearAdiabaticSaturationAndStillAirIsColder) {
  for (double air : {20.0, 35.0}) {
    const double h = 0.5;
    const double ta = wb::adiabatic_saturation(air, h), tp = wb::ventilated_psychrometer(air, h);
    const double ts = wb::still_air(air, h);
    // The psychrometer's A = 6.53e-4 (1 + 9.44e-4 T) against c_p / (0.622 L) = 6.6e-4 of
    // adiabatic saturation: the depressions (about 6 and 9 K) differ by about 2 %.
    EXPECT_NEAR(tp, ta, 0.02 * (air - ta)) << air;
    // Still air takes heat in by conduction against vapour out by diffusion: the ratio k/D =
    // rho c_p Le with Le = k / (rho c_p D) = 0.87-0.90 (20-35 degC), below the rho c_p of
    // adiabatic saturation (Le = 1), so less heat per kilogram evaporated reaches the drop and it
    // stands colder.
    EXPECT_LT(ts, ta) << air;
  }
}

}  // namespace
}  // namespace droplet
