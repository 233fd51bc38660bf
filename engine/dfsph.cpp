#include "engine/dfsph.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/pair_lanes.h"
#include "engine/parallel.h"

namespace droplet {

namespace {

// The pair loops are written once (engine/dfsph_pairs.inl) and built for baseline x86-64 and
// for AVX2, with the same bits (engine/pair_lanes.h, DfsphPasses.Avx2AndBaselineGiveTheSameBits).

// Every solve takes at least one step: without it a small time step would leave each step's
// compression uncorrected until the mean reached the tolerance, and a steady load (gravity,
// cohesion) would get its balancing pressure only now and then (measured: a cohesive drop at
// dt = 1e-5 s flew apart).
constexpr int kDensityMinimumIterations = 1;
constexpr int kDivergenceMinimumIterations = 1;

// Sums over the particles are taken in blocks of this many, each in index order, and the blocks
// added in block order: the same bits for any thread count.
constexpr std::size_t kSumBlock = 4096;

template <std::size_t K, class Term>
std::array<double, K> fixed_sums(std::size_t n, Term term) {
  const std::size_t blocks = (n + kSumBlock - 1) / kSumBlock;
  std::vector<std::array<double, K>> partial(blocks);
#pragma omp parallel for schedule(static) if (static_cast <std::int64_t>(n) >= \
                                              kLightLoopParallelMin)
  for (std::int64_t b = 0; b < static_cast<std::int64_t>(blocks); ++b) {
    const std::size_t begin = static_cast<std::size_t>(b) * kSumBlock;
    const std::size_t end = std::min(n, begin + kSumBlock);
    std::array<double, K> s{};
    for (std::size_t i = begin; i < end; ++i) {
      const std::array<double, K> t = term(i);
      for (std::size_t k = 0; k < K; ++k) s[k] += t[k];
    }
    partial[static_cast<std::size_t>(b)] = s;
  }
  std::array<double, K> total{};
  for (const std::array<double, K>& s : partial)
    for (std::size_t k = 0; k < K; ++k) total[k] += s[k];
  return total;
}

// What a pair pass needs of the kernel: grad_i W = g(r) x_ij with
// g = dW/dr / r = sigma / h (3 s^2 - 0.75 t^2) / r, t = (2 - q)+, s = (1 - q)+, q = r / h
// (CubicSplineKernel::derivative, the same operations; engine/dfsph_pairs.inl). r = 0 is taken
// as r = h: then x_ij = 0 and the pair adds nothing.
struct PairKernel {
  double inv_h, sigma_inv_h, h2;
  explicit PairKernel(const CubicSplineKernel& k)
      : inv_h(k.inv_h()), sigma_inv_h(k.sigma() * k.inv_h()), h2(k.h() * k.h()) {}
};

// The last one to three pairs of a list from entry s: d[c][l] = origin[c] - xyz_j[c] for
// entry s + l, zeros past the end of the list.
void tail_differences(const double* xyz, const NeighbourList& list, std::size_t s,
                      const Vec3& origin, double (*d)[kLanes]) {
  for (std::size_t l = 0; l < kLanes; ++l) {
    if (s + l < list.size()) {
      const double* xj = xyz + 3 * std::size_t{list[s + l]};
      d[0][l] = origin[0] - xj[0], d[1][l] = origin[1] - xj[1], d[2][l] = origin[2] - xj[2];
    } else {
      d[0][l] = d[1][l] = d[2][l] = 0.0;
    }
  }
}

// What one pass reads. `gradient` holds g_ij (as float) for every entry of the lists, at the
// list's offset: the factor pass writes it (the positions stay through each solve), the other
// passes read it instead of evaluating the kernel again (a square root and a division a pair).
struct Pass {
  const NeighbourLists& nl;
  const Particles& p;
  PairKernel kernel;
  const double* position;
  const double* velocity;  // the field D is taken of: velocities, or a trial acceleration
  float* gradient;
};

// What the density change pass sums for a particle (engine/dfsph_pairs.inl, rate).
struct RateSums {
  double rate;
  Vec3 s;
  double q;
};

namespace baseline {
using Lanes = Lanes2;
#include "engine/dfsph_pairs.inl"
}  // namespace baseline

DROPLET_AVX2_BEGIN
namespace avx2 {
using Lanes = Lanes4;
#include "engine/dfsph_pairs.inl"
}  // namespace avx2
DROPLET_AVX2_END

}  // namespace

DfsphSolver::DfsphSolver(const Model& model, const SphConstants& k, PairCode code)
    : model_(model),
      k_(k),
      code_(code),
      wall_factor_(model.fluid.wall_pressure == WallPressure::consistent ? 1.0 : 2.0),
      divergence_minimum_(0.6 * lattice_neighbour_count(model.fluid.smoothing_ratio)) {}

