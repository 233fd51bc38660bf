#include "engine/sph.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include <immintrin.h>

#include "engine/parallel.h"

namespace droplet {

namespace {

// The sound speed a drop of this size needs for density errors of about 1%: ten times the
// fastest free-fall speed over its size, and a Tait pressure able to carry the surface pressure
// Abe's force builds, c / (N dx^2) with N about 40 at the surface (docs/model.md).
double automatic_sound_speed(const Model& model, double largest_drop_size) {
  const double g = model.fluid.gravity.norm();
  const double dx = model.fluid.particle_spacing;
  const double rho0 = model.fluid.rest_density;
  const double gravity_speed = 10.0 * std::sqrt(2.0 * g * std::max(largest_drop_size, dx));
  double c = std::abs(model.tension.c);
  for (const SurfaceMaterial& m : model.surfaces) c = std::max(c, m.tension_c);  // < 0: unset
  double tension_pressure = c / (40.0 * dx * dx);
  // The physical form's pressure at the particle scale, gamma / dx: the curvature read from
  // the particles has noise of order 1 / dx, and the fluid must stay stiff against it (a free
  // drop at R = 13 dx shed particles with the drop's own Laplace pressure 2 gamma / R here).
  if (model.tension.form == TensionForm::physical) {
    tension_pressure = model.tension.surface_tension / dx;
  }
  const double tension_speed = std::sqrt(100.0 * tension_pressure / rho0);
  return std::max({gravity_speed, tension_speed, 1e-3});
}

}  // namespace

int lattice_neighbour_count(double smoothing_ratio) {
  const double reach = 2.0 * smoothing_ratio;  // support in units of dx
  const int m = static_cast<int>(std::ceil(reach));
  int count = 0;
  for (int z = -m; z <= m; ++z)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x)
        if ((x || y || z) && x * x + y * y + z * z < reach * reach) ++count;
  return count;
}

double lattice_particle_mass(const FluidParams& fluid) {
  return fluid.rest_density * std::pow(fluid.particle_spacing, 3);
}

SphConstants::SphConstants(const Model& model, double largest_drop_size)
    : kernel(model.fluid.smoothing_ratio * model.fluid.particle_spacing),
      wall(kernel, model.fluid.particle_spacing),
      particle_mass(lattice_particle_mass(model.fluid)),
      sound_speed(model.fluid.sound_speed > 0 ? model.fluid.sound_speed
                                              : automatic_sound_speed(model, largest_drop_size)),
      tait_stiffness(model.fluid.rest_density * sound_speed * sound_speed / model.fluid.tait_gamma),
      neighbour_threshold(model.tension.neighbour_threshold > 0
                              ? model.tension.neighbour_threshold
                              : static_cast<int>(std::lround(
                                    0.75 * lattice_neighbour_count(model.fluid.smoothing_ratio)))),
      contact_distance(model.fluid.particle_spacing),
      contact_radius(0.5 * model.fluid.particle_spacing) {}

namespace {

// (rho / rho0)^gamma; the default gamma = 7 by three multiplications instead of std::pow.
double tait_ratio(double ratio, double gamma) {
  if (gamma == 7.0) {
    const double r2 = ratio * ratio;
    return r2 * r2 * r2 * ratio;
  }
  return std::pow(ratio, gamma);
}

// The density and force passes come twice: vectorised by the compiler for baseline x86-64
// (two doubles per instruction), and written by hand for AVX2 (four), chosen at run time
// (pair_code()). Both give the same bits: every pair sum is split into kLanes partial sums,
// entry e of a list into partial e % kLanes, each added in list order, then the partials are
// added in a fixed order. That is the same arithmetic however many lanes an instruction holds,
// so the vector width only sets the speed. (No build fuses multiply-adds, -ffp-contract=off: a
// fused multiply-add rounds once where the other rounds twice.)
constexpr std::size_t kLanes = 4;
static_assert(kPairBlock % kLanes == 0);

double sum_lanes(const double (&lane)[kLanes]) { return (lane[0] + lane[1]) + (lane[2] + lane[3]); }

// mass / particle_mass of each particle into `scale`: exactly 1 for a particle of the seeded
// mass (x / x is 1 in IEEE arithmetic), so 1 * w leaves every pair term's bits as they were.
// Returns whether any differs from 1; while none does, the passes skip the multiplications
// (the same bits; with the weights always on, bench_engine density and forces at 100k took
// 9-10 % more CPU time, 1 thread).
bool fill_mass_scale(const SphConstants& k, const Particles& p, double* scale) {
  const auto n = static_cast<std::int64_t>(p.size());
  const double m0 = k.particle_mass;
  bool unequal = false;  // an or: the same whatever the thread count
#pragma omp parallel for schedule(static) reduction(|| : unequal) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    scale[i] = p.mass[i] / m0;
    unequal = unequal || scale[i] != 1.0;
  }
  return unequal;
}

