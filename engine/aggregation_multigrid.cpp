#define EIGEN_DONT_PARALLELIZE  // serial, the same bits at any thread count (vapour_field.cpp)
#include "engine/aggregation_multigrid.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace droplet {

namespace {
// Below this many unknowns a level is solved exactly: a sparse Cholesky factor of a few
// thousand rows costs less than the cycles it saves.
constexpr std::size_t kCoarsestUnknowns = 3000;
constexpr int kMaxLevels = 12;
}  // namespace

struct AggregationMultigrid::Coarsest {
  Eigen::SimplicialLDLT<Matrix> factor;
};

AggregationMultigrid::~AggregationMultigrid() = default;

AggregationMultigrid::Matrix AggregationMultigrid::matrix_of(const Rows& rows) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(rows.size() + rows.value.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto r = static_cast<int>(i);
    entries.emplace_back(r, r, rows.diagonal[i]);
    for (std::uint32_t e = rows.start[i]; e < rows.start[i + 1]; ++e)
      entries.emplace_back(r, static_cast<int>(rows.column[e]), rows.value[e]);
  }
  const auto n = static_cast<Eigen::Index>(rows.size());
  Matrix a(n, n);
  a.setFromTriplets(entries.begin(), entries.end());
  return a;
}

// One pass of pairwise aggregation: in row order, a free unknown joins the free neighbour it
// is most strongly coupled to (-a_ij largest), if that coupling is at least a quarter of its
// strongest; otherwise it stays alone. Returns the aggregate of each unknown.
std::vector<std::uint32_t> AggregationMultigrid::pair_up(const Rows& a) {
  const std::size_t n = a.size();
  constexpr std::uint32_t kFree = 0xFFFFFFFFu;
  std::vector<std::uint32_t> parent(n, kFree);
  std::uint32_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (parent[i] != kFree) continue;
    double strongest = 0.0;
    for (std::uint32_t e = a.start[i]; e < a.start[i + 1]; ++e)
      strongest = std::max(strongest, -a.value[e]);
    std::uint32_t partner = kFree;
    double best = 0.0;
    for (std::uint32_t e = a.start[i]; e < a.start[i + 1]; ++e) {
      const std::uint32_t j = a.column[e];
      const double strength = -a.value[e];
      if (parent[j] == kFree && j != i && strength >= 0.25 * strongest && strength > best) {
        partner = j;  // the first of equals in row order
        best = strength;
      }
    }
    parent[i] = next;
    if (partner != kFree) parent[partner] = next;
    ++next;
  }
  return parent;
}

// Galerkin's P^T A P with P piecewise constant: every entry lands on its parents' pair; row by
// coarse row, the children's entries gathered in a dense row marker.
AggregationMultigrid::Rows AggregationMultigrid::galerkin(const Rows& fine,
                                                          const std::vector<std::uint32_t>& parent,
                                                          std::size_t coarse_n) {
  const std::size_t n = fine.size();
  std::vector<std::uint32_t> child_start(coarse_n + 1, 0), children(n);
  for (std::size_t r = 0; r < n; ++r) ++child_start[parent[r] + 1];
  for (std::size_t c = 0; c < coarse_n; ++c) child_start[c + 1] += child_start[c];
  {
    std::vector<std::uint32_t> fill(child_start.begin(), child_start.end() - 1);
    for (std::size_t r = 0; r < n; ++r) children[fill[parent[r]]++] = static_cast<std::uint32_t>(r);
  }
  Rows coarse_rows;
  coarse_rows.diagonal.assign(coarse_n, 0.0);
  std::vector<std::int64_t> slot(coarse_n, -1);  // where column J sits in the current row
  for (std::size_t I = 0; I < coarse_n; ++I) {
    const std::size_t row_first = coarse_rows.column.size();
    for (std::uint32_t k = child_start[I]; k < child_start[I + 1]; ++k) {
      const std::uint32_t i = children[k];
      coarse_rows.diagonal[I] += fine.diagonal[i];
      for (std::uint32_t e = fine.start[i]; e < fine.start[i + 1]; ++e) {
        const std::uint32_t J = parent[fine.column[e]];
        if (J == I) {
          coarse_rows.diagonal[I] += fine.value[e];
        } else if (slot[J] < 0) {
          slot[J] = static_cast<std::int64_t>(coarse_rows.column.size());
          coarse_rows.column.push_back(J);
          coarse_rows.value.push_back(fine.value[e]);
        } else {
          coarse_rows.value[static_cast<std::size_t>(slot[J])] += fine.value[e];
        }
      }
    }
    for (std::size_t e = row_first; e < coarse_rows.column.size(); ++e)
      slot[coarse_rows.column[e]] = -1;
    coarse_rows.start.push_back(static_cast<std::uint32_t>(coarse_rows.column.size()));
  }
  return coarse_rows;
}

