// The cubic-spline kernel (lattice sums, normalisation, the gradient's sign and first moment,
// the piecewise form) and the wall's half-space integrals.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "engine/kernel.h"
#include "engine/sph.h"
#include "engine/wall_boundary.h"

namespace droplet {
namespace {

// Sums over a cubic lattice of spacing dx around a point at `offset` from a lattice site.
struct LatticeSums {
  double w = 0;
  Vec3 grad = Vec3::Zero();
};

LatticeSums lattice_sums(const CubicSplineKernel& kernel, double dx, const Vec3& offset) {
  LatticeSums s;
  const int m = static_cast<int>(std::ceil(kernel.support() / dx)) + 1;
  const double volume = dx * dx * dx;
  for (int z = -m; z <= m; ++z)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x) {
        const Vec3 xij = offset - dx * Vec3(x, y, z);
        const double r = xij.norm();
        s.w += kernel.value(r) * volume;
        if (r > 0) s.grad += kernel.derivative(r) / r * xij * volume;
      }
  return s;
}

TEST(Kernel, LatticeSumOfWTimesVolumeIsOne) {
  const double dx = 1e-3;
  for (double ratio : {1.2, 1.3, 1.5}) {
    const CubicSplineKernel kernel(ratio * dx);
    for (const Vec3& offset : std::vector<Vec3>{Vec3(0, 0, 0), Vec3(0.3, 0.1, 0.45) * dx}) {
      EXPECT_NEAR(lattice_sums(kernel, dx, offset).w, 1.0, 0.01) << "h/dx = " << ratio;
    }
  }
}

TEST(Kernel, LatticeSumOfGradientIsZero) {
  const double dx = 1e-3;
  const CubicSplineKernel kernel(1.3 * dx);
  // In units of 1/h, the size of a single term: the sum must cancel to far below it.
  const double scale = 1.0 / kernel.h();
  EXPECT_LT(lattice_sums(kernel, dx, Vec3::Zero()).grad.norm(), 1e-12 * scale);
  EXPECT_LT(lattice_sums(kernel, dx, Vec3(0.2, 0.3, 0.1) * dx).grad.norm(), 0.02 * scale);
}

TEST(Kernel, IntegratesToOneAndVanishesAtSupport) {
  const CubicSplineKernel kernel(0.7);
  double integral = 0;
  const int steps = 20000;
  const double dr = kernel.support() / steps;
  for (int k = 0; k < steps; ++k) {
    const double r = (k + 0.5) * dr;
    integral += 4.0 * std::numbers::pi * r * r * kernel.value(r) * dr;
  }
  EXPECT_NEAR(integral, 1.0, 1e-6);
  EXPECT_EQ(kernel.value(kernel.support()), 0.0);
  EXPECT_EQ(kernel.derivative(kernel.support()), 0.0);
  // The derivative is the slope of the value.
  for (double r : {0.1, 0.5, 0.9, 1.2, 1.3}) {
    const double e = 1e-6;
    EXPECT_NEAR(kernel.derivative(r), (kernel.value(r + e) - kernel.value(r - e)) / (2 * e), 1e-6);
  }
}

// Normalisation and the gradient's sign at three smoothing lengths: int W dV = 1; dW/dr < 0 inside
// the support (grad_i W_ij = W' x_ij / r points from i towards j, so a positive pressure pushes i
// away from j), 0 at r = 0 and from 2h on; and the gradient's first moment is the identity,
// -int x (x) grad W dV = I, that is -(4 pi / 3) int_0^2h r^3 W'(r) dr = 1 (int W dV = 1 by parts),
// which an SPH gradient needs to be exact for linear fields. Midpoint rule over 20000 steps: W is
// twice differentiable, so its error is of order (2h / 20000)^2 / h^2 = 1e-8, below the 1e-6.
TEST(Kernel, NormalisedWithAnInwardGradientOfUnitFirstMoment) {
  for (const double h : {1e-4, 4.29e-4, 0.7}) {
    const CubicSplineKernel kernel(h);
    const int steps = 20000;
    const double dr = kernel.support() / steps;
    double integral = 0.0, moment = 0.0;
    for (int k = 0; k < steps; ++k) {
      const double r = (k + 0.5) * dr;
      integral += 4.0 * std::numbers::pi * r * r * kernel.value(r) * dr;
      moment += 4.0 / 3.0 * std::numbers::pi * r * r * r * kernel.derivative(r) * dr;
    }
    EXPECT_NEAR(integral, 1.0, 1e-6) << "h " << h;
    EXPECT_NEAR(-moment, 1.0, 1e-6) << "h " << h;
    EXPECT_EQ(kernel.derivative(0.0), 0.0);
    for (int k = 1; k < 1000; ++k) {
      const double r = k * kernel.support() / 1000.0;
      EXPECT_LT(kernel.derivative(r), 0.0) << "h " << h << ", r / h " << r / h;
    }
    EXPECT_EQ(kernel.derivative(1.5 * kernel.support()), 0.0);
    EXPECT_EQ(kernel.value(1.5 * kernel.support()), 0.0);
  }
}

// The branch-free form is Monaghan's piecewise M4 spline, to round-off, on both sides of q = 1.
TEST(Kernel, BranchFreeFormIsThePiecewiseSpline) {
  const double h = 1.3e-4;
  const CubicSplineKernel kernel(h);
  const double sigma = 1.0 / (std::numbers::pi * h * h * h);
  for (int k = 0; k <= 400; ++k) {
    const double q = 2.2 * k / 400.0;
    const double value = q < 1.0   ? sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q)
                         : q < 2.0 ? sigma * 0.25 * (2.0 - q) * (2.0 - q) * (2.0 - q)
                                   : 0.0;
    const double slope = q < 1.0   ? sigma / h * (-3.0 * q + 2.25 * q * q)
                         : q < 2.0 ? -0.75 * sigma / h * (2.0 - q) * (2.0 - q)
                                   : 0.0;
    EXPECT_NEAR(kernel.value(q * h), value, 1e-13 * sigma) << "q = " << q;
    EXPECT_NEAR(kernel.derivative(q * h), slope, 1e-13 * sigma / h) << "q = " << q;
  }
}

