#include "engine/sph.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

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
  const double tension_pressure = c / (40.0 * dx * dx);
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

SphConstants::SphConstants(const Model& model, double largest_drop_size)
    : kernel(model.fluid.smoothing_ratio * model.fluid.particle_spacing),
      wall(kernel, model.fluid.particle_spacing),
      particle_mass(model.fluid.rest_density * std::pow(model.fluid.particle_spacing, 3)),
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

}  // namespace

namespace {

// The density and force passes are compiled twice: for baseline x86-64 (two doubles per
// instruction) and for AVX2 (four), chosen at run time (pair_code()). Both give the same bits:
// every pair sum is split into kLanes partial sums, entry e of a list into partial e % kLanes,
// each added in list order, then the partials are added in a fixed order. That is the same
// arithmetic however many lanes an instruction holds, so the vector width only sets the speed.
// (FMA is not enabled in either: a fused multiply-add rounds once where the other rounds twice.)
constexpr std::size_t kLanes = 4;
static_assert(kPairBlock % kLanes == 0);

double sum_lanes(const double (&lane)[kLanes]) { return (lane[0] + lane[1]) + (lane[2] + lane[3]); }

struct DensityPass {
  const Model& model;
  const SphConstants& k;
  const NeighbourLists& nl;
  Particles& p;
  double rho0 = model.fluid.rest_density;
  double inv_rho0 = 1.0 / rho0;
  double gamma = model.fluid.tait_gamma;
  double w0 = k.kernel.value(0.0);
  const double* position = p.position.data()->data();  // x, y, z of each particle in turn

  [[gnu::always_inline]] inline void particle(std::size_t i) const {
    const Vec3 xi = p.position[i];
    const std::span<const std::uint32_t> list = nl.of(i);
    double w_lane[kLanes] = {};
    // Gathered in blocks, then the kernel (a square root each) several pairs per instruction.
    // The block is padded to whole lanes with pairs at r = 2h, where the kernel is 0.
    const double pad_r2 = k.kernel.support() * k.kernel.support();
    for (std::size_t begin = 0; begin < list.size(); begin += kPairBlock) {
      const std::size_t count = std::min(kPairBlock, list.size() - begin);
      const std::size_t padded = (count + kLanes - 1) / kLanes * kLanes;
      double r2[kPairBlock];
      for (std::size_t s = 0; s < count; ++s) {
        const double* xj = position + 3 * std::size_t{list[begin + s]};
        const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
        r2[s] = dx * dx + dy * dy + dz * dz;
      }
      for (std::size_t s = count; s < padded; ++s) r2[s] = pad_r2;
      for (std::size_t s = 0; s < padded; s += kLanes) {
#pragma omp simd
        for (std::size_t l = 0; l < kLanes; ++l) w_lane[l] += k.kernel.value(std::sqrt(r2[s + l]));
      }
    }
    double rho = k.particle_mass * (w0 + sum_lanes(w_lane));
    const double d = p.wall_distance[i];
    const bool near_wall = p.wall_surface[i] >= 0 && d < k.kernel.support();
    if (near_wall) rho += rho0 * k.wall.density_fraction(d);
    p.density[i] = rho;
    p.neighbour_count[i] = static_cast<int>(list.size());
    p.wall_neighbours[i] = near_wall ? k.wall.neighbour_share(d) : 0.0;
    // Clamped at zero: cohesion comes from Abe's force, and negative pressure in WCSPH
    // clumps particles (tensile instability).
    p.pressure[i] = std::max(0.0, k.tait_stiffness * (tait_ratio(rho * inv_rho0, gamma) - 1.0));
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
  const double* position = p.position.data()->data();  // x, y, z of each particle in turn
  const double* velocity = p.velocity.data()->data();

  [[gnu::always_inline]] inline void particle(std::size_t i) const {
    const Vec3 xi = p.position[i];
    const Vec3 vi = p.velocity[i];
    const double rhoi = p.density[i];
    const double pi_term = pressure_term[i];
    const double inv_rhoi = inv_density[i];
    // Summed per particle, mass and m nu factored out of the pair sums:
    //   pressure_sum = sum (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij
    //   laminar_sum  = sum (1/rho_i + 1/rho_j) x_ij.grad_i W_ij / (r^2 + eta^2) v_ij
    double px[kLanes] = {}, py[kLanes] = {}, pz[kLanes] = {};
    double lx[kLanes] = {}, ly[kLanes] = {}, lz[kLanes] = {};
    const std::span<const std::uint32_t> list = nl.of(i);
    // Gathered in blocks, then evaluated several pairs per instruction. The block is padded
    // to whole lanes with pairs at r = 0 and v_ij = 0, which add exactly zero (every term
    // carries a factor x_ij or v_ij).
    for (std::size_t begin = 0; begin < list.size(); begin += kPairBlock) {
      const std::size_t count = std::min(kPairBlock, list.size() - begin);
      const std::size_t padded = (count + kLanes - 1) / kLanes * kLanes;
      double dx[kPairBlock], dy[kPairBlock], dz[kPairBlock], dvx[kPairBlock], dvy[kPairBlock], dvz[kPairBlock];
      double rho_j[kPairBlock], pressure_term_j[kPairBlock], inv_density_j[kPairBlock];
      for (std::size_t s = 0; s < count; ++s) {
        const std::size_t j = list[begin + s];
        const double* xj = position + 3 * j;
        const double* vj = velocity + 3 * j;
        dx[s] = xi[0] - xj[0], dy[s] = xi[1] - xj[1], dz[s] = xi[2] - xj[2];
        dvx[s] = vi[0] - vj[0], dvy[s] = vi[1] - vj[1], dvz[s] = vi[2] - vj[2];
        rho_j[s] = p.density[j];
        pressure_term_j[s] = pressure_term[j];
        inv_density_j[s] = inv_density[j];
      }
      for (std::size_t s = count; s < padded; ++s) {
        dx[s] = dy[s] = dz[s] = dvx[s] = dvy[s] = dvz[s] = 0.0;
        rho_j[s] = rhoi, pressure_term_j[s] = 0.0, inv_density_j[s] = 0.0;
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
          // One division for the three quotients of a pair: 1/r, 1/(r^2 + eta^2), 1/(rho_i + rho_j).
          const double r2eta = r2 + eta2;
          const double inv_all = 1.0 / (r * r2eta * rho_sum);
          const double inv_r2eta_rho = inv_all * r;
          const double gradient_over_r = k.kernel.derivative(r) * (inv_all * r2eta * rho_sum);
          // Monaghan's artificial viscosity on approaching pairs only (v.x < 0), without a branch.
          const double vx = dvx[s] * dx[s] + dvy[s] * dy[s] + dvz[s] * dz[s];
          const double approach = vx < 0.0 ? vx : 0.0;
          const double scalar =
              (pi_term + pressure_term_j[s] + viscosity_scale * approach * inv_r2eta_rho) *
              gradient_over_r;
          px[l] += scalar * dx[s], py[l] += scalar * dy[s], pz[l] += scalar * dz[s];
          // Morris et al. (1997) with mu = rho nu: nu (rho_i + rho_j) / (rho_i rho_j).
          const double laminar =
              (inv_rhoi + inv_density_j[s]) * gradient_over_r * r2 * (inv_r2eta_rho * rho_sum);
          lx[l] += laminar * dvx[s], ly[l] += laminar * dvy[s], lz[l] += laminar * dvz[s];
        }
      }
    }
    const Vec3 pressure_sum(sum_lanes(px), sum_lanes(py), sum_lanes(pz));
    const Vec3 laminar_sum(sum_lanes(lx), sum_lanes(ly), sum_lanes(lz));
    Vec3 a = gravity - m * pressure_sum + (m * nu) * laminar_sum;
    const double d = p.wall_distance[i];
    if (p.wall_surface[i] >= 0 && d < k.kernel.support()) {
      a += wall_pressure_factor * pi_term * rho0 * k.wall.density_gradient(d) * p.wall_normal[i];
    }
    if (p.tension[i].squaredNorm() > 0.0) a += (p.tension[i] - net_tension[p.drop_label[i]]) / m;
    p.acceleration[i] = a;
  }
};

// One particle of each pass, in each instruction set.
void density_baseline(const DensityPass& pass, std::size_t i) { pass.particle(i); }
void forces_baseline(const ForcePass& pass, std::size_t i) { pass.particle(i); }
[[gnu::target("avx2")]] void density_avx2(const DensityPass& pass, std::size_t i) { pass.particle(i); }
[[gnu::target("avx2")]] void forces_avx2(const ForcePass& pass, std::size_t i) { pass.particle(i); }

}  // namespace

