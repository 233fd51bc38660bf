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
// Beyond the paper, two terms on the contact line (docs/model.md, section 4). The paper's k_r
// acts on every particle that feels tension, which with a fluid-only N_i is the whole free
// surface and the whole base, so its total grows as (R/dx)^2. Contact-line particles are those
// touching the solid (in_contact), feeling tension and exposed (N_i + wall share < N); each
// stands for dx of line.
//  - contact_line_k (N/m): Sato's form on each line particle alone, k * dx * |v_i . f_i| (-v_i),
//    so the total is k times the line's length at any spacing.
//  - contact_line_friction (Pa s): a friction linear in the speed. Line particle i stands for
//    l_i = dx |v_i . f_i| of line (Sato's weighting: the line moving normal to itself is
//    resisted, the line sliding along itself is not). l_i is spread over i's kernel
//    neighbourhood, particle j getting l_i W_ij / S_i with S_i = W(0) + sum_k W(r_ik), and j
//    feels -friction * L_j * v_j with L_j the line length spread onto it. The total is
//    friction x line length x speed; spread, no single particle gets a rate so large that it is
//    held in place and torn from its drop (measured unspread: docs/validation.md).
//  - pinning (N/m): a static, Coulomb-like threshold force per unit length of line, on the
//    contact-line band (within kPinningBandHeight dx of a solid, feeling tension, exposed). Each
//    band particle stands for dx^2 / h of line (h = kPinningBandHeight dx, so the band's rows
//    together stand for dx). Its velocity across the line (along the in-plane part of its
//    tension, which points into the drop) loses at most pinning * (dx^2 / h) * dt / m per update
//    and stops there: the line stays until the liquid pulls it harder than that, advancing at the
//    front or receding at the rear, and then moves against that constant force. It never
//    reverses a velocity, so it is stable at any value.
// The first three terms share the implicit update above.
//
// The implicit update is accurate only while dt * gamma << 1: at a larger step it applies less
// than the drag's impulse (half of it where k_r |v_i . f_i| dt / m equals the speed). WCSPH's
// steps keep it small; DFSPH's, ten or more times longer, do not, and the default drop, whose
// k_r sits at the edge of sliding, then slid off (docs/model.md, section 4). The exact update
// (DragUpdate::exact) solves the drag's own equation over dt instead: the direction of v does not
// change, and its magnitude u obeys du/dt = -A u^2 / (u^2 + eps^2) - g u with
// A = k |cos(v, f)| / m and g = line_friction / m, solved term by term (the linear one,
// exp(-g dt), first), each exactly: u - eps^2 / u falls by A dt.
#pragma once

#include <vector>

#include "engine/kernel.h"
#include "engine/model.h"
#include "engine/neighbour_grid.h"
#include "engine/particles.h"

namespace droplet {

// Height of the pinning band in particle spacings.
inline constexpr double kPinningBandHeight = 2.0;

// Whether particle i is in the pinning band (reads wall_distance, tension, neighbour_count,
// wall_neighbours).
bool in_pinning_band(double particle_spacing, int neighbour_threshold, const Particles& p,
                     std::size_t i);

// The pinning update of one band particle: the component of v along the in-plane part of
// `tension` (in the plane normal to `wall_normal`) moves towards 0 by at most max_change (m/s)
// and never past it. Returns the change made (m/s).
double pin_line_velocity(const Vec3& wall_normal, const Vec3& tension, double max_change, Vec3& v);

// Writes line_friction (kg/s) from the contact line; reads position, velocity, tension,
// in_contact, neighbour_count, wall_neighbours. `scratch` is reused storage. Called after the
// neighbours and the tension of a force pass.
void spread_contact_line_friction(const DragParams& params, const CubicSplineKernel& kernel,
                                  double particle_spacing, int neighbour_threshold,
                                  const NeighbourLists& nl, Particles& p,
                                  std::vector<double>& scratch);

// How the drag's velocity update is integrated over dt (above): `implicit` (backward Euler, the
// default; WCSPH) or `exact` (DFSPH's long steps).
enum class DragUpdate { implicit, exact };

// Reads mass, tension, in_contact, neighbour_count, wall_neighbours, line_friction. Updates
// velocity over `dt` (s); `particle_spacing` in m, `neighbour_threshold` the paper's N.
void apply_sato_drag(const DragParams& params, double particle_spacing, int neighbour_threshold,
                     double dt, Particles& p, DragUpdate update = DragUpdate::implicit);

}  // namespace droplet