struct DensityPass {
  const Model& model;
  const SphConstants& k;
  const NeighbourLists& nl;
  Particles& p;
  const double* mass_scale;  // mass / particle_mass of each particle
  double rho0 = model.fluid.rest_density;
  double inv_rho0 = 1.0 / rho0;
  double gamma = model.fluid.tait_gamma;
  double w0 = k.kernel.value(0.0);
  const double* position = packed_xyz(p.position);  // x, y, z of each particle in turn
  // The squared distance that pads a group of pairs to whole lanes: r = 4h, where the kernel
  // is 0.
  double pad_r2 = 4.0 * k.kernel.support() * k.kernel.support();
  bool equation_of_state = true;

  // kScaled: weigh each pair by mass_scale[j] (some particle does not have the seeded mass).
  template <bool kScaled>
  [[gnu::always_inline]] inline void particle(std::size_t i) const {
    const Vec3 xi = p.position[i];
    const NeighbourList list = nl.of(i);
    double w_lane[kLanes] = {};
    // Gathered in blocks, then the kernel (a square root each) several pairs per instruction.
    for (std::size_t begin = 0; begin < list.size(); begin += kPairBlock) {
      const std::size_t count = std::min(kPairBlock, list.size() - begin);
      const std::size_t padded = (count + kLanes - 1) / kLanes * kLanes;
      double r2[kPairBlock], scale_j[kPairBlock];
      for (std::size_t s = 0; s < count; ++s) {
        const std::size_t j = list[begin + s];
        const double* xj = position + 3 * j;
        const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
        r2[s] = dx * dx + dy * dy + dz * dz;
        if constexpr (kScaled) scale_j[s] = mass_scale[j];
      }
      for (std::size_t s = count; s < padded; ++s) r2[s] = pad_r2, scale_j[s] = 1.0;
      for (std::size_t s = 0; s < padded; s += kLanes) {
#pragma omp simd
        for (std::size_t l = 0; l < kLanes; ++l) {
          if constexpr (kScaled) {
            w_lane[l] += scale_j[s + l] * k.kernel.value(std::sqrt(r2[s + l]));
          } else {
            w_lane[l] += k.kernel.value(std::sqrt(r2[s + l]));
          }
        }
      }
    }
    finish(i, sum_lanes(w_lane), list.size());
  }

  // Density, pressure, N_i and the wall share of i from its kernel sum over its neighbours
  // (each term weighted by m_j / particle_mass).
  [[gnu::always_inline]] inline void finish(std::size_t i, double w_sum,
                                            std::size_t neighbours) const {
    double rho = k.particle_mass * (mass_scale[i] * w0 + w_sum);
    const double d = p.wall_distance[i];
    const bool near_wall = p.wall_surface[i] >= 0 && d < k.kernel.support();
    if (near_wall) rho += rho0 * k.wall.density_fraction(d);
    p.density[i] = rho;
    p.neighbour_count[i] = static_cast<int>(neighbours);
    p.wall_neighbours[i] = near_wall ? k.wall.neighbour_share(d) : 0.0;
    // Clamped at zero: cohesion comes from Abe's force, and negative pressure in WCSPH
    // clumps particles (tensile instability).
    if (equation_of_state) {
      p.pressure[i] = std::max(0.0, k.tait_stiffness * (tait_ratio(rho * inv_rho0, gamma) - 1.0));
    }
  }
};

