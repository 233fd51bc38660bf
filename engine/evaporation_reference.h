// Published results for diffusion-limited evaporation that the vapour field is checked
// against (tests/test_vapour_field.cpp, tests/test_evaporation.cpp, docs/validation.md). All
// in units of D (c_s - c_inf) = 1: multiply by D (c_sat(T_s) - H c_sat(T_air)) for kg/s or
// kg/(m^2 s).
#pragma once

namespace droplet::reference {

// Total flux from a sphere of radius r in free space: 4 pi r.
double sphere_flux(double radius);

// Popov (2005, Phys. Rev. E 71:036313) for a spherical cap of contact radius a and
// contact angle theta (radians, 0 < theta < pi) on a plane the vapour does not enter:
//     pi a f(theta),  f = sin(theta) / (1 + cos(theta))
//                       + 4 int_0^inf (1 + cosh(2 theta t)) / sinh(2 pi t) tanh((pi - theta) t) dt
double popov_cap_flux(double contact_radius, double theta);

// Hu & Larson (2002, J. Phys. Chem. B 106:1334), their fit to the same total for
// theta up to pi/2: pi a (0.27 theta^2 + 1.30).
double hu_larson_cap_flux(double contact_radius, double theta);

// Popov's local flux at distance r < a from the axis on the cap's surface, for
// theta <= pi/2 (where r goes once from 0 to a along the surface):
//     J(r) = (1/a) [ sin(theta)/2 + sqrt(2) (cosh(alpha) + cos(theta))^(3/2)
//                    int_0^inf cosh(theta t)/cosh(pi t) tanh((pi - theta) t)
//                              P_{-1/2+it}(cosh(alpha)) t dt ]
// with r = a sinh(alpha) / (cosh(alpha) + cos(theta)) (toroidal coordinates) and the conical
// function P by Mehler's integral. J = 1/a everywhere at theta = pi/2 (a hemisphere).
double popov_local_flux(double r, double contact_radius, double theta);

// Deegan et al. (1997)'s exponent of J ~ (1 - r^2/a^2)^(-lambda): (pi - 2 theta) / (2 pi - 2
// theta).
double deegan_exponent(double theta);

// The conical function P_{-1/2 + i t}(cosh(alpha)) by Mehler's integral
// (sqrt(2)/pi) int_0^alpha cos(t s) / sqrt(cosh(alpha) - cosh(s)) ds.
double conical_function(double t, double alpha);

// Volume of a spherical cap of contact radius a and angle theta: pi a^3 (2 + cos)(1 - cos)^2 /
// (3 sin^3).
double cap_volume(double contact_radius, double theta);
// The contact radius of a cap of this volume and angle.
double cap_contact_radius(double volume, double theta);

// Seconds a cap of liquid of `density` (kg/m^3) takes to shrink from volume `volume_from` to
// `volume_to` (m^3) at a constant contact angle theta (the constant-angle mode of Picknett &
// Bexon 1977 and Hu & Larson 2002), when a cap of contact radius a loses pi a f(theta) D dc:
// `unit_flux` is that total for a = 1 (popov_cap_flux(1, theta) or hu_larson_cap_flux(1,
// theta)), `diffusivity_times_dc` D (c_s - c_inf) in kg/(m s). With a = (V / cap_volume(1,
// theta))^(1/3), rho dV/dt = -unit_flux a D dc makes V^(2/3) fall linearly:
//     t = 3 rho cap_volume(1, theta)^(1/3) (volume_from^(2/3) - volume_to^(2/3))
//         / (2 unit_flux D dc)
double constant_angle_time(double volume_from, double volume_to, double theta, double unit_flux,
                           double density, double diffusivity_times_dc);

// The surface temperature (degC) at which still air brings in by conduction what evaporation
// takes out as latent heat (the psychrometric relation for a drop in still air, where heat and
// vapour share one geometry, so their shape factors cancel):
//     k_air(T_a) (T_a - T_s) = L(T_s) D(T_a) (c_sat(T_s) - H c_sat(T_a))
// Properties at the air temperature, as engine/vapour_properties.h and the engine use them.
double still_air_wet_bulb(double air_temperature, double relative_humidity);

}  // namespace droplet::reference
