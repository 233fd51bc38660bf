// Surface tension with physical inputs (TensionParams::form = physical): the continuum surface
// force of Brackbill, Kothe & Zemach (1992) in the SPH form of Morris (2000), with the curvature
// taken by a least-squares tangential divergence of the normals that holds at a free surface
// (after the reproducing divergence of Adami, Hu & Adams 2010), plus the contact-line force of
// Huber et al. (2016), which puts Young's balance at the line. gamma (N/m) and Young's angle
// theta_e enter as they are; nothing is calibrated (docs/model.md, section 3).
//
// Per particle i, with V = m / rho_0 = dx^3 and the kernel W of support 2h:
//
//   g_i     = V sum_j grad_i W_ij - f_w G(d_i) n_w,i              colour gradient, into the liquid
//   n_i     = -g_i / |g_i|                                          outward unit normal
//   surface = |g_i| > g_min  and  lambda_min(M_i) < 0.6          a strong gradient, a free side
//             M_i = V sum_j (x_j - x_i)(x_j - x_i)^T |W'(r_ij)| / r_ij   (1 in a full
//             neighbourhood)
//   kappa_i = sum_j w_ij t_ij . A_i^-1 (n_j - n_i),  t_ij = P_i (x_j - x_i),  P_i = 1 - n_i n_i
//             A_i = sum_j w_ij t_ij t_ij^T + n_i n_i^T,  w_ij = W_ij,  j surface neighbours
//             (the trace of the least-squares tangential gradient of n: 2 / R on a sphere)
//   F_i     = -gamma kappa_i n_i V |g_i| / D                       CSF, N
//   F_i    += gamma cos theta_e nu_i L_i,  L_i = V |g_i| / D * 2 G(d_i) sin theta_e      line
//             nu_i = unit(n_i - (n_i . n_w,i) n_w,i)                                 (Huber)
//
// G(d) is the wall continuum's density gradient (WallBoundary, docs/model.md section 2), whose
// twice integrates to 1 over the distance from the wall: 2 G is the wall's delta function. D
// makes |g| a delta function of the free surface: D = dx sum_k |g_k| over the layers k of a flat
// cubic lattice whose |g| is above g_min (computed once, here), so a flat surface of the lattice
// the drops are seeded on carries gamma kappa per unit area. The line force is gamma cos theta_e
// per unit length of contact line (Young's balance of the solid's two tensions): the product of
// the two deltas integrates to 1 / sin theta over the cross-section of the line, hence the
// sin theta_e in L_i.
//
// The surface force of a drop sums to gamma times the line integral of its surface's conormal
// round its contact line: zero on a drop that touches no solid. The discrete sum of F_s does not
// vanish where the curvature is read poorly (7 % of gamma times the rim on a lattice half ball;
// a flat-bottomed drop pushed itself off the plate, docs/validation.md), so on such a drop its
// mean is taken away from each tension particle (net_tension_per_drop). On a drop touching a
// solid the sum is left as it is (on a lattice hemisphere 0.99 of 2 pi a gamma, into the wall).
#pragma once

#include <span>
#include <vector>

#include "engine/kernel.h"
#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"
#include "engine/wall_boundary.h"

namespace droplet {

class PhysicalTension {
 public:
  PhysicalTension(const CubicSplineKernel& kernel, const WallBoundary& wall,
                  double particle_spacing);

  // |g| of the layers of a flat half lattice, top first (1/m), and the normalisation D.
  const std::vector<double>& lattice_layers() const { return layers_; }
  double surface_norm() const { return surface_norm_; }
  double surface_threshold() const { return g_min_; }

  // Reads position, wall_distance, wall_normal, wall_surface. Writes tension (N): the surface
  // force and the contact-line force. `contact_cos` holds cos(theta_e) per surface.
  void compute(double surface_tension, std::span<const double> contact_cos,
               const NeighbourLists& nl, Particles& p);

  // Line friction zeta (Pa s, TensionParams::line_friction) on the contact-line band: each
  // particle loses zeta * (its length of line) * (its speed along the wall), implicitly over
  // dt, so it never reverses a velocity. No-op for zeta = 0.
  void apply_line_friction(double friction, double dt, Particles& p) const;

  // Per particle after compute(): colour gradient (1/m), curvature (1/m, 0 off the surface).
  const std::vector<Vec3>& colour_gradient() const { return gradient_; }
  const std::vector<double>& curvature() const { return curvature_; }
  const std::vector<Vec3>& normal() const { return normal_; }
  // Per particle after compute() (N): the surface force, tension less the line force.
  const std::vector<Vec3>& surface_force() const { return surface_force_; }

 private:
  // The three passes of compute(), in order: colour gradient and surface normal (1.), curvature
  // of the surface particles (2.), then the forces (3.).
  void gradients(const NeighbourLists& nl, const Particles& p);
  void curvatures(const NeighbourLists& nl, const Particles& p);
  void forces(double surface_tension, std::span<const double> contact_cos, const NeighbourLists& nl,
              Particles& p);

  CubicSplineKernel kernel_;
  WallBoundary wall_;
  double dx_;
  double volume_;
  double g_min_ = 0.0;
  double surface_norm_ = 1.0;
  std::vector<double> layers_;
  std::vector<Vec3> gradient_;
  std::vector<Vec3> normal_;
  std::vector<double> curvature_;
  std::vector<double> line_length_;  // m of contact line each particle stands for (0 off it)
  std::vector<Vec3> surface_force_;  // N, the csf part of tension
};

}  // namespace droplet
