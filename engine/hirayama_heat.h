// Heat transfer and evaporation after Hirayama et al., eqs. (4)-(7) and Steps 1-8.
// Temperatures in degC; Q is a temperature increment (the paper adds Q_i to t_i directly, so
// its heat capacity is folded into k and l). With s the heat time scale:
//
//   (4) Q_ia = k / N_a,i * (t_a - t_i) * s dt     if N_a,i < N (exposed to air), else 0
//   (5) Q_is = l * (t_s - t_i) * s dt             if the particle touches a surface
//   (6) Q_ij = k / N_i * sum_j (t_j - t_i) * s dt
//         paper_one_sided: only j with t_j > t_i (Step 4); the warmer j does not lose it
//         symmetric:       every j, weight 2 / (N_i + N_j) instead of 1 / N_i, so pairs cancel
//   (7) t_i <- t_i + Q_ia + Q_is + Q_ij           (all from the temperatures before the update)
//
// N_i counts the other fluid particles in the kernel support; N_a,i = N_i + the lattice sites
// the solid takes (wall_neighbours), so a particle sitting on the solid is not counted as
// exposed to air (docs/model.md). Divisions use max(N, 1): a lone particle gets k (t_a - t_i).
// Step 6: a particle whose temperature reaches the evaporation temperature is erased.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"

namespace droplet {

// Sums of the increments of one heat step over all particles (degC x particles).
struct HeatFlow {
  double from_air = 0.0;
  double from_solid = 0.0;
  double between_particles = 0.0;
};

// Reads temperature, neighbour_count, wall_neighbours, in_contact, wall_surface.
// Updates temperature. `scratch` is reused between calls.
HeatFlow apply_hirayama_heat(const HeatParams& params, std::span<const SurfaceMaterial> surfaces,
                             int neighbour_threshold, const NeighbourLists& nl, double dt,
                             Particles& p, std::vector<double>& scratch);

// Flags (1) the particles at or above the evaporation temperature; returns how many.
std::size_t mark_evaporated(const HeatParams& params, const Particles& p,
                            std::vector<std::uint8_t>& flags);

}  // namespace droplet
