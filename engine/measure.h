// What a user looks at in a drop: volume, contact and surface particle counts, the static contact
// angle with base radius and height from a spherical-cap fit, the advancing and receding angles in
// the plane of motion, the wetted area, and the footprint radius and contact angles read at the
// contact line itself. A pure function of the particle state; no I/O.
//
// Which particles: the largest connected drop (the drop_label with the most particles; ties go to
// the lower label). Every quantity below, the volume included, refers to that drop only; stray
// particles and smaller drops are left out. `drops` says how many labels there were.
//
// Which particles are "free surface": N_i + n_wall,i < N (neighbour_count + wall_neighbours below
// the threshold), the exposure test of the Hirayama heat step (engine/hirayama_heat.cpp), so a
// particle resting on the solid is not counted as open to the air because the wall stands in for
// its missing neighbours.
//
// The surface frame:
//   n   the mean wall_normal of the drop's in_contact particles (no contact: -gravity, or +z);
//   P0  the mean of x_i - wall_distance_i * wall_normal_i over the contact particles: the point
//       of the solid under each touching particle, so the base plane (through P0, normal n) is the
//       solid surface itself, not the plane of the lowest particle centres (dx/2 above it).
//
// Static angle (spherical cap): a sphere is fitted to the free-surface particles whose height
// above the base plane is at least `base_exclusion` (1 dx: the layer touching the wall, whose
// exposure is partly decided by the wall share, is left out): algebraic (Kasa) fit, then refined
// by Gauss-Newton on the geometric distances. Surface particle centres sit about dx/2 inside the
// free surface (each particle stands for a dx^3 cell of liquid), so the fitted radius is grown by
// dx/2: R = R_fit + dx/2, centre unchanged. With z_c the centre's height above the base plane,
//   cos(theta) = -z_c / R,   height = z_c + R,   base_radius = sqrt(R^2 - z_c^2).
// A sphere wholly above the plane (z_c >= R) gives theta = 180, base_radius = 0; one that does
// not reach above it (z_c <= -R) gives NaN.
//
// Wetted area: the area of the convex hull of the contact particles projected on the base plane,
// grown by dx/2 all round (Minkowski sum with a disc of radius dx/2: A + P dx/2 + pi dx^2/4), for
// the same reason the radius is grown. It does not assume a cap, so it also holds for puddles and
// sliding drops; for a cap it is close to pi * base_radius^2.
//
// Advancing and receding angles, in the plane of motion: s = unit(g - (g.n) n), the down-slope
// direction; if gravity has no component along the surface (|g_t| <= 1e-3 |g|), the direction of
// the drop's mean velocity along the surface, if that is at least `still_speed`; else both NaN.
// With t = n x s, the drop's particles with |(x - centroid).t| < 1.5 dx (the three lattice rows
// through the middle of the drop across the motion) are projected to 2-D (u along s, w along n,
// from P0). The front contact point is (u_max + dx/2, 0), u_max the largest u of the slab's
// contact particles; the rear one (u_min - dx/2, 0). At each, a circle of the drop's fitted
// radius R_fit is fitted (its centre only, Gauss-Newton from the cap's centre) to the slab's
// free-surface particles within W of the contact point; grown by dx/2 as above it meets the base
// line at the angle, measured inside the liquid, cos(theta) = -w_c / (R_fit + dx/2), w_c the
// circle centre's height. A symmetric cap gives advancing = receding = contact_angle_deg.
// The window W is the drop's half-width (its widest radius about the axis: the sphere radius
// above 90 degrees; below, the base radius or the footprint's sqrt(wetted_area / pi) if smaller,
// so that on a flattened drop, whose fitted sphere cuts the solid far outside it, the front and
// rear windows do not both cover the whole drop), at least `contact_window` = 3 dx. So the angle
// read is the mean tilt of the front (rear) part of the profile, not the tangent at the contact
// line itself. On a lattice a surface is a staircase; within 2-3 dx of a contact line near 90
// degrees it is one vertical facet some sqrt(2 R dx) high, so a short window reads the lattice, not
// the drop (tried: errors of 10-20 degrees at R = 8-16 dx, even on a symmetric cap). Over the
// half-width the error on a symmetric cap is about 3 degrees at R >= 10 dx; the price is that a
// drop whose profile tilts mostly near the contact line shows about half of that tilt
// (tests/test_measure.cpp, sheared cap). Above 90 degrees the front and rear windows overlap.
// The circle keeps the drop's curvature so that a window this long does not read the chord.
//
// At the contact line (footprint_radius, line_angle_deg, line_advancing_deg, line_receding_deg),
// read from the liquid's sections layer by layer, without assuming a cap:
//   Layers. The drop's particles are binned by height above the base plane into layers
//     [k dx, (k+1) dx), k = 0 the contact layer (its centres at dx/2), up to the lower
//     line_fit_fraction (0.85) of the drop's height (its top particle + dx/2), at most
//     line_max_layers (24). In the plane, about the footprint centre C (the mean position of the
//     contact particles), each layer's edge is found along rays: where the layer's number density
//     sum_j W2(|x - x_j|) (the 2-D cubic spline, h = line_smoothing dx = 1.3 dx) falls to half
//     that of a full lattice layer, outermost crossing. That half-density line lies where a
//     particle's cell ends, dx/2 beyond the outermost centres (the liquid's edge as the volume
//     N dx^3 has it); on a convex section it lies inside the edge by kappa h^2/6 (kappa the
//     section's curvature, taken as 1/radius), which is added back. The rays are at most dx/2
//     apart along the outermost edge (at least line_rays, 48).
//   Why layers and many rays: a lattice drop's surface is a staircase of facets up to
//     sqrt(2 R dx) long; one ray, or the outermost particle in a few height bins, reads a facet,
//     and a line through 2-3 such points reads the lattice (errors of 10-20 degrees, tried).
//     Averaged over many rays, a layer's mean edge is the radius of a section of the same area,
//     known to the few sites by which a lattice layer differs from its section's area (the Gauss
//     circle discrepancy, ~0.03 dx at R = 13 dx, ~0.1 dx when the lattice is symmetric about the
//     axis).
//   The profile. The mean profile of the rays (per layer the rms edge radius and the mean
//     height) is fitted by the meridian of a surface of revolution whose mean curvature is linear
//     in height, 2H = c0 + c1 z: a spherical cap (c1 = 0) and a sessile drop of Young-Laplace
//     (c1 = -rho g / gamma) exactly, at any height. From the contact point (r_c, 0) at the angle
//     theta, dx/ds = -cos a, dz/ds = sin a, da/ds = -(c0 + c1 z - sin(a)/x), a(0) = theta (RK4),
//     (r_c, theta, c0, c1) by Levenberg-Marquardt on the distances of the layer points normal to
//     it, from arcs through all the layers and through their lower half, keeping the better.
//     A short arc through the lowest 2-3 layers instead reads the curvature of the lattice's
//     counts (its lever arm is too short); a fixed curvature from higher up misses how gravity
//     bends the profile near the line (10 degrees at Bo = 3, tried).
//   footprint_radius = r_c: the radius of the circle of the footprint's area, at the solid (the
//     contact layer's edge carried down dx/2 along the fitted profile; the convex hull of the
//     contact particles, wetted_area, is the section at dx/2 grown by dx/2, which above 90
//     degrees is wider than the footprint).
//   line_angle_deg: theta, corrected for a footprint that is not round: a section offset inwards
//     by z cot(theta) along its outline of length P loses P z cot(theta) of area, so the profile
//     of equal areas has cot(theta_eq) = q cot(theta), q = P / (2 pi r) >= 1 (P of the contact
//     layer's edge smoothed to Fourier order 4).
//   line_advancing_deg, line_receding_deg: the same fit to the mean profile of the rays within
//     line_sector_deg (60) of the direction of motion (the plane of motion above; weights
//     falling linearly to 0 at 60 degrees), and of those opposite: the angle at the front and
//     at the rear averaged over that sector (for theta = t0 + d cos(phi) around the rim, about
//     t0 + 0.91 d). NaN without a plane of motion.
//   line_fit_rms: the rms distance (normal to it) of the layers' mean edges from the profile
//     fitted all round. A lattice layer's mean edge is off its section by up to ~0.1 dx (below);
//     beyond line_fit_tolerance (0.1 dx) the layers lie on no profile of this family and the four
//     measures above are NaN (line_fit_rms is still given). So are they when a fit runs to the
//     bound of the angle (within 0.5 degrees of 0 or 180). On the cut lattice drops below the
//     rms is at most 0.052 dx from R0 = 9 dx on (median 0.02 dx); on the paper's drops at
//     dx = 0.33 mm (default slope, scenes/sessile.yaml) 0.18-0.67 dx, the contact layer pulled
//     in 1.6-2.7 dx under the layer above (docs/validation.md).
//   Errors on cut lattice drops of known shape, jittered (tests/test_measure.cpp; table in
//   docs/validation.md): at R0 = 13 dx (R0 the radius of the sphere of the drop's volume) caps of
//   30-150 degrees and sheared caps within 1.7 degrees all round and 1.5 % in footprint, front
//   and rear within 3 degrees in the mean over lattice placements (single frames to 4 degrees);
//   Young-Laplace drops of Bo 0.1-3 within 3.7 degrees (2.8 at R0 = 18 dx). At R0 = 9 dx most
//   cases are within 4 degrees, a few to 12; at 6 dx errors reach 10-20 degrees.
//
// Undefined quantities are NaN: no contact particles (a drop in flight has no contact angle), too
// few surface points for a fit, no plane of motion. Zero particles give zeros and NaNs.
#pragma once