TEST(WallBoundary, HalfSpaceIntegralsMatchTheLattice) {
  const double dx = 1e-3;
  const CubicSplineKernel kernel(1.3 * dx);
  const WallBoundary wall(kernel, dx);
  // At the wall half of the kernel lies behind it; beyond the support none.
  EXPECT_NEAR(wall.density_fraction(0.0), 0.5, 1e-4);
  EXPECT_NEAR(wall.density_fraction(kernel.support()), 0.0, 1e-12);
  EXPECT_NEAR(wall.neighbour_share(0.0),
              0.5 * 4.0 / 3.0 * std::numbers::pi * std::pow(kernel.support() / dx, 3), 1e-9);
  // G is -dPhi/dd.
  for (double d : {0.2e-3, 0.5e-3, 1.0e-3, 2.0e-3}) {
    const double e = 1e-6;
    const double slope = (wall.density_fraction(d + e) - wall.density_fraction(d - e)) / (2 * e);
    EXPECT_NEAR(wall.density_gradient(d), -slope, 1e-3 * wall.density_gradient(0.0));
  }
  // A particle in the first lattice layer (d = dx/2): the fluid lattice above it plus the wall's
  // share gives the full density (to the lattice sum's 1%).
  const double d = 0.5 * dx;
  double fluid = 0;
  const int m = 4;
  for (int z = 0; z <= m; ++z)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x)
        fluid += kernel.value((dx * Vec3(x, y, z)).norm()) * dx * dx * dx;
  EXPECT_NEAR(fluid + wall.density_fraction(d), 1.0, 0.02);
}