// -rho0 G(d_i) n_i, the gradient of i's wall share of the density; zero away from walls.
Vec3 DfsphSolver::wall_gradient(const Particles& p, std::size_t i) const {
  const double d = p.wall_distance(i);
  if (p.wall_surface(i) < 0 || !(d < k_.kernel.support())) return Vec3::Zero();
  return -model_.fluid.rest_density * k_.wall.density_gradient(d) * p.wall_normal(i);
}

void DfsphSolver::rates(const NeighbourLists& nl, const Particles& p, const Vec3* field,
                        bool factors) {
  const std::size_t n = p.size();
  rate_.resize(n);
  if (factors) {
    factor_.resize(n);
    gradient_.resize(nl.total());
  }
  const Pass pass{
      nl, p, PairKernel(k_.kernel), packed_xyz(p.position), field->data(), gradient_.data()};
  const bool avx2 = code_ == PairCode::avx2;
  const double m = k_.particle_mass;
  const double f = wall_factor_;
  // A denominator below this is a particle without neighbours: it gets no pressure of its own.
  const double scale = m * k_.kernel.sigma() * k_.kernel.inv_h();
  const double tiny = 1e-12 * scale * scale;
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(n); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3 w = wall_gradient(p, i);
    if (factors) {
      const RateSums sums = avx2 ? avx2::rate<true>(pass, i) : baseline::rate<true>(pass, i);
      rate_[i] = m * sums.rate + w.dot(field[i]);
      const Vec3 S = m * sums.s;
      const double denominator = (S + f * w).dot(S + w) + m * m * sums.q;
      factor_[i] = denominator > tiny ? 1.0 / denominator : 0.0;
    } else {
      const RateSums sums = avx2 ? avx2::rate<false>(pass, i) : baseline::rate<false>(pass, i);
      rate_[i] = m * sums.rate + w.dot(field[i]);
    }
  }
}

void DfsphSolver::accelerations(const NeighbourLists& nl, const Particles& p) {
  const std::size_t n = p.size();
  trial_.resize(n);
  const Pass pass{nl, p, PairKernel(k_.kernel), packed_xyz(p.position), nullptr, gradient_.data()};
  const bool avx2 = code_ == PairCode::avx2;
  const double m = k_.particle_mass;
  const double f = wall_factor_;
  const double* pi = stiffness_.data();
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < static_cast<std::int64_t>(n); ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3 sum = avx2 ? avx2::pressure(pass, pi, i) : baseline::pressure(pass, pi, i);
    trial_[i] = -m * sum - f * pi[i] * wall_gradient(p, i);
  }
}

double DfsphSolver::positive_mean(const std::vector<double>& r) {
  const std::array<double, 1> sum = fixed_sums<1>(
      r.size(), [&](std::size_t i) { return std::array<double, 1>{std::max(r[i], 0.0)}; });
  return r.empty() ? 0.0 : sum[0] / static_cast<double>(r.size());
}

void DfsphSolver::compute_factors(const NeighbourLists& nl, const Particles& p) {
  rates(nl, p, p.velocity.data(), true);
}

std::vector<Vec3> DfsphSolver::pressure_acceleration(const NeighbourLists& nl, const Particles& p,
                                                     const std::vector<double>& pi) {
  stiffness_ = pi;
  accelerations(nl, p);
  return trial_;
}

std::vector<double> DfsphSolver::density_change(const NeighbourLists& nl, const Particles& p,
                                                const std::vector<Vec3>& field) {
  rates(nl, p, field.data(), false);
  return rate_;
}

