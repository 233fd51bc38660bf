#include "engine/evaporation.h"

#include <algorithm>

#include "engine/parallel.h"

namespace droplet {

void mass_loss(const Particles& p, double physical_dt, std::vector<double>& loss) {
  loss.resize(p.size());
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    loss[i] = std::min(p.vapour_flux[i] * physical_dt, p.mass[i]);
  }
}

MassExchange apply_mass_loss(const std::vector<double>& loss, double removal_mass,
                             const CubicSplineKernel& kernel, const NeighbourLists& nl,
                             Particles& p, std::vector<std::uint8_t>& flags) {
  MassExchange out;
  const std::size_t n = p.size();
  flags.assign(n, 0);
  // Serial sums: the totals in index order.
  for (std::size_t i = 0; i < n; ++i) {
    p.mass[i] -= loss[i];
    out.evaporated += loss[i];
    if (p.mass[i] < removal_mass) flags[i] = 1;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!flags[i]) continue;
    ++out.removed;
    const double held = p.mass[i];
    double weight_sum = 0.0;
    std::uint32_t last = 0;
    bool any = false;
    for (std::uint32_t j : nl.of(i)) {
      if (flags[j]) continue;
      const double w = kernel.value((p.position[i] - p.position[j]).norm());
      if (w <= 0.0) continue;
      weight_sum += w;
      last = j;
      any = true;
    }
    if (!any) {
      out.orphaned += held;
      continue;
    }
    out.passed_on += held;
    double given = 0.0, flux_given = 0.0, heat_given = 0.0;
    const double flux = p.vapour_flux[i], heat = p.air_heat[i];
    for (std::uint32_t j : nl.of(i)) {
      if (flags[j]) continue;
      const double w = kernel.value((p.position[i] - p.position[j]).norm());
      if (w <= 0.0) continue;
      double share, flux_share, heat_share;
      if (j == last) {
        share = held - given;
        flux_share = flux - flux_given;
        heat_share = heat - heat_given;
      } else {
        share = held * (w / weight_sum);
        flux_share = flux * (w / weight_sum);
        heat_share = heat * (w / weight_sum);
      }
      given += share;
      flux_given += flux_share;
      heat_given += heat_share;
      const double total = p.mass[j] + share;
      p.temperature[j] = (p.mass[j] * p.temperature[j] + share * p.temperature[i]) / total;
      p.velocity[j] = (p.mass[j] * p.velocity[j] + share * p.velocity[i]) / total;
      p.mass[j] = total;
      p.vapour_flux[j] += flux_share;
      p.air_heat[j] += heat_share;
    }
  }
  if (out.removed > 0) p.erase_if(flags);
  return out;
}

}  // namespace droplet
