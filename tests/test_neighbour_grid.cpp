// The grid neighbour search against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <random>
#include <sstream>
#include <string>

#include <omp.h>

#include "engine/neighbour_grid.h"
#include "engine/particles.h"
#include "engine/state_io.h"

namespace droplet {
namespace {

constexpr double kAnyMass = 1e-9;  // kg, a particle's mass where nothing here depends on it

std::vector<std::vector<std::uint32_t>> as_sets(const NeighbourLists& nl, std::size_t n) {
  std::vector<std::vector<std::uint32_t>> sets(n);
  for (std::size_t i = 0; i < n; ++i) {
    sets[i].assign(nl.of(i).begin(), nl.of(i).end());
    std::sort(sets[i].begin(), sets[i].end());
  }
  return sets;
}

Particles random_cloud(std::size_t n, double size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-size, size);
  Particles p;
  for (std::size_t i = 0; i < n; ++i)
    p.add(Vec3(u(rng), u(rng), 0.3 * u(rng)), Vec3::Zero(), 20.0, kAnyMass);
  return p;
}

TEST(NeighbourGrid, EqualsBruteForceOnRandomPoints) {
  for (unsigned seed : {1u, 2u, 3u}) {
    Particles p = random_cloud(3000, 1e-2, seed);
    NeighbourGrid grid;
    NeighbourLists fast, slow;
    const double radius = 1.1e-3;
    grid.build(p.position, radius, fast);
    brute_force_neighbours(p.position, radius, slow);
    EXPECT_EQ(as_sets(fast, p.size()), as_sets(slow, p.size()));
    EXPECT_GT(slow.total(), p.size());  // the test must actually find neighbours
  }
}

TEST(NeighbourGrid, EqualsBruteForceAfterErasingParticles) {
  Particles p = random_cloud(2000, 5e-3, 7);
  std::vector<std::uint8_t> remove(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); i += 3) remove[i] = 1;
  p.erase_if(remove);
  NeighbourGrid grid;
  NeighbourLists fast, slow;
  grid.build(p.position, 8e-4, fast);
  brute_force_neighbours(p.position, 8e-4, slow);
  EXPECT_EQ(as_sets(fast, p.size()), as_sets(slow, p.size()));
}

TEST(NeighbourGrid, HandlesPointsOnCellBordersAndCoincidentPoints) {
  Particles p;
  const double r = 1e-3;
  for (int i = 0; i < 5; ++i)
    p.add(Vec3(i * r, 0, 0), Vec3::Zero(), 0, kAnyMass);  // exactly r apart
  p.add(Vec3(0, 0, 0), Vec3::Zero(), 0, kAnyMass);        // on top of particle 0
  NeighbourGrid grid;
  NeighbourLists fast, slow;
  grid.build(p.position, r, fast);
  brute_force_neighbours(p.position, r, slow);
  EXPECT_EQ(as_sets(fast, p.size()), as_sets(slow, p.size()));
  EXPECT_EQ(fast.count(0), 1u);  // only the coincident one: distance r is not < r
}

// The documented order, straight from its definition: cells of side `radius` from the lowest
// corner of the points, the 27 cells around i's in z, y, x order, ascending index within a
// cell. The sums of the engine run over the lists in this order, so it must not change.
NeighbourLists in_cell_order(const std::vector<Vec3>& x, double radius) {
  Vec3 lo = x[0], hi = x[0];
  for (const Vec3& v : x) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  std::int64_t dims[3];
  for (int a = 0; a < 3; ++a)
    dims[a] = static_cast<std::int64_t>((hi[a] - lo[a]) * (1.0 / radius)) + 1;
  auto cell = [&](const Vec3& v, int a) {
    return std::min<std::int64_t>(static_cast<std::int64_t>((v[a] - lo[a]) * (1.0 / radius)),
                                  dims[a] - 1);
  };
  std::vector<std::uint32_t> offset(x.size() + 1, 0), index;
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (std::int64_t z = cell(x[i], 2) - 1; z <= cell(x[i], 2) + 1; ++z)
      for (std::int64_t y = cell(x[i], 1) - 1; y <= cell(x[i], 1) + 1; ++y)
        for (std::int64_t c = cell(x[i], 0) - 1; c <= cell(x[i], 0) + 1; ++c)
          for (std::size_t j = 0; j < x.size(); ++j) {
            if (j == i || cell(x[j], 0) != c || cell(x[j], 1) != y || cell(x[j], 2) != z) continue;
            if ((x[j] - x[i]).squaredNorm() < radius * radius)
              index.push_back(static_cast<std::uint32_t>(j));
          }
    offset[i + 1] = static_cast<std::uint32_t>(index.size());
  }
  NeighbourLists nl;
  nl.assign(std::move(offset), std::move(index));
  return nl;
}

