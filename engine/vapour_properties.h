// Properties of water, its vapour and air at 1 atm that evaporation by diffusion needs
// (docs/model.md, section 5b), each a published fit, temperatures in degC.
#pragma once

#include <cmath>

namespace droplet::water {

constexpr double kMolarMass = 0.018015;       // kg/mol, H2O
constexpr double kGasConstant = 8.314462618;  // J/(mol K)
constexpr double kZeroCelsius = 273.15;       // K
// Liquid water at 300 K (Incropera & DeWitt, Fundamentals of Heat and Mass Transfer, 6th ed.,
// Table A.6): specific heat and thermal conductivity, held constant; from 275 to 325 K the
// table's values differ from them by less than 1 % and 7 %.
constexpr double kSpecificHeat = 4179.0;        // J/(kg K)
constexpr double kThermalConductivity = 0.613;  // W/(m K)

// Pa, saturation vapour pressure over liquid water: Buck (1981, J. Appl. Meteor. 20:1527),
// with the constants of Buck's 1996 revision (the "Arden Buck equation"); 3169 Pa at 25 degC.
inline double saturation_pressure(double t_c) {
  return 611.21 * std::exp((18.678 - t_c / 234.5) * (t_c / (257.14 + t_c)));
}

// kg/m^3, vapour density at saturation, the ideal gas: p_sat M / (R T).
inline double saturation_concentration(double t_c) {
  return saturation_pressure(t_c) * kMolarMass / (kGasConstant * (t_c + kZeroCelsius));
}

// m^2/s, diffusivity of water vapour in air at 1013.25 hPa: Pruppacher & Klett (1997,
// Microphysics of Clouds and Precipitation, eq. 13.3), D = 0.211 (T / T0)^1.94 cm^2/s;
// 2.50e-5 at 25 degC.
inline double vapour_diffusivity(double t_c) {
  return 0.211e-4 * std::pow((t_c + kZeroCelsius) / kZeroCelsius, 1.94);
}

// J/kg, latent heat of vaporisation: the linear fit 2.501e6 - 2370 T of Rogers & Yau (1989,
// A Short Course in Cloud Physics, after their Table 2.1).
inline double latent_heat(double t_c) { return 2.501e6 - 2370.0 * t_c; }

// W/(m K), thermal conductivity of dry air at 1 atm: linear through Incropera & DeWitt's
// Table A.4 values at 250, 300 and 350 K (22.3, 26.3, 30.0 mW/(m K); the fit is within 1 % of
// them).
inline double air_conductivity(double t_c) {
  return 0.0263 + 7.7e-5 * (t_c + kZeroCelsius - 300.0);
}

}  // namespace droplet::water
