#include "engine/dfsph.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <immintrin.h>

#include "engine/parallel.h"

namespace droplet {

namespace {

// Each pair sum in kLanes partial sums, entry e of a list into partial e % kLanes, added in a
// fixed order (as engine/sph.cpp): the baseline code (one pair at a time) and the AVX2 code
// (four at a time) do the same operations in the same order, so they give the same bits
// (DfsphPasses.Avx2AndBaselineGiveTheSameBits). No build fuses multiply-adds.
constexpr std::size_t kLanes = 4;

double sum_lanes(const double (&lane)[kLanes]) { return (lane[0] + lane[1]) + (lane[2] + lane[3]); }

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
// (CubicSplineKernel::derivative, the same operations). r = 0 is taken as r = h: then x_ij = 0
// and the pair adds nothing.
struct PairKernel {
  double inv_h, sigma_inv_h, h2;
  explicit PairKernel(const CubicSplineKernel& k)
      : inv_h(k.inv_h()), sigma_inv_h(k.sigma() * k.inv_h()), h2(k.h() * k.h()) {}

  double gradient_over_r(double r2) const {
    const double r = std::sqrt(r2 > 0.0 ? r2 : h2);
    const double q = r * inv_h;
    const double t = std::max(0.0, 2.0 - q);
    const double s = std::max(0.0, 1.0 - q);
    return sigma_inv_h * (3.0 * s * s - 0.75 * t * t) / r;
  }
};

// The same with AVX2, four pairs at once.
struct PairKernel4 {
  __m256d inv_h, sigma_inv_h, h2, zero, one, two, three, three_quarters;
  [[gnu::target("avx2")]] explicit PairKernel4(const PairKernel& k)
      : inv_h(_mm256_set1_pd(k.inv_h)),
        sigma_inv_h(_mm256_set1_pd(k.sigma_inv_h)),
        h2(_mm256_set1_pd(k.h2)),
        zero(_mm256_setzero_pd()),
        one(_mm256_set1_pd(1.0)),
        two(_mm256_set1_pd(2.0)),
        three(_mm256_set1_pd(3.0)),
        three_quarters(_mm256_set1_pd(0.75)) {}