TEST(NeighbourGrid, ListsComeInCellOrderExactly) {
  // A jittered lattice as a drop is seeded, and random points; radius 2.6 spacings as in a run,
  // plus one whose cells cut the lattice planes.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01), u(0.0, 1.0);
  std::vector<Vec3> lattice, random;
  for (int z = 0; z < 9; ++z)
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 9; ++x)
        lattice.emplace_back(x + jitter(rng), y + jitter(rng), z + jitter(rng));
  for (int i = 0; i < 600; ++i) random.emplace_back(8 * u(rng), 8 * u(rng), 3 * u(rng));
  // Two clumps far apart, most cells between them empty.
  std::vector<Vec3> spread;
  for (int i = 0; i < 300; ++i) spread.emplace_back(3 * u(rng), 3 * u(rng), 3 * u(rng));
  for (int i = 0; i < 300; ++i) spread.emplace_back(60 + 3 * u(rng), 40 + 3 * u(rng), 3 * u(rng));
  for (const auto* points : {&lattice, &random, &spread}) {
    for (double radius : {2.6, 1.0, 1.7}) {
      const NeighbourLists want = in_cell_order(*points, radius);
      EXPECT_GT(want.total(), points->size());
      // Whatever the thread count, and so however the lists are split into blocks.
      for (int threads : {1, 2, 3}) {
        omp_set_num_threads(threads);
        NeighbourGrid grid;
        NeighbourLists fast;
        grid.build(*points, radius, fast);
        EXPECT_EQ(fast.offset, want.offset) << "radius " << radius << ", threads " << threads;
        EXPECT_EQ(fast.joined(), want.joined()) << "radius " << radius << ", threads " << threads;
        for (std::size_t i = 0; i < points->size(); ++i) {
          ASSERT_TRUE(std::equal(fast.of(i).begin(), fast.of(i).end(), want.of(i).begin(),
                                 want.of(i).end()))
              << "particle " << i << ", threads " << threads;
        }
      }
      omp_set_num_threads(omp_get_num_procs());
    }
  }
}

// Lists hold j - i in 16 bits while every pair fits, else j in 32 bits (NeighbourLists::narrow):
// a clump of points whose indices lie up to 69,000 apart among points in a row that have no
// neighbours must come out wide with the right entries, filter to wide lists, and a build of
// points that fit goes back to narrow entries.
TEST(NeighbourGrid, IndicesFarApartAreListedWholeAndRight) {
  const double radius = 1.0;
  constexpr std::size_t n = 70000, clump = 300, stride = 233;  // clump k at index k * stride
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0.0, 2.5 * radius);
  std::vector<Vec3> x(n);
  std::vector<Vec3> clumped;
  for (std::size_t i = 0; i < n; ++i) x[i] = Vec3(10.0 + 3.0 * radius * i, 0.0, 0.0);
  for (std::size_t k = 0; k < clump; ++k) {
    x[k * stride] = Vec3(u(rng), u(rng), u(rng));
    clumped.push_back(x[k * stride]);
  }
  NeighbourLists clump_lists;
  brute_force_neighbours(clumped, radius, clump_lists);
  std::vector<std::vector<std::uint32_t>> want(n);
  for (std::size_t k = 0; k < clump; ++k)
    for (const std::uint32_t m : clump_lists.of(k))
      want[k * stride].push_back(static_cast<std::uint32_t>(m * stride));
  for (auto& list : want) std::sort(list.begin(), list.end());
  ASSERT_GT(clump_lists.total(), 4 * clump);  // the clump has neighbours
  ASSERT_GT(want[0].back(), 40000u);          // beyond 16 bits of j - i

  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    NeighbourGrid grid;
    NeighbourLists wide, filtered;
    grid.build(x, radius, wide);
    EXPECT_FALSE(wide.narrow) << "threads " << threads;
    EXPECT_EQ(as_sets(wide, n), want) << "threads " << threads;
    filter_neighbours(wide, x, 0.5 * radius, filtered);
    NeighbourLists exact;
    grid.build(x, 0.5 * radius, exact);
    EXPECT_FALSE(filtered.narrow);
    EXPECT_EQ(as_sets(filtered, n), as_sets(exact, n)) << "threads " << threads;
    // The clump alone fits: right at once, narrow from the build after.
    NeighbourLists again;
    grid.build(clumped, radius, again);
    EXPECT_EQ(as_sets(again, clump), as_sets(clump_lists, clump));
    grid.build(clumped, radius, again);
    EXPECT_TRUE(again.narrow);
    EXPECT_EQ(as_sets(again, clump), as_sets(clump_lists, clump));
  }
  omp_set_num_threads(omp_get_num_procs());
}

