// The pairwise cohesion (TensionParams::form = conservative): equal and opposite pairs, the
// normalisation to Abe's magnitude, the solid's pull against the lattice it stands in for.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/cohesion.h"
#include "engine/neighbour_grid.h"

namespace droplet {
namespace {

constexpr double kAnyMass = 1e-9;  // kg, a particle's mass where nothing here depends on it

constexpr double kDx = 1e-3;
constexpr double kSupport = 2.6 * kDx;  // 2h at h = 1.3 dx
constexpr int kThreshold = 60;

struct Cloud {
  Particles p;
  NeighbourLists nl;
  void connect() {
    NeighbourGrid grid;
    grid.build(p.position, kSupport, nl);
    for (std::size_t i = 0; i < p.size(); ++i) p.neighbour_count[i] = static_cast<int>(nl.count(i));
  }
};

TensionParams conservative(double c) {
  TensionParams params;
  params.form = TensionForm::conservative;
  params.c = c;
  return params;
}

TEST(PairCohesion, PairsAreEqualAndOppositeSoADropFeelsNoNetForce) {
  // A jittered ball with two values of c (per-surface c on half of it): the pair strength
  // kappa_i + kappa_j is symmetric, so the forces cancel to rounding.
  Cloud cloud;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2 * kDx, 0.2 * kDx);
  for (int z = -4; z <= 4; ++z)
    for (int y = -4; y <= 4; ++y)
      for (int x = -4; x <= 4; ++x)
        if (x * x + y * y + z * z <= 16)
          cloud.p.add(kDx * Vec3(x, y, z) + Vec3(jitter(rng), jitter(rng), jitter(rng)),
                      Vec3::Zero(), 20.0, kAnyMass);
  for (std::size_t i = 0; i < cloud.p.size(); i += 2) cloud.p.set_wall_surface(i, 0);
  cloud.connect();
  const PairCohesion cohesion(kSupport, kDx, kThreshold);
  const double c = 2e-4;
  const std::vector<double> surface_c{3.0 * c};
  std::vector<double> scratch;
  cohesion.compute(conservative(c), cloud.nl, cloud.p, surface_c, scratch);
  Vec3 total = Vec3::Zero();
  double largest = 0.0;
  for (const Vec3& f : cloud.p.tension) total += f, largest = std::max(largest, f.norm());
  EXPECT_GT(largest, c / kThreshold);  // the surface is pulled (3c on half of it)
  EXPECT_LT(total.norm(), 1e-12 * largest * static_cast<double>(cloud.p.size()));
}

TEST(PairCohesion, TopOfAFlatLatticeIsPulledInWithCOverNAndTheInteriorNotAtAll) {
  // A slab 9 layers deep and wide enough that the middle column sees an infinite plane.
  Cloud cloud;
  for (int z = -8; z <= 0; ++z)
    for (int y = -6; y <= 6; ++y)
      for (int x = -6; x <= 6; ++x) cloud.p.add(kDx * Vec3(x, y, z), Vec3::Zero(), 20.0, kAnyMass);
  cloud.connect();
  const PairCohesion cohesion(kSupport, kDx, kThreshold);
  const double c = 2e-4;
  std::vector<double> scratch;
  cohesion.compute(conservative(c), cloud.nl, cloud.p, {}, scratch);
  for (std::size_t i = 0; i < cloud.p.size(); ++i) {
    const Vec3& x = cloud.p.position[i];
    if (x.x() != 0.0 || x.y() != 0.0) continue;
    const Vec3& f = cloud.p.tension[i];
    if (x.z() == 0.0) {
      EXPECT_NEAR(f.z(), -c / kThreshold, 1e-12 * c);
      EXPECT_NEAR(f.head<2>().norm(), 0.0, 1e-12 * c);
    } else if (x.z() == -4 * kDx) {
      EXPECT_NEAR(f.norm(), 0.0, 1e-12 * c);  // beyond the support of both faces
    }
  }
}

TEST(PairCohesion, SolidPullsLikeTheLatticeItStandsInFor) {
  // A particle a distance d above a plane that bounds a half-lattice of fluid (its top layer
  // dx/2 below the plane, as particles rest on a wall) feels that lattice's pull. The solid's
  // continuum must give the same at adhesion 1 where particles rest on it (dx/2 to dx): a
  // midpoint-rule sum against its integral, so they agree to a few per cent, not exactly.
  // (Farther out, where the support reaches only the top layer's nearest sites, the lattice
  // sum is a handful of terms and they part: 0.012 against 0.019 at 1.5 dx.)
  const PairCohesion cohesion(kSupport, kDx, kThreshold);
  for (const double d : {0.5 * kDx, 0.75 * kDx, 1.0 * kDx}) {
    double lattice = 0.0;
    for (int z = -4; z <= 0; ++z)
      for (int y = -4; y <= 4; ++y)
        for (int x = -4; x <= 4; ++x) {
          const Vec3 site(x * kDx, y * kDx, z * kDx - 0.5 * kDx);
          const Vec3 to_site = site - Vec3(0, 0, d);
          const double r = to_site.norm();
          if (r < kSupport) lattice += cohesion.profile(r) * (-to_site.z()) / r;
        }
    EXPECT_NEAR(cohesion.wall_pull(d), lattice, 0.06 * cohesion.wall_pull(0.5 * kDx))
        << "d = " << d / kDx << " dx";
  }
  EXPECT_EQ(cohesion.wall_pull(kSupport), 0.0);
}

TEST(PairCohesion, SolidPullIsTowardTheWallAndScalesWithTheAdhesion) {
  Cloud cloud;
  cloud.p.add(Vec3::Zero(), Vec3::Zero(), 20.0, kAnyMass);
  cloud.p.set_wall_surface(0, 0);
  cloud.p.set_wall_distance(0, kDx);
  cloud.p.set_wall_normal(0, Vec3(0, 0, 1));
  cloud.connect();
  const PairCohesion cohesion(kSupport, kDx, kThreshold);
  std::vector<double> scratch;
  TensionParams params = conservative(2e-4);
  for (const double adhesion : {0.0, 0.25, 0.5}) {
    params.wall_adhesion = adhesion;
    cohesion.compute(params, cloud.nl, cloud.p, {}, scratch);
    const double expected =
        2.0 * adhesion * params.c * cohesion.kappa_per_c() * cohesion.wall_pull(kDx);
    EXPECT_DOUBLE_EQ(-cloud.p.tension[0].z(), expected) << "adhesion " << adhesion;
  }
}

// The physical form's balanced pairs (tension_form: physical, physical_force: pairwise).

constexpr double kGamma = 0.072;  // N/m

// A lattice block x, y in [-w, w], z in [z0, z1], shifted up by `lift`.
void add_block(Cloud& cloud, int w, int z0, int z1, double lift) {
  for (int z = z0; z <= z1; ++z)
    for (int y = -w; y <= w; ++y)
      for (int x = -w; x <= w; ++x)
        cloud.p.add(kDx * Vec3(x, y, z) + Vec3(0, 0, lift), Vec3::Zero(), 20.0, kAnyMass);
}

TEST(PairCohesion, BalancedPairsHaveNoVirialInTheContinuum) {
  // int_0^H r^3 s(r) dr = 0: a uniform continuum of these pairs presses itself neither in nor
  // out (the virial pressure -(2 pi n^2 / 3) int r^3 u'(r) dr), while the pull beyond the core
  // still makes a tension. The midpoint rule over the profile as the pass evaluates it.
  const PairCohesion cohesion(kSupport, kDx, kThreshold, PairCohesion::Profile::balanced);
  EXPECT_LT(cohesion.profile(0.3 * kSupport), 0.0);  // repulsive core
  EXPECT_GT(cohesion.profile(0.8 * kSupport), 0.0);  // attractive beyond
  constexpr int kPoints = 100000;
  double virial = 0.0, attractive = 0.0, tension = 0.0;
  for (int q = 0; q < kPoints; ++q) {
    const double r = (q + 0.5) * kSupport / kPoints;
    const double s = cohesion.profile(r);
    virial += r * r * r * s;
    attractive += r * r * r * std::max(0.0, s);
    tension += r * r * r * r * s;
  }
  EXPECT_LT(std::abs(virial), 1e-8 * attractive);
  EXPECT_GT(tension, 0.0);
}

TEST(PairCohesion, SplittingTheLatticeCostsTwiceGammaPerArea) {
  // Lift the top half of a lattice slab off the bottom half and integrate the force on the
  // middle column's top particles over the lift: the work per column is 2 gamma dx^2, the two
  // new surfaces (Kirkwood & Buff's energy route, here through the real force pass).
  const PairCohesion cohesion(kSupport, kDx, kThreshold, PairCohesion::Profile::balanced);
  std::vector<double> scratch;
  auto pull_on_column = [&](double lift) {
    Cloud cloud;
    add_block(cloud, 4, -4, -1, 0.0);
    add_block(cloud, 4, 0, 3, lift);
    cloud.connect();
    cohesion.compute_physical(kGamma, {}, cloud.nl, cloud.p, scratch);
    double down = 0.0;  // force on the column's top-half particles toward the bottom half
    for (std::size_t i = 0; i < cloud.p.size(); ++i) {
      const Vec3& x = cloud.p.position[i];
      if (x.x() == 0.0 && x.y() == 0.0 && x.z() > -0.5 * kDx) down -= cloud.p.tension[i].z();
    }
    return down;
  };
  const double apart = pull_on_column(kSupport + kDx);  // the halves no longer interact
  constexpr int kSteps = 64;
  const double step = kSupport / kSteps;
  double work = 0.0;
  for (int k = 0; k < kSteps; ++k) work += (pull_on_column((k + 0.5) * step) - apart) * step;
  EXPECT_NEAR(work, 2.0 * kGamma * kDx * kDx, 0.01 * 2.0 * kGamma * kDx * kDx);
}

TEST(PairCohesion, LiftingALatticeOffTheSolidCostsYoungDupresWork) {
  // A lattice slab resting on a solid (layers at dx/2, 3dx/2, ...) lifted off it: the work per
  // column is (1 + cos theta_e) gamma dx^2, Young-Dupre's work of adhesion, so Young's angle
  // follows from the energies of the two interfaces. Integrated from the wall forces of the pass.
  const PairCohesion cohesion(kSupport, kDx, kThreshold, PairCohesion::Profile::balanced);
  std::vector<double> scratch;
  for (const double theta_deg : {45.0, 90.0, 135.0}) {
    const std::vector<double> contact_cos{std::cos(theta_deg * std::acos(-1.0) / 180.0)};
    auto pull_on_column = [&](double lift) {
      Cloud cloud;
      add_block(cloud, 0, 0, 5, 0.5 * kDx + lift);  // one column; the wall acts per particle
      for (std::size_t i = 0; i < cloud.p.size(); ++i) {
        cloud.p.set_wall_surface(i, 0);
        cloud.p.set_wall_distance(i, cloud.p.position[i].z());
        cloud.p.set_wall_normal(i, Vec3(0, 0, 1));
      }
      cloud.connect();
      cohesion.compute_physical(kGamma, contact_cos, cloud.nl, cloud.p, scratch);
      double down = 0.0;
      for (const Vec3& f : cloud.p.tension) down -= f.z();  // the column's own pairs cancel
      return down;
    };
    constexpr int kSteps = 64;
    const double step = kSupport / kSteps;
    double work = 0.0;
    for (int k = 0; k < kSteps; ++k) work += pull_on_column((k + 0.5) * step) * step;
    const double young_dupre = (1.0 + contact_cos[0]) * kGamma * kDx * kDx;
    EXPECT_NEAR(work, young_dupre, 0.01 * kGamma * kDx * kDx) << theta_deg << " deg";
  }
}

}  // namespace
}  // namespace droplet
