#include "engine/hirayama_heat.h"

#include <algorithm>

#include <immintrin.h>

#include "engine/parallel.h"

namespace droplet {

namespace {

constexpr std::size_t kHeatBlock = 4096;  // particles per block of the heat totals

}  // namespace

HeatFlow apply_hirayama_heat(const HeatParams& params, std::span<const SurfaceMaterial> surfaces,
                             int neighbour_threshold, const NeighbourLists& nl, double dt,
                             Particles& p, std::vector<double>& scratch) {
  const std::size_t n = p.size();
  const double sdt = params.heat_time_scale * dt;
  const double k = params.conductivity_k;
  const bool symmetric = params.neighbour_rule == NeighbourHeatRule::symmetric;
  // No conduction anywhere (k = 0 and every surface's l = 0, as in the plain dam break):
  // no temperature changes, nothing to sum.
  const auto conducts = [](const SurfaceMaterial& s) { return s.conductivity_l != 0.0; };
  const bool any_conduction = k != 0.0 || std::any_of(surfaces.begin(), surfaces.end(), conducts);
  if (!any_conduction) return HeatFlow{};
  // The temperature increments from the air and from the solid over the step (K): of particle
  // i alone, so taken where its temperature is updated, just before it is.
  const auto from_air = [&](std::size_t i) {
    const double ti = p.temperature[i];
    double q_air = 0.0;
    const double air_count = p.neighbour_count[i] + p.wall_neighbours(i);
    if (air_count < neighbour_threshold) {
      q_air = k / std::max(air_count, 1.0) * (params.air_temperature - ti) * sdt;
    }
    return q_air;
  };
  const auto from_solid = [&](std::size_t i) {
    const double ti = p.temperature[i];
    double q_solid = 0.0;
    if (p.in_contact[i] && p.wall_surface(i) >= 0) {
      const SurfaceMaterial& s = surfaces[static_cast<std::size_t>(p.wall_surface(i))];
      q_solid = s.conductivity_l * (s.temperature - ti) * sdt;
    }
    return q_solid;
  };
  // The increment from the neighbours of each particle, which read the temperatures before any
  // changes: one double a particle (the other two are taken again below, 16 bytes a particle less).
  double* const between = fresh_scratch(scratch, n);
  const auto ni = static_cast<std::int64_t>(n);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < ni; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double ti = p.temperature[i];
    const int count = p.neighbour_count[i];

    double q_neighbours = 0.0;
    if (count > 0) {
      double sum = 0.0;
      if (symmetric) {
        nl.of(i).for_each([&](std::uint32_t j) {
          sum += 2.0 * (p.temperature[j] - ti) / (count + p.neighbour_count[j]);
        });
      } else {
        // Only from hotter neighbours (max, not a branch: it would be mispredicted half the
        // time), two neighbours per instruction.
        const NeighbourList list = nl.of(i);
        const double* const t = p.temperature.data();
        const __m128d t_i = _mm_set1_pd(ti), zero = _mm_setzero_pd();
        // max(d, 0) as std::max gives it: 0 > d ? 0 : d.
        const auto warmer = [&](__m128d d) { return _mm_max_pd(zero, d); };
        list.with_entries([&](const auto* entries, std::uint32_t origin) {
          const auto tj = [&](std::size_t e) {
            return t[origin + static_cast<std::uint32_t>(entries[e])];
          };
          // Blocks of kPairBlock entries, each summed in two lanes (entry s of a block into
          // lane s % 2, the last of an odd block into lane 0) and added to the sum as
          // (sum + lane 0) + lane 1: the order of the omp simd reduction this replaced, with
          // the temperatures taken straight from the list.
          for (std::size_t begin = 0; begin < list.size(); begin += kPairBlock) {
            const std::size_t end = begin + std::min(kPairBlock, list.size() - begin);
            __m128d lanes = zero;
            std::size_t e = begin;
            for (; e + 2 <= end; e += 2) {
              const __m128d d = _mm_sub_pd(_mm_setr_pd(tj(e), tj(e + 1)), t_i);
              lanes = _mm_add_pd(lanes, warmer(d));
            }
            if (e < end) {
              const __m128d d = _mm_sub_sd(_mm_set_sd(tj(e)), t_i);
              lanes = _mm_add_sd(lanes, warmer(d));  // lane 0 only
            }
            sum = (sum + _mm_cvtsd_f64(lanes)) + _mm_cvtsd_f64(_mm_unpackhi_pd(lanes, lanes));
          }
        });
        sum /= count;
      }
      q_neighbours = k * sum * sdt;
    }
    between[i] = q_neighbours;
  }
  // The totals in blocks of a fixed size, added in block order: the same bits whatever the
  // thread count, without a serial pass over every particle.
  const std::size_t blocks = (n + kHeatBlock - 1) / kHeatBlock;
  std::vector<HeatFlow> block_flow(blocks);
  const auto nb = static_cast<std::int64_t>(blocks);
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t bb = 0; bb < nb; ++bb) {
    const auto b = static_cast<std::size_t>(bb);
    HeatFlow& f = block_flow[b];
    for (std::size_t i = b * kHeatBlock; i < std::min(n, (b + 1) * kHeatBlock); ++i) {
      const double q_air = from_air(i), q_solid = from_solid(i);
      p.temperature[i] += q_air + q_solid + between[i];
      f.from_air += q_air;
      f.from_solid += q_solid;
      f.between_particles += between[i];
    }
  }
  HeatFlow flow;
  for (const HeatFlow& f : block_flow) {
    flow.from_air += f.from_air;
    flow.from_solid += f.from_solid;
    flow.between_particles += f.between_particles;
  }
  return flow;
}

std::size_t mark_evaporated(const HeatParams& params, const Particles& p,
                            std::vector<std::uint8_t>& flags) {
  flags.assign(p.size(), 0);
  std::size_t count = 0;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) reduction(+ : count) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (p.temperature[i] >= params.evaporation_temperature) {
      flags[i] = 1;
      ++count;
    }
  }
  return count;
}

}  // namespace droplet