// Verlet lists: the lists of a larger radius, cut down to the pairs now within the radius after
// the points moved less than half the difference, are the grid's lists at the radius (as sets),
// in the order of the wider lists, whatever the thread count.
TEST(NeighbourGrid, FilteredWideListsAreTheListsOfTheRadius) {
  const double radius = 1.0e-3, skin = 0.2e-3;
  Particles p = random_cloud(3000, 4e-3, 5);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  NeighbourLists wide;
  NeighbourGrid().build(p.position, radius + skin, wide);
  std::vector<Vec3> moved = p.position;
  for (Vec3& x : moved) {
    const Vec3 step(u(rng), u(rng), u(rng));
    x += (0.499 * skin / std::sqrt(3.0)) * step;  // under half the skin
  }
  NeighbourLists exact;
  NeighbourGrid().build(moved, radius, exact);
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    NeighbourLists filtered;
    filter_neighbours(wide, moved, radius, filtered);
    EXPECT_EQ(as_sets(filtered, p.size()), as_sets(exact, p.size())) << "threads " << threads;
    for (std::size_t i = 0; i < p.size(); ++i) {
      // In wide's order: what is kept is a subsequence of wide's list.
      const auto w = wide.of(i), f = filtered.of(i);
      std::size_t k = 0;
      for (std::size_t s = 0; s < w.size() && k < f.size(); ++s) k += w[s] == f[k];
      ASSERT_EQ(k, f.size()) << "particle " << i << ", threads " << threads;
    }
  }
  omp_set_num_threads(omp_get_num_procs());
  EXPECT_GT(exact.total(), 20 * p.size());  // the test must find neighbours
  EXPECT_TRUE(wide.narrow);                 // 3000 points: every j - i fits 16 bits
}

// Verlet lists cut in place (NeighbourGrid::cut, what a step does): after each of several moves
// (within half the skin of the build, some back towards it, so that pairs leave the lists and
// come back), the lists are filter_neighbours' from the build, entry for entry and in order,
// whatever the thread count; the rows keep every pair of the build.
TEST(NeighbourGrid, ListsCutInPlaceAreTheFilteredLists) {
  const double radius = 1.0e-3, skin = 0.2e-3;
  Particles p = random_cloud(2000, 4e-3, 11);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> wobble(p.size());
  for (Vec3& w : wobble) w = (0.499 * skin / std::sqrt(3.0)) * Vec3(u(rng), u(rng), u(rng));
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    NeighbourGrid grid;
    NeighbourLists wide, cut;
    grid.build(p.position, radius + skin, wide);
    grid.build(p.position, radius + skin, cut);
    std::size_t changed = 0;
    for (const double scale : {1.0, -0.5, 0.25, -1.0, 0.0}) {
      std::vector<Vec3> moved = p.position;
      for (std::size_t i = 0; i < moved.size(); ++i) moved[i] += scale * wobble[i];
      const std::vector<std::uint32_t> before = cut.offset;
      grid.cut(moved, radius, cut);
      NeighbourLists filtered;
      filter_neighbours(wide, moved, radius, filtered);
      ASSERT_EQ(cut.offset, filtered.offset) << "threads " << threads << ", move " << scale;
      ASSERT_EQ(cut.joined(), filtered.joined()) << "threads " << threads << ", move " << scale;
      changed += before != cut.offset;
    }
    EXPECT_GE(changed, 4u);  // the moves change the lists
    // Every pair of the build is still in its row.
    for (std::size_t i = 0; i < p.size(); ++i)
      ASSERT_EQ(cut.row[i + 1] - cut.row[i], wide.count(i)) << "particle " << i;
  }
  omp_set_num_threads(omp_get_num_procs());
}

