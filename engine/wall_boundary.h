// How a solid wall enters the SPH sums: as a continuum of fluid at rest density filling the
// half-space behind the nearest surface point (docs/model.md, "The wall in the density").
// For a particle at distance d from the wall:
//   density share     rho_wall(d) = rho_0 * Phi(d),   Phi(d) = int_{z>d} W dV  (Phi(0) = 1/2)
//                     or, with fluid.wall_density: layered, the continuum as lattice layers at
//                     depths (k + 1/2) dx behind the wall, each the plane integral of W:
//                     Phi(d) = sum_k dx P(d + (k + 1/2) dx),  P(z) = 2 pi int_z^2h r W dr
//   pressure force    a_wall = 2 p_i / rho_i^2 * rho_0 * G(d) * n,   G = -dPhi/dd
//                     (layered: G(d) = sum_k dx 2 pi z_k W(z_k), z_k = d + (k + 1/2) dx)
//                     (the symmetric SPH pressure term with a mirror particle at p_j = p_i)
//   neighbour share   n_wall(d) = V_cap(d) / dx^3, the lattice sites of the support sphere
//                     that lie behind the wall.
//   viscous stress    a_wall = -nu (1 + rho_0 / rho_i) K(d, b) v_t  (fluid.wall_slip): Morris's
//                     laminar pair term with the continuum, whose velocity is extrapolated from
//                     v_i so that the liquid's is b times its normal gradient at the wall,
//                     K(d, b) = (d K0(d) + K1(d)) / (d + b),
//                     K0 = -int_{z>d} F dV,  K1 = -int_{z>d} F (z - d) dV,
//                     F(r) = r W'(r) / (r^2 + eta^2)  (docs/model.md, section 2).
#pragma once

#include <vector>

#include "engine/kernel.h"
#include "engine/model.h"

namespace droplet {

// eta^2 / h^2 of Morris's laminar term, r W' / (r^2 + eta^2): it keeps the pair term finite
// at r = 0 (engine/sph.cpp), and the wall's viscous integrals take the same term.
inline constexpr double kLaminarEtaSquared = 0.01;

class WallBoundary {
 public:
  WallBoundary(const CubicSplineKernel& kernel, double particle_spacing,
               WallDensity density = WallDensity::continuum);

  double density_fraction(double d) const;  // Phi(d), dimensionless
  double density_gradient(double d) const;  // G(d) = -dPhi/dd, 1/m
  double neighbour_share(double d) const;   // n_wall(d), lattice sites
  // K0(d) = -int_{z>d} r W'(r) / (r^2 + eta^2) dV, 1/m^2: Morris's pair weight summed over
  // the continuum behind the wall (the wall at rest).
  double viscous_weight(double d) const;
  // K1(d) = -int_{z>d} r W'(r) / (r^2 + eta^2) (z - d) dV, 1/m: the same weighted by the
  // depth behind the wall.
  double viscous_moment(double d) const;
  // K(d, b) = (d K0 + K1) / (d + b), 1/m^2: the weight with the continuum's velocity
  // extrapolated linearly from the particle's through u = b du/dn at the wall (b = 0: no slip).
  double viscous_coefficient(double d, double slip_length) const;

 private:
  double lookup(const std::vector<double>& table, double d) const;

  double support_;
  double particle_volume_;
  double step_;
  std::vector<double> phi_;
  std::vector<double> gradient_;
  std::vector<double> viscous_weight_;
  std::vector<double> viscous_moment_;
};

}  // namespace droplet