#include <cstddef>

#include "engine/model.h"
#include "engine/particles.h"

namespace droplet {

struct SphConstants;

struct MeasureSettings {
  double particle_spacing = 0.0;  // m, dx
  int neighbour_threshold = 0;    // the paper's N, resolved (SphConstants::neighbour_threshold)
  Vec3 gravity{0.0, 0.0, -9.81};  // m/s^2
  double base_exclusion = 1.0;    // dx; surface particles lower than this are not in the cap fit
  double contact_window = 3.0;    // dx; least reach of the front and rear fits
  double contact_window_scale = 1.0;  // their reach in drop half-widths, if more
  double still_speed = 1.0e-5;        // m/s; below it a drop on a level surface has no direction
  // At the contact line (see above):
  double line_smoothing = 1.3;      // dx; h of the in-plane kernel that finds each layer's edge
  int line_rays = 48;               // least number of rays from the footprint centre
  double line_fit_fraction = 0.85;  // the layers in this lower part of the drop's height,
  int line_max_layers = 24;         // at most this many
  double line_sector_deg = 60.0;    // half-width of the front (rear) window of rays, degrees
  double line_fit_tolerance = 0.1;  // dx; largest rms distance of the layers from the profile
};

// The settings a simulation's model and constants imply.
MeasureSettings measure_settings(const Model& model, const SphConstants& k);

struct DropMeasures {
  int drops = 0;                      // drop labels present
  std::size_t particles = 0;          // in the measured (largest) drop
  double volume = 0.0;                // m^3, particles * dx^3
  std::size_t contact_particles = 0;  // in_contact
  std::size_t surface_particles = 0;  // N_i + n_wall,i < N
  Vec3 centroid = Vec3::Zero();       // m
  Vec3 normal = Vec3::Zero();         // unit, the surface frame's n
  Vec3 base_point = Vec3::Zero();     // m, P0 on the solid
  double contact_angle_deg;           // spherical-cap fit
  double base_radius;                 // m
  double height;                      // m, cap top above the solid
  double wetted_area;                 // m^2
  double advancing_deg;               // front (down-slope) contact angle
  double receding_deg;                // rear contact angle
  double sphere_radius;               // m, R = R_fit + dx/2
  double sphere_fit_rms;              // m, rms geometric residual of the fitted surface particles
  std::size_t fit_points = 0;         // surface particles in the sphere fit
  double footprint_radius;            // m, sqrt(footprint area / pi) at the contact line
  double line_angle_deg;              // at the contact line, mean all round it
  double line_advancing_deg;          // at the contact line, front sector
  double line_receding_deg;           // at the contact line, rear sector
  double line_fit_rms;                // m, rms distance of the layers' edges from that profile
  DropMeasures();                     // the NaN quantities start as NaN
};

DropMeasures measure_drop(const Particles& p, const MeasureSettings& settings);

}  // namespace droplet
