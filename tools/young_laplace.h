// The axisymmetric sessile drop of Young-Laplace, integrated numerically: the reference the
// simulated drops are checked against (docs/validation.md). Not part of the simulator.
//
// The profile, from the apex down (Bashforth-Adams form; apex at the origin, z the depth below
// it, s the arc length, phi the tangent's angle from the horizontal, b the apex radius,
// l_c = sqrt(gamma / (rho g)) the capillary length, g the gravity normal to the plate):
//   dx/ds = cos(phi),  dz/ds = sin(phi),  dphi/ds = 2/b + z/l_c^2 - sin(phi)/x   (1/b at the apex).
// For a sessile drop dphi/ds > 0 all the way (the pressure grows with depth), so phi serves as
// the independent variable: dx/dphi = cos(phi)/phi', dz/dphi = sin(phi)/phi', integrated by
// classical Runge-Kutta (4th order) from the apex (started a little off it on the sphere,
// x = b sin(phi), z = b (1 - cos(phi)), whose error there is of order phi^2 Bo) to phi = theta,
// the contact angle, where the profile meets the plate: base radius x, height z. The volume
// V = integral of pi x^2 dz along the way. The apex radius b is found by bisection (in log b)
// for the volume asked: V grows with b at fixed theta and l_c.
// Without gravity (g = 0) the profile is the spherical cap of radius b.
#pragma once

#include <vector>

namespace droplet::young_laplace {

struct DropSpec {
  double volume = 0.0;              // m^3, > 0
  double contact_angle_deg = 90.0;  // (0, 180)
  double surface_tension = 0.072;   // N/m, > 0
  double density = 1000.0;          // kg/m^3, > 0
  double gravity = 9.81;            // m/s^2, the component normal to the plate, >= 0
};

struct ProfilePoint {
  double x = 0.0;  // m, distance from the axis
  double z = 0.0;  // m, depth below the apex
};

struct Drop {
  double base_radius = 0.0;       // m, contact radius
  double height = 0.0;            // m, apex above the plate
  double apex_radius = 0.0;       // m, b (the apex curvature is 1/b, its mean curvature 2/b too)
  double volume = 0.0;            // m^3, of the profile found (equal to the one asked, closely)
  double capillary_length = 0.0;  // m, sqrt(gamma/(rho g)); +inf without gravity
  double bond = 0.0;              // rho g R0^2 / gamma, R0 the radius of the sphere of volume V
  std::vector<ProfilePoint> profile;  // from the apex to the contact line, `steps` + 1 points
};

// The profile of apex radius b meeting the plate at theta (radians), l_c in m (+inf: no
// gravity), with `steps` Runge-Kutta steps in phi.
Drop integrate(double apex_radius, double contact_angle, double capillary_length, int steps);

// The drop of the given volume. Throws std::invalid_argument naming a field out of range.
Drop solve(const DropSpec& spec, int steps = 4000);

}  // namespace droplet::young_laplace