// Compact lists (one byte a neighbour: its slot in a run of three cells, NeighbourLists::compact)
// are the indexed lists entry for entry, fresh from the build and through cuts that move
// particles out of and back into the radius, on 1 to 3 threads; the rows keep every pair.
TEST(NeighbourGrid, CompactListsAreTheIndexedListsThroughCuts) {
  const double radius = 1.0e-3, skin = 0.2e-3;
  Particles p = random_cloud(2000, 4e-3, 11);
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> wobble(p.size());
  for (Vec3& w : wobble) w = (0.499 * skin / std::sqrt(3.0)) * Vec3(u(rng), u(rng), u(rng));
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    NeighbourGrid indexed_grid, compact_grid;
    compact_grid.compact_lists(true);
    NeighbourLists indexed, compact;
    indexed_grid.build(p.position, radius + skin, indexed);
    compact_grid.build(p.position, radius + skin, compact);
    ASSERT_TRUE(compact.compact);
    ASSERT_FALSE(indexed.compact);
    ASSERT_EQ(compact.offset, indexed.offset) << "threads " << threads;
    ASSERT_EQ(compact.joined(), indexed.joined()) << "threads " << threads;
    std::size_t changed = 0;
    for (const double scale : {1.0, -0.5, 0.25, -1.0, 0.0}) {
      std::vector<Vec3> moved = p.position;
      for (std::size_t i = 0; i < moved.size(); ++i) moved[i] += scale * wobble[i];
      const std::vector<std::uint32_t> before = compact.offset;
      indexed_grid.cut(moved, radius, indexed);
      compact_grid.cut(moved, radius, compact);
      ASSERT_EQ(compact.offset, indexed.offset) << "threads " << threads << ", move " << scale;
      ASSERT_EQ(compact.joined(), indexed.joined()) << "threads " << threads << ", move " << scale;
      changed += before != compact.offset;
    }
    EXPECT_GE(changed, 4u);  // the moves change the lists
    EXPECT_EQ(compact.row, indexed.row);
    // Four views of one thread at a time stay valid (NeighbourLists::kDecodeBuffers).
    const NeighbourList a = compact.of(0), b = compact.of(1), c = compact.of(2), d = compact.of(3);
    for (const auto& [view, i] : {std::pair{a, 0}, {b, 1}, {c, 2}, {d, 3}})
      EXPECT_TRUE(std::equal(view.begin(), view.end(), indexed.of(i).begin(), indexed.of(i).end()))
          << "particle " << i;
  }
  omp_set_num_threads(omp_get_num_procs());
}

// More than 256 particles in three cells of a row do not fit one-byte slots: the build lists
// them in the indexed form instead, rightly, and a later build that fits is compact again.
TEST(NeighbourGrid, CompactListsFallBackWhereARunHoldsTooMany) {
  const double radius = 1.0;
  Particles clumped = random_cloud(300, 0.3 * radius, 23);  // 300 in one cell
  Particles spread = random_cloud(300, 4.0 * radius, 23);
  NeighbourGrid grid;
  grid.compact_lists(true);
  NeighbourLists lists, want;
  grid.build(clumped.position, radius, lists);
  EXPECT_FALSE(lists.compact);
  brute_force_neighbours(clumped.position, radius, want);
  EXPECT_EQ(as_sets(lists, clumped.size()), as_sets(want, clumped.size()));
  grid.build(spread.position, radius, lists);
  EXPECT_TRUE(lists.compact);
  brute_force_neighbours(spread.position, radius, want);
  EXPECT_EQ(as_sets(lists, spread.size()), as_sets(want, spread.size()));
}

