#include "engine/cohesion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/parallel.h"

namespace droplet {

namespace {
constexpr int kTableSize = 512;
constexpr int kSubsteps = 32;  // quadrature points per table interval
}  // namespace

PairCohesion::PairCohesion(double support, double particle_spacing, int neighbour_threshold)
    : support_(support),
      inv_support_(1.0 / support),
      table_step_(support / kTableSize),
      wall_table_(kTableSize + 1, 0.0) {
  // The pull on the top particle of a flat lattice: its neighbours on its own layer and below.
  const int m = static_cast<int>(std::ceil(support / particle_spacing));
  double top_pull = 0.0;
  for (int z = -m; z <= 0; ++z)
    for (int y = -m; y <= m; ++y)
      for (int x = -m; x <= m; ++x) {
        const double r = particle_spacing * std::sqrt(double(x * x + y * y + z * z));
        if ((x || y || z) && r < support) top_pull += profile(r) * (-z * particle_spacing) / r;
      }
  kappa_per_c_ = 1.0 / (2.0 * neighbour_threshold * top_pull);
  // A(d) = (2 pi / dx^3) int_d^H z S(z) dz with S(z) = int_z^H s(r) dr (cylinders about the
  // normal through the particle), by the midpoint rule inwards from the support.
  const double fine = table_step_ / kSubsteps;
  double tail = 0.0;  // S(z) at the table point
  const double site_volume = particle_spacing * particle_spacing * particle_spacing;
  for (int k = kTableSize - 1; k >= 0; --k) {
    double pull = 0.0;
    for (int s = kSubsteps - 1; s >= 0; --s) {
      const double z = k * table_step_ + (s + 0.5) * fine;
      const double s_mid = tail + 0.5 * profile(z) * fine;
      pull += z * s_mid * fine;
      tail += profile(z) * fine;
    }
    wall_table_[k] = wall_table_[k + 1] + 2.0 * std::numbers::pi * pull / site_volume;
  }
}

double PairCohesion::profile(double r) const {
  const double x = std::min(r * inv_support_, 1.0);
  const double cubes = (1.0 - x) * (1.0 - x) * (1.0 - x) * x * x * x;
  return x > 0.5 ? cubes : 2.0 * cubes - 1.0 / 64.0;
}

double PairCohesion::wall_pull(double d) const {
  const double u = std::clamp(d, 0.0, support_) / table_step_;
  const int k = std::min(static_cast<int>(u), kTableSize - 1);
  const double f = u - k;
  return (1.0 - f) * wall_table_[k] + f * wall_table_[k + 1];
}

void PairCohesion::compute(const TensionParams& params, const NeighbourLists& nl, Particles& p,
                           std::span<const double> surface_c, std::vector<double>& scratch) const {
  const auto n = static_cast<std::int64_t>(p.size());
  // kappa_i once per particle: each pair needs both ends.
  scratch.resize(p.size());
  double* const kappa = scratch.data();
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double c = params.c_near(p.wall_surface[i], surface_c);
    kappa[i] = c * kappa_per_c_;
  }
  const double* const position = packed_xyz(p.position);
  const double adhesion = params.wall_adhesion;
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3 xi = p.position[i];
    const double kappa_i = kappa[i];
    double fx = 0.0, fy = 0.0, fz = 0.0;
    for (std::uint32_t j : nl.of(i)) {
      const double* xj = position + 3 * std::size_t{j};
      const double dx = xj[0] - xi[0], dy = xj[1] - xi[1], dz = xj[2] - xi[2];
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 <= 0.0) continue;  // coincident particles: no direction
      const double r = std::sqrt(r2);
      const double scalar = (kappa_i + kappa[j]) * profile(r) / r;
      fx += scalar * dx, fy += scalar * dy, fz += scalar * dz;
    }
    Vec3 force(fx, fy, fz);
    const double d = p.wall_distance[i];
    if (adhesion > 0.0 && p.wall_surface[i] >= 0 && d < support_) {
      force -= (2.0 * adhesion * kappa_i * wall_pull(d)) * p.wall_normal[i];
    }
    p.tension[i] = force;
  }
}

}  // namespace droplet