// fluid.wall_density: layered. The continuum behind the wall taken as lattice layers at depths
// (k + 1/2) dx, each spread over its plane: a particle in the first lattice layer (d = dx/2)
// then reads the density of a particle in the bulk, up to the plane sums of the two layers the
// wall stands for (a lattice layer at the distance z sums to a little less than the plane
// integral dx P(z), P(z) = 2 pi int_z^2h r W dr: the bound below is that difference, computed).
// The continuum's half-space is the midpoint rule of the same sum, whose cells dx/2, 3dx/2, ...
// behind the particle it fills exactly: it fills the layer over by the rule's error, to leading
// order pi dx^3 W(dx/2) / 24 = 1.6 % at h = 1.3 dx (the next terms add to it; more than 1 % asked).
// And G = -dPhi/dd, as for the continuum.
TEST(WallBoundary, LayeredShareFillsTheFirstLayerToTheBulksDensity) {
  const double dx = 1e-3;
  const CubicSplineKernel kernel(1.3 * dx);
  const WallBoundary continuum(kernel, dx);
  const WallBoundary layered(kernel, dx, WallDensity::layered);
  const int m = 4;
  double bulk = 0.0, above = 0.0;         // the full lattice's sum and its half from the layer up
  std::vector<double> plane(m + 1, 0.0);  // the lattice's sum over the layer at z = k dx
  for (int z = -m; z <= m; ++z)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x) {
        const double w = kernel.value((dx * Vec3(x, y, z)).norm()) * dx * dx * dx;
        bulk += w;
        if (z >= 0) above += w, plane[z] += w;
      }
  double bound = 0.0;  // the layers the wall stands for: at dx and 2 dx from the particle
  for (int k = 1; k <= m; ++k)
    bound += std::abs(dx * continuum.density_gradient(k * dx) - plane[k]);
  EXPECT_GT(bound, 0.0);
  EXPECT_LT(bound, 2e-3);
  EXPECT_NEAR(above + layered.density_fraction(0.5 * dx), bulk, bound + 1e-5);
  EXPECT_GT(above + continuum.density_fraction(0.5 * dx) - bulk, 0.01);
  for (double d : {0.2e-3, 0.5e-3, 0.7e-3, 1.0e-3, 2.0e-3}) {
    const double e = 1e-6;
    const double slope =
        (layered.density_fraction(d + e) - layered.density_fraction(d - e)) / (2 * e);
    EXPECT_NEAR(layered.density_gradient(d), -slope, 1e-3 * layered.density_gradient(0.0)) << d;
  }
  // Nothing behind a particle farther than 2h - dx/2 (a table step on): the nearest layer is
  // out of reach.
  EXPECT_EQ(layered.density_fraction(kernel.support() - 0.5 * dx + 1e-5), 0.0);
}

