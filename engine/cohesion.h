// Pairwise cohesion: an option beyond the paper (TensionParams::form = conservative) that gives
// the drop its tension through equal and opposite pair forces instead of Abe's one-sided pull,
// so no drop pushes itself and the tension adds no energy (docs/model.md, section 3).
//
//     F_i = sum_j (kappa_i + kappa_j) s(r_ij / H) (x_j - x_i) / r_ij          fluid pairs
//         - 2 a kappa_i A(d_i) n_i                                            the solid
//
// s is the cohesion spline of Akinci et al. (2013), attractive from 0.28 H to the support H = 2h
// and repulsive closer in, so that the pull cannot collapse particles onto each other (a purely
// attractive profile did, docs/model.md). The solid is a continuum of fluid sites behind the
// nearest surface point (as in the density, WallBoundary): A(d) is the pull such a filled
// half-space at distance d exerts per unit kappa, and a = TensionParams::wall_adhesion says how
// strongly the solid attracts the liquid against the liquid itself. Young's law then gives
// cos(theta) = 2 a - 1: a = 0 does not wet (180 deg), a = 1/2 gives 90 deg, a = 1 spreads.
// kappa_i = c_i / (2 N G_top) sets the pull on the top particle of a flat lattice to c / N,
// Abe's force at the threshold N, so c keeps its order of magnitude.
#pragma once

#include <span>
#include <vector>

#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"

namespace droplet {

class PairCohesion {
 public:
  PairCohesion(double support, double particle_spacing, int neighbour_threshold);

  // s(r / H), dimensionless: > 0 pulls the pair together, < 0 pushes it apart; 0 from H on.
  double profile(double r) const;
  // A(d): sum of s cos over the fluid sites of a half-space beyond distance d (per site volume).
  double wall_pull(double d) const;
  // kappa per newton of c (dimensionless).
  double kappa_per_c() const { return kappa_per_c_; }

  // Reads position, wall_distance, wall_normal, wall_surface. Writes tension (the whole cohesion
  // force on each particle). `surface_c` as in compute_abe_tension; `scratch` reused storage.
  void compute(const TensionParams& params, const NeighbourLists& nl, Particles& p,
               std::span<const double> surface_c, std::vector<double>& scratch) const;

 private:
  double support_;
  double inv_support_;
  double kappa_per_c_ = 0.0;
  double table_step_;
  std::vector<double> wall_table_;
};

}  // namespace droplet
