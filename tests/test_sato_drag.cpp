// Sato's drag (eq. 2), applied implicitly.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/sato_drag.h"

namespace droplet {
namespace {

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
  apply_sato_drag(params, m, dt, p);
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
    apply_sato_drag(params, 1e-8, 1e-4, p);
    EXPECT_GT(p.velocity[0].dot(v), 0.0) << "k_r " << k_r;
    EXPECT_LT(p.velocity[0].norm(), v.norm());
  }
}

TEST(SatoDrag, NoDragSidewaysToTensionOrWithoutTension) {
  DragParams params;
  params.k_r = 1.0;
  Particles sideways = one_particle(Vec3(0.1, 0, 0), Vec3(0, 1e-5, 0));
  apply_sato_drag(params, 1e-8, 1e-4, sideways);
  EXPECT_EQ(sideways.velocity[0], Vec3(0.1, 0, 0));
  Particles free = one_particle(Vec3(0.1, 0, 0), Vec3::Zero());
  apply_sato_drag(params, 1e-8, 1e-4, free);
  EXPECT_EQ(free.velocity[0], Vec3(0.1, 0, 0));
}

}  // namespace
}  // namespace droplet
