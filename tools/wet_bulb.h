// Wet-bulb temperatures of water in air at 1 atm, four forms of the psychrometric relation, so
// that a simulated drop's surface temperature (model.heat_form: physical, docs/model.md §5c)
// can be held against the one that describes it and the others told apart from it
// (scripts/validate-wet-bulb.sh, docs/validation.md "Evaporative cooling"). Temperatures in
// degC, relative humidity H in 0..1, the properties of engine/vapour_properties.h (Buck's
// p_sat, Pruppacher & Klett's D, Rogers & Yau's L, Incropera's k_air) wherever a form has them.
#pragma once

namespace droplet::wet_bulb {

constexpr double kStandardPressure = 101325.0;  // Pa
constexpr double kDryAirHeat = 1005.0;          // J/(kg K), c_p of dry air near 300 K
constexpr double kVapourHeat = 1860.0;          // J/(kg K), c_p of water vapour
constexpr double kMassRatio = 0.62198;          // M_water / M_dry air

// Still air, heat and vapour both diffusion-limited in one geometry (the shape factor, e.g.
// 4 pi R ln 2 for a ball on a plate, cancels): k_air(T_a) (T_a - T) = L(T) D(T_a) (c_sat(T) -
// H c_sat(T_a)). This is how the engine's physical heat takes heat from still air
// (air.heat_transfer: 0); reference::still_air_wet_bulb.
double still_air(double air_temperature, double relative_humidity);

// The adiabatic saturation temperature ("thermodynamic wet bulb"): air brought to saturation
// by evaporating water into it at constant pressure, (c_pd + w c_pv)(T_a - T) = L(T) (w_s(T) -
// w), w = 0.622 e / (p - e) the mixing ratio (e = H p_sat(T_a)), w_s its value at saturation
// at T. What a well-ventilated wet bulb reads for water in air (Lewis number near 1).
double adiabatic_saturation(double air_temperature, double relative_humidity,
                            double pressure = kStandardPressure);

// A ventilated (Assmann) psychrometer: e = p_sat(T) - A p (T_a - T), A = 6.53e-4 (1 + 9.44e-4
// T) 1/K (WMO-No. 8, Guide to Meteorological Instruments, 2008, Annex 4.B).
double ventilated_psychrometer(double air_temperature, double relative_humidity,
                               double pressure = kStandardPressure);

// Stull (2011, J. Appl. Meteor. Climatol. 50:2267), eq. 1: a fit to the psychrometric chart at
// 101.325 kPa, for RH 5-99 % and -20..50 degC, within -1 to +0.65 K of it.
double stull(double air_temperature, double relative_humidity);

}  // namespace droplet::wet_bulb