struct ForcePass {
  const Model& model;
  const SphConstants& k;
  const NeighbourLists& nl;
  std::span<const Vec3> net_tension;
  Particles& p;
  const double* pressure_term;  // p / rho^2 of each particle
  const double* inv_density;    // 1 / rho
  const double* mass_scale;     // mass / particle_mass
  Vec3 gravity;
  double m = k.particle_mass;
  double h = k.kernel.h();
  double eta2 = 0.01 * h * h;
  // Monaghan's term -alpha c0 mu / rho_mean with mu = h v.x / (r^2 + eta^2), rho_mean the
  // pair's mean density: -2 alpha c0 h min(v.x, 0) / ((r^2 + eta^2) (rho_i + rho_j)).
  double viscosity_scale = -2.0 * model.fluid.viscosity_alpha * k.sound_speed * h;
  double nu = model.fluid.kinematic_viscosity;
  double rho0 = model.fluid.rest_density;
  double wall_pressure_factor = model.fluid.wall_pressure == WallPressure::consistent ? 1.0 : 2.0;
  const double* position = packed_xyz(p.position);  // x, y, z of each particle in turn
  const double* velocity = packed_xyz(p.velocity);

  // kScaled: weigh each pair by mass_scale[j] (some particle does not have the seeded mass).
  template <bool kScaled>
  [[gnu::always_inline]] inline void particle(std::size_t i) const {
    const Vec3 xi = p.position[i];
    const Vec3 vi = p.velocity[i];
    const double rhoi = p.density[i];
    const double pi_term = pressure_term[i];
    const double inv_rhoi = inv_density[i];
    // Summed per particle, mass and m nu factored out of the pair sums:
    //   pressure_sum = sum s_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij
    //   laminar_sum  = sum s_j (1/rho_i + 1/rho_j) x_ij.grad_i W_ij / (r^2 + eta^2) v_ij
    // with s_j = m_j / particle_mass (1 for a particle of the seeded mass).
    double px[kLanes] = {}, py[kLanes] = {}, pz[kLanes] = {};
    double lx[kLanes] = {}, ly[kLanes] = {}, lz[kLanes] = {};
    const NeighbourList list = nl.of(i);
    // Gathered in blocks, then evaluated several pairs per instruction. The block is padded
    // to whole lanes with pairs at r = 0 and v_ij = 0, which add exactly zero (every term
    // carries a factor x_ij or v_ij).
    for (std::size_t begin = 0; begin < list.size(); begin += kPairBlock) {
      const std::size_t count = std::min(kPairBlock, list.size() - begin);
      const std::size_t padded = (count + kLanes - 1) / kLanes * kLanes;
      double dx[kPairBlock], dy[kPairBlock], dz[kPairBlock], dvx[kPairBlock], dvy[kPairBlock],
          dvz[kPairBlock];
      double rho_j[kPairBlock], pressure_term_j[kPairBlock], inv_density_j[kPairBlock];
      double scale_j[kPairBlock];
      for (std::size_t s = 0; s < count; ++s) {
        const std::size_t j = list[begin + s];
        const double* xj = position + 3 * j;
        const double* vj = velocity + 3 * j;
        dx[s] = xi[0] - xj[0], dy[s] = xi[1] - xj[1], dz[s] = xi[2] - xj[2];
        dvx[s] = vi[0] - vj[0], dvy[s] = vi[1] - vj[1], dvz[s] = vi[2] - vj[2];
        rho_j[s] = p.density[j];
        pressure_term_j[s] = pressure_term[j];
        inv_density_j[s] = inv_density[j];
        if constexpr (kScaled) scale_j[s] = mass_scale[j];
      }
      for (std::size_t s = count; s < padded; ++s) {
        dx[s] = dy[s] = dz[s] = dvx[s] = dvy[s] = dvz[s] = 0.0;
        rho_j[s] = rhoi, pressure_term_j[s] = 0.0, inv_density_j[s] = 0.0, scale_j[s] = 1.0;
      }
      for (std::size_t s0 = 0; s0 < padded; s0 += kLanes) {
#pragma omp simd
        for (std::size_t l = 0; l < kLanes; ++l) {
          const std::size_t s = s0 + l;
          const double r2 = dx[s] * dx[s] + dy[s] * dy[s] + dz[s] * dz[s];
          // Two particles at the same point (r = 0) exert nothing on each other: every term
          // below carries a factor x_ij or r^2, and r is taken positive to keep them finite.
          const double r = std::sqrt(r2 > 0.0 ? r2 : eta2);
          const double rho_sum = rhoi + rho_j[s];
          // One division for the three quotients of a pair: 1/r, 1/(r^2 + eta^2), 1/(rho_i +
          // rho_j).
          const double r2eta = r2 + eta2;
          const double inv_all = 1.0 / (r * r2eta * rho_sum);
          const double inv_r2eta_rho = inv_all * r;
          const double gradient_over_r = k.kernel.derivative(r) * (inv_all * r2eta * rho_sum);
          // Monaghan's artificial viscosity on approaching pairs only (v.x < 0), without a branch.
          const double vx = dvx[s] * dx[s] + dvy[s] * dy[s] + dvz[s] * dz[s];
          const double approach = vx < 0.0 ? vx : 0.0;
          double scalar =
              (pi_term + pressure_term_j[s] + viscosity_scale * approach * inv_r2eta_rho) *
              gradient_over_r;
          if constexpr (kScaled) scalar = scale_j[s] * scalar;
          px[l] += scalar * dx[s], py[l] += scalar * dy[s], pz[l] += scalar * dz[s];
          // Morris et al. (1997) with mu = rho nu: nu (rho_i + rho_j) / (rho_i rho_j).
          double laminar =
              (inv_rhoi + inv_density_j[s]) * gradient_over_r * r2 * (inv_r2eta_rho * rho_sum);
          if constexpr (kScaled) laminar = scale_j[s] * laminar;
          lx[l] += laminar * dvx[s], ly[l] += laminar * dvy[s], lz[l] += laminar * dvz[s];
        }
      }
    }
    finish(i, Vec3(sum_lanes(px), sum_lanes(py), sum_lanes(pz)),
           Vec3(sum_lanes(lx), sum_lanes(ly), sum_lanes(lz)));
  }

