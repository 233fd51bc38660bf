// How a solid wall enters the SPH sums: as a continuum of fluid at rest density filling the
// half-space behind the nearest surface point (docs/model.md, "The wall in the density").
// For a particle at distance d from the wall:
//   density share     rho_wall(d) = rho_0 * Phi(d),   Phi(d) = int_{z>d} W dV  (Phi(0) = 1/2)
//   pressure force    a_wall = 2 p_i / rho_i^2 * rho_0 * G(d) * n,   G = -dPhi/dd
//                     (the symmetric SPH pressure term with a mirror particle at p_j = p_i)
//   neighbour share   n_wall(d) = V_cap(d) / dx^3, the lattice sites of the support sphere
//                     that lie behind the wall.
#pragma once

#include <vector>

#include "engine/kernel.h"

namespace droplet {

class WallBoundary {
 public:
  WallBoundary(const CubicSplineKernel& kernel, double particle_spacing);

  double density_fraction(double d) const;  // Phi(d), dimensionless
  double density_gradient(double d) const;  // G(d) = -dPhi/dd, 1/m
  double neighbour_share(double d) const;   // n_wall(d), lattice sites

 private:
  double lookup(const std::vector<double>& table, double d) const;

  double support_;
  double particle_volume_;
  double step_;
  std::vector<double> phi_;
  std::vector<double> gradient_;
};

}  // namespace droplet
