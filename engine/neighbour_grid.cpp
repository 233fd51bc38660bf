#include "engine/neighbour_grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <omp.h>

namespace droplet {

void NeighbourGrid::build(std::span<const Vec3> positions, double radius, NeighbourLists& out) {
  const std::size_t n = positions.size();
  out.offset.assign(n + 1, 0);
  out.index.clear();
  if (n == 0) return;

  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& x : positions) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const double inv_cell = 1.0 / radius;
  std::array<std::int64_t, 3> dims{};
  for (int a = 0; a < 3; ++a) dims[a] = static_cast<std::int64_t>((hi[a] - lo[a]) * inv_cell) + 1;
  const std::int64_t cells = dims[0] * dims[1] * dims[2];
  // The domain box bounds the extent; this only guards against a caller that skipped it.
  if (cells > std::int64_t{1} << 30) {
    throw std::runtime_error("neighbour grid: particles spread over too many cells (" +
                             std::to_string(cells) + "); is the domain box too large?");
  }

  auto cell_coord = [&](const Vec3& x, int a) {
    return std::min<std::int64_t>(static_cast<std::int64_t>((x[a] - lo[a]) * inv_cell), dims[a] - 1);
  };

  // Counting sort by cell: stable, so each cell lists its particles by ascending index.
  cell_of_.resize(n);
  cell_start_.assign(static_cast<std::size_t>(cells) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = positions[i];
    const auto c = static_cast<std::uint32_t>(
        (cell_coord(x, 2) * dims[1] + cell_coord(x, 1)) * dims[0] + cell_coord(x, 0));
    cell_of_[i] = c;
    ++cell_start_[c + 1];
  }
  for (std::size_t c = 0; c < static_cast<std::size_t>(cells); ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  sorted_position_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t slot = fill[cell_of_[i]]++;
      sorted_[slot] = static_cast<std::uint32_t>(i);
      sorted_position_[slot] = positions[i];  // a cell's positions side by side for the scan
    }
  }

  const double r2 = radius * radius;
  // Visits the neighbours of i in a fixed order: cell by cell, ascending index within a cell.
  auto visit = [&](std::size_t i, std::vector<std::uint32_t>& found) {
    const Vec3& xi = positions[i];
    const std::int64_t cx = cell_coord(xi, 0), cy = cell_coord(xi, 1), cz = cell_coord(xi, 2);
    for (std::int64_t z = std::max<std::int64_t>(cz - 1, 0); z <= std::min(cz + 1, dims[2] - 1); ++z)
      for (std::int64_t y = std::max<std::int64_t>(cy - 1, 0); y <= std::min(cy + 1, dims[1] - 1); ++y) {
        // The three cells along x are consecutive, so one run of slots covers them.
        const std::int64_t x0 = std::max<std::int64_t>(cx - 1, 0), x1 = std::min(cx + 1, dims[0] - 1);
        const std::size_t row = static_cast<std::size_t>((z * dims[1] + y) * dims[0]);
        const std::uint32_t begin = cell_start_[row + static_cast<std::size_t>(x0)];
        const std::uint32_t stop = cell_start_[row + static_cast<std::size_t>(x1) + 1];
        for (std::uint32_t s = begin; s < stop; ++s) {
          const std::uint32_t j = sorted_[s];
          if (j != i && (sorted_position_[s] - xi).squaredNorm() < r2) found.push_back(j);
        }
      }
  };

  // One pass: each thread lists the neighbours of its own contiguous block of particles, then
  // the blocks are joined in particle order, so the result does not depend on the thread count.
  const auto ni = static_cast<std::int64_t>(n);
#pragma omp parallel
  {
#pragma omp single
    thread_found_.resize(static_cast<std::size_t>(omp_get_num_threads()));
    std::vector<std::uint32_t>& found = thread_found_[static_cast<std::size_t>(omp_get_thread_num())];
    found.clear();
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < ni; ++i) {
      const std::size_t before = found.size();
      visit(static_cast<std::size_t>(i), found);
      out.offset[static_cast<std::size_t>(i) + 1] = static_cast<std::uint32_t>(found.size() - before);
    }
  }
  for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  out.index.resize(out.offset[n]);
  // With a static schedule thread t holds a block of lower indices than thread t + 1.
  std::size_t at = 0;
  for (const std::vector<std::uint32_t>& found : thread_found_) {
    std::copy(found.begin(), found.end(), out.index.begin() + static_cast<std::ptrdiff_t>(at));
    at += found.size();
  }
}

void brute_force_neighbours(std::span<const Vec3> positions, double radius, NeighbourLists& out) {
  const std::size_t n = positions.size();
  out.offset.assign(n + 1, 0);
  out.index.clear();
  const double r2 = radius * radius;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i && (positions[j] - positions[i]).squaredNorm() < r2) {
        out.index.push_back(static_cast<std::uint32_t>(j));
      }
    }
    out.offset[i + 1] = static_cast<std::uint32_t>(out.index.size());
  }
}

}  // namespace droplet
