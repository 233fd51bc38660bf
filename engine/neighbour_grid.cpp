#include "engine/neighbour_grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <omp.h>

namespace droplet {

namespace {

// Writes the lists of n particles in one parallel region: each thread calls
// fill(its block of the lists, first, end) for its own run of consecutive particles, which
// writes their lists into the block (kept, with its room, from the last call) and their counts
// into out.offset[i + 1]; the counts are then summed into offsets. No thread copies its lists
// into one array: that copy held the lists twice over at the memory peak of a step.
template <class Fill>
void fill_in_blocks(std::size_t n, NeighbourLists& out, Fill&& fill) {
  out.offset.assign(n + 1, 0);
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
    fill(out.blocks[t], out.first[t], out.first[t + 1]);
#pragma omp barrier
#pragma omp single
    for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  }
}

}  // namespace

std::vector<std::uint32_t> NeighbourLists::joined() const {
  std::vector<std::uint32_t> all;
  all.reserve(total());
  for (const std::vector<std::uint32_t>& block : blocks) {
    all.insert(all.end(), block.begin(), block.end());
  }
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
  // Cells as wide as the radius. (Cells half as wide scan fewer slots, about 10 r^3 instead of
  // 22 r^3 for 4.2 r^3 of neighbours: 12 % faster on a 200k-particle drop, but 40 % slower on the
  // 925-particle default drop, where most particles lie near the surface and the 25 rows around
  // each cost more than the slots they save; docs/performance.md.)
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
    return std::min<std::int64_t>(static_cast<std::int64_t>((x[a] - lo[a]) * inv_cell),
                                  dims[a] - 1);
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
  for (std::size_t c = 0; c < static_cast<std::size_t>(cells); ++c)
    cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  sorted_position_.resize(n);
  {
    fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t slot = fill_[cell_of_[i]]++;
      sorted_[slot] = static_cast<std::uint32_t>(i);
      sorted_position_[slot] = positions[i];  // a cell's positions side by side for the scan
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
    double below[3], above[3];  // squared gaps to the lower and upper faces of i's cell
    for (int a = 0; a < 3; ++a) {
      const double u = (xi[a] - lo[a]) * inv_cell;
      const double gl = std::max(0.0, u - static_cast<double>(c[a]) - kGapMargin);
      const double gh = std::max(0.0, static_cast<double>(c[a] + 1) - u - kGapMargin);
      below[a] = gl * gl;
      above[a] = gh * gh;
    }
    auto gap2 = [&](int a, std::int64_t cell) {
      return cell < c[a] ? below[a] : cell > c[a] ? above[a] : 0.0;
    };
    const std::uint32_t self = static_cast<std::uint32_t>(i);
    for (std::int64_t z = std::max<std::int64_t>(c[2] - 1, 0); z <= std::min(c[2] + 1, dims[2] - 1);
         ++z)
      for (std::int64_t y = std::max<std::int64_t>(c[1] - 1, 0);
           y <= std::min(c[1] + 1, dims[1] - 1); ++y) {
        const double row_gap2 = gap2(2, z) + gap2(1, y);
        if (row_gap2 >= 1.0) continue;
        // The three cells along x are consecutive, so one run of slots covers them.
        std::int64_t x0 = std::max<std::int64_t>(c[0] - 1, 0), x1 = std::min(c[0] + 1, dims[0] - 1);
        if (x0 < c[0] && row_gap2 + below[0] >= 1.0) ++x0;
        if (x1 > c[0] && row_gap2 + above[0] >= 1.0) --x1;
        const std::size_t row = static_cast<std::size_t>((z * dims[1] + y) * dims[0]);
        const std::uint32_t begin = cell_start_[row + static_cast<std::size_t>(x0)];
        const std::uint32_t stop = cell_start_[row + static_cast<std::size_t>(x1) + 1];
        if (buf.size() < used + (stop - begin)) {
          // Into the room the buffer already has (the lists of the last build were shorter),
          // else a quarter more: while it grows the old and the new buffer are held at once,
          // the memory peak of a run, and the lists rarely grow by more than that.
          const std::size_t want = used + (stop - begin);
          const std::size_t grown = std::max(buf.size() + buf.size() / 4, want + 4096);
          buf.resize(want <= buf.capacity() ? buf.capacity() : grown);
        }
        // Branch-free: every slot is written, the count only advances for a neighbour (about
        // one slot in six is, too many for the branch predictor).
        std::uint32_t* write = buf.data() + used;
        for (std::uint32_t s = begin; s < stop; ++s) {
          const std::uint32_t j = sorted_[s];
          *write = j;
          write += static_cast<int>(j != self) &
                   static_cast<int>((sorted_position_[s] - xi).squaredNorm() < r2);
        }
        used = static_cast<std::size_t>(write - buf.data());
      }
  };

  // Room for the lists before the first build grows it step by step (each growth would hold
  // the old and the new buffer at once, the peak of a run): the slots of the cells around each
  // particle, times the share of them a drop lists. Later builds start from the size of the
  // last lists.
  std::size_t expected = 0;
  const auto never_used = [](const std::vector<std::uint32_t>& b) { return b.capacity() == 0; };
  const bool first_build = std::all_of(out.blocks.begin(), out.blocks.end(), never_used);
  if (first_build) {
    std::uint64_t slots = 0;
    for (std::int64_t z = 0; z < dims[2]; ++z)
      for (std::int64_t y = 0; y < dims[1]; ++y)
        for (std::int64_t x = 0; x < dims[0]; ++x) {
          const auto cell = static_cast<std::size_t>((z * dims[1] + y) * dims[0] + x);
          const std::uint32_t here = cell_start_[cell + 1] - cell_start_[cell];
          if (here == 0) continue;
          std::uint64_t around = 0;
          for (std::int64_t zz = std::max<std::int64_t>(z - 1, 0);
               zz <= std::min(z + 1, dims[2] - 1); ++zz)
            for (std::int64_t yy = std::max<std::int64_t>(y - 1, 0);
                 yy <= std::min(y + 1, dims[1] - 1); ++yy) {
              const auto row = static_cast<std::size_t>((zz * dims[1] + yy) * dims[0]);
              around +=
                  cell_start_[row + static_cast<std::size_t>(std::min(x + 1, dims[0] - 1)) + 1] -
                  cell_start_[row + static_cast<std::size_t>(std::max<std::int64_t>(x - 1, 0))];
            }
          slots += std::uint64_t{here} * around;
        }
    // A sphere of radius 1 cell fills 0.155 of a cube of 3 cells, and a drop on the seeding
    // lattice lists 0.18 of its slots (measured).
    expected = static_cast<std::size_t>(static_cast<double>(slots) * 0.2);
  }

  // One pass: each thread lists the neighbours of its own block of consecutive particles into
  // its own block of the lists; each list is the same whatever the thread count.
  fill_in_blocks(
      n, out, [&](std::vector<std::uint32_t>& found, std::size_t begin, std::size_t end) {
        const double share = static_cast<double>(end - begin) / static_cast<double>(n);
        const auto room = static_cast<std::size_t>(static_cast<double>(expected) * share);
        if (found.size() < room) found.resize(room);
        std::size_t used = 0;
        for (std::size_t i = begin; i < end; ++i) {
          const std::size_t before = used;
          visit(i, found, used);
          out.offset[i + 1] = static_cast<std::uint32_t>(used - before);
        }
        found.resize(used);  // keeps its capacity for the next build
      });
}

void filter_neighbours(const NeighbourLists& wide, std::span<const Vec3> positions, double radius,
                       NeighbourLists& out) {
  const double r2 = radius * radius;
  fill_in_blocks(
      positions.size(), out,
      [&](std::vector<std::uint32_t>& kept, std::size_t begin, std::size_t end) {
        // Never more than the wide lists of the block hold.
        const std::size_t most = end > begin ? wide.offset[end] - wide.offset[begin] : 0;
        if (kept.size() < most) kept.resize(most);
        std::uint32_t* write = kept.data();
        for (std::size_t i = begin; i < end; ++i) {
          const Vec3 xi = positions[i];
          const std::uint32_t* const before = write;
          // Branch-free, as in the build: most pairs are kept, but which ones is not predictable.
          for (const std::uint32_t j : wide.of(i)) {
            *write = j;
            write += static_cast<int>((positions[j] - xi).squaredNorm() < r2);
          }
          out.offset[i + 1] = static_cast<std::uint32_t>(write - before);
        }
        kept.resize(static_cast<std::size_t>(write - kept.data()));  // keeps its capacity
      });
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
