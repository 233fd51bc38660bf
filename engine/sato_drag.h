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
#pragma once

#include "engine/model.h"
#include "engine/particles.h"

namespace droplet {

// Reads tension. Updates velocity. `dt` in s, `particle_mass` in kg.
void apply_sato_drag(const DragParams& params, double particle_mass, double dt, Particles& p);

}  // namespace droplet