// What N_i counts: neighbours strictly closer than the radius (docs/model.md section 1). Pairs
// at exactly the radius (distances exact in binary) are not neighbours, in the grid, the brute
// force and the Verlet filter alike.
TEST(NeighbourGrid, PairAtExactlyTheRadiusIsNotANeighbour) {
  const double radius = 0.625;
  // 0-1 and 0-2 at exactly 0.625 (0.375^2 + 0.5^2 = 0.625^2); 0-3 and 1-2 closer; the rest farther.
  const std::vector<Vec3> x = {Vec3(0, 0, 0), Vec3(0.375, 0.5, 0), Vec3(0.625, 0, 0),
                               Vec3(0, 0, 0.6)};
  const std::vector<std::vector<std::uint32_t>> want = {{3}, {2}, {1}, {0}};
  auto lists = [](const NeighbourLists& nl) {
    std::vector<std::vector<std::uint32_t>> out;
    for (std::size_t i = 0; i < 4; ++i) out.emplace_back(nl.of(i).begin(), nl.of(i).end());
    return out;
  };
  NeighbourLists grid, brute, wide, filtered;
  NeighbourGrid().build(x, radius, grid);
  brute_force_neighbours(x, radius, brute);
  NeighbourGrid().build(x, 2.0 * radius, wide);
  filter_neighbours(wide, x, radius, filtered);
  EXPECT_EQ(lists(grid), want);
  EXPECT_EQ(lists(brute), want);
  EXPECT_EQ(lists(filtered), want);
}

TEST(NeighbourGrid, EmptyAndSingle) {
  NeighbourGrid grid;
  NeighbourLists nl;
  grid.build(std::vector<Vec3>{}, 1.0, nl);
  EXPECT_EQ(nl.offset.size(), 1u);
  grid.build(std::vector<Vec3>{Vec3::Zero()}, 1.0, nl);
  EXPECT_EQ(nl.count(0), 0u);
}