  [[gnu::target("avx2"), gnu::always_inline]] inline __m256d gradient_over_r(__m256d r2) const {
    const __m256d r = _mm256_sqrt_pd(_mm256_blendv_pd(h2, r2, _mm256_cmp_pd(r2, zero, _CMP_GT_OQ)));
    const __m256d q = _mm256_mul_pd(r, inv_h);
    const __m256d t = _mm256_max_pd(_mm256_sub_pd(two, q), zero);
    const __m256d s = _mm256_max_pd(_mm256_sub_pd(one, q), zero);
    return _mm256_div_pd(
        _mm256_mul_pd(sigma_inv_h,
                      _mm256_sub_pd(_mm256_mul_pd(_mm256_mul_pd(three, s), s),
                                    _mm256_mul_pd(_mm256_mul_pd(three_quarters, t), t))),
        r);
  }
};

// x, y, z of particles j[0..3] (Vec3 arrays as doubles; a masked load, so the double after the
// third is not read) into three vectors, one coordinate each (as engine/sph.cpp).
[[gnu::target("avx2"), gnu::always_inline]] inline void gather3(const double* base,
                                                                const std::uint32_t* j, __m256d& x,
                                                                __m256d& y, __m256d& z) {
  const __m256i first_three = _mm256_setr_epi64x(-1, -1, -1, 0);
  const __m256d a = _mm256_maskload_pd(base + 3 * std::size_t{j[0]}, first_three);
  const __m256d b = _mm256_maskload_pd(base + 3 * std::size_t{j[1]}, first_three);
  const __m256d c = _mm256_maskload_pd(base + 3 * std::size_t{j[2]}, first_three);
  const __m256d d = _mm256_maskload_pd(base + 3 * std::size_t{j[3]}, first_three);
  const __m256d ab_even = _mm256_unpacklo_pd(a, b), ab_odd = _mm256_unpackhi_pd(a, b);
  const __m256d cd_even = _mm256_unpacklo_pd(c, d), cd_odd = _mm256_unpackhi_pd(c, d);
  x = _mm256_permute2f128_pd(ab_even, cd_even, 0x20);
  y = _mm256_permute2f128_pd(ab_odd, cd_odd, 0x20);
  z = _mm256_permute2f128_pd(ab_even, cd_even, 0x31);
}

// The last one to three pairs of a list, padded to four with entries that add exactly zero:
// lane l holds entry s + l, or zeros.
[[gnu::target("avx2"), gnu::always_inline]] inline void gather3_tail(
    const double* base, const NeighbourList& list, std::size_t s, std::size_t n, __m256d& x,
    __m256d& y, __m256d& z, const Vec3& origin) {
  alignas(32) double d[3][4];
  for (std::size_t l = 0; l < 4; ++l) {
    if (s + l < n) {
      const double* xj = base + 3 * std::size_t{list[s + l]};
      d[0][l] = origin[0] - xj[0], d[1][l] = origin[1] - xj[1], d[2][l] = origin[2] - xj[2];
    } else {
      d[0][l] = d[1][l] = d[2][l] = 0.0;
    }
  }
  x = _mm256_load_pd(d[0]), y = _mm256_load_pd(d[1]), z = _mm256_load_pd(d[2]);
}

[[gnu::target("avx2"), gnu::always_inline]] inline double lanes_sum(__m256d v) {
  alignas(32) double lane[kLanes];
  _mm256_store_pd(lane, v);
  return sum_lanes(lane);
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

// ---- the density change D_i(v) = m sum_j g_ij (v_i - v_j) . x_ij (the wall term apart),
// and with `factors` also S_i = m sum_j g_ij x_ij and Q_i = m^2 sum_j |g_ij x_ij|^2 (and g_ij
// into the cache; without, g_ij from it).
struct RateSums {
  double rate;
  Vec3 s;
  double q;
};

template <bool kFactors>
RateSums rate_baseline(const Pass& f, std::size_t i) {
  const Vec3 xi = f.p.position[i];
  const double* own = f.velocity + 3 * i;
  const Vec3 vi(own[0], own[1], own[2]);
  const NeighbourList list = f.nl.of(i);
  float* const cache = f.gradient + f.nl.offset[i];
  double d[kLanes] = {}, sx[kLanes] = {}, sy[kLanes] = {}, sz[kLanes] = {}, q[kLanes] = {};
  for (std::size_t e = 0; e < list.size(); ++e) {
    const std::size_t l = e % kLanes;
    const double* xj = f.position + 3 * std::size_t{list[e]};
    const double* vj = f.velocity + 3 * std::size_t{list[e]};
    const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
    const double u = (vi[0] - vj[0]) * dx + (vi[1] - vj[1]) * dy + (vi[2] - vj[2]) * dz;
    if constexpr (kFactors) {
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double g = f.kernel.gradient_over_r(r2);
      cache[e] = static_cast<float>(g);
      d[l] += g * u;
      sx[l] += g * dx, sy[l] += g * dy, sz[l] += g * dz;
      q[l] += g * g * r2;
    } else {
      d[l] += static_cast<double>(cache[e]) * u;
    }
  }
  return {sum_lanes(d), Vec3(sum_lanes(sx), sum_lanes(sy), sum_lanes(sz)), sum_lanes(q)};
}

// Four cached g's (the last group of a list padded with zeros, which add nothing).
[[gnu::target("avx2"), gnu::always_inline]] inline __m256d cached4(const float* cache,
                                                                   std::size_t s, std::size_t n) {
  if (s + 4 <= n) return _mm256_cvtps_pd(_mm_loadu_ps(cache + s));
  alignas(16) float g[4];
  for (std::size_t l = 0; l < 4; ++l) g[l] = s + l < n ? cache[s + l] : 0.0f;
  return _mm256_cvtps_pd(_mm_load_ps(g));
}

template <bool kFactors>
[[gnu::target("avx2")]] RateSums rate_avx2(const Pass& f, std::size_t i) {
  const Vec3 xi = f.p.position[i];
  const double* own = f.velocity + 3 * i;
  const Vec3 vi(own[0], own[1], own[2]);
  const NeighbourList list = f.nl.of(i);
  float* const cache = f.gradient + f.nl.offset[i];
  const PairKernel4 k(f.kernel);
  const __m256d x_i = _mm256_set1_pd(xi[0]), y_i = _mm256_set1_pd(xi[1]),
                z_i = _mm256_set1_pd(xi[2]);
  const __m256d u_i = _mm256_set1_pd(vi[0]), v_i = _mm256_set1_pd(vi[1]),
                w_i = _mm256_set1_pd(vi[2]);
  __m256d d = k.zero, sx = k.zero, sy = k.zero, sz = k.zero, q = k.zero;
  const std::size_t n = list.size();
  // dx.. are x_i - x_j, du.. are v_i - v_j (zero in padding lanes); s the first entry.
  auto pairs = [&](std::size_t s, __m256d dx, __m256d dy, __m256d dz, __m256d du, __m256d dv,
                   __m256d dw) __attribute__((always_inline, target("avx2"))) {
    const __m256d u = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(du, dx), _mm256_mul_pd(dv, dy)),
                                    _mm256_mul_pd(dw, dz));
    if constexpr (kFactors) {
      const __m256d r2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                       _mm256_mul_pd(dz, dz));
      const __m256d g = k.gradient_over_r(r2);
      if (s + 4 <= n) {
        _mm_storeu_ps(cache + s, _mm256_cvtpd_ps(g));
      } else {
        alignas(16) float g4[4];
        _mm_store_ps(g4, _mm256_cvtpd_ps(g));
        for (std::size_t l = 0; s + l < n; ++l) cache[s + l] = g4[l];
      }
      d = _mm256_add_pd(d, _mm256_mul_pd(g, u));
      sx = _mm256_add_pd(sx, _mm256_mul_pd(g, dx));
      sy = _mm256_add_pd(sy, _mm256_mul_pd(g, dy));
      sz = _mm256_add_pd(sz, _mm256_mul_pd(g, dz));
      q = _mm256_add_pd(q, _mm256_mul_pd(_mm256_mul_pd(g, g), r2));
    } else {
      d = _mm256_add_pd(d, _mm256_mul_pd(cached4(cache, s, n), u));
    }
  };
  std::size_t s = 0;
  alignas(16) std::uint32_t chunk[NeighbourList::kChunk];
  for (; s + 4 <= n; s += 4) {
    __m256d xj, yj, zj, uj, vj, wj;
    if (s % NeighbourList::kChunk == 0)
      list.copy_indices(s, std::min(NeighbourList::kChunk, n - s), chunk);
    const std::uint32_t* const j = chunk + s % NeighbourList::kChunk;
    gather3(f.position, j, xj, yj, zj);
    gather3(f.velocity, j, uj, vj, wj);
    pairs(s, _mm256_sub_pd(x_i, xj), _mm256_sub_pd(y_i, yj), _mm256_sub_pd(z_i, zj),
          _mm256_sub_pd(u_i, uj), _mm256_sub_pd(v_i, vj), _mm256_sub_pd(w_i, wj));
  }
  if (s < n) {
    __m256d dx, dy, dz, du, dv, dw;
    gather3_tail(f.position, list, s, n, dx, dy, dz, xi);
    gather3_tail(f.velocity, list, s, n, du, dv, dw, vi);
    pairs(s, dx, dy, dz, du, dv, dw);
  }
  return {lanes_sum(d), Vec3(lanes_sum(sx), lanes_sum(sy), lanes_sum(sz)), lanes_sum(q)};
}