AggregationMultigrid::AggregationMultigrid(Rows rows) : coarsest_(std::make_unique<Coarsest>()) {
  if (rows.start.size() != rows.size() + 1 || rows.start.back() != rows.column.size() ||
      rows.column.size() != rows.value.size()) {
    throw std::invalid_argument(
        "AggregationMultigrid: row starts, columns and values do not match");
  }
  levels_.emplace_back();
  static_cast<Rows&>(levels_.back()) = std::move(rows);
  while (true) {
    Level& fine = levels_.back();
    const std::size_t n = fine.size();
    fine.inverse_diagonal.resize(n);
    for (std::size_t i = 0; i < n; ++i) fine.inverse_diagonal[i] = 1.0 / fine.diagonal[i];
    if (n <= kCoarsestUnknowns || static_cast<int>(levels_.size()) >= kMaxLevels) break;
    // Coarse unknowns: two passes of pairing each unknown with its most strongly coupled
    // free neighbour, so that aggregates of up to four follow the strong couplings (Notay
    // 2010), also where the cells are long and thin.
    std::vector<std::uint32_t> parent = pair_up(fine);
    std::size_t coarse_n = 0;
    for (std::uint32_t q : parent) coarse_n = std::max<std::size_t>(coarse_n, q + 1);
    {
      const Rows pairs = galerkin(fine, parent, coarse_n);
      const std::vector<std::uint32_t> second = pair_up(pairs);
      coarse_n = 0;
      for (std::uint32_t& q : parent) {
        q = second[q];
        coarse_n = std::max<std::size_t>(coarse_n, q + 1);
      }
    }
    if (2 * coarse_n > n) break;  // not coarsening any more: solve this level exactly
    Rows coarse_rows = galerkin(fine, parent, coarse_n);
    fine.parent = std::move(parent);
    levels_.emplace_back();
    static_cast<Rows&>(levels_.back()) = std::move(coarse_rows);
  }
  levels_.back().parent.clear();
  coarsest_->factor.compute(matrix_of(levels_.back()));
  if (coarsest_->factor.info() != Eigen::Success) {
    throw std::runtime_error(
        "AggregationMultigrid: the coarsest operator is not positive definite");
  }
  residual_.resize(levels_.size());
  coarse_b_.resize(levels_.size());
  coarse_x_.resize(levels_.size());
}

void AggregationMultigrid::multiply(const Level& l, const Eigen::VectorXd& x,
                                    Eigen::VectorXd& y) const {
  const std::size_t n = l.size();
  y.resize(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    double sum = l.diagonal[i] * x[static_cast<Eigen::Index>(i)];
    for (std::uint32_t e = l.start[i]; e < l.start[i + 1]; ++e) sum += l.value[e] * x[l.column[e]];
    y[static_cast<Eigen::Index>(i)] = sum;
  }
}

std::size_t AggregationMultigrid::unknowns(int level) const {
  return levels_[static_cast<std::size_t>(level)].size();
}

void AggregationMultigrid::cycle(std::size_t level, const Eigen::VectorXd& b,
                                 Eigen::VectorXd& x) const {
  if (level + 1 == levels_.size()) {
    x = coarsest_->factor.solve(b);
    return;
  }
  const Level& l = levels_[level];
  const std::size_t n = l.size();
  x.setZero(static_cast<Eigen::Index>(n));
  auto relax = [&](std::size_t i) {
    double sum = b[static_cast<Eigen::Index>(i)];
    for (std::uint32_t e = l.start[i]; e < l.start[i + 1]; ++e) sum -= l.value[e] * x[l.column[e]];
    x[static_cast<Eigen::Index>(i)] = sum * l.inverse_diagonal[i];
  };
  for (std::size_t i = 0; i < n; ++i) relax(i);  // forward Gauss-Seidel
  Eigen::VectorXd& r = residual_[level];
  multiply(l, x, r);
  r = b - r;
  Eigen::VectorXd& cb = coarse_b_[level];
  cb.setZero(static_cast<Eigen::Index>(levels_[level + 1].size()));
  for (std::size_t i = 0; i < n; ++i) cb[l.parent[i]] += r[static_cast<Eigen::Index>(i)];
  Eigen::VectorXd& cx = coarse_x_[level];
  cycle(level + 1, cb, cx);
  for (std::size_t i = 0; i < n; ++i) x[static_cast<Eigen::Index>(i)] += cx[l.parent[i]];
  // Backward Gauss-Seidel: the adjoint of the forward sweep, so the cycle is symmetric.
  for (std::size_t i = n; i-- > 0;) relax(i);
}

void AggregationMultigrid::precondition(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  cycle(0, r, z);
}

MultigridSolve AggregationMultigrid::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x,
                                           double tolerance, int max_iterations) const {
  const Level& a = levels_.front();
  MultigridSolve out;
  const double b_norm2 = b.squaredNorm();
  if (b_norm2 == 0.0) {
    x.setZero(static_cast<Eigen::Index>(a.size()));
    return out;
  }
  const double threshold = tolerance * tolerance * b_norm2;
  Eigen::VectorXd r, z, p, q;
  multiply(a, x, r);
  r = b - r;
  double r_norm2 = r.squaredNorm();
  precondition(r, z);
  p = z;
  double rz = r.dot(z);
  int k = 0;
  while (r_norm2 > threshold && k < max_iterations) {
    multiply(a, p, q);
    const double alpha = rz / p.dot(q);
    x += alpha * p;
    r -= alpha * q;
    r_norm2 = r.squaredNorm();
    ++k;
    if (r_norm2 <= threshold) break;
    precondition(r, z);
    const double rz_next = r.dot(z);
    p = z + (rz_next / rz) * p;
    rz = rz_next;
  }
  out.iterations = k;
  out.error = std::sqrt(r_norm2 / b_norm2);
  return out;
}

}  // namespace droplet