TEST(Particles, EraseKeepsEveryFieldInStep) {
  Particles p;
  for (int i = 0; i < 10; ++i) p.add(Vec3(i, 0, 0), Vec3(0, i, 0), 10.0 + i, kAnyMass);
  for (std::size_t i = 0; i < p.size(); ++i) p.neighbour_count[i] = static_cast<int>(i);
  std::vector<std::uint8_t> remove(p.size(), 0);
  remove[0] = remove[4] = remove[9] = 1;
  EXPECT_EQ(p.erase_if(remove), 3u);
  ASSERT_EQ(p.size(), 7u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double original = p.position[i].x();
    EXPECT_EQ(p.id[i], static_cast<std::uint32_t>(original));
    EXPECT_EQ(p.velocity[i].y(), original);
    EXPECT_EQ(p.temperature[i], 10.0 + original);
    EXPECT_EQ(p.neighbour_count[i], static_cast<int>(original));
    EXPECT_EQ(p.density.size(), p.size());
    EXPECT_EQ(p.near_surface.size(), p.size());
  }
  // Ids are never reused.
  p.add(Vec3::Zero(), Vec3::Zero(), 0, kAnyMass);
  EXPECT_EQ(p.id.back(), 10u);
}

}  // namespace
bool same_bits(const Vec3& a, const Vec3& b) {
  for (int k = 0; k < 3; ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}

// The contact stage's state is stored only for particles near a surface: a slot for a particle
// with candidates or a wall record other than the fresh one, kept through erasure, the wall
// normal kept once set (frames show the last one).
TEST(NearSurface, SlotsOnlyForParticlesWithCandidatesOrAWallRecord) {
  Particles p;
  for (int i = 0; i < 5; ++i) p.add(Vec3(i, 0, 0), Vec3::Zero(), 20.0, kAnyMass);
  EXPECT_EQ(p.near_surface.stored_count(), 0u);
  p.set_wall_distance(0, std::numeric_limits<double>::infinity());  // the fresh value
  p.set_wall_surface(1, -1);
  EXPECT_EQ(p.near_surface.stored_count(), 0u);
  p.set_wall_normal(3, Vec3::UnitZ());
  p.set_wall_neighbours(4, -0.0);  // not 0 bit for bit
  EXPECT_EQ(p.near_surface.stored_count(), 2u);
  collision::TriangleCandidates c;
  c.count = 1;
  p.near_surface.set_candidates(2, c);
  EXPECT_EQ(p.near_surface.stored_count(), 3u);
  for (std::size_t i : {0u, 1u}) {
    EXPECT_EQ(p.wall_surface(i), -1);
    EXPECT_EQ(p.wall_distance(i), std::numeric_limits<double>::infinity());
    EXPECT_EQ(p.wall_normal(i), Vec3::Zero());
    EXPECT_EQ(p.near_surface.candidates(i).count, 0);
  }
  std::vector<std::uint8_t> remove = {1, 0, 1, 0, 0};
  EXPECT_EQ(p.erase_if(remove), 2u);
  EXPECT_EQ(p.near_surface.stored_count(), 2u);  // particle 2's slot went with it
  EXPECT_EQ(p.wall_normal(1), Vec3::UnitZ());    // was particle 3
  EXPECT_TRUE(std::signbit(p.wall_neighbours(2)));
  EXPECT_EQ(p.near_surface.candidates(1).count, 0);
  // A slot given back keeps the anchor (in floats) and drops the rest.
  p.near_surface.set_anchor(1, Vec3(0.5, 0.25, -2.0));  // floats exactly
  p.near_surface.release(1);
  EXPECT_EQ(p.near_surface.stored_count(), 1u);
  EXPECT_EQ(p.wall_normal(1), Vec3::Zero());
  EXPECT_EQ(p.near_surface.anchor(1), Vec3(0.5, 0.25, -2.0));
}

// An anchor kept in floats stands for a look-up about the unrounded point: `within` says yes
// only where the point is within r of that one, whatever the rounding; an anchor that is no
// float is kept exactly (in a slot).
TEST(NearSurface, AFloatAnchorIsTrustedOnlyWithinItsRounding) {
  Particles p;
  p.add(Vec3::Zero(), Vec3::Zero(), 20.0, kAnyMass);
  EXPECT_FALSE(p.near_surface.within(0, Vec3::Zero(), 1e300)) << "fresh: look up first";
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double r = 2.6e-4;  // m, about the look-up skin of a 0.1 mm spacing
  int inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 anchor(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
    p.near_surface.set_far_anchor(0, anchor);
    // A point at r (1 +- 1e-4) from the unrounded anchor: the rounding is up to 3e-9 m here.
    const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
    const Vec3 x = anchor + r * (1.0 + 1e-4 * u(rng)) * dir;
    if (p.near_surface.within(0, x, r)) {
      ++inside;
      EXPECT_LE((x - anchor).norm(), r) << k;
    }
  }
  EXPECT_GT(inside, 1000) << "trusted only far inside the sphere";
  const Vec3 exact(0.1, 0.2, 0.3);  // no floats
  p.near_surface.set_anchor(0, exact);
  EXPECT_EQ(p.near_surface.stored_count(), 1u);
  EXPECT_TRUE(same_bits(p.near_surface.anchor(0), exact));
  EXPECT_TRUE(p.near_surface.within(0, exact + Vec3(r, 0, 0), r));
}

// A checkpoint gives back every slot's entry and every anchor bit for bit.
TEST(NearSurface, CheckpointRestoresCandidatesAnchorsAndWallRecords) {
  Particles p;
  for (int i = 0; i < 6; ++i) p.add(Vec3(i, 0, 0), Vec3::Zero(), 20.0, kAnyMass);
  collision::TriangleCandidates c;
  c.count = 2;
  c.surface = {1, 0};
  c.triangle = {7, 9};
  p.near_surface.set_anchor(1, Vec3(0.1, 0.2, 0.3));
  p.near_surface.set_candidates(1, c);
  p.set_wall_surface(1, 1);
  p.set_wall_distance(1, 1.25e-4);
  p.set_wall_normal(1, Vec3(0.6, 0.0, 0.8));
  p.set_wall_neighbours(1, 12.5);
  p.near_surface.set_far_anchor(2, Vec3(0.5, 0.25, 4.0));
  p.set_wall_normal(4, Vec3(0.0, 0.0, -1.0));
  std::ostringstream bytes;
  StateWriter out(bytes);
  p.save(out);
  Particles q;
  const std::string saved = bytes.str();  // the reader views it: it must outlive the reader
  StateReader in(saved, "test");
  q.restore(in);
  ASSERT_EQ(q.size(), p.size());
  EXPECT_EQ(q.near_surface.stored_count(), p.near_surface.stored_count());
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_TRUE(same_bits(q.near_surface.anchor(i), p.near_surface.anchor(i))) << i;
    EXPECT_EQ(q.near_surface.candidates(i).count, p.near_surface.candidates(i).count) << i;
    EXPECT_EQ(q.wall_surface(i), p.wall_surface(i)) << i;
    EXPECT_TRUE(same_bits(Vec3(q.wall_distance(i), q.wall_neighbours(i), 0.0),
                          Vec3(p.wall_distance(i), p.wall_neighbours(i), 0.0)))
        << i;
    EXPECT_TRUE(same_bits(q.wall_normal(i), p.wall_normal(i))) << i;
  }
  EXPECT_EQ(q.near_surface.candidates(1).triangle[1], 9);
}

}  // namespace droplet
