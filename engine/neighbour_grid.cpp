#include "engine/neighbour_grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <omp.h>

namespace droplet {

namespace {

// Slots per chunk of the row scan (a stack buffer of flags).
constexpr std::uint32_t kChunk = 64;

}  // namespace

std::vector<std::uint32_t> NeighbourLists::joined() const {
  std::vector<std::uint32_t> all;
  all.reserve(total());
  for (const std::vector<std::uint32_t>& block : blocks) all.insert(all.end(), block.begin(), block.end());
  return all;
}

void NeighbourLists::assign(std::vector<std::uint32_t> joined_offset,
                            std::vector<std::uint32_t> joined_index) {
  offset = std::move(joined_offset);
  blocks.assign(1, std::move(joined_index));
  first = {0, offset.empty() ? 0 : offset.size() - 1};
}

void NeighbourGrid::build(std::span<const Vec3> positions, double radius, NeighbourLists& out) {
  const std::size_t n = positions.size();
  out.offset.assign(n + 1, 0);
  // The blocks keep their room from the last build: each thread writes into its own again.
  if (n == 0) {
    out.blocks.clear();
    out.first = {0, 0};
    return;
  }

  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& x : positions) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  // Cells half as wide as the radius: the scan around a particle then covers about 10 r^3
  // instead of about 22 r^3 with cells as wide as the radius, for 4.2 r^3 of neighbours. Where
  // the particles spread so far that the finer grid would have more than a few cells per
  // particle, cells as wide as the radius keep the grid's memory in bounds.
  auto cell_count = [&](double inv_width, std::array<std::int64_t, 3>& d) {
    for (int a = 0; a < 3; ++a) d[a] = static_cast<std::int64_t>((hi[a] - lo[a]) * inv_width) + 1;
    return d[0] * d[1] * d[2];
  };
  std::array<std::int64_t, 3> dims{};
  std::int64_t reach = 2;  // cells per radius
  std::int64_t cells = cell_count(2.0 / radius, dims);
  if (cells > 8 * static_cast<std::int64_t>(n) + 4096) {
    reach = 1;
    cells = cell_count(1.0 / radius, dims);
  }
  const double inv_cell = static_cast<double>(reach) / radius;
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
  sorted_x_.resize(n);
  sorted_y_.resize(n);
  sorted_z_.resize(n);
  {
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t slot = fill_[cell_of_[i]]++;
      sorted_[slot] = static_cast<std::uint32_t>(i);
      // A row's coordinates side by side for the scan, one array per axis.
      sorted_x_[slot] = positions[i][0];
      sorted_y_[slot] = positions[i][1];
      sorted_z_[slot] = positions[i][2];
    }
  }

  const double r2 = radius * radius;
  // Visits the neighbours of i in a fixed order: cell by cell, ascending index within a cell.
  // Appends them to buf[used..], growing buf as needed (it is kept from build to build).
  //
  // Rows of cells and end cells of a row that lie wholly beyond the radius are skipped; that
  // skips only slots the distance test would reject, so the lists are the same. The gap from
  // x_i to a face of its cell, in cell widths, is taken kGapMargin smaller than computed:
  // round-off in the cell coordinates is below 1e-9 cells (up to 2^30 cells), so a skipped
  // slot is truly farther than the radius by far more than the round-off of its distance.
  constexpr double kGapMargin = 1e-6;
  auto visit = [&](std::size_t i, std::vector<std::uint32_t>& buf, std::size_t& used) {
    const Vec3& xi = positions[i];
    const std::int64_t c[3] = {cell_coord(xi, 0), cell_coord(xi, 1), cell_coord(xi, 2)};
    // gap2[a][k]: squared gap, in cell widths, from x_i to the cells c[a] - reach + k along a
    // (0 for its own cell; reach^2 or more: wholly beyond the radius).
    double gap2[3][5];
    for (int a = 0; a < 3; ++a) {
      const double u = (xi[a] - lo[a]) * inv_cell;
      const double below = std::max(0.0, u - static_cast<double>(c[a]) - kGapMargin);
      const double above = std::max(0.0, static_cast<double>(c[a] + 1) - u - kGapMargin);
      for (std::int64_t k = 0; k <= 2 * reach; ++k) {
        const std::int64_t offset = k - reach;
        const double gap = offset < 0   ? below + static_cast<double>(-offset - 1)
                           : offset > 0 ? above + static_cast<double>(offset - 1)
                                        : 0.0;
        gap2[a][k] = gap * gap;
      }
    }
    const double reach_cells2 = static_cast<double>(reach * reach);
    const std::uint32_t self = static_cast<std::uint32_t>(i);
    const double xi_x = xi[0], xi_y = xi[1], xi_z = xi[2], reach2 = r2;
    for (std::int64_t z = std::max<std::int64_t>(c[2] - reach, 0); z <= std::min(c[2] + reach, dims[2] - 1); ++z)
      for (std::int64_t y = std::max<std::int64_t>(c[1] - reach, 0); y <= std::min(c[1] + reach, dims[1] - 1); ++y) {
        const double row_gap2 = gap2[2][z - c[2] + reach] + gap2[1][y - c[1] + reach];
        if (row_gap2 >= reach_cells2) continue;
        // The cells along x are consecutive, so one run of slots covers them; the end cells
        // wholly beyond the radius are left out.
        std::int64_t x0 = std::max<std::int64_t>(c[0] - reach, 0), x1 = std::min(c[0] + reach, dims[0] - 1);
        while (x0 < c[0] && row_gap2 + gap2[0][x0 - c[0] + reach] >= reach_cells2) ++x0;
        while (x1 > c[0] && row_gap2 + gap2[0][x1 - c[0] + reach] >= reach_cells2) --x1;
        const std::size_t row = static_cast<std::size_t>((z * dims[1] + y) * dims[0]);
        const std::uint32_t begin = cell_start_[row + static_cast<std::size_t>(x0)];
        const std::uint32_t stop = cell_start_[row + static_cast<std::size_t>(x1) + 1];
        if (buf.size() < used + (stop - begin)) {
          // Into the room the buffer already has (the lists of the last build were shorter),
          // else a quarter more: while it grows the old and the new buffer are held at once,
          // the memory peak of a run, and the lists rarely grow by more than that.
          const std::size_t want = used + (stop - begin);
          buf.resize(want <= buf.capacity() ? buf.capacity() : std::max(buf.size() + buf.size() / 4, want + 4096));
        }
        // In chunks: the distance test over a chunk's contiguous coordinates first, two slots
        // per instruction, then the chunk is compacted branch-free: every slot is written, the
        // count only advances for a neighbour (about one slot in six is, too many for the
        // branch predictor).
        std::uint32_t* write = buf.data() + used;
        for (std::uint32_t chunk = begin; chunk < stop; chunk += kChunk) {
          const std::uint32_t count = std::min<std::uint32_t>(kChunk, stop - chunk);
          const double* sx = sorted_x_.data() + chunk;
          const double* sy = sorted_y_.data() + chunk;
          const double* sz = sorted_z_.data() + chunk;
          double distance2[kChunk];
          for (std::size_t s = 0; s < count; ++s) {
            const double dx = sx[s] - xi_x, dy = sy[s] - xi_y, dz = sz[s] - xi_z;
            distance2[s] = dx * dx + dy * dy + dz * dz;
          }
          const std::uint32_t* index = sorted_.data() + chunk;
          for (std::uint32_t s = 0; s < count; ++s) {
            *write = index[s];
            write += static_cast<int>(distance2[s] < reach2) & static_cast<int>(index[s] != self);
          }
        }
        used = static_cast<std::size_t>(write - buf.data());
      }
  };

  // Room for the lists before the first build grows it step by step (each growth would hold
  // the old and the new buffer at once, the peak of a run): the slots of the cells around each
  // particle, times the share of them a drop lists. Later builds start from the size of the
  // last lists.
  std::size_t expected = 0;
  const bool first_build =
      std::all_of(out.blocks.begin(), out.blocks.end(), [](const auto& b) { return b.capacity() == 0; });
  if (first_build) {
    std::uint64_t slots = 0;
    for (std::int64_t z = 0; z < dims[2]; ++z)
      for (std::int64_t y = 0; y < dims[1]; ++y)
        for (std::int64_t x = 0; x < dims[0]; ++x) {
          const auto cell = static_cast<std::size_t>((z * dims[1] + y) * dims[0] + x);
          const std::uint32_t here = cell_start_[cell + 1] - cell_start_[cell];
          if (here == 0) continue;
          std::uint64_t around = 0;
          for (std::int64_t zz = std::max<std::int64_t>(z - reach, 0); zz <= std::min(z + reach, dims[2] - 1); ++zz)
            for (std::int64_t yy = std::max<std::int64_t>(y - reach, 0); yy <= std::min(y + reach, dims[1] - 1); ++yy) {
              const auto row = static_cast<std::size_t>((zz * dims[1] + yy) * dims[0]);
              around += cell_start_[row + static_cast<std::size_t>(std::min(x + reach, dims[0] - 1)) + 1] -
                        cell_start_[row + static_cast<std::size_t>(std::max<std::int64_t>(x - reach, 0))];
            }
          slots += std::uint64_t{here} * around;
        }
    // A sphere of radius `reach` cells fills 0.155 (reach 1) or 0.268 (reach 2) of the cube of
    // 2 reach + 1 cells around; a drop on the seeding lattice lists about 1.15 (reach 1) and 1.2
  // (reach 2, measured 77 of 73 expected at 0.3) times that.
    expected = static_cast<std::size_t>(static_cast<double>(slots) * (reach == 1 ? 0.18 : 0.33));
  }

  // One pass: each thread lists the neighbours of its own block of consecutive particles into
  // its own block of the lists; each list is the same whatever the thread count.