  // The acceleration of i from its two pair sums, the wall, gravity and the tension.
  [[gnu::always_inline]] inline void finish(std::size_t i, const Vec3& pressure_sum,
                                            const Vec3& laminar_sum) const {
    const double pi_term = pressure_term[i];
    Vec3 a = gravity - m * pressure_sum + (m * nu) * laminar_sum;
    const double d = p.wall_distance[i];
    if (p.wall_surface[i] >= 0 && d < k.kernel.support()) {
      a += wall_pressure_factor * pi_term * rho0 * k.wall.density_gradient(d) * p.wall_normal[i];
    }
    if (p.tension[i].squaredNorm() > 0.0)
      a += (p.tension[i] - net_tension[p.drop_label[i]]) / p.mass[i];
    p.acceleration[i] = a;
  }
};

// One particle of each pass, in each instruction set.
template <bool kScaled>
void density_baseline(const DensityPass& pass, std::size_t i) {
  pass.particle<kScaled>(i);
}
template <bool kScaled>
void forces_baseline(const ForcePass& pass, std::size_t i) {
  pass.particle<kScaled>(i);
}

// x, y, z of particles j[0..3] (Vec3 arrays as doubles; a masked load, so the double after
// the third is not read) into three vectors, one coordinate each.
[[gnu::target("avx2"), gnu::always_inline]] inline void gather_coordinates(const double* base,
                                                                           const std::uint32_t* j,
                                                                           __m256d& x, __m256d& y,
                                                                           __m256d& z) {
  const __m256i first_three = _mm256_setr_epi64x(-1, -1, -1, 0);
  const __m256d a = _mm256_maskload_pd(base + 3 * std::size_t{j[0]}, first_three);
  const __m256d b = _mm256_maskload_pd(base + 3 * std::size_t{j[1]}, first_three);
  const __m256d c = _mm256_maskload_pd(base + 3 * std::size_t{j[2]}, first_three);
  const __m256d d = _mm256_maskload_pd(base + 3 * std::size_t{j[3]}, first_three);
  const __m256d ab_even = _mm256_unpacklo_pd(a, b),
                ab_odd = _mm256_unpackhi_pd(a, b);  // x x z z, y y 0 0
  const __m256d cd_even = _mm256_unpacklo_pd(c, d), cd_odd = _mm256_unpackhi_pd(c, d);
  x = _mm256_permute2f128_pd(ab_even, cd_even, 0x20);
  y = _mm256_permute2f128_pd(ab_odd, cd_odd, 0x20);
  z = _mm256_permute2f128_pd(ab_even, cd_even, 0x31);
}

