#include "tools/young_laplace.h"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace droplet::young_laplace {

namespace {

// State along the profile: x, z, V (m, m, m^3); derivatives with respect to phi.
using State = std::array<double, 3>;

State slope(double phi, const State& y, double b, double inverse_lc2) {
  const double curvature = 2.0 / b + y[1] * inverse_lc2 - std::sin(phi) / y[0];  // dphi/ds
  const double dx = std::cos(phi) / curvature;
  const double dz = std::sin(phi) / curvature;
  return {dx, dz, std::numbers::pi * y[0] * y[0] * dz};
}

State add(const State& y, const State& k, double h) {
  return {y[0] + h * k[0], y[1] + h * k[1], y[2] + h * k[2]};
}

void require(bool ok, const std::string& field, const std::string& expected, double value) {
  if (!ok)
    throw std::invalid_argument(field + " = " + std::to_string(value) + ": expected " + expected);
}

}  // namespace

Drop integrate(double apex_radius, double contact_angle, double capillary_length, int steps) {
  const double b = apex_radius;
  const double inverse_lc2 =
      std::isfinite(capillary_length) ? 1.0 / (capillary_length * capillary_length) : 0.0;
  // Start just off the apex on the sphere of radius b (volume of that cap included).
  const double phi0 = std::min(1e-4, 0.01 * contact_angle);
  State y{b * std::sin(phi0), b * (1.0 - std::cos(phi0)), 0.0};
  y[2] = std::numbers::pi * y[1] * y[1] * (3.0 * b - y[1]) / 3.0;
  Drop d;
  d.apex_radius = b;
  d.capillary_length = capillary_length;
  d.profile.reserve(static_cast<std::size_t>(steps) + 2);
  d.profile.push_back({0.0, 0.0});
  d.profile.push_back({y[0], y[1]});
  const double h = (contact_angle - phi0) / steps;
  for (int i = 0; i < steps; ++i) {
    const double phi = phi0 + i * h;
    const State k1 = slope(phi, y, b, inverse_lc2);
    const State k2 = slope(phi + 0.5 * h, add(y, k1, 0.5 * h), b, inverse_lc2);
    const State k3 = slope(phi + 0.5 * h, add(y, k2, 0.5 * h), b, inverse_lc2);
    const State k4 = slope(phi + h, add(y, k3, h), b, inverse_lc2);
    for (int c = 0; c < 3; ++c) y[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
    d.profile.push_back({y[0], y[1]});
  }
  d.base_radius = y[0];
  d.height = y[1];
  d.volume = y[2];
  return d;
}

Drop solve(const DropSpec& spec, int steps) {
  require(spec.volume > 0.0 && std::isfinite(spec.volume), "volume", "> 0 (m^3)", spec.volume);
  require(spec.contact_angle_deg > 0.0 && spec.contact_angle_deg < 180.0, "angle",
          "in (0, 180) degrees", spec.contact_angle_deg);
  require(spec.surface_tension > 0.0 && std::isfinite(spec.surface_tension), "gamma", "> 0 (N/m)",
          spec.surface_tension);
  require(spec.density > 0.0 && std::isfinite(spec.density), "rho", "> 0 (kg/m^3)", spec.density);
  require(spec.gravity >= 0.0 && std::isfinite(spec.gravity), "g", ">= 0 (m/s^2)", spec.gravity);
  require(steps >= 10, "steps", ">= 10", steps);
  const double theta = spec.contact_angle_deg * std::numbers::pi / 180.0;
  const double lc = spec.gravity > 0.0
                        ? std::sqrt(spec.surface_tension / (spec.density * spec.gravity))
                        : std::numeric_limits<double>::infinity();
  // The spherical cap of this volume brackets nothing by itself (gravity widens the apex), so
  // bisect log b over a wide range around it: V(b) grows monotonically from the cap of radius
  // b (b small against l_c) to a puddle as wide as b.
  const double c = std::cos(theta);
  const double cap_radius =
      std::cbrt(3.0 * spec.volume / (std::numbers::pi * (2.0 - 3.0 * c + c * c * c)));
  double lo = std::log(1e-3 * cap_radius), hi = std::log(1e6 * cap_radius);
  Drop best;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    best = integrate(std::exp(mid), theta, lc, steps);
    (best.volume < spec.volume ? lo : hi) = mid;
  }
  best = integrate(std::exp(0.5 * (lo + hi)), theta, lc, steps);
  const double r0 = std::cbrt(3.0 * spec.volume / (4.0 * std::numbers::pi));
  best.bond = spec.density * spec.gravity * r0 * r0 / spec.surface_tension;
  return best;
}

}  // namespace droplet::young_laplace
