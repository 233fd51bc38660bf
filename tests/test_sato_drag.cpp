// Sato's drag (eq. 2), applied implicitly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/neighbour_grid.h"
#include "engine/sato_drag.h"

namespace droplet {
namespace {

constexpr double kAnyMass = 1e-9;  // kg, replaced by each test's mass (drag below)

constexpr double kSpacing = 1e-4;  // m
constexpr int kThreshold = 60;

// apply_sato_drag with every particle of mass m (kg).
void drag(const DragParams& params, double m, double particle_spacing, int neighbour_threshold,
          double dt, Particles& p, DragUpdate update = DragUpdate::implicit) {
  std::fill(p.mass.begin(), p.mass.end(), m);
  apply_sato_drag(params, particle_spacing, neighbour_threshold, dt, p, update);
}

Particles one_particle(const Vec3& v, const Vec3& tension) {
  Particles p;
  p.add(Vec3::Zero(), v, 20.0, kAnyMass);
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
  drag(params, m, kSpacing, kThreshold, dt, p);
  // R = k_r |v.f| (-v), as acceleration R/m over dt.
  const double cos_angle = std::abs(v.normalized().dot(f.normalized()));
  const Vec3 explicit_v = v - dt * params.k_r * cos_angle / m * v.normalized();
  // They differ at second order in dt * gamma (here 7e-6).
  EXPECT_NEAR((p.velocity[0] - explicit_v).norm(), 0.0, 1e-4 * (v - explicit_v).norm());
}

// At speeds of the order of eps the regularisation shows: s = sqrt(|v|^2 + eps^2), and one
// half-kick gives v / (1 + dt k_r |v.f| / (m s^2 |f|)) exactly (docs/model.md section 4),
// whether the particle moves with or against its tension.
TEST(SatoDrag, AtTheRegularisationSpeedTheUpdateIsTheImplicitFormula) {
  const double m = 1e-9, dt = 1e-4;
  DragParams params;
  params.k_r = 2e-9;
  params.velocity_epsilon = 1e-3;
  const Vec3 f = Vec3(2, 1, -2) / 3.0 * 4e-6;
  for (const Vec3& v : {Vec3(1e-3, 0, 0), Vec3(-0.6e-3, 0, 0.8e-3), Vec3(0, -2e-3, 0)}) {
    Particles p = one_particle(v, f);
    drag(params, m, kSpacing, kThreshold, dt, p);
    const double s2 = v.squaredNorm() + 1e-6;
    const double gamma = params.k_r * std::abs(v.dot(f)) / (m * s2 * f.norm());
    ASSERT_GT(dt * gamma, 0.02);  // the drag is more than round-off here
    EXPECT_NEAR((p.velocity[0] - v / (1.0 + dt * gamma)).norm(), 0.0, 1e-14 * v.norm())
        << v.transpose();
  }
}

TEST(SatoDrag, NeverReversesAVelocityAtAnyStrength) {
  DragParams params;
  for (double k_r : {1e-6, 1e-2, 1e3}) {
    params.k_r = k_r;
    const Vec3 v(0.05, -0.02, 0.01);
    Particles p = one_particle(v, Vec3(-1, 0, 0) * 1e-5);
    drag(params, 1e-8, kSpacing, kThreshold, 1e-4, p);
    EXPECT_GT(p.velocity[0].dot(v), 0.0) << "k_r " << k_r;
    EXPECT_LT(p.velocity[0].norm(), v.norm());
  }
}

// The exact update (DragUpdate::exact, for DFSPH's long steps) is the limit of ever smaller
// implicit steps, and one step of it equals two of half the length: it does not depend on dt.
// At k_r dt / m against the speed as here (the drag's impulse 1.5 times the momentum across the
// regularisation), one implicit step applies far too little.
TEST(SatoDrag, ExactUpdateIsTheDragsOwnSolutionAtAnyStep) {
  const double m = 1e-8, dt = 2e-4;
  DragParams params;
  params.k_r = 4e-6;
  params.velocity_epsilon = 1e-3;
  params.contact_line_friction = 1.0;  // and a linear friction, through line_friction
  const Vec3 v(0.03, 0.01, 0.0);
  const Vec3 f = Vec3(-1, 0.2, 0).normalized() * 3e-6;
  auto with_friction = [&](Particles p) {
    p.line_friction[0] = 2e-6;  // kg/s: a rate of 200 1/s
    return p;
  };
  Particles exact = with_friction(one_particle(v, f));
  drag(params, m, kSpacing, kThreshold, dt, exact, DragUpdate::exact);
  Particles fine = with_friction(one_particle(v, f));
  constexpr int kSubsteps = 100000;
  for (int s = 0; s < kSubsteps; ++s) drag(params, m, kSpacing, kThreshold, dt / kSubsteps, fine);
  Particles coarse = with_friction(one_particle(v, f));
  drag(params, m, kSpacing, kThreshold, dt, coarse);
  // The two terms are split (friction first): that, not the fine steps, limits the agreement
  // to about (dt g) (dt A / u) / 2 of the change.
  const double change = (v - fine.velocity[0]).norm();
  EXPECT_NEAR((exact.velocity[0] - fine.velocity[0]).norm(), 0.0, 0.05 * change);
  EXPECT_GT((coarse.velocity[0] - fine.velocity[0]).norm(), 0.2 * change);
  // Direction kept.
  EXPECT_NEAR(exact.velocity[0].normalized().dot(v.normalized()), 1.0, 1e-12);
  // Without the friction the Coulomb part alone is exact: halves compose.
  params.contact_line_friction = 0.0;
  Particles whole = one_particle(v, f), halves = one_particle(v, f);
  drag(params, m, kSpacing, kThreshold, dt, whole, DragUpdate::exact);
  drag(params, m, kSpacing, kThreshold, 0.5 * dt, halves, DragUpdate::exact);
  drag(params, m, kSpacing, kThreshold, 0.5 * dt, halves, DragUpdate::exact);
  EXPECT_NEAR((whole.velocity[0] - halves.velocity[0]).norm(), 0.0, 1e-12 * v.norm());
}

TEST(SatoDrag, NoDragSidewaysToTensionOrWithoutTension) {
  DragParams params;
  params.k_r = 1.0;
  Particles sideways = one_particle(Vec3(0.1, 0, 0), Vec3(0, 1e-5, 0));
  drag(params, 1e-8, kSpacing, kThreshold, 1e-4, sideways);
  EXPECT_EQ(sideways.velocity[0], Vec3(0.1, 0, 0));
  Particles free = one_particle(Vec3(0.1, 0, 0), Vec3::Zero());
  drag(params, 1e-8, kSpacing, kThreshold, 1e-4, free);
  EXPECT_EQ(free.velocity[0], Vec3(0.1, 0, 0));
}

// A row of contact-line particles along x, moving along x, with tension pointing back.
Particles contact_line_row(double length, double dx, double speed) {
  Particles p;
  const int count = static_cast<int>(std::lround(length / dx));
  for (int k = 0; k < count; ++k) {
    p.add(Vec3((k + 0.5) * dx, 0, 0.5 * dx), Vec3(speed, 0, 0), 20.0, kAnyMass);
    const std::size_t i = p.size() - 1;
    p.tension[i] = Vec3(-1, 0, 1).normalized() * 1e-6;
    p.in_contact[i] = 1;
    p.neighbour_count[i] = 30;
    p.set_wall_neighbours(i, 20.0);  // 50 < N: exposed, so on the contact line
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
    drag(params, m, dx, kThreshold, dt, p);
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
  p.set_wall_neighbours(1, 40.0);  // 30 + 40 >= N: under the drop, not on its rim
  p.in_contact[2] = 0;             // exposed but off the solid: free surface
  drag(params, 1e-9, 1e-4, kThreshold, 1e-4, p);
  EXPECT_LT(p.velocity[0].x(), 0.01);
  EXPECT_EQ(p.velocity[1].x(), 0.01);
  EXPECT_EQ(p.velocity[2].x(), 0.01);
}

// A slab of fluid resting on z = 0, three layers deep, with a contact-line row (y = 0, bottom
// layer) that moves along x with tension pointing back into the drop; the rest is interior.
struct LineSlab {
  Particles p;
  NeighbourLists nl;
  std::size_t line_particles = 0;
};

LineSlab line_slab(double length, double dx, double speed) {
  LineSlab s;
  const int count = static_cast<int>(std::lround(length / dx));
  for (int z = 0; z < 3; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < count; ++x) {
        s.p.add(Vec3((x + 0.5) * dx, y * dx, (z + 0.5) * dx), Vec3(speed, 0, 0), 20.0, kAnyMass);
        const std::size_t i = s.p.size() - 1;
        s.p.neighbour_count[i] = 70;  // interior: at or above N
        if (z == 0 && y == 0) {
          s.p.tension[i] = Vec3(-1, 0, 1).normalized() * 1e-6;
          s.p.in_contact[i] = 1;
          s.p.neighbour_count[i] = 30;
          s.p.set_wall_neighbours(i, 20.0);  // 50 < N: exposed, on the contact line
          ++s.line_particles;
        }
      }
  NeighbourGrid grid;
  grid.build(s.p.position, CubicSplineKernel(1.3 * dx).support(), s.nl);
  return s;
}

void spread(const DragParams& params, double dx, LineSlab& s) {
  std::vector<double> scratch;
  spread_contact_line_friction(params, CubicSplineKernel(1.3 * dx), dx, kThreshold, s.nl, s.p,
                               scratch);
}

// Total drag, N, that one small step dt took out of the slab's momentum along x.
double total_drag(const LineSlab& s, double m, double speed, double dt, bool line_only = false) {
  double force = 0.0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    if (!line_only || s.p.in_contact[i]) force += m * (speed - s.p.velocity[i].x()) / dt;
  }
  return force;
}

TEST(SatoDrag, ContactLineFrictionIsSpreadNearTheLineOnly) {
  DragParams params;
  params.contact_line_friction = 1.0;
  const double dx = 1e-4;
  LineSlab s = line_slab(1e-3, dx, 0.01);
  spread(params, dx, s);
  drag(params, 1e-9, dx, kThreshold, 1e-4, s.p);
  const double support = CubicSplineKernel(1.3 * dx).support();
  int slowed_off_line = 0;
  for (std::size_t i = 0; i < s.p.size(); ++i) {
    // The line runs along x at y = 0, z = dx/2.
    const double from_line = std::hypot(s.p.position[i].y(), s.p.position[i].z() - 0.5 * dx);
    if (from_line >= support) {
      EXPECT_EQ(s.p.velocity[i].x(), 0.01) << "particle " << i << " is beyond the kernel";
    } else {
      EXPECT_LT(s.p.velocity[i].x(), 0.01) << "particle " << i << " is near the line";
      if (!s.p.in_contact[i]) ++slowed_off_line;
    }
  }
  EXPECT_GT(slowed_off_line, 0);
}

// The friction form is a force per unit length of line that grows linearly with the speed:
// spread or not, the total over all particles is friction * length * |v.f| * speed, at any
// spacing and any speed; and it is spread, so the line particles do not carry it alone.
TEST(SatoDrag, ContactLineFrictionIsForcePerLengthProportionalToSpeed) {
  DragParams params;
  params.contact_line_friction = 0.5;  // Pa s
  params.velocity_epsilon = 1e-9;
  const double length = 2e-3, rho = 1000.0;
  const double cos_angle = std::sqrt(0.5);
  for (double dx : {1e-4, 5e-5, 2.5e-5}) {
    for (double speed : {1e-3, 1e-2, 1e-1}) {
      LineSlab s = line_slab(length, dx, speed);
      spread(params, dx, s);
      const double m = rho * dx * dx * dx, dt = 1e-12;
      drag(params, m, dx, kThreshold, dt, s.p);
      const double force = total_drag(s, m, speed, dt), on_line = total_drag(s, m, speed, dt, true);
      const double expected = params.contact_line_friction * length * cos_angle * speed;
      EXPECT_NEAR(force, expected, 1e-4 * expected) << "dx " << dx << ", speed " << speed;
      EXPECT_LT(on_line, 0.5 * expected) << "dx " << dx;
    }
  }
}

// Implicit: however strong, the friction slows a particle and never turns it back; over a step
// dt each velocity falls by exactly 1 / (1 + dt line_friction / m).
TEST(SatoDrag, ContactLineFrictionIsImplicitAndStableAtAnyStrength) {
  const double dx = 1e-4, m = 1000.0 * dx * dx * dx, dt = 1e-5;
  for (double friction : {1e-3, 1.0, 1e4}) {
    DragParams params;
    params.contact_line_friction = friction;
    LineSlab s = line_slab(1e-3, dx, 0.02);
    spread(params, dx, s);
    drag(params, m, dx, kThreshold, dt, s.p);
    for (std::size_t i = 0; i < s.p.size(); ++i) {
      EXPECT_GT(s.p.velocity[i].x(), 0.0);
      EXPECT_NEAR(s.p.velocity[i].x(), 0.02 / (1.0 + dt * s.p.line_friction[i] / m), 1e-15);
    }
  }
}

// Contact-line pinning (model.drag_pinning): a band of particles within 2 dx of a plate z = 0,
// `rows` rows deep, along a line of length `length` in y at x = 0, all moving with velocity v;
// tension points back into the drop (-x) and up, and every particle is exposed.
Particles pinning_band(double length, double dx, int rows, const Vec3& v) {
  Particles p;
  const int count = static_cast<int>(std::lround(length / dx));
  for (int z = 0; z < rows; ++z)
    for (int y = 0; y < count; ++y) {
      p.add(Vec3(0, (y + 0.5) * dx, (z + 0.5) * dx), v, 20.0, kAnyMass);
      const std::size_t i = p.size() - 1;
      p.tension[i] = Vec3(-1, 0, 1).normalized() * 1e-6;
      p.set_wall_distance(i, (z + 0.5) * dx);
      p.set_wall_normal(i, Vec3(0, 0, 1));
      p.in_contact[i] = z == 0;
      p.neighbour_count[i] = 30;
      p.set_wall_neighbours(i, 20.0);  // 50 < N: exposed
    }
  return p;
}

// Static friction: the speed across the line falls by at most pinning * dx/2 * dt / m and stops
// at zero, never past it, at any strength; the motion along the line and off the solid is free.
TEST(SatoDrag, PinningStopsOrSlowsTheLineButNeverReversesIt) {
  const double dx = 1e-4, m = 1000.0 * dx * dx * dx, dt = 1e-5;
  const Vec3 v(0.0, 0.03, 0.01);  // along the line (y) and off the solid (z)
  for (double pinning : {1e-4, 1e-3, 1e-2, 1.0, 1e4}) {
    DragParams params;
    params.pinning = pinning;
    for (double vx : {-0.02, 0.02}) {  // receding (into the drop) and advancing (out of it)
      Particles p = pinning_band(1e-4, dx, 1, Vec3(vx, v.y(), v.z()));
      drag(params, m, dx, kThreshold, dt, p);
      const double cap = pinning * dx / 2.0 * dt / m;  // m/s
      const Vec3& out = p.velocity[0];
      // Tension (-1, 0, 1): across the line is x; y (along the line) and z (off the solid) stay.
      EXPECT_EQ(out.y(), v.y());
      EXPECT_EQ(out.z(), v.z());
      EXPECT_GE(out.x() * vx, 0.0) << "reversed at pinning " << pinning;
      EXPECT_NEAR(std::abs(out.x()), std::max(0.0, std::abs(vx) - cap), 1e-15)
          << "pinning " << pinning << ", vx " << vx;
    }
  }
}

// The holding force is per unit length of line whatever the spacing: the band is 2 dx high, so
// it holds 2 rows of particles and each stands for dx/2 of line; moving faster than the cap,
// each loses exactly pinning * dx/2 of force, and the band's total is pinning * length.
TEST(SatoDrag, PinningIsTheSameForcePerLengthOfLineAtAnySpacing) {
  DragParams params;
  params.pinning = 5e-3;  // N/m
  const double length = 2e-3, rho = 1000.0, speed = 0.01;
  for (double dx : {1e-4, 5e-5, 2.5e-5}) {
    Particles p = pinning_band(length, dx, 3, Vec3(speed, 0, 0));  // a third row above the band
    const double m = rho * dx * dx * dx, dt = 1e-9;                // cap << speed: sliding
    drag(params, m, dx, kThreshold, dt, p);
    double force = 0.0, above = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double f = m * (speed - p.velocity[i].x()) / dt;
      if (p.wall_distance(i) < 2.0 * dx)
        force += f;
      else
        above += f;
    }
    EXPECT_NEAR(force, params.pinning * length, 1e-6 * params.pinning * length) << "dx " << dx;
    EXPECT_EQ(above, 0.0) << "dx " << dx << ": the third row is above the band";
  }
}

// Only the band: a particle under the drop (N_i + wall share >= N) or one without tension is
// not pinned, and nothing is when the pinning is off.
TEST(SatoDrag, PinningSparesInteriorAndTensionFreeParticles) {
  const double dx = 1e-4;
  DragParams params;
  params.pinning = 1.0;
  Particles p = pinning_band(3e-4, dx, 1, Vec3(0.01, 0, 0));
  p.set_wall_neighbours(1, 40.0);  // 30 + 40 >= N: interior
  p.tension[2].setZero();
  drag(params, 1e-9, dx, kThreshold, 1e-4, p);
  EXPECT_EQ(p.velocity[0].x(), 0.0);  // held
  EXPECT_EQ(p.velocity[1].x(), 0.01);
  EXPECT_EQ(p.velocity[2].x(), 0.01);
  params.pinning = 0.0;
  Particles off = pinning_band(3e-4, dx, 1, Vec3(0.01, 0, 0));
  drag(params, 1e-9, dx, kThreshold, 1e-4, off);
  for (const Vec3& v : off.velocity) EXPECT_EQ(v.x(), 0.01);
}

}  // namespace
}  // namespace droplet