// The wall's viscous integrals K0, K1 (docs/model.md section 2) against the same pair term
// summed over a half lattice behind the wall: -sum V F(r) and -sum V F(r) s, F = r W' / (r^2 +
// eta^2), s the site's depth behind the wall. The lattice sum is a midpoint quadrature of the
// integral, of second order: from dx / 2 to dx / 16 its error falls by about 4 at each halving
// (at least 3 asked; 3.8-4.0 measured), and at dx / 16 it is within 0.5 % (0.06-0.27 %).
TEST(WallBoundary, ViscousIntegralsAreTheHalfLatticeSumsOfMorrissTerm) {
  const double dx = 1e-3;
  const CubicSplineKernel kernel(1.3 * dx);
  const WallBoundary wall(kernel, dx);
  const double eta2 = kLaminarEtaSquared * kernel.h() * kernel.h();
  const auto pair = [&](double r) { return r * kernel.derivative(r) / (r * r + eta2); };
  // Sites of spacing dx / sub at depths (k + 1/2) dx / sub behind a wall d below the particle,
  // one column under it (sub = 1: the particles' own lattice).
  const auto lattice = [&](double d, int sub) {
    const double a = dx / sub, volume = a * a * a;
    const int m = static_cast<int>(std::ceil(kernel.support() / a));
    double weight = 0.0, moment = 0.0;
    for (int k = 0; k < m; ++k)
      for (int y = -m; y <= m; ++y)
        for (int x = -m; x <= m; ++x) {
          const double depth = (k + 0.5) * a;
          const double r = Vec3(x * a, y * a, d + depth).norm();
          if (r >= kernel.support()) continue;
          weight -= volume * pair(r), moment -= volume * pair(r) * depth;
        }
    return std::pair{weight, moment};
  };
  for (double d : {0.5 * dx, 1.0 * dx, 1.5 * dx}) {
    double last_error = 3.0;
    for (int sub : {2, 4, 8, 16}) {
      const auto [weight, moment] = lattice(d, sub);
      const double error = std::max(std::abs(weight / wall.viscous_weight(d) - 1.0),
                                    std::abs(moment / wall.viscous_moment(d) - 1.0));
      EXPECT_LT(error, last_error / 3.0) << "d = " << d << ", dx / " << sub;
      last_error = error;
    }
    EXPECT_LT(last_error, 0.005) << "d = " << d;
  }
  // On the particles' own lattice (the wall halfway between layers), the first layer's
  // weight with the extrapolated velocity, d K0 + K1, is the lattice's within 5 %.
  const auto [weight, moment] = lattice(0.5 * dx, 1);
  const double first = wall.viscous_coefficient(0.5 * dx, 0.0) * 0.5 * dx;
  EXPECT_NEAR((0.5 * dx * weight + moment) / first, 1.0, 0.05);
  EXPECT_EQ(wall.viscous_weight(kernel.support()), 0.0);
  EXPECT_EQ(wall.viscous_moment(kernel.support()), 0.0);
}

// In the linear shear flow u = gamma' (z + b), which has u = b du/dz at the wall z = 0, the
// wall term with the extrapolated velocity pulls the layers of a lattice on the wall (at
// (k + 1/2) dx) with mu gamma' per unit area, the wall's shear stress, for every slip length b:
// sum_k dx 2 K(d_k, b) u(d_k) = 2 sum_k dx (d_k K0 + K1) = -int F z^2 dV = 1 in the continuum
// (eta^2 takes 1 % off; docs/model.md section 2).
TEST(WallBoundary, LayersOnTheWallFeelTheShearStressOfALinearFlow) {
  const double dx = 1e-3;
  const CubicSplineKernel kernel(1.3 * dx);
  const WallBoundary wall(kernel, dx);
  for (double slip : {0.0, 0.5 * dx, 3.0 * dx, 100.0 * dx}) {
    double stress = 0.0;  // per mu gamma'
    for (double d = 0.5 * dx; d < kernel.support(); d += dx)
      stress += dx * 2.0 * wall.viscous_coefficient(d, slip) * (d + slip);
    EXPECT_NEAR(stress, 1.0, 0.02) << "b = " << slip;
  }
  // A wall at rest (its continuum not moving) instead holds only half of it.
  double at_rest = 0.0;
  for (int k = 0; k < 4096; ++k) {
    const double d = (k + 0.5) * kernel.support() / 4096;
    at_rest += kernel.support() / 4096 * 2.0 * wall.viscous_weight(d) * d;
  }
  EXPECT_NEAR(at_rest, 0.5, 0.01);
}

TEST(Sph, LatticeNeighbourCount) {
  // Sites with x^2 + y^2 + z^2 < 2.6^2, self excluded, counted by hand from the shells.
  EXPECT_EQ(lattice_neighbour_count(1.3), 80);
  EXPECT_EQ(lattice_neighbour_count(1.0), 26);
}

}  // namespace
}  // namespace droplet
