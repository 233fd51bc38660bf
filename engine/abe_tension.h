// Interfacial tension after Abe et al. (2009), as used by Hirayama et al., eq. (1):
//
//     F_i = (c / N_i) * u_i,   u_i = unit( sum_j (x_j - x_i) / |x_j - x_i| )   if N_i < N
//     F_i = 0                                                                otherwise
//
// N_i counts the other fluid particles within the kernel support (the wall is not counted),
// N is the neighbour threshold, c (newtons) sets the contact angle. u_i points into the drop.
// The force has no reaction partner, so a lone drop would push itself along; with
// remove_net_force each connected drop's mean tension is subtracted from the particles that
// feel it (docs/model.md).
#pragma once

#include <span>
#include <vector>

#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"

namespace droplet {

// Reads position, neighbour_count, wall_surface. Writes tension (the paper's F_i, before any
// correction). `surface_c` (N, one per surface, may be empty): the c of a particle whose
// nearest surface within reach is k is surface_c[k] (per-surface wettability, beyond the
// paper); every other particle uses params.c.
void compute_abe_tension(const TensionParams& params, int neighbour_threshold,
                         const NeighbourLists& nl, Particles& p,
                         std::span<const double> surface_c = {});

// Labels the connected drops (components of the neighbour graph) 0, 1, ... in order of their
// lowest particle index; writes drop_label and returns the number of drops.
int label_drops(const NeighbourLists& nl, Particles& p);

// Per drop: the mean of F_i over the particles of that drop that feel tension (zero when
// remove_net_force is off). Subtracting it makes the drop's total tension zero.
// With `surface_force` (the physical form's csf, PhysicalTension::surface_force): on each drop
// with no particle in contact with a solid, the mean of its sum over the drop's tension
// particles (the surface force of a drop without a contact line sums to zero), whether
// remove_net_force is set or not; zero on the drops that touch a solid.
std::vector<Vec3> net_tension_per_drop(const TensionParams& params, int drop_count,
                                       const Particles& p,
                                       std::span<const Vec3> surface_force = {});

}  // namespace droplet