// The iteration both solvers share (engine/dfsph.h): residual_ holds what is to be removed
// (> 0 where compressed); `gain` turns a residual into pi (1 / dt^2 or 1 / dt), and a residual
// changes by D(a(pi)) / gain per unit step along pi. `left_out` (may be null) marks particles
// whose residual is held at 0.
int DfsphSolver::solve(const NeighbourLists& nl, Particles& p, double dt, double gain,
                       double error_scale, const std::vector<std::uint8_t>* left_out, int minimum,
                       double& error) {
  const std::size_t n = p.size();
  const auto count = static_cast<std::int64_t>(n);
  stiffness_.resize(n);
  change_.resize(n);
  last_trial_.assign(n, Vec3::Zero());
  last_stiffness_.assign(n, 0.0);
  last_change_.assign(n, 0.0);
  const double tolerance = model_.fluid.density_tolerance;
  const int most = model_.fluid.max_solver_iterations;
  auto kept = [&](std::size_t i) { return left_out == nullptr || !(*left_out)[i]; };
  int iterations = 0;
  error = positive_mean(residual_) * error_scale;
  while ((error > tolerance || iterations < minimum) && iterations < most) {
    // The Jacobi direction: each compressed particle's own pi for its own residual.
#pragma omp parallel for schedule(static) if (count >= kLightLoopParallelMin)
    for (std::int64_t ii = 0; ii < count; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      stiffness_[i] = gain * factor_[i] * std::max(residual_[i], 0.0);
    }
    accelerations(nl, p);                // a(pi) into trial_
    rates(nl, p, trial_.data(), false);  // D(a(pi)) into rate_
#pragma omp parallel for schedule(static) if (count >= kLightLoopParallelMin)
    for (std::int64_t ii = 0; ii < count; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      change_[i] = kept(i) ? rate_[i] / gain : 0.0;  // the residual's change per unit step
    }
    // The steps along this direction and the last step's that leave the least squared residual
    // on the compressed particles (a minimal residual over two directions; the last one is
    // zero in the first iteration).
    const std::array<double, 5> d = fixed_sums<5>(n, [&](std::size_t i) {
      const bool active = residual_[i] > 0.0 && kept(i);
      const double c1 = active ? change_[i] : 0.0, c2 = active ? last_change_[i] : 0.0;
      return std::array<double, 5>{c1 * c1, c1 * c2, c2 * c2, residual_[i] * c1, residual_[i] * c2};
    });
    double s1 = 0.0, s2 = 0.0;
    const double det = d[0] * d[2] - d[1] * d[1];
    if (d[2] > 0.0 && det > 1e-12 * d[0] * d[2]) {
      s1 = (-d[3] * d[2] + d[4] * d[1]) / det;
      s2 = (-d[4] * d[0] + d[3] * d[1]) / det;
    } else if (d[0] > 0.0) {
      s1 = -d[3] / d[0];
    }
    if (!(s1 != 0.0 || s2 != 0.0) || !(d[0] > 0.0)) break;
#pragma omp parallel for schedule(static) if (count >= kLightLoopParallelMin)
    for (std::int64_t ii = 0; ii < count; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      const Vec3 a = s1 * trial_[i] + s2 * last_trial_[i];
      const double pi = s1 * stiffness_[i] + s2 * last_stiffness_[i];
      const double change = s1 * change_[i] + s2 * last_change_[i];
      p.velocity[i] += dt * a;
      total_[i] += pi;
      // Exact: the residual is linear in the velocities, and the positions stay.
      residual_[i] = kept(i) ? residual_[i] + change : 0.0;
      last_trial_[i] = a, last_stiffness_[i] = pi, last_change_[i] = change;
    }
    error = positive_mean(residual_) * error_scale;
    ++iterations;
  }
  return iterations;
}

int DfsphSolver::correct_density(const NeighbourLists& nl, Particles& p, double dt) {
  const std::size_t n = p.size();
  const auto count = static_cast<std::int64_t>(n);
  const double rho0 = model_.fluid.rest_density;
  residual_.resize(n);
  total_.assign(n, 0.0);
  rates(nl, p, p.velocity.data(), false);
#pragma omp parallel for schedule(static) if (count >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < count; ++ii) {  // r_i = rho_i + dt D_i(v) - rho0
    const auto i = static_cast<std::size_t>(ii);
    residual_[i] = p.density[i] + dt * rate_[i] - rho0;
  }
  double error = 0.0;
  const int iterations =
      solve(nl, p, dt, 1.0 / (dt * dt), 1.0 / rho0, nullptr, kDensityMinimumIterations, error);
  // p = rho^2 sum pi: the pressure of the step (Pa).
#pragma omp parallel for schedule(static) if (count >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < count; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    p.pressure[i] = total_[i] * p.density[i] * p.density[i];
  }
  ++counts_.density_solves;
  counts_.density_iterations += iterations;
  counts_.density_error = error;
  if (error > model_.fluid.density_tolerance) ++counts_.unconverged;
  return iterations;
}

int DfsphSolver::correct_divergence(const NeighbourLists& nl, Particles& p, double dt) {
  const std::size_t n = p.size();
  const auto count = static_cast<std::int64_t>(n);
  const double rho0 = model_.fluid.rest_density;
  residual_.resize(n);
  left_out_.resize(n);
  total_.assign(n, 0.0);
  rates(nl, p, p.velocity.data(), true);  // and the factors, for this and the next density solve
#pragma omp parallel for schedule(static) if (count >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < count; ++ii) {  // r_i = D_i(v) where the neighbourhood is full
    const auto i = static_cast<std::size_t>(ii);
    left_out_[i] = p.neighbour_count[i] + p.wall_neighbours(i) < divergence_minimum_;
    residual_[i] = left_out_[i] ? 0.0 : rate_[i];
  }
  double error = 0.0;
  const int iterations =
      solve(nl, p, dt, 1.0 / dt, dt / rho0, &left_out_, kDivergenceMinimumIterations, error);
  // Its pressure adds to the constant-density solve's: both change the velocity by dt a(pi)
  // within the step, and at rest they share the load of gravity (at a short step the divergence
  // solve carries half of it), so `pressure` is the pressure of both solves (Pa).
#pragma omp parallel for schedule(static) if (count >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < count; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    p.pressure[i] += total_[i] * p.density[i] * p.density[i];
  }
  ++counts_.divergence_solves;
  counts_.divergence_iterations += iterations;
  counts_.divergence_error = error;
  if (error > model_.fluid.density_tolerance) ++counts_.unconverged;
  return iterations;
}

}  // namespace droplet