// ---- the pressure acceleration's pair sum: sum_j g_ij (pi_i + pi_j) x_ij, g from the cache.
Vec3 pressure_baseline(const Pass& f, const double* pi, std::size_t i) {
  const Vec3 xi = f.p.position[i];
  const NeighbourList list = f.nl.of(i);
  const float* const cache = f.gradient + f.nl.offset[i];
  double ax[kLanes] = {}, ay[kLanes] = {}, az[kLanes] = {};
  for (std::size_t e = 0; e < list.size(); ++e) {
    const std::size_t l = e % kLanes;
    const std::size_t j = list[e];
    const double* xj = f.position + 3 * j;
    const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
    const double scalar = static_cast<double>(cache[e]) * (pi[i] + pi[j]);
    ax[l] += scalar * dx, ay[l] += scalar * dy, az[l] += scalar * dz;
  }
  return Vec3(sum_lanes(ax), sum_lanes(ay), sum_lanes(az));
}

[[gnu::target("avx2")]] Vec3 pressure_avx2(const Pass& f, const double* pi, std::size_t i) {
  const Vec3 xi = f.p.position[i];
  const NeighbourList list = f.nl.of(i);
  const float* const cache = f.gradient + f.nl.offset[i];
  const __m256d zero = _mm256_setzero_pd();
  const __m256d x_i = _mm256_set1_pd(xi[0]), y_i = _mm256_set1_pd(xi[1]),
                z_i = _mm256_set1_pd(xi[2]);
  const __m256d pi_i = _mm256_set1_pd(pi[i]);
  __m256d ax = zero, ay = zero, az = zero;
  const std::size_t n = list.size();
  auto pairs = [&](std::size_t s, __m256d dx, __m256d dy, __m256d dz, __m256d pi_j)
      __attribute__((always_inline, target("avx2"))) {
    const __m256d scalar = _mm256_mul_pd(cached4(cache, s, n), _mm256_add_pd(pi_i, pi_j));
    ax = _mm256_add_pd(ax, _mm256_mul_pd(scalar, dx));
    ay = _mm256_add_pd(ay, _mm256_mul_pd(scalar, dy));
    az = _mm256_add_pd(az, _mm256_mul_pd(scalar, dz));
  };
  std::size_t s = 0;
  alignas(16) std::uint32_t chunk[NeighbourList::kChunk];
  for (; s + 4 <= n; s += 4) {
    if (s % NeighbourList::kChunk == 0)
      list.copy_indices(s, std::min(NeighbourList::kChunk, n - s), chunk);
    const std::uint32_t* const j = chunk + s % NeighbourList::kChunk;
    __m256d xj, yj, zj;
    gather3(f.position, j, xj, yj, zj);
    pairs(s, _mm256_sub_pd(x_i, xj), _mm256_sub_pd(y_i, yj), _mm256_sub_pd(z_i, zj),
          _mm256_setr_pd(pi[j[0]], pi[j[1]], pi[j[2]], pi[j[3]]));
  }
  if (s < n) {
    __m256d dx, dy, dz;
    gather3_tail(f.position, list, s, n, dx, dy, dz, xi);
    alignas(32) double pj[4];  // padding lanes: g = 0 and x_ij = 0, any finite pi_j adds nothing
    for (std::size_t l = 0; l < 4; ++l) pj[l] = s + l < n ? pi[list[s + l]] : 0.0;
    pairs(s, dx, dy, dz, _mm256_load_pd(pj));
  }
  return Vec3(lanes_sum(ax), lanes_sum(ay), lanes_sum(az));
}

}  // namespace

