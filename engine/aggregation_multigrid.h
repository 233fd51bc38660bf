// Conjugate gradients preconditioned by one multigrid V-cycle, for the vapour field's
// symmetric positive definite operator on a Cartesian grid (engine/vapour_field.*).
//
// The hierarchy is pairwise aggregation (Notay 2010, "An aggregation-based algebraic multigrid
// method"): each unknown is paired with its most strongly coupled free neighbour, twice, so an
// aggregate of up to four unknowns is one coarse unknown (piecewise constant prolongation P);
// the coarse operator is Galerkin's P^T A P; and so on down to a few thousand unknowns that a
// sparse Cholesky factor solves exactly. Smoothing is one forward Gauss-Seidel sweep before
// the coarse correction and one backward sweep after it, so the cycle is a symmetric operator,
// as CG needs. Piecewise constant prolongation makes the coarse correction too small by about
// half on the Laplacian (Braess 1995), but scaling it up did not pay here: on a sphere of
// R / 20 cells (bench/bench_vapour.cpp) CG took 65, 93 and 136 iterations with the correction
// scaled by 1, 1.5 and 2. Everything is serial and in a fixed order: the same bits whatever the
// thread count.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Sparse>

namespace droplet {

struct MultigridSolve {
  int iterations = 0;
  double error = 0.0;  // |b - A x| / |b| reached
};

class AggregationMultigrid {
 public:
  using Matrix = Eigen::SparseMatrix<double>;

  // A symmetric positive definite operator by rows: row r's diagonal, and its other entries
  // value[e] in column[e] for e in [start[r], start[r + 1]) (both triangles). `cell[r]`: the
  // (No geometry: the aggregates follow the matrix.)
  struct Rows {
    std::vector<std::uint32_t> start{0}, column;
    std::vector<double> value, diagonal;
    std::size_t size() const { return diagonal.size(); }
  };
  explicit AggregationMultigrid(Rows rows);
  ~AggregationMultigrid();

  // CG from the guess in x until |b - A x| <= tolerance |b| or max_iterations.
  MultigridSolve solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, double tolerance,
                       int max_iterations) const;

  // z = M^-1 r, one V-cycle from zero (public for the symmetry test).
  void precondition(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

  int levels() const { return static_cast<int>(levels_.size()); }
  std::size_t unknowns(int level) const;

 private:
  struct Level : Rows {
    std::vector<double> inverse_diagonal;
    std::vector<std::uint32_t> parent;  // the coarse unknown of each unknown (empty: coarsest)
  };
  static Matrix matrix_of(const Rows& rows);
  static std::vector<std::uint32_t> pair_up(const Rows& a);
  static Rows galerkin(const Rows& fine, const std::vector<std::uint32_t>& parent,
                       std::size_t coarse_n);
  void multiply(const Level& l, const Eigen::VectorXd& x, Eigen::VectorXd& y) const;
  void cycle(std::size_t level, const Eigen::VectorXd& b, Eigen::VectorXd& x) const;

  std::vector<Level> levels_;
  struct Coarsest;
  std::unique_ptr<Coarsest> coarsest_;
  mutable std::vector<Eigen::VectorXd> residual_, coarse_b_, coarse_x_;  // per level scratch
};

}  // namespace droplet
