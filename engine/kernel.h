// The cubic-spline (M4) smoothing kernel of Monaghan (1992) in 3D, support radius 2h.
#pragma once

#include <numbers>

namespace droplet {

class CubicSplineKernel {
 public:
  explicit CubicSplineKernel(double h) : h_(h), sigma_(1.0 / (std::numbers::pi * h * h * h)) {}

  double h() const { return h_; }
  double support() const { return 2.0 * h_; }

  // W(r), 1/m^3.
  double value(double r) const {
    const double q = r / h_;
    if (q < 1.0) return sigma_ * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return sigma_ * 0.25 * t * t * t;
    }
    return 0.0;
  }

  // dW/dr, 1/m^4 (<= 0). The gradient with respect to x_i is derivative(r) * (x_i - x_j) / r.
  double derivative(double r) const {
    const double q = r / h_;
    if (q < 1.0) return sigma_ / h_ * (-3.0 * q + 2.25 * q * q);
    if (q < 2.0) {
      const double t = 2.0 - q;
      return -0.75 * sigma_ / h_ * t * t;
    }
    return 0.0;
  }

 private:
  double h_;
  double sigma_;
};

}  // namespace droplet
