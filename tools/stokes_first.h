// Stokes' first problem, the check of the wall's viscous stress (fluid.wall_slip,
// docs/model.md section 2; docs/validation.md "The wall's viscous stress"). Not part of the
// simulator: scripts/validate-wall-viscosity.sh and tests/test_stokes_first.cpp run it.
//
// A liquid filling z > 0 above a plate moves at the uniform speed U along the plate from t = 0;
// the plate holds it. Momentum diffuses into the plate's boundary layer (u_t = nu u_zz):
//   no slip, u(0) = 0:         u = U erf(eta),  eta = z / (2 sqrt(nu t))
//                              tau_w = mu U / sqrt(pi nu t),   P = 2 rho U sqrt(nu t / pi)
//   Navier slip, u(0) = b u_z(0) (the radiation condition of heat conduction, Carslaw &
//   Jaeger 1959 section 2.7, here for the deficit U - u), with x = sqrt(nu t) / b:
//                              u = U [erf(eta) + exp(-eta^2) erfcx(eta + x)]
//                              tau_w = mu U x erfcx(x) / sqrt(nu t)
//                              P = rho U b [erfcx(x) - 1 + 2 x / sqrt(pi)]
// with erfcx(x) = exp(x^2) erfc(x), tau_w the wall's shear stress and P = int_0^t tau_w the
// momentum the liquid has lost per unit area of the plate by time t (= rho int (U - u) dz).
// b -> 0 gives the no-slip forms, b -> infinity no loss.
#pragma once

#include <cstddef>
#include <vector>

#include "engine/model.h"

namespace droplet::stokes {

// exp(x^2) erfc(x) for x >= 0, without the overflow of exp(x^2) (asymptotic series past 26).
double scaled_erfc(double x);

// m/s: the liquid's speed at height z (m) above the plate at time t (s) > 0; b (m) >= 0.
double velocity(double z, double time, double speed, double nu, double slip_length);
// Pa: the plate's shear stress on the liquid at time t > 0 (rho: kg/m^3, nu: m^2/s).
double wall_stress(double time, double speed, double rho, double nu, double slip_length);
// kg/(m s): the liquid's momentum lost per unit area of the plate by time t.
double momentum_loss(double time, double speed, double rho, double nu, double slip_length);

// The same in the simulation: a slab of water on a level plate, seeded on the lattice and moving
// at U along x from t = 0, no gravity, no surface tension. With delta = 2 sqrt(nu end_time) its
// thickness is 3 delta (erf(3) = 1 - 2e-5: the free top does not see the plate) and its
// footprint 4 delta square; the centre, the particles that start within delta of the slab's
// axis (delta from its sides), is the one-dimensional problem.
struct SlabSpec {
  double spacing = 4e-4;              // m, dx
  double speed = 0.01;                // m/s, U (the slab moves U t, under dx, in the run)
  double kinematic_viscosity = 1e-4;  // m^2/s, nu: the boundary layer spans many dx quickly
  double end_time = 0.01;             // s
  WallSlip slip = WallSlip::no_slip;  // fluid.wall_slip
  double slip_length = 0.0;           // m, b of WallSlip::navier
  WallDensity wall_density = WallDensity::continuum;  // fluid.wall_density
  double viscosity_alpha = 0.0;  // Monaghan's alpha; 0: Morris's viscosity alone
  double sound_speed = 1.0;      // m/s, c0: Mach U / c0 = 0.01
  int threads = 1;
};

struct Layer {
  double height = 0.0;     // m, the layer's mean height above the plate at the end
  double velocity = 0.0;   // m/s, its mean x velocity at the end
  double reference = 0.0;  // m/s, velocity() at that height and time
};

struct SlabResult {
  std::size_t particles = 0;
  double time = 0.0;                  // s, reached (the first step end at or past end_time)
  double momentum_loss_centre = 0.0;  // kg/(m s), the centre's deficit rho int (U - u) dz
  double momentum_loss_slab = 0.0;    // kg/(m s), the whole slab's loss over its footprint
  double reference_loss = 0.0;        // kg/(m s), momentum_loss() at that time
  double profile_rms = 0.0;   // (u - u_ref) / U over the centre's layers below 1.5 delta, rms
  double profile_max = 0.0;   // and largest |u - u_ref| / U there
  double lowest_layer = 0.0;  // m, the mean height of the centre's lowest layer at the end
  // m, the slip length the layers at their measured heights d_k hold, from the wall tables:
  // with w_k = 2 dx (d_k K0 + K1) (docs/model.md section 2), a linear profile u0 + g' z whose
  // wall force sum_k w_k (u0 + g' d_k) / (d_k + b) carries its stress g' has
  //   u0 / g' = (1 - sum_k w_k d_k / (d_k + b)) / sum_k w_k / (d_k + b),
  // which is b when sum_k w_k = 1 (the layers at (k + 1/2) dx: 0.992) and more where the
  // layers sit higher.
  double effective_slip = 0.0;
  double estimate_loss = 0.0;  // kg/(m s), momentum_loss() with that slip length
  std::vector<Layer> layers;   // of the centre, from the plate up
};

SlabResult run(const SlabSpec& spec);

}  // namespace droplet::stokes
