// Evaporation by diffusion, the particles' side (docs/model.md, section 5b): each particle
// loses mass at the rate the vapour field gives it (Particles::vapour_flux, kg/s); one that
// falls below a fraction of its seeded mass is removed and what it still holds passes to its
// neighbours, so the liquid's mass follows the integrated flux exactly (up to rounding).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/kernel.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"

namespace droplet {

// What one call moved, kg.
struct MassExchange {
  double evaporated = 0.0;  // taken from the particles by their flux (negative: condensed)
  double passed_on = 0.0;   // held by removed particles and given to their neighbours
  double orphaned = 0.0;    // held by removed particles without a neighbour: gone as vapour
  std::size_t removed = 0;  // particles
};

// The mass each particle loses over `physical_dt` (s): vapour_flux * physical_dt, but never
// more than it holds. Writes it (kg, one per particle) into `loss`; does not change the mass.
void mass_loss(const Particles& p, double physical_dt, std::vector<double>& loss);

// Takes `loss` from each particle, then removes every particle whose mass is below
// `removal_mass` (kg) and gives what it holds to its neighbours within the kernel support
// that stay, in proportion to W(r_ij); the last of them gets the remainder, so that nothing is
// lost to rounding of the shares. Its vapour flux (kg/s) and air heat (W) pass on the same way,
// so the totals stay until the next solve; temperature and velocity mix by mass (heat and momentum
// kept). Serial in index order: the same bits for any thread count. `flags` is scratch.
MassExchange apply_mass_loss(const std::vector<double>& loss, double removal_mass,
                             const CubicSplineKernel& kernel, const NeighbourLists& nl,
                             Particles& p, std::vector<std::uint8_t>& flags);

}  // namespace droplet
