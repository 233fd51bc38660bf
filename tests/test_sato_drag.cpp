// Sato's drag (eq. 2), applied implicitly.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/sato_drag.h"

namespace droplet {
namespace {

constexpr double kSpacing = 1e-4;  // m
constexpr int kThreshold = 60;

Particles one_particle(const Vec3& v, const Vec3& tension) {
  Particles p;
  p.add(Vec3::Zero(), v, 20.0);
  p.tension[0] = tension;
  return p;
}

TEST(SatoDrag, MatchesTheExplicitForceForSmallSteps) {
  const double m = 1e-7, dt = 1e-7;
  DragParams params;
  params.k_r = 1e-6;
  params.velocity_epsilon = 1e-6;
  const Vec3 v(0.1, 0.0, 0.0);
  const Vec3 f = Vec3(1, 1, 0).normalized() * 3e-6;
  Particles p = one_particle(v, f);
  apply_sato_drag(params, m, kSpacing, kThreshold, dt, p);
  // R = k_r |v.f| (-v), as acceleration R/m over dt.
  const double cos_angle = std::abs(v.normalized().dot(f.normalized()));
  const Vec3 explicit_v = v - dt * params.k_r * cos_angle / m * v.normalized();
  // They differ at second order in dt * gamma (here 7e-6).
  EXPECT_NEAR((p.velocity[0] - explicit_v).norm(), 0.0, 1e-4 * (v - explicit_v).norm());
}

TEST(SatoDrag, NeverReversesAVelocityAtAnyStrength) {
  DragParams params;
  for (double k_r : {1e-6, 1e-2, 1e3}) {
    params.k_r = k_r;
    const Vec3 v(0.05, -0.02, 0.01);
    Particles p = one_particle(v, Vec3(-1, 0, 0) * 1e-5);
    apply_sato_drag(params, 1e-8, kSpacing, kThreshold, 1e-4, p);
    EXPECT_GT(p.velocity[0].dot(v), 0.0) << "k_r " << k_r;
    EXPECT_LT(p.velocity[0].norm(), v.norm());
  }
}

TEST(SatoDrag, NoDragSidewaysToTensionOrWithoutTension) {
  DragParams params;
  params.k_r = 1.0;
  Particles sideways = one_particle(Vec3(0.1, 0, 0), Vec3(0, 1e-5, 0));
  apply_sato_drag(params, 1e-8, kSpacing, kThreshold, 1e-4, sideways);
  EXPECT_EQ(sideways.velocity[0], Vec3(0.1, 0, 0));
  Particles free = one_particle(Vec3(0.1, 0, 0), Vec3::Zero());
  apply_sato_drag(params, 1e-8, kSpacing, kThreshold, 1e-4, free);
  EXPECT_EQ(free.velocity[0], Vec3(0.1, 0, 0));
}

// A row of contact-line particles along x, moving along x, with tension pointing back.
Particles contact_line_row(double length, double dx, double speed) {
  Particles p;
  const int count = static_cast<int>(std::lround(length / dx));
  for (int k = 0; k < count; ++k) {
    p.add(Vec3((k + 0.5) * dx, 0, 0.5 * dx), Vec3(speed, 0, 0), 20.0);
    const std::size_t i = p.size() - 1;
    p.tension[i] = Vec3(-1, 0, 1).normalized() * 1e-6;
    p.in_contact[i] = 1;
    p.neighbour_count[i] = 30;
    p.wall_neighbours[i] = 20.0;  // 50 < N: exposed, so on the contact line
  }
  return p;
}

TEST(SatoDrag, ContactLineDragIsTheSameTotalForceAtAnySpacing) {
  DragParams params;
  params.contact_line_k = 2e-3;  // N/m
  params.velocity_epsilon = 1e-9;
  const double length = 2e-3, speed = 0.01, rho = 1000.0;
  const double cos_angle = std::sqrt(0.5);
  for (double dx : {1e-4, 5e-5, 2.5e-5}) {
    Particles p = contact_line_row(length, dx, speed);
    const double m = rho * dx * dx * dx, dt = 1e-12;  // dt * gamma < 1e-6: the explicit force
    apply_sato_drag(params, m, dx, kThreshold, dt, p);
    double force = 0.0;  // N, summed over the row
    for (std::size_t i = 0; i < p.size(); ++i) force += m * (speed - p.velocity[i].x()) / dt;
    EXPECT_NEAR(force, params.contact_line_k * length * cos_angle,
                1e-4 * params.contact_line_k * length)
        << "dx " << dx;
  }
}

TEST(SatoDrag, ContactLineDragSparesTheBaseInteriorAndTheFreeSurface) {
  DragParams params;
  params.contact_line_k = 1.0;
  Particles p = contact_line_row(3e-4, 1e-4, 0.01);
  p.wall_neighbours[1] = 40.0;  // 30 + 40 >= N: under the drop, not on its rim
  p.in_contact[2] = 0;          // exposed but off the solid: free surface
  apply_sato_drag(params, 1e-9, 1e-4, kThreshold, 1e-4, p);
  EXPECT_LT(p.velocity[0].x(), 0.01);
  EXPECT_EQ(p.velocity[1].x(), 0.01);
  EXPECT_EQ(p.velocity[2].x(), 0.01);
}

}  // namespace
}  // namespace droplet