DfsphSolver::DfsphSolver(const Model& model, const SphConstants& k, PairCode code)
    : model_(model),
      k_(k),
      code_(code),
      wall_factor_(model.fluid.wall_pressure == WallPressure::consistent ? 1.0 : 2.0),
      divergence_minimum_(0.6 * lattice_neighbour_count(model.fluid.smoothing_ratio)) {}

// -rho0 G(d_i) n_i, the gradient of i's wall share of the density; zero away from walls.
Vec3 DfsphSolver::wall_gradient(const Particles& p, std::size_t i) const {
  const double d = p.wall_distance[i];
  if (p.wall_surface[i] < 0 || !(d < k_.kernel.support())) return Vec3::Zero();
  return -model_.fluid.rest_density * k_.wall.density_gradient(d) * p.wall_normal[i];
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
      const RateSums sums = avx2 ? rate_avx2<true>(pass, i) : rate_baseline<true>(pass, i);
      rate_[i] = m * sums.rate + w.dot(field[i]);
      const Vec3 S = m * sums.s;
      const double denominator = (S + f * w).dot(S + w) + m * m * sums.q;
      factor_[i] = denominator > tiny ? 1.0 / denominator : 0.0;
    } else {
      const RateSums sums = avx2 ? rate_avx2<false>(pass, i) : rate_baseline<false>(pass, i);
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
    const Vec3 sum = avx2 ? pressure_avx2(pass, pi, i) : pressure_baseline(pass, pi, i);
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
    left_out_[i] = p.neighbour_count[i] + p.wall_neighbours[i] < divergence_minimum_;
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
