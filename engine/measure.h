// What a user looks at in a drop: volume, contact and surface particle counts, the static contact
// angle with base radius and height from a spherical-cap fit, the advancing and receding angles in
// the plane of motion, and the wetted area. A pure function of the particle state; no I/O.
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
  DropMeasures();                     // the NaN quantities start as NaN
};

DropMeasures measure_drop(const Particles& p, const MeasureSettings& settings);

}  // namespace droplet
