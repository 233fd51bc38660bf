// Abe's interfacial tension (eq. 1) and the per-drop net-force correction.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "engine/abe_tension.h"
#include "engine/neighbour_grid.h"

namespace droplet {
namespace {

constexpr double kAnyMass = 1e-9;  // kg, a particle's mass where nothing here depends on it

struct Cloud {
  Particles p;
  NeighbourLists nl;
  void add_lattice_ball(const Vec3& centre, int radius_cells, double dx) {
    for (int z = -radius_cells; z <= radius_cells; ++z)
      for (int y = -radius_cells; y <= radius_cells; ++y)
        for (int x = -radius_cells; x <= radius_cells; ++x)
          if (x * x + y * y + z * z <= radius_cells * radius_cells)
            p.add(centre + dx * Vec3(x, y, z), Vec3::Zero(), 20.0, kAnyMass);
  }
  void connect(double radius) {
    NeighbourGrid grid;
    grid.build(p.position, radius, nl);
    for (std::size_t i = 0; i < p.size(); ++i) p.neighbour_count[i] = static_cast<int>(nl.count(i));
  }
};

TEST(AbeTension, MagnitudeIsCOverNAndPointsIntoTheDrop) {
  Cloud cloud;
  const double dx = 1e-3;
  cloud.add_lattice_ball(Vec3::Zero(), 5, dx);
  cloud.connect(2.6 * dx);
  TensionParams params;
  params.c = 2e-4;
  const int threshold = 60;
  compute_abe_tension(params, threshold, cloud.nl, cloud.p);
  int feeling = 0;
  for (std::size_t i = 0; i < cloud.p.size(); ++i) {
    const int n = cloud.p.neighbour_count[i];
    const Vec3& f = cloud.p.tension[i];
    if (n >= threshold) {
      EXPECT_EQ(f.norm(), 0.0) << "interior particle " << i;
      continue;
    }
    ++feeling;
    EXPECT_NEAR(f.norm(), params.c / n, 1e-15);
    // Into the drop: against the outward radial direction, within the lattice's anisotropy.
    const Vec3 outward = cloud.p.position[i].normalized();
    EXPECT_LT(f.normalized().dot(outward), -0.8) << "particle " << i;
  }
  EXPECT_GT(feeling, 100);
}

// Eq. 1 on one particle, where every number is known: the force is zero from N_i = N on (the
// paper's "more than the threshold" includes N itself: the issue-21 boundary), and below it is
// c / N_i along the normalised sum of the unit vectors to the neighbours (not weighted by
// distance), times min(1, (N - N_i) / ramp) with a threshold ramp.
TEST(AbeTension, ZeroAtExactlyNNeighboursAndCOverNAlongTheUnitVectorsBelow) {
  Cloud cloud;
  const double dx = 1e-3;
  cloud.p.add(Vec3::Zero(), Vec3::Zero(), 20.0, kAnyMass);
  // Four neighbours of particle 0 at different distances, all on one side.
  const std::vector<Vec3> around = {Vec3(1, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 0.5),
                                    Vec3(1.2, 1.2, 0)};
  for (const Vec3& x : around) cloud.p.add(dx * x, Vec3::Zero(), 20.0, kAnyMass);
  cloud.connect(2.6 * dx);
  ASSERT_EQ(cloud.p.neighbour_count[0], 4);
  Vec3 unit_sum = Vec3::Zero();
  for (const Vec3& x : around) unit_sum += x.normalized();
  const Vec3 direction = unit_sum.normalized();
  TensionParams params;
  params.c = 3e-5;
  for (int threshold : {3, 4}) {  // N_i = 4 >= N: no force
    compute_abe_tension(params, threshold, cloud.nl, cloud.p);
    EXPECT_EQ(cloud.p.tension[0], Vec3::Zero()) << "N = " << threshold;
  }
  for (int threshold : {5, 9}) {  // N_i < N: c / N_i, whatever N is
    compute_abe_tension(params, threshold, cloud.nl, cloud.p);
    EXPECT_NEAR((cloud.p.tension[0] - params.c / 4 * direction).norm(), 0.0, 1e-14 * params.c)
        << "N = " << threshold;
  }
  // The ramp: at N - N_i = 1 with a ramp of 2 the force is half; a ramp of 0.5 leaves it whole.
  params.threshold_ramp = 2.0;
  compute_abe_tension(params, 5, cloud.nl, cloud.p);
  EXPECT_NEAR((cloud.p.tension[0] - 0.5 * params.c / 4 * direction).norm(), 0.0, 1e-14 * params.c);
  params.threshold_ramp = 0.5;
  compute_abe_tension(params, 5, cloud.nl, cloud.p);
  EXPECT_NEAR((cloud.p.tension[0] - params.c / 4 * direction).norm(), 0.0, 1e-14 * params.c);
}

TEST(AbeTension, NetForceOfEachDropIsRemoved) {
  Cloud cloud;
  const double dx = 1e-3;
  cloud.add_lattice_ball(Vec3::Zero(), 3, dx);
  // A second, lopsided drop far away: its raw net tension is not zero.
  cloud.add_lattice_ball(Vec3(0.1, 0, 0), 3, dx);
  for (int k = 0; k < 6; ++k)
    cloud.p.add(Vec3(0.1 + 4 * dx, k * dx * 0.5, 0), Vec3::Zero(), 20.0, kAnyMass);
  cloud.connect(2.6 * dx);
  TensionParams params;
  params.c = 1e-4;
  params.remove_net_force = true;
  compute_abe_tension(params, 60, cloud.nl, cloud.p);
  const int drops = label_drops(cloud.nl, cloud.p);
  ASSERT_EQ(drops, 2);
  const std::vector<Vec3> net = net_tension_per_drop(params, drops, cloud.p);
  std::vector<Vec3> raw_sum(2, Vec3::Zero()), corrected_sum(2, Vec3::Zero());
  for (std::size_t i = 0; i < cloud.p.size(); ++i) {
    const Vec3& f = cloud.p.tension[i];
    if (f.squaredNorm() == 0) continue;
    raw_sum[cloud.p.drop_label[i]] += f;
    corrected_sum[cloud.p.drop_label[i]] += f - net[cloud.p.drop_label[i]];
  }
  EXPECT_GT(raw_sum[1].norm(), 1e-3 * params.c);  // the lopsided drop pushed itself
  for (int d = 0; d < 2; ++d) EXPECT_LT(corrected_sum[d].norm(), 1e-12 * params.c);

  params.remove_net_force = false;  // the paper's force as written
  for (const Vec3& v : net_tension_per_drop(params, drops, cloud.p)) EXPECT_EQ(v.norm(), 0.0);
}

// Labels by their definition: a breadth-first walk of the neighbour graph from the lowest
// index not yet labelled, so drops are numbered in order of their lowest particle index.
std::vector<int> labels_by_walking(const NeighbourLists& nl, std::size_t n) {
  std::vector<int> label(n, -1);
  int drops = 0;
  for (std::size_t start = 0; start < n; ++start) {
    if (label[start] >= 0) continue;
    std::vector<std::size_t> queue{start};
    label[start] = drops;
    for (std::size_t q = 0; q < queue.size(); ++q)
      for (std::uint32_t j : nl.of(queue[q]))
        if (label[j] < 0) label[j] = drops, queue.push_back(j);
    ++drops;
  }
  return label;
}

TEST(AbeTension, DropLabelsFollowTheLowestIndexOfEachDrop) {
  // Random points at a density near the percolation threshold: many drops of every size,
  // their particles interleaved in index order.
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Cloud cloud;
    for (int i = 0; i < 3000; ++i)
      cloud.p.add(Vec3(u(rng), u(rng), u(rng)), Vec3::Zero(), 20.0, kAnyMass);
    cloud.connect(0.06);
    const int drops = label_drops(cloud.nl, cloud.p);
    const std::vector<int> want = labels_by_walking(cloud.nl, cloud.p.size());
    EXPECT_EQ(cloud.p.drop_label, want) << "seed " << seed;
    EXPECT_EQ(drops, *std::max_element(want.begin(), want.end()) + 1);
    EXPECT_GT(drops, 50);                                    // many drops
    EXPECT_LT(drops, static_cast<int>(cloud.p.size()) / 2);  // and some of them large
  }
}

TEST(AbeTension, LoneParticleFeelsNothing) {
  Cloud cloud;
  cloud.p.add(Vec3::Zero(), Vec3::Zero(), 20.0, kAnyMass);
  cloud.connect(1.0);
  compute_abe_tension(TensionParams{}, 60, cloud.nl, cloud.p);
  EXPECT_EQ(cloud.p.tension[0].norm(), 0.0);
  EXPECT_EQ(label_drops(cloud.nl, cloud.p), 1);
}

// Per-surface wettability: a particle whose nearest surface within reach is k uses that
// surface's c; the others keep the model's.
TEST(AbeTension, ParticlesNearASurfaceUseItsC) {
  Cloud cloud;
  const double dx = 1e-3;
  cloud.add_lattice_ball(Vec3::Zero(), 4, dx);
  cloud.connect(2.6 * dx);
  TensionParams params;
  params.c = 1e-4;
  compute_abe_tension(params, 60, cloud.nl, cloud.p);
  const std::vector<Vec3> plain = cloud.p.tension;
  for (std::size_t i = 0; i < cloud.p.size(); ++i) {
    // The lower half "near" surface 1.
    cloud.p.set_wall_surface(i, cloud.p.position[i].z() < 0 ? 1 : -1);
  }
  const std::vector<double> surface_c = {5e-5, 3e-4};
  compute_abe_tension(params, 60, cloud.nl, cloud.p, surface_c);
  int scaled = 0;
  for (std::size_t i = 0; i < cloud.p.size(); ++i) {
    if (plain[i].norm() == 0.0) continue;
    if (cloud.p.wall_surface(i) == 1) {
      EXPECT_NEAR((cloud.p.tension[i] - 3.0 * plain[i]).norm(), 0.0, 1e-18) << i;
      ++scaled;
    } else {
      EXPECT_EQ(cloud.p.tension[i], plain[i]) << i;
    }
  }
  EXPECT_GT(scaled, 20);
}

}  // namespace
}  // namespace droplet
