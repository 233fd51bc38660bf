// Dynamic contact angle drag after Sato et al. (2014), Hirayama et al. eq. (2):
//
//     R_i = k_r |v_i . f_i| (-v_i)      on every particle that feels Abe's tension
//
// with v_i, f_i the unit velocity and unit tension. The unit velocity is regularised,
// v_i = v / sqrt(|v|^2 + eps^2), so the drag fades out smoothly as a particle stops.
// Applied implicitly over a time interval dt (backward Euler in the velocity):
//
//     v <- v / (1 + dt * k_r |v_i . f_i| / (m sqrt(|v|^2 + eps^2)))
//
// which is the explicit update when dt * gamma << 1, never reverses a velocity and is stable
// at any k_r (an explicit drag flips velocities once dt * gamma > 2).
//
// Beyond the paper (DragParams::contact_line_k, N/m): the paper's k_r acts on every particle
// that feels tension, which with a fluid-only N_i is the whole free surface and the whole base,
// and its total grows as (R/dx)^2. The contact-line drag acts only on contact-line particles:
// touching the solid (in_contact) and exposed (N_i + wall share < N), one row of them along
// the line, each with coefficient contact_line_k * dx, so the total is contact_line_k times the
// line's length at any spacing. Both terms add up in the same implicit update.
#pragma once

#include "engine/model.h"
#include "engine/particles.h"

namespace droplet {

// Reads tension, in_contact, neighbour_count, wall_neighbours. Updates velocity. `dt` in s,
// `particle_mass` in kg, `particle_spacing` in m, `neighbour_threshold` the paper's N.
void apply_sato_drag(const DragParams& params, double particle_mass, double particle_spacing,
                     int neighbour_threshold, double dt, Particles& p);

}  // namespace droplet
