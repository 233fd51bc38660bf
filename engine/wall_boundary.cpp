#include "engine/wall_boundary.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace droplet {

namespace {
constexpr int kTableSize = 1024;
constexpr int kSubsteps = 64;  // quadrature points per table interval
}  // namespace

WallBoundary::WallBoundary(const CubicSplineKernel& kernel, double particle_spacing,
                           WallDensity density)
    : support_(kernel.support()),
      particle_volume_(particle_spacing * particle_spacing * particle_spacing),
      step_(kernel.support() / kTableSize),
      phi_(kTableSize + 1, 0.0),
      gradient_(kTableSize + 1, 0.0),
      viscous_weight_(kTableSize + 1, 0.0),
      viscous_moment_(kTableSize + 1, 0.0) {
  // G(z) = 2 pi int_z^H r W(r) dr, then Phi(d) = int_d^H G(z) dz, both by the midpoint rule
  // integrated inwards from the edge of the support where both vanish.
  const double fine = step_ / kSubsteps;
  for (int k = kTableSize - 1; k >= 0; --k) {
    double integral = 0.0;
    for (int s = 0; s < kSubsteps; ++s) {
      const double r = k * step_ + (s + 0.5) * fine;
      integral += r * kernel.value(r) * fine;
    }
    gradient_[k] = gradient_[k + 1] + 2.0 * std::numbers::pi * integral;
  }
  for (int k = kTableSize - 1; k >= 0; --k) {
    phi_[k] = phi_[k + 1] + 0.5 * (gradient_[k] + gradient_[k + 1]) * step_;
  }
  if (density == WallDensity::layered) {
    // The continuum behind the wall as the lattice's layers, at the depths (j + 1/2) dx where a
    // mirrored lattice on a layer at dx/2 would put them, each spread over its plane: a layer at
    // the distance z holds dx P(z) of the density, P(z) = 2 pi int_z^2h r W dr (the continuum's
    // G above, read from its table), and pushes with dx 2 pi z W(z) = -dx dP/dz. The half-space
    // integral is the midpoint rule of this sum (the layers' cells fill it behind a particle at
    // dx/2), and over-fills that particle by the rule's error: 1.8 % of rho0 at h = 1.3 dx
    // (docs/model.md, section 2).
    const double dx = particle_spacing;
    const std::vector<double> plane = gradient_;
    for (int k = 0; k <= kTableSize; ++k) {
      const double d = k * step_;
      double share = 0.0, push = 0.0;
      for (int j = 0; d + (j + 0.5) * dx < support_; ++j) {
        const double z = d + (j + 0.5) * dx;
        share += dx * lookup(plane, z);
        push += dx * 2.0 * std::numbers::pi * z * kernel.value(z);
      }
      phi_[k] = share;
      gradient_[k] = push;
    }
  }
  // The sphere of radius r > d has the area 2 pi r (r - d) behind the plane z = d, whose
  // depth z - d integrates to pi r (r - d)^2 over it, so with F = r W' / (r^2 + eta^2)
  //   K0(d) = -2 pi int_d^H r F (r - d) dr = -2 pi (B - d A)
  //   K1(d) = -pi int_d^H r F (r - d)^2 dr = -pi (C - 2 d B + d^2 A)
  // with A, B, C = int_d^H r^n F dr, n = 1, 2, 3, summed inwards by the midpoint rule.
  const double eta2 = kLaminarEtaSquared * kernel.h() * kernel.h();
  double a = 0.0, b = 0.0, c = 0.0;
  for (int k = kTableSize - 1; k >= 0; --k) {
    for (int s = 0; s < kSubsteps; ++s) {
      const double r = k * step_ + (s + 0.5) * fine;
      const double rf = r * r * kernel.derivative(r) / (r * r + eta2) * fine;  // r F dr
      a += rf, b += r * rf, c += r * r * rf;
    }
    const double d = k * step_;
    viscous_weight_[k] = -2.0 * std::numbers::pi * (b - d * a);
    viscous_moment_[k] = -std::numbers::pi * (c - 2.0 * d * b + d * d * a);
  }
}

double WallBoundary::lookup(const std::vector<double>& table, double d) const {
  const double u = std::clamp(d, 0.0, support_) / step_;
  const int k = std::min(static_cast<int>(u), kTableSize - 1);
  const double f = u - k;
  return (1.0 - f) * table[k] + f * table[k + 1];
}

double WallBoundary::density_fraction(double d) const { return lookup(phi_, d); }

double WallBoundary::density_gradient(double d) const { return lookup(gradient_, d); }

double WallBoundary::viscous_weight(double d) const { return lookup(viscous_weight_, d); }

double WallBoundary::viscous_moment(double d) const { return lookup(viscous_moment_, d); }

double WallBoundary::viscous_coefficient(double d, double slip_length) const {
  return (d * viscous_weight(d) + viscous_moment(d)) / (d + slip_length);
}

double WallBoundary::neighbour_share(double d) const {
  const double depth = support_ - std::clamp(d, 0.0, support_);  // cap height
  const double cap_volume = std::numbers::pi * depth * depth * (3.0 * support_ - depth) / 3.0;
  return cap_volume / particle_volume_;
}

}  // namespace droplet
