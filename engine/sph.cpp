#include "engine/sph.h"

#include <algorithm>
#include <cmath>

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

void compute_density(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                     Particles& p) {
  const double rho0 = model.fluid.rest_density;
  const double gamma = model.fluid.tait_gamma;
  const double self = k.particle_mass * k.kernel.value(0.0);
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    double rho = self;
    for (std::uint32_t j : nl.of(i)) rho += k.particle_mass * k.kernel.value((p.position[i] - p.position[j]).norm());
    const double d = p.wall_distance[i];
    const bool near_wall = p.wall_surface[i] >= 0 && d < k.kernel.support();
    if (near_wall) rho += rho0 * k.wall.density_fraction(d);
    p.density[i] = rho;
    p.neighbour_count[i] = static_cast<int>(nl.count(i));
    p.wall_neighbours[i] = near_wall ? k.wall.neighbour_share(d) : 0.0;
    // Clamped at zero: cohesion comes from Abe's force, and negative pressure in WCSPH
    // clumps particles (tensile instability).
    p.pressure[i] = std::max(0.0, k.tait_stiffness * (std::pow(rho / rho0, gamma) - 1.0));
  }
}

void compute_fluid_forces(const Model& model, const SphConstants& k, const NeighbourLists& nl,
                          std::span<const Vec3> net_tension, Particles& p, double gravity_scale) {
  const double m = k.particle_mass;
  const double h = k.kernel.h();
  const double eta2 = 0.01 * h * h;
  const double alpha = model.fluid.viscosity_alpha;
  const double nu = model.fluid.kinematic_viscosity;
  const double c0 = k.sound_speed;
  const double rho0 = model.fluid.rest_density;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3& xi = p.position[i];
    const Vec3& vi = p.velocity[i];
    const double rhoi = p.density[i];
    const double pi_term = p.pressure[i] / (rhoi * rhoi);
    Vec3 a = gravity_scale * model.fluid.gravity;
    for (std::uint32_t j : nl.of(i)) {
      const Vec3 xij = xi - p.position[j];
      const double r = xij.norm();
      if (r <= 0.0) continue;
      const Vec3 grad = k.kernel.derivative(r) / r * xij;  // grad_i W_ij
      const Vec3 vij = vi - p.velocity[j];
      const double rhoj = p.density[j];
      double scalar = pi_term + p.pressure[j] / (rhoj * rhoj);
      const double vx = vij.dot(xij);
      if (vx < 0.0) {  // approaching pair: Monaghan's artificial viscosity
        const double mu = h * vx / (r * r + eta2);
        scalar += -alpha * c0 * mu / (0.5 * (rhoi + rhoj));
      }
      a -= m * scalar * grad;
      // Morris et al. (1997) laminar viscosity with mu = rho * nu.
      a += m * (nu * (rhoi + rhoj)) / (rhoi * rhoj) * (xij.dot(grad) / (r * r + eta2)) * vij;
    }
    const double d = p.wall_distance[i];
    if (p.wall_surface[i] >= 0 && d < k.kernel.support()) {
      a += 2.0 * pi_term * rho0 * k.wall.density_gradient(d) * p.wall_normal[i];
    }
    if (p.tension[i].squaredNorm() > 0.0) a += (p.tension[i] - net_tension[p.drop_label[i]]) / m;
    p.acceleration[i] = a;
  }
}

double stable_time_step(const Model& model, const SphConstants& k, const Particles& p) {
  double v_max = 0.0, a_max = 0.0;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for reduction(max : v_max, a_max) schedule(static)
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
