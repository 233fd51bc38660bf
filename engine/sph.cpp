#include "engine/sph.h"

#include <algorithm>
#include <cmath>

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

void compute_density(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                     Particles& p) {
  const double rho0 = model.fluid.rest_density;
  const double inv_rho0 = 1.0 / rho0;
  const double gamma = model.fluid.tait_gamma;
  const double w0 = k.kernel.value(0.0);
  const double* const position = p.position.data()->data();  // x, y, z of each particle in turn
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3 xi = p.position[i];
    const std::span<const std::uint32_t> list = nl.of(i);
    double w_sum = 0.0;
    // Gathered in blocks, then the kernel (a square root each) two pairs per instruction:
    // the reduction order is fixed by the build, not by the thread count.
    for (std::size_t begin = 0; begin < list.size(); begin += kPairBlock) {
      const std::size_t count = std::min(kPairBlock, list.size() - begin);
      double r2[kPairBlock];
      for (std::size_t s = 0; s < count; ++s) {
        const double* xj = position + 3 * std::size_t{list[begin + s]};
        const double dx = xi[0] - xj[0], dy = xi[1] - xj[1], dz = xi[2] - xj[2];
        r2[s] = dx * dx + dy * dy + dz * dz;
      }
#pragma omp simd reduction(+ : w_sum)
      for (std::size_t s = 0; s < count; ++s) w_sum += k.kernel.value(std::sqrt(r2[s]));
    }
    double rho = k.particle_mass * (w0 + w_sum);
    const double d = p.wall_distance[i];
    const bool near_wall = p.wall_surface[i] >= 0 && d < k.kernel.support();
    if (near_wall) rho += rho0 * k.wall.density_fraction(d);
    p.density[i] = rho;
    p.neighbour_count[i] = static_cast<int>(nl.count(i));
    p.wall_neighbours[i] = near_wall ? k.wall.neighbour_share(d) : 0.0;
    // Clamped at zero: cohesion comes from Abe's force, and negative pressure in WCSPH
    // clumps particles (tensile instability).
    p.pressure[i] = std::max(0.0, k.tait_stiffness * (tait_ratio(rho * inv_rho0, gamma) - 1.0));
  }
}

void compute_fluid_forces(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                          std::span<const Vec3> net_tension, Particles& p, double gravity_scale,
                          std::vector<double>& scratch) {
  const double m = k.particle_mass;
  const double h = k.kernel.h();
  const double eta2 = 0.01 * h * h;
  // Monaghan's term -alpha c0 mu / rho_mean with mu = h v.x / (r^2 + eta^2), rho_mean the
  // pair's mean density: -2 alpha c0 h min(v.x, 0) / ((r^2 + eta^2) (rho_i + rho_j)).
  const double viscosity_scale = -2.0 * model.fluid.viscosity_alpha * k.sound_speed * h;
  const double nu = model.fluid.kinematic_viscosity;
  const double rho0 = model.fluid.rest_density;
  const double wall_pressure_factor =
      model.fluid.wall_pressure == WallPressure::consistent ? 1.0 : 2.0;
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
  const Vec3 gravity = gravity_scale * model.fluid.gravity;
  const double* const position = p.position.data()->data();  // x, y, z of each particle in turn
  const double* const velocity = p.velocity.data()->data();
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3 xi = p.position[i];
    const Vec3 vi = p.velocity[i];
    const double rhoi = p.density[i];
    const double pi_term = pressure_term[i];
    const double inv_rhoi = inv_density[i];
    // Summed per particle, mass and m nu factored out of the pair sums:
    //   pressure_sum = sum (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij
    //   laminar_sum  = sum (1/rho_i + 1/rho_j) x_ij.grad_i W_ij / (r^2 + eta^2) v_ij
    double px = 0.0, py = 0.0, pz = 0.0, lx = 0.0, ly = 0.0, lz = 0.0;
    const std::span<const std::uint32_t> list = nl.of(i);
    // Gathered in blocks, then evaluated two pairs per instruction (the reduction order is
    // fixed by the build, not by the thread count).
    for (std::size_t begin = 0; begin < list.size(); begin += kPairBlock) {
      const std::size_t count = std::min(kPairBlock, list.size() - begin);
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
#pragma omp simd reduction(+ : px, py, pz, lx, ly, lz)
      for (std::size_t s = 0; s < count; ++s) {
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
        px += scalar * dx[s], py += scalar * dy[s], pz += scalar * dz[s];
        // Morris et al. (1997) with mu = rho nu: nu (rho_i + rho_j) / (rho_i rho_j).
        const double laminar =
            (inv_rhoi + inv_density_j[s]) * gradient_over_r * r2 * (inv_r2eta_rho * rho_sum);
        lx += laminar * dvx[s], ly += laminar * dvy[s], lz += laminar * dvz[s];
      }
    }
    const Vec3 pressure_sum(px, py, pz), laminar_sum(lx, ly, lz);
    Vec3 a = gravity - m * pressure_sum + (m * nu) * laminar_sum;
    const double d = p.wall_distance[i];
    if (p.wall_surface[i] >= 0 && d < k.kernel.support()) {
      a += wall_pressure_factor * pi_term * rho0 * k.wall.density_gradient(d) * p.wall_normal[i];
    }
    if (p.tension[i].squaredNorm() > 0.0) a += (p.tension[i] - net_tension[p.drop_label[i]]) / m;
    p.acceleration[i] = a;
  }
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
