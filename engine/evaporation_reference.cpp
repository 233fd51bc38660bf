#include "engine/evaporation_reference.h"

#include <cmath>
#include <functional>
#include <numbers>

#include "engine/vapour_properties.h"

namespace droplet::reference {

namespace {

constexpr double kPi = std::numbers::pi;

// Composite Simpson over [a, b] with an even number of intervals.
double simpson(const std::function<double(double)>& f, double a, double b, int intervals) {
  if (intervals % 2) ++intervals;
  const double h = (b - a) / intervals;
  double sum = f(a) + f(b);
  for (int i = 1; i < intervals; ++i) sum += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return sum * h / 3.0;
}

// Where the integrands of Popov's formulas have fallen below 1e-16 of their start: they decay
// as exp(-2 (pi - theta) t) and exp(-(pi - theta) t).
double popov_cutoff(double theta, double rate) { return 37.0 / (rate * (kPi - theta)); }

}  // namespace

double sphere_flux(double radius) { return 4.0 * kPi * radius; }

double popov_cap_flux(double contact_radius, double theta) {
  auto integrand = [theta](double t) {
    if (t == 0.0) return (kPi - theta) / kPi;  // the limit: 2 / (2 pi t) * (pi - theta) t
    // (1 + cosh(2 theta t)) / sinh(2 pi t) in exponentials that cannot overflow: near
    // theta = pi the cutoff reaches t ~ 1000, where cosh and sinh alone are both infinite.
    const double ratio = (2.0 * std::exp(-2.0 * kPi * t) + std::exp(2.0 * (theta - kPi) * t) +
                          std::exp(-2.0 * (theta + kPi) * t)) /
                         -std::expm1(-4.0 * kPi * t);
    return ratio * std::tanh((kPi - theta) * t);
  };
  const double f = std::sin(theta) / (1.0 + std::cos(theta)) +
                   4.0 * simpson(integrand, 0.0, popov_cutoff(theta, 2.0), 20000);
  return kPi * contact_radius * f;
}

double hu_larson_cap_flux(double contact_radius, double theta) {
  return kPi * contact_radius * (0.27 * theta * theta + 1.30);
}

double conical_function(double t, double alpha) {
  if (alpha == 0.0) return 1.0;
  // s = alpha (1 - u^2) takes the 1/sqrt singularity at s = alpha away:
  // ds = -2 alpha u du and cosh(alpha) - cosh(s) ~ sinh(alpha) alpha u^2 near u = 0.
  auto integrand = [t, alpha](double u) {
    if (u == 0.0) return 2.0 * alpha / std::sqrt(std::sinh(alpha) * alpha) * std::cos(t * alpha);
    const double s = alpha * (1.0 - u * u);
    // cosh(alpha) - cosh(s) as a product, without the cancellation of the difference
    const double gap = 2.0 * std::sinh(0.5 * (alpha + s)) * std::sinh(0.5 * alpha * u * u);
    return 2.0 * alpha * u * std::cos(t * s) / std::sqrt(gap);
  };
  return std::numbers::sqrt2 / kPi * simpson(integrand, 0.0, 1.0, 400);
}

double popov_local_flux(double r, double contact_radius, double theta) {
  const double a = contact_radius;
  // r / a = sinh(alpha) / (cosh(alpha) + cos(theta)): solve for alpha by bisection (r grows
  // with alpha for theta <= pi/2).
  const double target = r / a;
  double lo = 0.0, hi = 1.0;
  auto radius_at = [theta](double alpha) {
    return std::sinh(alpha) / (std::cosh(alpha) + std::cos(theta));
  };
  while (radius_at(hi) < target) hi *= 2.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (radius_at(mid) < target ? lo : hi) = mid;
  }
  const double alpha = 0.5 * (lo + hi);
  auto integrand = [theta, alpha](double t) {
    return std::cosh(theta * t) / std::cosh(kPi * t) * std::tanh((kPi - theta) * t) *
           conical_function(t, alpha) * t;
  };
  const double integral = simpson(integrand, 0.0, popov_cutoff(theta, 1.0), 600);
  return (0.5 * std::sin(theta) +
          std::numbers::sqrt2 * std::pow(std::cosh(alpha) + std::cos(theta), 1.5) * integral) /
         a;
}

double deegan_exponent(double theta) { return (kPi - 2.0 * theta) / (2.0 * kPi - 2.0 * theta); }

double cap_volume(double contact_radius, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return kPi * std::pow(contact_radius, 3) * (2.0 + c) * (1.0 - c) * (1.0 - c) / (3.0 * s * s * s);
}

double cap_contact_radius(double volume, double theta) {
  return std::cbrt(volume / cap_volume(1.0, theta));
}

double constant_angle_time(double volume_from, double volume_to, double theta, double unit_flux,
                           double density, double diffusivity_times_dc) {
  return 3.0 * density * std::cbrt(cap_volume(1.0, theta)) *
         (std::pow(volume_from, 2.0 / 3.0) - std::pow(volume_to, 2.0 / 3.0)) /
         (2.0 * unit_flux * diffusivity_times_dc);
}

double still_air_wet_bulb(double air_temperature, double relative_humidity) {
  const double k = water::air_conductivity(air_temperature);
  const double d = water::vapour_diffusivity(air_temperature);
  const double c_far = relative_humidity * water::saturation_concentration(air_temperature);
  // Heat in minus latent heat out: falls with T_s; bisection between far below and T_a.
  auto balance = [&](double ts) {
    return k * (air_temperature - ts) -
           water::latent_heat(ts) * d * (water::saturation_concentration(ts) - c_far);
  };
  double lo = air_temperature - 60.0, hi = air_temperature;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (balance(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace droplet::reference