PairCode pair_code() {
  static const PairCode code = [] {
    const char* baseline = std::getenv("DROPLET_BASELINE_X86");
    if (baseline != nullptr && *baseline != '\0' && std::string(baseline) != "0") return PairCode::baseline;
    return __builtin_cpu_supports("avx2") ? PairCode::avx2 : PairCode::baseline;
  }();
  return code;
}

void compute_density(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                     Particles& p, PairCode code) {
  const DensityPass pass{model, k, nl, p};
  const auto one = code == PairCode::avx2 ? density_avx2 : density_baseline;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) one(pass, static_cast<std::size_t>(ii));
}

void compute_fluid_forces(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                          std::span<const Vec3> net_tension, Particles& p, double gravity_scale,
                          std::vector<double>& scratch, PairCode code) {
  const auto n = static_cast<std::int64_t>(p.size());
  // Per particle once, rather than per pair: p / rho^2 and 1 / rho (the pair loop is bound by
  // divisions; docs/performance.md).
  scratch.resize(2 * p.size());
  double* const pressure_term = scratch.data();
  double* const inv_density = scratch.data() + p.size();
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    inv_density[i] = 1.0 / p.density[i];
    pressure_term[i] = p.pressure[i] * inv_density[i] * inv_density[i];
  }
  const ForcePass pass{model, k, nl, net_tension, p, pressure_term, inv_density,
                       gravity_scale * model.fluid.gravity};
  const auto one = code == PairCode::avx2 ? forces_avx2 : forces_baseline;
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) one(pass, static_cast<std::size_t>(ii));
}

double stable_time_step(const Model& model, const SphConstants& k, const Particles& p) {
  double v_max = 0.0, a_max = 0.0;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for reduction(max : v_max, a_max) schedule(static) \
    if (n >= kLightLoopParallelMin)
  for (std::int64_t i = 0; i < n; ++i) {
    v_max = std::max(v_max, p.velocity[static_cast<std::size_t>(i)].norm());
    a_max = std::max(a_max, p.acceleration[static_cast<std::size_t>(i)].norm());
  }
  const double h = k.kernel.h();
  double dt = model.fluid.cfl * h / (k.sound_speed + v_max);
  if (a_max > 0.0) dt = std::min(dt, 0.25 * std::sqrt(h / a_max));
  if (model.fluid.kinematic_viscosity > 0.0) {
    dt = std::min(dt, 0.125 * h * h / model.fluid.kinematic_viscosity);
  }
  return std::min(dt, model.fluid.max_time_step);
}

}  // namespace droplet
