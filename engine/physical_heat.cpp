#include "engine/physical_heat.h"

#include <algorithm>
#include <cmath>

#include "engine/parallel.h"
#include "engine/vapour_properties.h"

namespace droplet {

namespace {

// The explicit conduction substep, as a fraction of 1 / max_i sum_j w_ij / (m_i c): up to 1
// every new temperature is a weighted mean of old ones (monotone, so stable); half of that.
constexpr double kConductionStepFraction = 0.5;

constexpr std::size_t kHeatBlock = 4096;  // particles per block of the heat totals

}  // namespace

PhysicalHeat::PhysicalHeat(const SphConstants& k, double particle_spacing, double rest_density)
    : rest_density_(rest_density) {
  const double dx = particle_spacing;
  const double support = k.kernel.support();
  const int layers = static_cast<int>(std::ceil(support / dx)) + 1;
  // S_G: a column of particles resting on a wall at d = dx/2, 3dx/2, ... sums dx G(d) dx^2.
  for (int layer = 0; layer < layers; ++layer) {
    contact_sum_ += dx * k.wall.density_gradient((layer + 0.5) * dx);
  }
  // S_C: a column below a flat free surface (top layer at z = 0, lattice below) sums
  // dx |dC/dz| dx^2 over its layers, C the colour of the half-lattice.
  const int m = layers + 1;
  for (int layer = 0; layer < layers; ++layer) {
    double gradient = 0.0;
    for (int z = 0; z <= layer + m; ++z)
      for (int y = -m; y <= m; ++y)
        for (int x = -m; x <= m; ++x) {
          const double dz = (z - layer) * dx;  // x_i - x_j along z, j at depth z
          const double r = std::sqrt((x * x + y * y) * dx * dx + dz * dz);
          if (r <= 0.0 || r >= support) continue;
          gradient += dx * dx * dx * k.kernel.derivative(r) * dz / r;
        }
    surface_sum_ += dx * std::abs(gradient);
  }
}

double PhysicalHeat::contact_area(const SphConstants& k, const Particles& p, std::size_t i) const {
  const double d = p.wall_distance(i);
  if (p.wall_surface(i) < 0 || !(d < k.kernel.support())) return 0.0;
  return p.mass[i] / rest_density_ * k.wall.density_gradient(d) / contact_sum_;
}

void PhysicalHeat::surface_areas(const SphConstants& k, const NeighbourLists& nl,
                                 const Particles& p, std::vector<double>& area) const {
  area.resize(p.size());
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    Vec3 gradient = Vec3::Zero();
    for (std::uint32_t j : nl.of(i)) {
      const Vec3 x = p.position[i] - p.position[j];
      const double r = x.norm();
      if (r > 0.0) gradient += (p.mass[j] / rest_density_) * k.kernel.derivative(r) / r * x;
    }
    // The solid counts as liquid here, so that the footprint is not taken for surface.
    const double d = p.wall_distance(i);
    if (p.wall_surface(i) >= 0 && d < k.kernel.support()) {
      gradient -= k.wall.density_gradient(d) * p.wall_normal(i);
    }
    area[i] = p.mass[i] / rest_density_ * gradient.norm() / surface_sum_;
  }
}

