// The mode-2 oscillation of a free drop with model.tension_form: physical, measured against
// Rayleigh's f = (1/2 pi) sqrt(8 gamma / (rho R^3)) (docs/validation.md). Not part of the
// simulator: scripts/validate-physical-rayleigh.sh and tests/test_physical_tension.cpp run it.
//
// A sphere of water (no gravity, no solid) is seeded on the lattice and given the potential
// flow of the l = 2 mode, v = A (-x, -y, 2z) about its centre, with A = amplitude omega_R / 2
// (omega_R = 2 pi f), so that its poles first move out by about `amplitude` R. Each step the
// deformation D(t) = <z^2> - (<x^2> + <y^2>)/2 about the centroid is taken; its zero crossings
// (linearly interpolated) after the start give the half periods.
#pragma once

#include <cstddef>

namespace droplet::rayleigh {

struct DropSpec {
  double radius_over_spacing = 6.0;  // R / dx, > 0
  double radius = 1e-3;              // m
  double surface_tension = 0.072;    // N/m
  double amplitude = 0.05;           // first excursion of the poles, in R
  double end_time = 0.03;            // s, simulated
  int threads = 1;
};

struct Oscillation {
  std::size_t particles = 0;
  std::size_t crossings = 0;           // zero crossings of D seen
  double frequency = 0.0;              // Hz, from the first to the last crossing (nan: < 2)
  double rayleigh_frequency = 0.0;     // Hz, of R from the particles' volume N dx^3
  double second_half_amplitude = 0.0;  // m^2, largest |D| between the 1st and 2nd crossings
  double last_half_amplitude = 0.0;    // m^2, largest |D| before the last crossing
};

Oscillation run(const DropSpec& spec);

}  // namespace droplet::rayleigh
