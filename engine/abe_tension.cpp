#include "engine/abe_tension.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "engine/parallel.h"

namespace droplet {

void compute_abe_tension(const TensionParams& params, int neighbour_threshold,
                         const NeighbourLists& nl, Particles& p,
                         std::span<const double> surface_c) {
  const auto n = static_cast<std::int64_t>(p.size());
  // No tension anywhere (c = 0, as in the plain dam break): the same zeros without the pair sums.
  const bool any_c = params.c != 0.0 || std::any_of(surface_c.begin(), surface_c.end(),
                                                    [](double c) { return c != 0.0; });
  if (!any_c) {
    std::fill(p.tension.begin(), p.tension.end(), Vec3::Zero());
    return;
  }
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const int count = p.neighbour_count[i];
    p.tension[i].setZero();
    if (count == 0 || count >= neighbour_threshold) continue;
    // The sum of unit vectors towards the neighbours, gathered in blocks, then two neighbours
    // per instruction (a coincident neighbour, r = 0, adds nothing).
    double ux = 0.0, uy = 0.0, uz = 0.0;
    const Vec3 xi = p.position[i];
    const NeighbourList list = nl.of(i);
    for (std::size_t begin = 0; begin < list.size(); begin += kPairBlock) {
      const std::size_t n_block = std::min(kPairBlock, list.size() - begin);
      double dx[kPairBlock], dy[kPairBlock], dz[kPairBlock];
      list.with_entries([&](const auto* entries, std::uint32_t origin) {
        for (std::size_t s = 0; s < n_block; ++s) {
          const Vec3& xj = p.position[origin + static_cast<std::uint32_t>(entries[begin + s])];
          dx[s] = xj[0] - xi[0], dy[s] = xj[1] - xi[1], dz[s] = xj[2] - xi[2];
        }
      });
#pragma omp simd reduction(+ : ux, uy, uz)
      for (std::size_t s = 0; s < n_block; ++s) {
        const double r2 = dx[s] * dx[s] + dy[s] * dy[s] + dz[s] * dz[s];
        const double inv_r = r2 > 0.0 ? 1.0 / std::sqrt(r2) : 0.0;
        ux += dx[s] * inv_r, uy += dy[s] * inv_r, uz += dz[s] * inv_r;
      }
    }
    const Vec3 inward(ux, uy, uz);
    const double length = inward.norm();
    // A particle surrounded evenly has no inward direction and so no tension.
    if (length <= 1e-9 * count) continue;
    const double fade = params.threshold_ramp > 0.0
                            ? std::min(1.0, (neighbour_threshold - count) / params.threshold_ramp)
                            : 1.0;
    const double c = params.c_near(p.wall_surface(i), surface_c);
    p.tension[i] = (fade * c / count) * (inward / length);
  }
}

int label_drops(const NeighbourLists& nl, Particles& p) {
  const std::size_t n = p.size();
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::length_error("label_drops: more particles than an int labels");
  // The union-find's parents are kept in drop_label itself, which then becomes the labels in
  // place: no array of its own (8 bytes a particle at the memory peak of a step).
  std::vector<int>& parent = p.drop_label;
  std::iota(parent.begin(), parent.end(), 0);
  // A union-find that threads share: a root is only ever linked under a lower root, so each
  // drop ends with its lowest index as root whatever the order of the joins, and a parent only
  // ever moves to an ancestor (the halving in find is safe while other threads link). So every
  // parent is a lower index than its child, or the child itself.
  auto parent_ref = [&](int i) {
    return std::atomic_ref<int>(parent[static_cast<std::size_t>(i)]);
  };
  auto find = [&](int i) {
    for (;;) {
      const int up = parent_ref(i).load(std::memory_order_relaxed);
      if (up == i) return i;
      const int grand = parent_ref(up).load(std::memory_order_relaxed);
      if (grand != up) parent_ref(i).store(grand, std::memory_order_relaxed);  // path halving
      i = grand;
    }
  };
  const auto ni = static_cast<std::int64_t>(n);
  // Neighbour lists are symmetric (j lists i when i lists j), so each pair is joined once,
  // from its lower index.
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < ni; ++ii) {
    const auto i = static_cast<int>(ii);
    // The root of i, found once and followed through its joins. It may go stale when another
    // thread links it; the compare-exchange below only ever links a root that still is one,
    // and under a lower index, so a stale value costs a retry, never a wrong tree.
    int a = find(i);
    nl.of(static_cast<std::size_t>(i)).for_each([&](std::uint32_t jj) {
      const auto j = static_cast<int>(jj);
      if (j < i) return;
      // Most neighbours already hang right under i's root: no walk, no join.
      if (parent_ref(j).load(std::memory_order_relaxed) == a) return;
      int b = find(j);
      while (a != b) {
        if (a < b) {  // b goes under a
          int expected = b;
          if (parent_ref(b).compare_exchange_strong(expected, a, std::memory_order_relaxed)) break;
          b = find(b);
        } else {  // a goes under b, which becomes the root of i
          int expected = a;
          if (parent_ref(a).compare_exchange_strong(expected, b, std::memory_order_relaxed)) {
            a = b;
            break;
          }
          a = find(a);
        }
      }
    });
  }
  // Labels by ascending root, that is by the lowest index of each drop, in ascending order: a
  // root takes the next label, any other particle its parent's, a lower index that already
  // holds its label.
  int drops = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int up = parent[i];
    parent[i] = up == static_cast<int>(i) ? drops++ : parent[static_cast<std::size_t>(up)];
  }
  return drops;
}

std::vector<Vec3> net_tension_per_drop(const TensionParams& params, int drop_count,
                                       const Particles& p, std::span<const Vec3> surface_force) {
  std::vector<Vec3> net(static_cast<std::size_t>(drop_count), Vec3::Zero());
  if (!surface_force.empty()) {
    std::vector<int> feeling(static_cast<std::size_t>(drop_count), 0);
    std::vector<char> touching(static_cast<std::size_t>(drop_count), 0);
    // Serial, in index order: the sum must not depend on the thread count.
    for (std::size_t i = 0; i < p.size(); ++i) {
      const int d = p.drop_label[i];
      net[d] += surface_force[i];
      if (p.tension[i].squaredNorm() > 0.0) ++feeling[d];
      if (p.in_contact[i] != 0) touching[d] = 1;
    }
    for (std::size_t d = 0; d < net.size(); ++d)
      net[d] = feeling[d] > 0 && touching[d] == 0 ? Vec3(net[d] / feeling[d]) : Vec3::Zero();
    return net;
  }
  // The pairwise cohesion sums to zero over a drop by itself; what is left is the solid's pull,
  // an outside force like gravity, which must not be taken away. The physical form's csf is
  // handled above; its line force is the solid's.
  if (!params.remove_net_force || params.form != TensionForm::paper) return net;
  std::vector<int> feeling(static_cast<std::size_t>(drop_count), 0);
  // Serial, in index order: the sum must not depend on the thread count.
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.tension[i].squaredNorm() == 0.0) continue;
    net[p.drop_label[i]] += p.tension[i];
    ++feeling[p.drop_label[i]];
  }
  for (std::size_t d = 0; d < net.size(); ++d) {
    if (feeling[d] > 0) net[d] /= feeling[d];
  }
  return net;
}

}  // namespace droplet