// The four partial sums of v added in the order of sum_lanes.
[[gnu::target("avx2"), gnu::always_inline]] inline double lanes_sum(__m256d v) {
  alignas(32) double lane[kLanes];
  _mm256_store_pd(lane, v);
  return sum_lanes(lane);
}

// DensityPass::particle with AVX2 by hand, as forces_avx2 below: the same operations in the
// same order, lane l taking entries l, l + 4, ..., the last group padded as there.
template <bool kScaled>
[[gnu::target("avx2")]] void density_avx2(const DensityPass& pass, std::size_t i) {
  const Particles& p = pass.p;
  const CubicSplineKernel& kernel = pass.k.kernel;
  const Vec3 xi = p.position[i];
  const NeighbourList list = pass.nl.of(i);
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
  const __m256d quarter = _mm256_set1_pd(0.25), inv_h = _mm256_set1_pd(kernel.inv_h());
  const __m256d sigma = _mm256_set1_pd(kernel.sigma());
  const __m256d x_i = _mm256_set1_pd(xi[0]), y_i = _mm256_set1_pd(xi[1]),
                z_i = _mm256_set1_pd(xi[2]);
  __m256d w = zero;
  // m_j / particle_mass times CubicSplineKernel::value: sigma (t^3 / 4 - s^3), t = (2 - q)+,
  // s = (1 - q)+.
  auto add_kernel = [&](__m256d r2, __m256d scale) __attribute__((always_inline, target("avx2"))) {
    const __m256d q = _mm256_mul_pd(_mm256_sqrt_pd(r2), inv_h);
    const __m256d t = _mm256_max_pd(_mm256_sub_pd(two, q), zero);
    const __m256d s = _mm256_max_pd(_mm256_sub_pd(one, q), zero);
    const __m256d value = _mm256_mul_pd(
        sigma, _mm256_sub_pd(_mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(quarter, t), t), t),
                             _mm256_mul_pd(_mm256_mul_pd(s, s), s)));
    if constexpr (kScaled) {
      w = _mm256_add_pd(w, _mm256_mul_pd(scale, value));
    } else {
      w = _mm256_add_pd(w, value);
    }
  };
  const double* const mass_scale = pass.mass_scale;
  const std::size_t n = list.size();
  std::size_t s = 0;
  // The entries as stored (one test of their form per list, not per entry).
  const auto groups = [&](const auto* entries, std::uint32_t origin)
      __attribute__((always_inline, target("avx2"))) {
    for (; s + 4 <= n; s += 4) {
      const std::uint32_t j[4] = {origin + static_cast<std::uint32_t>(entries[s]),
                                  origin + static_cast<std::uint32_t>(entries[s + 1]),
                                  origin + static_cast<std::uint32_t>(entries[s + 2]),
                                  origin + static_cast<std::uint32_t>(entries[s + 3])};
      __m256d xj, yj, zj;
      gather_coordinates(pass.position, j, xj, yj, zj);
      const __m256d dx = _mm256_sub_pd(x_i, xj), dy = _mm256_sub_pd(y_i, yj),
                    dz = _mm256_sub_pd(z_i, zj);
      const __m256d r2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                       _mm256_mul_pd(dz, dz));
      if constexpr (kScaled) {
        add_kernel(r2, _mm256_setr_pd(mass_scale[j[0]], mass_scale[j[1]], mass_scale[j[2]],
                                      mass_scale[j[3]]));
      } else {
        add_kernel(r2, one);
      }
    }
  };
  if (list.narrow_entries() != nullptr) {
    groups(list.narrow_entries(), list.origin());
  } else {
    groups(list.wide_entries(), list.origin());
  }
  if (s < n) {  // the last one to three pairs, padded as in DensityPass::particle
    alignas(32) double r2[4], scale[4];
    for (std::size_t l = 0; l < 4; ++l) {
      if (s + l < n) {
        const std::size_t j = list[s + l];
        const double* xj = pass.position + 3 * j;
        const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
        r2[l] = dx * dx + dy * dy + dz * dz;
        scale[l] = kScaled ? mass_scale[j] : 1.0;
      } else {
        r2[l] = pass.pad_r2;
        scale[l] = 1.0;
      }
    }
    add_kernel(_mm256_load_pd(r2), _mm256_load_pd(scale));
  }
  pass.finish(i, lanes_sum(w), n);
}

