// The cubic-spline (M4) smoothing kernel of Monaghan (1992) in 3D, support radius 2h.
//
// Written without branches, W = sigma [ (2 - q)_+^3 / 4 - (1 - q)_+^3 ] with (x)_+ = max(x, 0):
// the pair loops call it for about 76 neighbours per particle, half of them on either side of
// q = 1, and a branch on q is mispredicted about every other pair.
#pragma once

#include <algorithm>
#include <numbers>

namespace droplet {

class CubicSplineKernel {
 public:
  explicit CubicSplineKernel(double h)
      : h_(h), inv_h_(1.0 / h), sigma_(1.0 / (std::numbers::pi * h * h * h)) {}

  double h() const { return h_; }
  double inv_h() const { return inv_h_; }  // 1 / h, as value() and derivative() use it
  double sigma() const { return sigma_; }  // 1 / (pi h^3), the 3D normalisation
  double support() const { return 2.0 * h_; }

  // W(r), 1/m^3; 0 from r = 2h on.
  double value(double r) const {
    const double q = r * inv_h_;
    const double t = std::max(0.0, 2.0 - q);
    const double s = std::max(0.0, 1.0 - q);
    return sigma_ * (0.25 * t * t * t - s * s * s);
  }

  // dW/dr, 1/m^4 (<= 0). The gradient with respect to x_i is derivative(r) * (x_i - x_j) / r.
  double derivative(double r) const {
    const double q = r * inv_h_;
    const double t = std::max(0.0, 2.0 - q);
    const double s = std::max(0.0, 1.0 - q);
    return sigma_ * inv_h_ * (3.0 * s * s - 0.75 * t * t);
  }

 private:
  double h_;
  double inv_h_;
  double sigma_;
};

}  // namespace droplet