PhysicalHeatFlow PhysicalHeat::apply(const Model& model, const SphConstants& k,
                                     std::span<const double> loss, double physical_dt,
                                     const NeighbourLists& nl, Particles& p,
                                     std::vector<double>& scratch) const {
  PhysicalHeatFlow flow;
  const std::size_t n = p.size();
  if (n == 0) return flow;
  const double c = water::kSpecificHeat;
  const double t_air = model.heat.air_temperature;
  const double h_air = model.heat.air_heat_transfer;
  const auto count = static_cast<std::int64_t>(n);
  // scratch: [0, n) surface area (fixed h only), [n, 2n) air J, [2n, 3n) latent J,
  // [3n, 4n) solid J, [4n, 5n) the conduction's row sum, [5n, 6n) new temperatures,
  // then the pair weights.
  scratch.resize(6 * n + nl.total());
  double* const area = scratch.data();
  double* const air = area + n;
  double* const latent = air + n;
  double* const solid = latent + n;
  double* const row = solid + n;
  double* const next = row + n;
  double* const weight = next + n;
  if (h_air > 0.0) {
    std::vector<double> a;
    surface_areas(k, nl, p, a);
    std::copy(a.begin(), a.end(), area);
  }

  // Air and latent heat, explicit, from this step's temperatures; the heat capacity is that of
  // the mass that stays.
#pragma omp parallel for schedule(static) if (count >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < count; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double t = p.temperature[i];
    const double q_air =
        (h_air > 0.0 ? h_air * area[i] * (t_air - t) : p.air_heat[i]) * physical_dt;
    const double q_latent = water::latent_heat(t) * loss[i];
    const double staying = p.mass[i] - loss[i];
    air[i] = q_air;
    latent[i] = q_latent;
    if (staying > 0.0) p.temperature[i] = t + (q_air - q_latent) / (staying * c);
  }

  // Conduction inside the liquid (Cleary & Monaghan), the pair weights w_ij (W/K) once.
  const double k_water = water::kThermalConductivity;
  const double eta2 = 0.01 * k.kernel.h() * k.kernel.h();
  double largest = 0.0;  // 1/s, max of sum_j w_ij / (m_i c): a max, the same in any order
#pragma omp parallel for schedule(static) reduction(max : largest)
  for (std::int64_t ii = 0; ii < count; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double vi = p.mass[i] / p.density[i];
    double sum = 0.0;
    std::size_t e = nl.offset[i];
    for (std::uint32_t j : nl.of(i)) {
      const double r = (p.position[i] - p.position[j]).norm();
      const double vj = p.mass[j] / p.density[j];
      const double w =
          r > 0.0 ? 2.0 * k_water * vi * vj * (-k.kernel.derivative(r) * r) / (r * r + eta2) : 0.0;
      weight[e++] = w;
      sum += w;
    }
    row[i] = sum;
    largest = std::max(largest, sum / (p.mass[i] * c));
  }
  const int substeps =
      std::max(1, static_cast<int>(std::ceil(largest * physical_dt / kConductionStepFraction)));
  const double sub_dt = physical_dt / substeps;
  flow.conduction_steps = substeps;
  for (int s = 0; s < substeps; ++s) {
#pragma omp parallel for schedule(static)
    for (std::int64_t ii = 0; ii < count; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      const double ti = p.temperature[i];
      double q = 0.0;  // W
      std::size_t e = nl.offset[i];
      for (std::uint32_t j : nl.of(i)) q += weight[e++] * (p.temperature[j] - ti);
      next[i] = ti + q * sub_dt / (p.mass[i] * c);
    }
    std::copy(next, next + n, p.temperature.begin());
  }

  // The solid, implicit: T relaxes to T_s at the rate G A / (m c), exactly over the step.
#pragma omp parallel for schedule(static) if (count >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < count; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    solid[i] = 0.0;
    if (p.wall_surface(i) < 0) continue;
    const SurfaceMaterial& s = model.surfaces[static_cast<std::size_t>(p.wall_surface(i))];
    if (s.conductance <= 0.0) continue;
    const double mc = (p.mass[i] - loss[i]) * c;
    if (mc <= 0.0) continue;
    const double rate = s.conductance * contact_area(k, p, i) / mc;
    if (rate <= 0.0) continue;
    const double t = p.temperature[i];
    const double after = s.temperature + (t - s.temperature) * std::exp(-rate * physical_dt);
    solid[i] = mc * (after - t);
    p.temperature[i] = after;
  }

  // Totals in blocks of a fixed size, added in block order (the same bits for any threads).
  const std::size_t blocks = (n + kHeatBlock - 1) / kHeatBlock;
  for (std::size_t b = 0; b < blocks; ++b) {
    double a = 0.0, l = 0.0, so = 0.0;
    for (std::size_t i = b * kHeatBlock; i < std::min(n, (b + 1) * kHeatBlock); ++i) {
      a += air[i];
      l += latent[i];
      so += solid[i];
    }
    flow.from_air += a;
    flow.latent += l;
    flow.from_solid += so;
  }
  return flow;
}

}  // namespace droplet
