// Stokes' first problem (tools/stokes_first.h): the closed forms against their own equation
// (the diffusion equation, the wall condition, the momentum balance), and the simulation's
// slab against them at one coarse spacing (docs/validation.md, "The wall's viscous stress").
#include "tools/stokes_first.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace droplet::stokes {
namespace {

constexpr double kRho = 1000.0, kNu = 1e-4, kSpeed = 0.01;

TEST(StokesReference, ScaledErfcIsContinuousWhereItsSeriesTakesOver) {
  EXPECT_NEAR(scaled_erfc(0.0), 1.0, 1e-15);
  // Both branches at 26 (the closed form is still finite there).
  const double x = 26.0;
  const double closed = std::exp(x * x) * std::erfc(x);
  EXPECT_NEAR(scaled_erfc(x), closed, 1e-12 * closed);
  EXPECT_NEAR(scaled_erfc(x - 1e-9), closed, 1e-8 * closed);
  // Large x: 1 / (x sqrt(pi)).
  EXPECT_NEAR(scaled_erfc(1e6) * 1e6 * std::sqrt(std::numbers::pi), 1.0, 1e-11);
}

// The profile solves u_t = nu u_zz, with u = b u_z at the wall, u = 0 there for no slip, and U
// far from it; a tiny b is no slip, and a huge one loses U nu t / b (the whole liquid sliding
// at U against the stress mu U / b).
TEST(StokesReference, ProfileSolvesTheDiffusionEquationWithItsWallCondition) {
  const double t = 0.01;
  for (double b : {0.0, 2e-4, 1e-3}) {
    for (double z : {1e-4, 1e-3, 3e-3}) {
      const double e = 1e-6, tau = 1e-6;
      const double u_t =
          (velocity(z, t + tau, kSpeed, kNu, b) - velocity(z, t - tau, kSpeed, kNu, b)) / (2 * tau);
      const double u_zz = (velocity(z + e, t, kSpeed, kNu, b) - 2 * velocity(z, t, kSpeed, kNu, b) +
                           velocity(z - e, t, kSpeed, kNu, b)) /
                          (e * e);
      EXPECT_NEAR(u_t, kNu * u_zz, 1e-4 * std::abs(u_t) + 1e-6) << "b " << b << " z " << z;
    }
    const double e = 1e-7;
    const double u0 = velocity(0.0, t, kSpeed, kNu, b);
    const double u_z =
        (-3 * u0 + 4 * velocity(e, t, kSpeed, kNu, b) - velocity(2 * e, t, kSpeed, kNu, b)) /
        (2 * e);
    EXPECT_NEAR(u0, b * u_z, 1e-6 * kSpeed) << "b " << b;
    EXPECT_NEAR(velocity(0.02, t, kSpeed, kNu, b), kSpeed, 1e-9 * kSpeed);
    // The stress is mu u_z at the wall.
    EXPECT_NEAR(wall_stress(t, kSpeed, kRho, kNu, b), kRho * kNu * u_z,
                1e-5 * wall_stress(t, kSpeed, kRho, kNu, b));
  }
  EXPECT_NEAR(momentum_loss(t, kSpeed, kRho, kNu, 1e-12), momentum_loss(t, kSpeed, kRho, kNu, 0.0),
              1e-6 * momentum_loss(t, kSpeed, kRho, kNu, 0.0));
  EXPECT_NEAR(velocity(3e-4, t, kSpeed, kNu, 1e-12), velocity(3e-4, t, kSpeed, kNu, 0.0), 1e-9);
  EXPECT_NEAR(momentum_loss(t, kSpeed, kRho, kNu, 10.0), kRho * kSpeed * kNu * t / 10.0,
              1e-4 * kRho * kSpeed * kNu * t / 10.0);
}

// P(t) is the stress integrated over time and the deficit rho int (U - u) dz.
TEST(StokesReference, MomentumLossIsTheStressOverTimeAndTheDeficitInTheLiquid) {
  const double t = 0.01;
  for (double b : {0.0, 2e-4, 1e-3}) {
    // int_0^t tau dt with t = s^2 (tau ~ 1 / sqrt(t) at the start for no slip): Simpson.
    const int n = 2000;
    const double ds = std::sqrt(t) / n;
    double over_time = 0.0;
    for (int k = 0; k <= n; ++k) {
      const double s = k * ds;
      const double f =
          k == 0 ? (b > 0 ? 0.0 : 2.0 * kRho * kNu * kSpeed / std::sqrt(std::numbers::pi * kNu))
                 : wall_stress(s * s, kSpeed, kRho, kNu, b) * 2.0 * s;
      over_time += (k == 0 || k == n ? 1.0 : k % 2 ? 4.0 : 2.0) * f;
    }
    over_time *= ds / 3.0;
    double deficit = 0.0;  // rho int_0^20 mm (U - u) dz, Simpson
    const double dz = 0.02 / n;
    for (int k = 0; k <= n; ++k)
      deficit += (k == 0 || k == n ? 1.0
                  : k % 2          ? 4.0
                                   : 2.0) *
                 (kSpeed - velocity(k * dz, t, kSpeed, kNu, b));
    deficit *= kRho * dz / 3.0;
    const double loss = momentum_loss(t, kSpeed, kRho, kNu, b);
    EXPECT_NEAR(over_time, loss, 1e-6 * loss) << "b " << b;
    EXPECT_NEAR(deficit, loss, 1e-6 * loss) << "b " << b;
  }
}

// The slab at 4 dx per boundary layer (delta = 2 sqrt(nu t) = 2 mm, dx = 0.5 mm; 3072
// particles, 0.3 s). The bottom layer of a slab with no load rises by about 0.1 dx (the wall's
// density share over-fills it by 1.6 % at dx/2, docs/validation.md), and the layers then hold
// a linear flow's wall stress only in part: that acts as a slip of SlabResult::effective_slip,
// 0.09 dx here, and the closed form with it loses 3.8 % less. Tolerances: that, plus 2 % for
// the spacing (scripts/validate-wall-viscosity.sh: 4.3 % short at 0.4 mm, 2.2 % at 0.14 mm).
TEST(StokesFirstProblem, TheSlabLosesTheMomentumOfTheClosedForm) {
  SlabSpec spec;
  spec.spacing = 5e-4;
  spec.threads = 2;
  const SlabResult no_slip = run(spec);
  EXPECT_EQ(no_slip.particles, 3072u);
  const double ratio = no_slip.momentum_loss_centre / no_slip.reference_loss;
  EXPECT_LT(ratio, 1.0);
  EXPECT_GT(ratio, 0.94);
  EXPECT_NEAR(no_slip.momentum_loss_slab / no_slip.reference_loss, ratio, 0.02);
  EXPECT_LT(no_slip.profile_rms, 0.015);  // of U
  EXPECT_LT(no_slip.profile_max, 0.03);
  EXPECT_GT(no_slip.effective_slip, 0.0);
  EXPECT_LT(no_slip.effective_slip, 0.2 * spec.spacing);

  // A frictionless wall takes nothing: the pair forces conserve momentum.
  spec.slip = WallSlip::free;
  const SlabResult free = run(spec);
  EXPECT_LT(std::abs(free.momentum_loss_slab), 1e-9 * no_slip.reference_loss);

  // Navier slip of 2 dx loses less, as the closed form does: within 10 % of it (the layers'
  // share of the stress at their height, 0.85, puts the slip 1.19 b; effective_slip).
  spec.slip = WallSlip::navier;
  spec.slip_length = 1e-3;
  const SlabResult navier = run(spec);
  EXPECT_LT(navier.momentum_loss_centre, 0.6 * no_slip.momentum_loss_centre);
  EXPECT_NEAR(navier.momentum_loss_centre / navier.reference_loss, 1.0, 0.1);
  EXPECT_NEAR(navier.effective_slip / spec.slip_length, 1.19, 0.05);
}

// The same slab with fluid.wall_density: layered. The first layer then reads the bulk's density
// (WallBoundary.LayeredShareFillsTheFirstLayerToTheBulksDensity), below rho0 as the bulk's lattice
// sum is (0.997): every pressure is zero and the layers stay where they were seeded, the lowest
// at dx/2. The layers at (k + 1/2) dx hold 0.992 of a linear flow's wall stress (WallBoundary.
// LayersOnTheWallFeelTheShearStressOfALinearFlow): 0.8 % short, which reads as a slip over b by
// that times about 1 + d/b, d the layers' weighted height (under dx): under 2 % at b = 2 dx, and
// under dx / 100 with no slip (1 - 0.992 over sum w_k / d_k, about 1.3 / dx). Tolerances for the
// loss: the sweep's largest error at 0.4 mm (1.2 %, scripts/validate-wall-viscosity.sh),
// about first order in dx (0.5 % at 0.2 mm), so 1.5 % at 0.5 mm, doubled.
TEST(StokesFirstProblem, WithTheLayeredWallShareTheLayerStaysAtDxOverTwoAndSlipConverges) {
  SlabSpec spec;
  spec.spacing = 5e-4;
  spec.threads = 2;
  spec.wall_density = WallDensity::layered;
  for (const double b : {0.0, 1e-3}) {
    spec.slip = b > 0.0 ? WallSlip::navier : WallSlip::no_slip;
    spec.slip_length = b;
    const SlabResult r = run(spec);
    EXPECT_NEAR(r.lowest_layer, 0.5 * spec.spacing, 1e-6 * spec.spacing) << "b " << b;
    EXPECT_NEAR(r.momentum_loss_centre / r.reference_loss, 1.0, 0.03) << "b " << b;
    EXPECT_NEAR(r.momentum_loss_slab / r.reference_loss, 1.0, 0.03) << "b " << b;
    EXPECT_LT(r.profile_rms, 0.01) << "b " << b;  // of U
    if (b > 0.0) {
      EXPECT_NEAR(r.effective_slip / b, 1.0, 0.02);
    } else {
      EXPECT_LT(r.effective_slip, 0.01 * spec.spacing);
    }
  }
}

}  // namespace
}  // namespace droplet::stokes