#pragma omp parallel
  {
#pragma omp single
    {
      const auto threads = static_cast<std::size_t>(omp_get_num_threads());
      out.blocks.resize(threads);
      out.first.resize(threads + 1);
      for (std::size_t b = 0; b <= threads; ++b) out.first[b] = n * b / threads;
    }
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    std::vector<std::uint32_t>& found = out.blocks[t];
    const std::size_t begin = out.first[t], end = out.first[t + 1];
    const std::size_t room = static_cast<std::size_t>(static_cast<double>(expected) * static_cast<double>(end - begin) / static_cast<double>(n));
    if (found.size() < room) found.resize(room);
    std::size_t used = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t before = used;
      visit(i, found, used);
      out.offset[i + 1] = static_cast<std::uint32_t>(used - before);
    }
    found.resize(used);  // keeps its capacity for the next build
#pragma omp barrier
#pragma omp single
    for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  }
}

void brute_force_neighbours(std::span<const Vec3> positions, double radius, NeighbourLists& out) {
  const std::size_t n = positions.size();
  std::vector<std::uint32_t> offset(n + 1, 0), index;
  const double r2 = radius * radius;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (j != i && (positions[j] - positions[i]).squaredNorm() < r2) {
        index.push_back(static_cast<std::uint32_t>(j));
      }
    }
    offset[i + 1] = static_cast<std::uint32_t>(index.size());
  }
  out.assign(std::move(offset), std::move(index));
}

}  // namespace droplet
