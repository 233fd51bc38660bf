// Divergence-free SPH (Bender & Koschier 2015, SCA; 2017, IEEE TVCG): an incompressible
// pressure solver, `fluid.solver: dfsph` (docs/model.md, section 1, "DFSPH"). Instead of a
// pressure from an equation of state (WCSPH), which needs a stiff fluid and so a time step set
// by the sound speed, the pressure is solved for in each step: once so that the density after
// the step is rho0 (constant-density solver), once so that the velocity field does not compress
// (divergence solver). The step is then set by the flow (CFL on the velocity).
//
// With g_ij = grad_i W(|x_i - x_j|), the wall's share of the density rho0 Phi(d_i) and its
// gradient w_i = grad_i (rho0 Phi(d_i)) = -rho0 G(d_i) n_i (engine/wall_boundary.h):
//
//   density change   D_i(v) = sum_j m_j (v_i - v_j) . g_ij + w_i . v_i           (wall at rest)
//   pressure         a_i(pi) = -sum_j m_j (pi_i + pi_j) g_ij - f pi_i w_i        pi = p / rho^2
//                    f = 2 with fluid.wall_pressure: mirror, 1 with consistent (as in WCSPH)
//   factor           beta_i = 1 / ((S_i + f w_i) . (S_i + w_i) + m_i sum_j m_j |g_ij|^2),
//                    S_i = sum_j m_j g_ij: the coefficient of pi_i in D_i(a(pi)), so that
//                    pi_i = beta_i r_i / dt^2 removes a density excess r_i by itself (the
//                    alpha_i / rho_i of the papers; 0 for a particle without neighbours)
//
// Constant-density solver, on the velocities after the non-pressure forces, before the drift:
//   r_i = rho_i + dt D_i(v) - rho0;  while mean_i max(r_i, 0) > tol rho0:
//   pi_i = beta_i max(r_i, 0) / dt^2, v_i += dt a_i(pi), r_i again.
// Divergence solver, after the drift, the contacts and the new densities:
//   r_i = D_i(v);  while mean_i max(r_i, 0) dt > tol rho0:
//   pi_i = beta_i max(r_i, 0) / dt, v_i += dt a_i(pi), r_i again;
//   particles with fewer than 0.6 of the lattice's neighbours (wall share counted) are left
//   out, as in SPlisHSPlasH (20 of its 33): their sums do not see a full neighbourhood.
// Only compression is corrected (max(r, 0)): pressure stays >= 0, as WCSPH's clamp.
// tol = fluid.density_tolerance; at most fluid.max_solver_iterations iterations per solve.
// Each iteration is a Jacobi step (every particle's pi from its own residual). There is no
// warm start from the last step's pressure: measured, it saved no iteration (docs/model.md).
// `pressure` holds the constant-density solve's p = rho^2 sum pi (Pa), for output.
//
// Determinism: every pass writes only its own particle and sums over its own neighbour list in
// list order, in 4 partial sums (entry e into sum e mod 4, as engine/sph.cpp); the mean error
// is summed in blocks of 4096 particles in index order, the blocks in block order. So the
// iterations and every bit do not depend on the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"
#include "engine/sph.h"

namespace droplet {

// Iterations summed over all solves, and the last solves' errors.
struct DfsphCounts {
  long density_solves = 0, density_iterations = 0;
  long divergence_solves = 0, divergence_iterations = 0;
  long unconverged = 0;           // solves stopped at max_solver_iterations
  double density_error = 0.0;     // last constant-density solve: mean max(rho - rho0, 0) / rho0
  double divergence_error = 0.0;  // last divergence solve: mean max(Drho/Dt, 0) dt / rho0
};

class DfsphSolver {
 public:
  // `model` and `k` must outlive the solver. `code`: which instructions the pair passes run
  // on (engine/sph.h; both give the same bits).
  DfsphSolver(const Model& model, const SphConstants& k, PairCode code = pair_code());

  // Reads position, velocity, density, wall_*. Writes the factors beta_i. After compute_density.
  void compute_factors(const NeighbourLists& nl, const Particles& p);
  // Reads position, velocity, density, wall_*. Writes velocity and pressure. Returns the
  // iterations. Needs the factors of these positions.
  int correct_density(const NeighbourLists& nl, Particles& p, double dt);
  // Reads position, velocity, density, wall_*, neighbour_count, wall_neighbours. Writes
  // velocity and the factors of these positions (for this and the next correct_density).
  int correct_divergence(const NeighbourLists& nl, Particles& p, double dt);

  const DfsphCounts& counts() const { return counts_; }
  void restore_counts(const DfsphCounts& counts) { counts_ = counts; }  // from a checkpoint
  const std::vector<double>& factors() const { return factor_; }

  // The two operators the solves are made of, at the factors' positions (for tests):
  // a(pi) = -sum_j m_j (pi_i + pi_j) g_ij - f pi_i w_i, and D(field) (above).
  std::vector<Vec3> pressure_acceleration(const NeighbourLists& nl, const Particles& p,
                                          const std::vector<double>& pi);
  std::vector<double> density_change(const NeighbourLists& nl, const Particles& p,
                                     const std::vector<Vec3>& field);

 private:
  Vec3 wall_gradient(const Particles& p, std::size_t i) const;
  // D_i(field) into rate_ (field: velocities, or trial_); with `factors` also beta_i into
  // factor_ (one pass for both).
  void rates(const NeighbourLists& nl, const Particles& p, const Vec3* field, bool factors);
  void accelerations(const NeighbourLists& nl, const Particles& p);  // a(stiffness_) into trial_
  double positive_mean(const std::vector<double>& r);  // mean max(r_i, 0), in fixed blocks
  int solve(const NeighbourLists& nl, Particles& p, double dt, double gain, double error_scale,
            const std::vector<std::uint8_t>* left_out, int minimum, double& error);

  const Model& model_;
  const SphConstants& k_;
  PairCode code_;
  double wall_factor_;  // f
  double
      divergence_minimum_;  // neighbours (wall share counted) to take part in the divergence solve
  std::vector<double> factor_;  // beta_i, 1 / (kg/m^4)^2
  std::vector<float>
      gradient_;  // g_ij = W'(r) / r of each list entry, 1/m^5, at the factors' positions
  std::vector<double> rate_;       // D_i(v), kg/m^3/s
  std::vector<double> residual_;   // r_i, kg/m^3 (density) or kg/m^3/s (divergence)
  std::vector<double> stiffness_;  // pi_i of this iteration's direction, p / rho^2
  std::vector<double> change_;     // the residual's change per unit step, on the active particles
  std::vector<Vec3> trial_;        // a(stiffness_), m/s^2
  std::vector<double> total_;      // sum of the steps' pi_i over a solve
  std::vector<std::uint8_t> left_out_;  // divergence solve: a neighbourhood too thin
  std::vector<Vec3> last_trial_;        // the last step's direction: a, pi, residual change
  std::vector<double> last_stiffness_;
  std::vector<double> last_change_;
  DfsphCounts counts_;
};

}  // namespace droplet
