#include "engine/cohesion.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/parallel.h"

namespace droplet {

namespace {
constexpr int kTableSize = 512;
constexpr int kSubsteps = 32;      // quadrature points per table interval
constexpr int kLinePoints = 2048;  // midpoint rule for the potentials along a line
}  // namespace

PairCohesion::PairCohesion(double support, double particle_spacing, int neighbour_threshold,
                           Profile shape)
    : profile_(shape),
      support_(support),
      inv_support_(1.0 / support),
      table_step_(support / kTableSize),
      wall_table_(kTableSize + 1, 0.0) {
  // The lattice offsets within the support, in units of dx.
  const int m = static_cast<int>(std::ceil(support / particle_spacing));
  auto for_each_offset = [&](auto&& visit) {
    for (int z = -m; z <= m; ++z)
      for (int y = -m; y <= m; ++y)
        for (int x = -m; x <= m; ++x) {
          const double r = particle_spacing * std::sqrt(double(x * x + y * y + z * z));
          if ((x || y || z) && r < support) visit(z, r);
        }
  };
  // x0 so that int_0^1 x^3 s(x) dx = 0, the virial of a continuum of pairs: B(5,3) / B(4,3).
  // (Zero over the seeded lattice instead, x0 = 0.585 at h = 1.3 dx, spread the 90 deg drop
  // into a skirt at 50 deg at the line; docs/validation.md.)
  if (profile_ == Profile::balanced) balance_point_ = 4.0 / 7.0;
  // The pull on the top particle of a flat lattice: its neighbours on its own layer and below.
  double top_pull = 0.0;
  for_each_offset([&](int z, double r) {
    if (z <= 0) top_pull += profile(r) * (-z * particle_spacing) / r;
  });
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
  if (profile_ != Profile::balanced) return;
  // gamma = kappa E / dx^2: a column's pairs across a (001) cut, one for each of the |z| sites
  // above the cut that an offset of height z < 0 reaches below it, each with the energy
  // -u(r) / (2 kappa) = int_r^H s dr' it takes to pull apart.
  auto integral_to_support = [&](double from, auto&& f) {
    const double step = (support - from) / kLinePoints;
    double sum = 0.0;
    for (int q = 0; q < kLinePoints; ++q) sum += f(from + (q + 0.5) * step);
    return sum * step;
  };
  double cut_energy = 0.0;  // m
  for_each_offset([&](int z, double r) {
    if (z < 0) cut_energy += -z * integral_to_support(r, [&](double t) { return profile(t); });
  });
  kappa_per_gamma_ = particle_spacing * particle_spacing / cut_energy;
  // Young-Dupre: the work of adhesion 2 a gamma per unit area. The layers of a lattice on the
  // solid lie at (k + 1/2) dx; each gains int_d^H A per unit 2 a kappa.
  double adhesion_energy = 0.0;  // m
  for (double d = 0.5 * particle_spacing; d < support; d += particle_spacing)
    adhesion_energy += integral_to_support(d, [&](double t) { return wall_pull(t); });
  wall_scale_ = cut_energy / adhesion_energy;
}

double PairCohesion::profile(double r) const {
  const double x = std::min(r * inv_support_, 1.0);
  if (profile_ == Profile::balanced) return (x - balance_point_) * (1.0 - x) * (1.0 - x);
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
  scratch.resize(2 * p.size());
  double* const kappa = scratch.data();
  double* const wall_strength = kappa + p.size();
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    kappa[i] = params.c_near(p.wall_surface(i), surface_c) * kappa_per_c_;
    wall_strength[i] = 2.0 * params.wall_adhesion * kappa[i];
  }
  pair_forces(nl, p, kappa, wall_strength);
}

void PairCohesion::compute_physical(double gamma, std::span<const double> contact_cos,
                                    const NeighbourLists& nl, Particles& p,
                                    std::vector<double>& scratch) const {
  const auto n = static_cast<std::int64_t>(p.size());
  scratch.resize(2 * p.size());
  double* const kappa = scratch.data();
  double* const wall_strength = kappa + p.size();
  const double kappa_gamma = gamma * kappa_per_gamma_;
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    kappa[i] = kappa_gamma;
    const int surface = p.wall_surface(i);
    const double cos_theta = surface >= 0 && static_cast<std::size_t>(surface) < contact_cos.size()
                                 ? contact_cos[static_cast<std::size_t>(surface)]
                                 : 0.0;
    // a = (1 + cos theta_e) / 2, so 2 a kappa = (1 + cos theta_e) kappa.
    wall_strength[i] = (1.0 + cos_theta) * wall_scale_ * kappa_gamma;
  }
  pair_forces(nl, p, kappa, wall_strength);
}

void PairCohesion::pair_forces(const NeighbourLists& nl, Particles& p, const double* kappa,
                               const double* wall_strength) const {
  const auto n = static_cast<std::int64_t>(p.size());
  const double* const position = packed_xyz(p.position);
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
    const double d = p.wall_distance(i);
    if (wall_strength[i] > 0.0 && p.wall_surface(i) >= 0 && d < support_) {
      force -= (wall_strength[i] * wall_pull(d)) * p.wall_normal(i);
    }
    p.tension[i] = force;
  }
}

}  // namespace droplet
