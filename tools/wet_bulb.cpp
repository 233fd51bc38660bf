#include "tools/wet_bulb.h"

#include <cmath>
#include <functional>

#include "engine/evaporation_reference.h"
#include "engine/vapour_properties.h"

namespace droplet::wet_bulb {

namespace {

// The root of a balance that is positive below it and negative above, between T_a - 60 and
// T_a (every form here: the air's heat in falls with T, the latent heat out rises).
double bisect(double air_temperature, const std::function<double(double)>& balance) {
  double lo = air_temperature - 60.0, hi = air_temperature;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (balance(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double mixing_ratio(double vapour_pressure, double pressure) {
  return kMassRatio * vapour_pressure / (pressure - vapour_pressure);
}

}  // namespace

double still_air(double air_temperature, double relative_humidity) {
  return reference::still_air_wet_bulb(air_temperature, relative_humidity);
}

double adiabatic_saturation(double air_temperature, double relative_humidity, double pressure) {
  const double w =
      mixing_ratio(relative_humidity * water::saturation_pressure(air_temperature), pressure);
  return bisect(air_temperature, [&](double t) {
    const double ws = mixing_ratio(water::saturation_pressure(t), pressure);
    return (kDryAirHeat + w * kVapourHeat) * (air_temperature - t) -
           water::latent_heat(t) * (ws - w);
  });
}

double ventilated_psychrometer(double air_temperature, double relative_humidity, double pressure) {
  const double e = relative_humidity * water::saturation_pressure(air_temperature);
  return bisect(air_temperature, [&](double t) {
    const double a = 6.53e-4 * (1.0 + 9.44e-4 * t);
    return a * pressure * (air_temperature - t) - (water::saturation_pressure(t) - e);
  });
}

double stull(double air_temperature, double relative_humidity) {
  const double t = air_temperature, rh = 100.0 * relative_humidity;
  return t * std::atan(0.151977 * std::sqrt(rh + 8.313659)) + std::atan(t + rh) -
         std::atan(rh - 1.676331) + 0.00391838 * std::pow(rh, 1.5) * std::atan(0.023101 * rh) -
         4.686035;
}

}  // namespace droplet::wet_bulb