// ForcePass::particle with AVX2 by hand, four pairs (one per lane) at a time, without the
// blocks: the gather of the scalar loop (9 loads and 9 stores a pair, half the pass's time)
// becomes 8 vector loads and a transpose for four pairs. Every operation is the scalar
// expression's, in its order, lane l taking entries l, l + 4, ...; the last group is padded as
// there. So the bits are ForcePass::particle's (SphPasses.Avx2AndBaselineGiveTheSameBits).
template <bool kScaled>
[[gnu::target("avx2")]] void forces_avx2(const ForcePass& f, std::size_t i) {
  const Particles& p = f.p;
  const Vec3 xi = p.position[i];
  const Vec3 vi = p.velocity[i];
  const double rhoi = p.density[i];
  const NeighbourList list = f.nl.of(i);
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
  const __m256d three = _mm256_set1_pd(3.0), three_quarters = _mm256_set1_pd(0.75);
  const __m256d eta2 = _mm256_set1_pd(f.eta2), inv_h = _mm256_set1_pd(f.k.kernel.inv_h());
  const __m256d sigma_inv_h = _mm256_set1_pd(f.k.kernel.sigma() * f.k.kernel.inv_h());
  const __m256d viscosity = _mm256_set1_pd(f.viscosity_scale);
  const __m256d rho_i = _mm256_set1_pd(rhoi), pi_term = _mm256_set1_pd(f.pressure_term[i]);
  const __m256d inv_rho_i = _mm256_set1_pd(f.inv_density[i]);
  const __m256d x_i = _mm256_set1_pd(xi[0]), y_i = _mm256_set1_pd(xi[1]),
                z_i = _mm256_set1_pd(xi[2]);
  const __m256d vx_i = _mm256_set1_pd(vi[0]), vy_i = _mm256_set1_pd(vi[1]),
                vz_i = _mm256_set1_pd(vi[2]);
  __m256d px = zero, py = zero, pz = zero, lx = zero, ly = zero, lz = zero;

  auto pairs = [&](__m256d dx, __m256d dy, __m256d dz, __m256d dvx, __m256d dvy, __m256d dvz,
                   __m256d rho_j, __m256d pressure_term_j, __m256d inv_density_j, __m256d scale_j)
      __attribute__((always_inline, target("avx2"))) {
    const __m256d r2 = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
                                     _mm256_mul_pd(dz, dz));
    const __m256d r =
        _mm256_sqrt_pd(_mm256_blendv_pd(eta2, r2, _mm256_cmp_pd(r2, zero, _CMP_GT_OQ)));
    const __m256d rho_sum = _mm256_add_pd(rho_i, rho_j);
    const __m256d r2eta = _mm256_add_pd(r2, eta2);
    const __m256d inv_all = _mm256_div_pd(one, _mm256_mul_pd(_mm256_mul_pd(r, r2eta), rho_sum));
    const __m256d inv_r2eta_rho = _mm256_mul_pd(inv_all, r);
    // CubicSplineKernel::derivative: sigma / h (3 s^2 - 0.75 t^2), t = (2 - q)+, s = (1 - q)+.
    const __m256d q = _mm256_mul_pd(r, inv_h);
    const __m256d t = _mm256_max_pd(_mm256_sub_pd(two, q), zero);
    const __m256d s = _mm256_max_pd(_mm256_sub_pd(one, q), zero);
    const __m256d derivative = _mm256_mul_pd(
        sigma_inv_h, _mm256_sub_pd(_mm256_mul_pd(_mm256_mul_pd(three, s), s),
                                   _mm256_mul_pd(_mm256_mul_pd(three_quarters, t), t)));
    const __m256d gradient_over_r =
        _mm256_mul_pd(derivative, _mm256_mul_pd(_mm256_mul_pd(inv_all, r2eta), rho_sum));
    const __m256d vx = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dvx, dx), _mm256_mul_pd(dvy, dy)),
                                     _mm256_mul_pd(dvz, dz));
    const __m256d approach = _mm256_min_pd(vx, zero);
    __m256d scalar = _mm256_mul_pd(
        _mm256_add_pd(_mm256_add_pd(pi_term, pressure_term_j),
                      _mm256_mul_pd(_mm256_mul_pd(viscosity, approach), inv_r2eta_rho)),
        gradient_over_r);
    if constexpr (kScaled) scalar = _mm256_mul_pd(scale_j, scalar);
    px = _mm256_add_pd(px, _mm256_mul_pd(scalar, dx));
    py = _mm256_add_pd(py, _mm256_mul_pd(scalar, dy));
    pz = _mm256_add_pd(pz, _mm256_mul_pd(scalar, dz));
    __m256d laminar = _mm256_mul_pd(
        _mm256_mul_pd(_mm256_mul_pd(_mm256_add_pd(inv_rho_i, inv_density_j), gradient_over_r), r2),
        _mm256_mul_pd(inv_r2eta_rho, rho_sum));
    if constexpr (kScaled) laminar = _mm256_mul_pd(scale_j, laminar);
    lx = _mm256_add_pd(lx, _mm256_mul_pd(laminar, dvx));
    ly = _mm256_add_pd(ly, _mm256_mul_pd(laminar, dvy));
    lz = _mm256_add_pd(lz, _mm256_mul_pd(laminar, dvz));
  };

  const std::size_t n = list.size();
  const double* const density = p.density.data();
  std::size_t s = 0;
  // The entries as stored (one test of their form per list, not per entry).
  const auto groups = [&](const auto* entries, std::uint32_t origin)
      __attribute__((always_inline, target("avx2"))) {
    for (; s + 4 <= n; s += 4) {
      const std::uint32_t j[4] = {origin + static_cast<std::uint32_t>(entries[s]),
                                  origin + static_cast<std::uint32_t>(entries[s + 1]),
                                  origin + static_cast<std::uint32_t>(entries[s + 2]),
                                  origin + static_cast<std::uint32_t>(entries[s + 3])};
      __m256d xj, yj, zj, vxj, vyj, vzj;
      gather_coordinates(f.position, j, xj, yj, zj);
      gather_coordinates(f.velocity, j, vxj, vyj, vzj);
      pairs(_mm256_sub_pd(x_i, xj), _mm256_sub_pd(y_i, yj), _mm256_sub_pd(z_i, zj),
            _mm256_sub_pd(vx_i, vxj), _mm256_sub_pd(vy_i, vyj), _mm256_sub_pd(vz_i, vzj),
            _mm256_setr_pd(density[j[0]], density[j[1]], density[j[2]], density[j[3]]),
            _mm256_setr_pd(f.pressure_term[j[0]], f.pressure_term[j[1]], f.pressure_term[j[2]],
                           f.pressure_term[j[3]]),
            _mm256_setr_pd(f.inv_density[j[0]], f.inv_density[j[1]], f.inv_density[j[2]],
                           f.inv_density[j[3]]),
            kScaled ? _mm256_setr_pd(f.mass_scale[j[0]], f.mass_scale[j[1]], f.mass_scale[j[2]],
                                     f.mass_scale[j[3]])
                    : one);
    }
  };
  if (list.narrow_entries() != nullptr) {
    groups(list.narrow_entries(), list.origin());
  } else {
    groups(list.wide_entries(), list.origin());
  }
  if (s < n) {  // the last one to three pairs, padded as in ForcePass::particle
    alignas(32) double d[10][4];
    for (int l = 0; l < 4; ++l) {
      if (s + static_cast<std::size_t>(l) < n) {
        const std::size_t j = list[s + static_cast<std::size_t>(l)];
        const double* xj = f.position + 3 * j;
        const double* vj = f.velocity + 3 * j;
        d[0][l] = xi[0] - xj[0], d[1][l] = xi[1] - xj[1], d[2][l] = xi[2] - xj[2];
        d[3][l] = vi[0] - vj[0], d[4][l] = vi[1] - vj[1], d[5][l] = vi[2] - vj[2];
        d[6][l] = density[j], d[7][l] = f.pressure_term[j], d[8][l] = f.inv_density[j];
        d[9][l] = kScaled ? f.mass_scale[j] : 1.0;
      } else {
        for (int c = 0; c < 6; ++c) d[c][l] = 0.0;
        d[6][l] = rhoi, d[7][l] = 0.0, d[8][l] = 0.0, d[9][l] = 1.0;
      }
    }
    pairs(_mm256_load_pd(d[0]), _mm256_load_pd(d[1]), _mm256_load_pd(d[2]), _mm256_load_pd(d[3]),
          _mm256_load_pd(d[4]), _mm256_load_pd(d[5]), _mm256_load_pd(d[6]), _mm256_load_pd(d[7]),
          _mm256_load_pd(d[8]), _mm256_load_pd(d[9]));
  }
  f.finish(i, Vec3(lanes_sum(px), lanes_sum(py), lanes_sum(pz)),
           Vec3(lanes_sum(lx), lanes_sum(ly), lanes_sum(lz)));
}

}  // namespace

