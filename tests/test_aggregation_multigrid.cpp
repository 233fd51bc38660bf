// The multigrid-preconditioned CG of the vapour field (engine/aggregation_multigrid.h) on 3D
// Poisson problems whose answer the test checks by itself: the residual it reports is the one
// the test computes, the cycle is a symmetric positive definite operator (CG's requirement), and
// it needs far fewer iterations than Jacobi-preconditioned CG, on a uniform box and on a
// stretched grid with a hole (the vapour grid's shape: cells growing away from a core, liquid
// cells held fixed).
#include <gtest/gtest.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "engine/aggregation_multigrid.h"

namespace droplet {
namespace {

struct Problem {
  AggregationMultigrid::Rows rows;
  std::vector<std::array<std::uint32_t, 3>> cell;
  Eigen::SparseMatrix<double> matrix;  // the same operator, for the checks and for Jacobi CG
};

// The finite-volume Laplacian on an n^3 grid whose cell widths grow by `stretch` from the
// middle out, u = 0 on the outer faces and in the cells of a ball of radius `hole` (cells)
// about the centre (those are not unknowns; their links go to the diagonal).
Problem poisson(int n, double stretch, double hole) {
  std::vector<double> width(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    width[static_cast<std::size_t>(i)] = std::pow(stretch, std::abs(2 * i - n + 1) / 2);
  std::vector<double> centre(static_cast<std::size_t>(n));
  double x = 0.0;
  for (int i = 0; i < n; ++i) {
    centre[static_cast<std::size_t>(i)] = x + 0.5 * width[static_cast<std::size_t>(i)];
    x += width[static_cast<std::size_t>(i)];
  }
  auto index = [n](int i, int j, int k) { return i + n * (j + n * k); };
  auto inside_hole = [&](int i, int j, int k) {
    const double c = 0.5 * (n - 1);
    return std::hypot(i - c, j - c, k - c) < hole;
  };
  std::vector<std::int32_t> unknown(static_cast<std::size_t>(n * n * n), -1);
  Problem p;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (!inside_hole(i, j, k)) {
          unknown[static_cast<std::size_t>(index(i, j, k))] =
              static_cast<std::int32_t>(p.cell.size());
          p.cell.push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j),
                            static_cast<std::uint32_t>(k)});
        }
  std::vector<Eigen::Triplet<double>> entries;
  for (const auto& c : p.cell) {
    const int ijk[3] = {static_cast<int>(c[0]), static_cast<int>(c[1]), static_cast<int>(c[2])};
    const auto row = static_cast<int>(p.rows.size());
    double diagonal = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double area = width[static_cast<std::size_t>(ijk[(a + 1) % 3])] *
                          width[static_cast<std::size_t>(ijk[(a + 2) % 3])];
      for (int step : {-1, 1}) {
        int q[3] = {ijk[0], ijk[1], ijk[2]};
        q[a] += step;
        const bool outside = q[a] < 0 || q[a] >= n;
        const double distance = outside ? 0.5 * width[static_cast<std::size_t>(ijk[a])]
                                        : std::abs(centre[static_cast<std::size_t>(q[a])] -
                                                   centre[static_cast<std::size_t>(ijk[a])]);
        const double g = area / distance;
        diagonal += g;
        if (outside) continue;
        const std::int32_t col = unknown[static_cast<std::size_t>(index(q[0], q[1], q[2]))];
        if (col < 0) continue;  // a held cell: its value 0 enters through the diagonal
        p.rows.column.push_back(static_cast<std::uint32_t>(col));
        p.rows.value.push_back(-g);
        entries.emplace_back(row, col, -g);
      }
    }
    p.rows.diagonal.push_back(diagonal);
    p.rows.start.push_back(static_cast<std::uint32_t>(p.rows.column.size()));
    entries.emplace_back(row, row, diagonal);
  }
  p.matrix.resize(static_cast<Eigen::Index>(p.cell.size()),
                  static_cast<Eigen::Index>(p.cell.size()));
  p.matrix.setFromTriplets(entries.begin(), entries.end());
  return p;
}

Eigen::VectorXd random_vector(Eigen::Index n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

void expect_solves_faster_than_jacobi(const Problem& p, double tolerance) {
  const AggregationMultigrid mg(p.rows);
  ASSERT_GE(mg.levels(), 3);
  const Eigen::VectorXd b = random_vector(p.matrix.rows(), 3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(p.matrix.rows());
  const MultigridSolve s = mg.solve(b, x, tolerance, 1000);
  const double residual = (b - p.matrix * x).norm() / b.norm();
  EXPECT_LE(residual, tolerance);
  EXPECT_NEAR(s.error, residual, 1e-3 * tolerance);
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> jacobi;
  jacobi.setTolerance(tolerance);
  jacobi.compute(p.matrix);
  const Eigen::VectorXd y = jacobi.solve(b);
  EXPECT_LE((x - y).norm(), 1e-5 * y.norm());
  // A V-cycle costs about four of Jacobi's iterations: it has to take at most a quarter of
  // them to be worth it (measured: 15 against 145 and 22 against 195; bench/bench_vapour.cpp
  // for the time).
  std::printf("multigrid %d jacobi %ld\n", s.iterations, static_cast<long>(jacobi.iterations()));
  EXPECT_LT(4 * s.iterations, jacobi.iterations())
      << s.iterations << " against Jacobi's " << jacobi.iterations();
}

TEST(AggregationMultigrid, SolvesTheUniformBoxInAFractionOfJacobisIterations) {
  expect_solves_faster_than_jacobi(poisson(40, 1.0, 0.0), 1e-8);
}

TEST(AggregationMultigrid, SolvesAStretchedGridWithAHeldBall) {
  expect_solves_faster_than_jacobi(poisson(40, 1.1, 6.0), 1e-8);
}

TEST(AggregationMultigrid, TheCycleIsSymmetricAndPositive) {
  const Problem p = poisson(24, 1.1, 4.0);
  const AggregationMultigrid mg(p.rows);
  const Eigen::VectorXd u = random_vector(p.matrix.rows(), 1),
                        v = random_vector(p.matrix.rows(), 2);
  Eigen::VectorXd mu, mv;
  mg.precondition(u, mu);
  mg.precondition(v, mv);
  EXPECT_NEAR(v.dot(mu), u.dot(mv), 1e-12 * mu.norm() * v.norm());
  EXPECT_GT(u.dot(mu), 0.0);
  EXPECT_GT(v.dot(mv), 0.0);
}

TEST(AggregationMultigrid, RejectsRowsThatDoNotMatch) {
  Problem p = poisson(8, 1.0, 0.0);
  p.rows.start.pop_back();
  EXPECT_THROW(AggregationMultigrid{p.rows}, std::invalid_argument);
}

}  // namespace
}  // namespace droplet