PairCode pair_code() {
  static const PairCode code = [] {
    const char* baseline = std::getenv("DROPLET_BASELINE_X86");
    if (baseline != nullptr && *baseline != '\0' && std::string(baseline) != "0")
      return PairCode::baseline;
    return __builtin_cpu_supports("avx2") ? PairCode::avx2 : PairCode::baseline;
  }();
  return code;
}

void compute_density(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                     Particles& p, std::vector<double>& scratch, PairCode code,
                     bool equation_of_state) {
  scratch.resize(p.size());
  const bool scaled = fill_mass_scale(k, p, scratch.data());
  DensityPass pass{model, k, nl, p, scratch.data()};
  pass.equation_of_state = equation_of_state;
  const auto one = code == PairCode::avx2
                       ? (scaled ? density_avx2<true> : density_avx2<false>)
                       : (scaled ? density_baseline<true> : density_baseline<false>);
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) one(pass, static_cast<std::size_t>(ii));
}

void compute_fluid_forces(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                          std::span<const Vec3> net_tension, Particles& p, double gravity_scale,
                          std::vector<double>& scratch, PairCode code, bool with_pressure) {
  const auto n = static_cast<std::int64_t>(p.size());
  // Per particle once, rather than per pair: p / rho^2 and 1 / rho (the pair loop is bound by
  // divisions; docs/performance.md).
  scratch.resize(3 * p.size());
  double* const pressure_term = scratch.data();
  double* const inv_density = scratch.data() + p.size();
  double* const mass_scale = scratch.data() + 2 * p.size();
  const bool scaled = fill_mass_scale(k, p, mass_scale);
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    inv_density[i] = 1.0 / p.density[i];
    pressure_term[i] = with_pressure ? p.pressure[i] * inv_density[i] * inv_density[i] : 0.0;
  }
  const ForcePass pass{model,       k,          nl,
                       net_tension, p,          pressure_term,
                       inv_density, mass_scale, gravity_scale * model.fluid.gravity};
  const auto one = code == PairCode::avx2
                       ? (scaled ? forces_avx2<true> : forces_avx2<false>)
                       : (scaled ? forces_baseline<true> : forces_baseline<false>);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) one(pass, static_cast<std::size_t>(ii));
}

}  // namespace droplet
