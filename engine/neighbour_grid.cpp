#include "engine/neighbour_grid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#include "engine/pair_lanes.h"
#include "engine/parallel.h"
#include "engine/sph.h"

#include <omp.h>

namespace droplet {

namespace {

// The buffer of a block that holds entries of this form; the others of the block released (a
// block holds one form at a time).
EntryBuffer<std::int16_t>& entries_of(NeighbourLists::Block& b, std::int16_t*) { return b.narrow; }
EntryBuffer<std::uint32_t>& entries_of(NeighbourLists::Block& b, std::uint32_t*) { return b.wide; }
EntryBuffer<std::uint8_t>& entries_of(NeighbourLists::Block& b, std::uint8_t*) { return b.slots; }
template <class Entry>
void release_others(NeighbourLists::Block& b) {
  if (!std::is_same_v<Entry, std::int16_t>) b.narrow.release();
  if (!std::is_same_v<Entry, std::uint32_t>) b.wide.release();
  if (!std::is_same_v<Entry, std::uint8_t>) b.slots.release();
}

// The stored entry for a neighbour j of i, and whether it stands for j (a narrow entry only for
// |j - i| < 2^15). The test is branch-free: it runs for every candidate slot of a build.
template <class Entry>
Entry entry_for(std::uint32_t i, std::uint32_t j) {
  if constexpr (std::is_same_v<Entry, std::int16_t>) {
    return static_cast<std::int16_t>(static_cast<std::int64_t>(j) - static_cast<std::int64_t>(i));
  } else {
    return j;
  }
}
// How many of the entries e[begin .. end - 1] of a row of particle i (origin: i for narrow entries,
// 0 for wide ones) stand for particles closer than r (r2 = r^2, strictly less) to xi, where xi
// is i's position: the cut's count of the pairs a row keeps. The squared distance is
// (xj - xi).squaredNorm(), that is (dx^2 + dy^2) + dz^2, in both versions: the same answers.
template <class Entry>
std::size_t count_within(const Entry* e, std::size_t begin, std::size_t end, std::uint32_t origin,
                         std::span<const Vec3> positions, const Vec3& xi, double r2) {
  std::size_t count = 0;
  for (std::size_t k = begin; k < end; ++k)
    count += static_cast<std::size_t>(
        (positions[origin + static_cast<std::uint32_t>(e[k])] - xi).squaredNorm() < r2);
  return count;
}

DROPLET_AVX2_BEGIN
// count_within four entries at a time (positions by masked loads and a transpose, as the pair
// passes gather them; the last one to three entries as count_within). Most rows keep the same
// pairs from step to step, so the cut is mostly this count: the scalar loop took about as long
// as the density pass (docs/performance.md).
template <class Entry>
std::size_t count_within_avx2(const Entry* e, std::size_t begin, std::size_t end,
                              std::uint32_t origin, std::span<const Vec3> positions, const Vec3& xi,
                              double r2) {
  const double* const xyz = positions.data()->data();
  const Lanes4 x_i = Lanes4::all(xi[0]), y_i = Lanes4::all(xi[1]), z_i = Lanes4::all(xi[2]);
  const __m256d radius2 = _mm256_set1_pd(r2);
  std::size_t count = 0, k = begin;
  for (; k + 4 <= end; k += 4) {
    std::uint32_t j[4];
    for (std::size_t l = 0; l < 4; ++l) j[l] = origin + static_cast<std::uint32_t>(e[k + l]);
    Lanes4 x, y, z;
    Lanes4::gather3(xyz, j, x, y, z);
    const Lanes4 dx = x - x_i, dy = y - y_i, dz = z - z_i;
    const Lanes4 d2 = dx * dx + dy * dy + dz * dz;
    const int in = _mm256_movemask_pd(_mm256_cmp_pd(d2.v, radius2, _CMP_LT_OQ));
    count += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(in)));
  }
  for (; k < end; ++k)
    count += static_cast<std::size_t>(
        (positions[origin + static_cast<std::uint32_t>(e[k])] - xi).squaredNorm() < r2);
  return count;
}
DROPLET_AVX2_END

inline int too_far_for_narrow(std::uint32_t i, std::uint32_t j) {
  const std::int64_t d = static_cast<std::int64_t>(j) - static_cast<std::int64_t>(i);
  return static_cast<int>(static_cast<std::uint64_t>(d + 32768) > 65535);
}

// Writes the lists of n particles in one parallel region, in the form Entry (std::int16_t:
// narrow, std::uint32_t: wide): each thread calls fill(its block of the lists, first, end) for
// its own run of consecutive particles, which writes their lists into the block (kept, with its
// room, from the last call) and their counts into out.offset[i + 1], and returns whether every
// entry it listed fits a narrow one; the counts are then summed into offsets. No thread copies
// its lists into one array: that copy held the lists twice over at the memory peak of a step.
// Returns whether all entries fit narrow ones (for Entry = std::int16_t: whether the lists are
// right).
template <class Entry, class Fill>
bool fill_in_blocks(std::size_t n, NeighbourLists& out, Fill&& fill) {
  out.offset.assign(n + 1, 0);
  out.row.clear();  // each row is its list
  out.narrow = std::is_same_v<Entry, std::int16_t>;
  out.compact = std::is_same_v<Entry, std::uint8_t>;
  bool fits = true;  // an and: the same whatever the thread count
#pragma omp parallel reduction(&& : fits)
  {
#pragma omp single
    {
      const auto threads = static_cast<std::size_t>(omp_get_num_threads());
      out.blocks.resize(threads);
      out.first.resize(threads + 1);
      for (std::size_t b = 0; b <= threads; ++b) out.first[b] = n * b / threads;
    }
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    // A block holds one form at a time: the room of the others goes back.
    release_others<Entry>(out.blocks[t]);
    fits = fill(entries_of(out.blocks[t], static_cast<Entry*>(nullptr)), out.first[t],
                out.first[t + 1]);
#pragma omp barrier
#pragma omp single
    for (std::size_t i = 0; i < n; ++i) out.offset[i + 1] += out.offset[i];
  }
  return fits;
}

// Entries of the list of i in the form Entry, in its block.
template <class Entry>
const Entry* raw_list(const NeighbourLists& nl, std::size_t i) {
  std::size_t b = 0;
  while (i >= nl.first[b + 1]) ++b;
  const NeighbourLists::Block& block = nl.blocks[b];
  const std::size_t at = nl.start(b, i);
  if constexpr (std::is_same_v<Entry, std::int16_t>) {
    return block.narrow.data() + at;
  } else {
    return block.wide.data() + at;
  }
}

// The grid of cells (CellGrid) as wide as the radius. (Cells half as wide scan fewer slots,
// about 10 r^3 instead of 22 r^3 for 4.2 r^3 of neighbours: 12 % faster on a 200k-particle
// drop, but 40 % slower on the 925-particle default drop, where most particles lie near the
// surface and the 25 rows around each cost more than the slots they save; docs/performance.md.)
CellGrid cell_grid(std::span<const Vec3> positions, double radius) {
  Vec3 lo = positions[0], hi = positions[0];
  for (const Vec3& x : positions) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  CellGrid g{lo, 1.0 / radius, {}};
  for (int a = 0; a < 3; ++a)
    g.dims[a] = static_cast<std::int64_t>((hi[a] - lo[a]) * g.inv_cell) + 1;
  const std::int64_t cells = g.dims[0] * g.dims[1] * g.dims[2];
  // The domain box bounds the extent; this only guards against a caller that skipped it.
  if (cells > std::int64_t{1} << 30) {
    throw std::runtime_error("neighbour grid: particles spread over too many cells (" +
                             std::to_string(cells) + "); is the domain box too large?");
  }
  return g;
}

// Counting sort by cell: stable, so each cell lists its particles by ascending index.
// cell_start gets the first sorted slot of each cell (size cells + 1), sorted the particles in
// cell order, slot each particle's sorted slot, sorted_position the positions in cell order (a
// cell's positions side by side for the scan); fill is scratch.
void sort_by_cell(const CellGrid& g, std::span<const Vec3> positions,
                  std::vector<std::uint32_t>& cell_start, std::vector<std::uint32_t>& fill,
                  std::vector<std::uint32_t>& sorted, std::vector<std::uint32_t>& slot,
                  std::vector<Vec3>& sorted_position) {
  const std::size_t n = positions.size();
  const auto cells = static_cast<std::size_t>(g.dims[0] * g.dims[1] * g.dims[2]);
  cell_start.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++cell_start[g.cell_of(positions[i]) + 1];
  for (std::size_t c = 0; c < cells; ++c) cell_start[c + 1] += cell_start[c];
  fill.assign(cell_start.begin(), cell_start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t at = fill[g.cell_of(positions[i])]++;
    sorted[at] = static_cast<std::uint32_t>(i);
    slot[i] = at;
    sorted_position[at] = positions[i];
  }
}

// Room for the lists before the first build grows it step by step (each growth would hold the
// old and the new buffer at once, the peak of a run): the slots of the cells around each
// particle, times the share of them a drop lists. Later builds start from the size of the last
// lists. Room never written costs no memory.
std::size_t expected_entries(const CellGrid& g, const std::vector<std::uint32_t>& cell_start) {
  const std::array<std::int64_t, 3>& dims = g.dims;
  std::uint64_t slots = 0;
  for (std::int64_t z = 0; z < dims[2]; ++z)
    for (std::int64_t y = 0; y < dims[1]; ++y)
      for (std::int64_t x = 0; x < dims[0]; ++x) {
        const std::size_t cell = g.row(z, y) + static_cast<std::size_t>(x);
        const std::uint32_t here = cell_start[cell + 1] - cell_start[cell];
        if (here == 0) continue;
        std::uint64_t around = 0;
        for (std::int64_t zz = std::max<std::int64_t>(z - 1, 0); zz <= std::min(z + 1, dims[2] - 1);
             ++zz)
          for (std::int64_t yy = std::max<std::int64_t>(y - 1, 0);
               yy <= std::min(y + 1, dims[1] - 1); ++yy) {
            const std::size_t row = g.row(zz, yy);
            around += cell_start[row + static_cast<std::size_t>(std::min(x + 1, dims[0] - 1)) + 1] -
                      cell_start[row + static_cast<std::size_t>(std::max<std::int64_t>(x - 1, 0))];
          }
        slots += std::uint64_t{here} * around;
      }
  // A sphere of radius 1 cell fills 0.155 of a cube of 3 cells, and a drop on the seeding
  // lattice lists 0.18 of its slots (measured).
  return static_cast<std::size_t>(static_cast<double>(slots) * 0.2);
}

// Whether every run of three cells along x (CompactSource) holds at most 256 slots, so that
// each slot of a run is one byte above its first.
bool runs_fit_compact(const CellGrid& g, const std::vector<std::uint32_t>& cell_start) {
  const std::int64_t nx = g.dims[0];
  for (std::int64_t z = 0; z < g.dims[2]; ++z)
    for (std::int64_t y = 0; y < g.dims[1]; ++y) {
      const std::size_t row = g.row(z, y);
      for (std::int64_t x = 0; x < nx; ++x) {
        const auto x0 = static_cast<std::size_t>(std::max<std::int64_t>(x - 1, 0));
        const auto x1 = static_cast<std::size_t>(std::min(x + 1, nx - 1));
        if (cell_start[row + x1 + 1] - cell_start[row + x0] > 256) return false;
      }
    }
  return true;
}

// The neighbours of one particle in a sorted grid.
struct NeighbourScan {
  const CellGrid& grid;
  std::span<const Vec3> positions;
  const std::vector<std::uint32_t>& cell_start;
  const std::vector<std::uint32_t>& sorted;
  const std::vector<Vec3>& sorted_position;
  double r2;  // m^2, the radius squared

  // Visits the neighbours of i in a fixed order: cell by cell, ascending index within a cell.
  // Appends them to buf[used..] as entries of buf's form, growing buf as needed (it is kept
  // from build to build). Returns 1 if one of them is too far from i for a narrow entry, else 0.
  // Compact entries (std::uint8_t) are slots less their run's first (CompactSource), the
  // count of each run goes into `runs`, and the return value is the cell of the first run.
  //
  // Rows of cells and end cells of a row that lie wholly beyond the radius are skipped; that
  // skips only slots the distance test would reject, so the lists are the same. The gap from
  // x_i to a face of its cell, in cell widths, is taken kGapMargin smaller than computed:
  // round-off in the cell coordinates is below 1e-9 cells (up to 2^30 cells), so a skipped
  // slot is truly farther than the radius by far more than the round-off of its distance.
  template <class Entry>
  int visit(std::size_t i, EntryBuffer<Entry>& buf, std::size_t& used,
            RunCounts* runs = nullptr) const {
    constexpr bool kCompact = std::is_same_v<Entry, std::uint8_t>;
    if constexpr (kCompact) *runs = RunCounts{};
    constexpr double kGapMargin = 1e-6;
    const std::array<std::int64_t, 3>& dims = grid.dims;
    const Vec3& xi = positions[i];
    const std::int64_t c[3] = {grid.coord(xi, 0), grid.coord(xi, 1), grid.coord(xi, 2)};
    double below[3], above[3];  // squared gaps to the lower and upper faces of i's cell
    for (int a = 0; a < 3; ++a) {
      const double u = (xi[a] - grid.lo[a]) * grid.inv_cell;
      const double gl = std::max(0.0, u - static_cast<double>(c[a]) - kGapMargin);
      const double gh = std::max(0.0, static_cast<double>(c[a] + 1) - u - kGapMargin);
      below[a] = gl * gl;
      above[a] = gh * gh;
    }
    auto gap2 = [&](int a, std::int64_t cell) {
      return cell < c[a] ? below[a] : cell > c[a] ? above[a] : 0.0;
    };
    const std::uint32_t self = static_cast<std::uint32_t>(i);
    int too_far = 0;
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
        const std::size_t row = grid.row(z, y);
        const std::size_t before = used;
        const std::uint32_t run_base =
            cell_start[row + static_cast<std::size_t>(std::max<std::int64_t>(c[0] - 1, 0))];
        too_far |= scan_run(self, row + static_cast<std::size_t>(x0),
                            row + static_cast<std::size_t>(x1), run_base, buf, used);
        if constexpr (kCompact) {
          const auto r = static_cast<std::size_t>(3 * (z - std::max<std::int64_t>(c[2] - 1, 0)) +
                                                  (y - std::max<std::int64_t>(c[1] - 1, 0)));
          runs->total[r] = runs->kept[r] = static_cast<std::uint8_t>(used - before);
        }
      }
    if constexpr (kCompact) {
      return static_cast<int>(
          grid.row(std::max<std::int64_t>(c[2] - 1, 0), std::max<std::int64_t>(c[1] - 1, 0)) +
          static_cast<std::size_t>(std::max<std::int64_t>(c[0] - 1, 0)));
    }
    return too_far;
  }

  // Lists the neighbours of `self` among the slots of the cells first..last (consecutive) into
  // buf[used..]; returns 1 if one of them is too far for a narrow entry, else 0. A compact entry
  // is its slot less run_base.
  template <class Entry>
  int scan_run(std::uint32_t self, std::size_t first, std::size_t last, std::uint32_t run_base,
               EntryBuffer<Entry>& buf, std::size_t& used) const {
    constexpr bool kCompact = std::is_same_v<Entry, std::uint8_t>;
    const std::uint32_t begin = cell_start[first];
    const std::uint32_t stop = cell_start[last + 1];
    if (buf.capacity() < used + (stop - begin)) {
      // A quarter more: while it grows the old and the new buffer are held at once, the memory
      // peak of a run, and the lists rarely grow by more than that. The room is not written,
      // so it costs no memory until it is used.
      buf.set_size(used);
      buf.reserve(std::max(buf.capacity() + buf.capacity() / 4, used + (stop - begin) + 4096));
    }
    // Whether some candidate of the run may be too far from i for a narrow entry, from the
    // first (lowest) and last (highest) index of each of its cells: only then does each slot
    // take the test.
    int run_too_far = 0;
    for (std::size_t cell = first; cell <= last && !kCompact; ++cell) {
      if (cell_start[cell] == cell_start[cell + 1]) continue;
      run_too_far |= too_far_for_narrow(self, sorted[cell_start[cell]]) |
                     too_far_for_narrow(self, sorted[cell_start[cell + 1] - 1]);
    }
    const Vec3& xi = positions[self];
    int too_far = 0;
    // Branch-free: every slot is written, the count only advances for a neighbour (about one
    // slot in six is, too many for the branch predictor).
    Entry* write = buf.data() + used;
    const auto scan = [&](auto track) {
      for (std::uint32_t s = begin; s < stop; ++s) {
        const std::uint32_t j = sorted[s];
        if constexpr (kCompact) {
          *write = static_cast<std::uint8_t>(s - run_base);
        } else {
          *write = entry_for<Entry>(self, j);
        }
        const int keep = static_cast<int>(j != self) &
                         static_cast<int>((sorted_position[s] - xi).squaredNorm() < r2);
        if constexpr (decltype(track)::value) too_far |= keep & too_far_for_narrow(self, j);
        write += keep;
      }
    };
    if (run_too_far != 0) {
      scan(std::true_type{});
    } else {
      scan(std::false_type{});
    }
    used = static_cast<std::size_t>(write - buf.data());
    return too_far;
  }
};

}  // namespace

NeighbourList NeighbourLists::compact_of(std::size_t i) const {
  thread_local std::array<std::vector<std::uint32_t>, kDecodeBuffers> buffers;
  thread_local std::size_t next = 0;
  std::vector<std::uint32_t>& out = buffers[next];
  next = (next + 1) % kDecodeBuffers;
  const std::size_t n = count(i);
  // Each run is read four entries at a time, so up to three past its end are written too (and
  // overwritten by the next run's).
  if (out.size() < n + 4) out.resize(std::max(n + 4, std::size_t{128}));
  const std::size_t b = block_of(i);
  const std::uint8_t* e = blocks[b].slots.data() + start(b, i);
  const std::array<const std::uint32_t*, CompactSource::kRuns> base =
      source.run_bases(first_cell[i]);
  const RunCounts& rc = runs[i];
  std::uint32_t* write = out.data();
  for (std::size_t r = 0; r < CompactSource::kRuns; ++r) {
    const std::uint32_t* const from = base[r];
    // The entries past the run's end are those of the next run or the row after (bytes the
    // block holds: EntryBuffer's slack), each at most 255 slots past `from` (kPad).
    for (std::size_t k = 0; k < rc.kept[r]; k += 4) {
      write[k] = from[e[k]];
      write[k + 1] = from[e[k + 1]];
      write[k + 2] = from[e[k + 2]];
      write[k + 3] = from[e[k + 3]];
    }
    write += rc.kept[r];
    e += rc.kept[r];
  }
  return NeighbourList(nullptr, out.data(), static_cast<std::uint32_t>(i), n);
}

std::vector<std::uint32_t> NeighbourLists::joined() const {
  std::vector<std::uint32_t> all;
  all.reserve(total());
  for (std::size_t i = 0; i + 1 < offset.size(); ++i) {
    for (const std::uint32_t j : of(i)) all.push_back(j);
  }
  return all;
}

void NeighbourLists::assign(std::vector<std::uint32_t> joined_offset,
                            std::vector<std::uint32_t> joined_index) {
  offset = std::move(joined_offset);
  const std::size_t n = offset.empty() ? 0 : offset.size() - 1;
  int too_far = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t e = offset[i]; e < offset[i + 1]; ++e)
      too_far |= too_far_for_narrow(static_cast<std::uint32_t>(i), joined_index[e]);
  narrow = too_far == 0;
  row.clear();
  blocks.clear();
  blocks.emplace_back();
  Block& block = blocks[0];
  if (narrow) {
    block.narrow.reserve(joined_index.size());
    for (std::size_t i = 0; i < n; ++i)
      for (std::uint32_t e = offset[i]; e < offset[i + 1]; ++e)
        block.narrow.data()[e] =
            entry_for<std::int16_t>(static_cast<std::uint32_t>(i), joined_index[e]);
    block.narrow.set_size(joined_index.size());
  } else {
    block.wide.reserve(joined_index.size());
    std::copy(joined_index.begin(), joined_index.end(), block.wide.data());
    block.wide.set_size(joined_index.size());
  }
  first = {0, n};
}

double NeighbourGrid::largest_move2(std::span<const Vec3> now) const {
  double moved2 = 0.0;  // a max: the same whatever the thread count
  const auto n = static_cast<std::int64_t>(slot_.size());
#pragma omp parallel for schedule(static) reduction(max : moved2) if (n >= kLightLoopParallelMin)
  for (std::int64_t s = 0; s < n; ++s) {
    const auto k = static_cast<std::size_t>(s);
    moved2 = std::max(moved2, (now[sorted_[k]] - sorted_position_[k]).squaredNorm());
  }
  return moved2;
}

std::vector<Vec3> NeighbourGrid::built_positions() const {
  std::vector<Vec3> x(slot_.size());
  for (std::size_t s = 0; s < slot_.size(); ++s) x[sorted_[s]] = sorted_position_[s];
  return x;
}

void NeighbourGrid::build(std::span<const Vec3> positions, double radius, NeighbourLists& out) {
  const std::size_t n = positions.size();
  sorted_.resize(n + CompactSource::kPad);
  sorted_position_.resize(n);
  slot_.resize(n);
  // The blocks keep their room from the last build: each thread writes into its own again.
  if (n == 0) {
    out.offset.assign(1, 0);
    out.blocks.clear();
    out.first = {0, 0};
    out.compact = false;
    return;
  }
  const CellGrid grid = cell_grid(positions, radius);
  sort_by_cell(grid, positions, cell_start_, fill_, sorted_, slot_, sorted_position_);
  const NeighbourScan scan{grid,    positions,        cell_start_,
                           sorted_, sorted_position_, radius * radius};

  const auto never_used = [](const NeighbourLists::Block& b) {
    return b.narrow.capacity() == 0 && b.wide.capacity() == 0 && b.slots.capacity() == 0;
  };
  const bool first_build = std::all_of(out.blocks.begin(), out.blocks.end(), never_used);
  const std::size_t expected = first_build ? expected_entries(grid, cell_start_) : 0;

  // One pass: each thread lists the neighbours of its own block of consecutive particles into
  // its own block of the lists; each list is the same whatever the thread count.
  const auto fill = [&](auto& found, std::size_t begin, std::size_t end) {
    const double share = static_cast<double>(end - begin) / static_cast<double>(n);
    found.reserve(static_cast<std::size_t>(static_cast<double>(expected) * share));
    std::size_t used = 0;
    int too_far = 0;
    for (std::size_t i = begin; i < end; ++i) {
      const std::size_t before = used;
      if constexpr (std::is_same_v<std::remove_cvref_t<decltype(found)>,
                                   EntryBuffer<std::uint8_t>>) {
        out.first_cell[i] = scan.visit(i, found, used, &out.runs[i]);
      } else {
        too_far |= scan.visit(i, found, used);
      }
      out.offset[i + 1] = static_cast<std::uint32_t>(used - before);
    }
    found.set_size(used);  // keeps its room for the next build
    return too_far == 0;
  };
  if (compact_ && runs_fit_compact(grid, cell_start_)) {
    out.runs.resize(n);  // each written by its particle's visit
    out.first_cell.resize(n);
    const auto row_cells = static_cast<std::size_t>(grid.dims[0]);
    const std::size_t plane_cells = row_cells * static_cast<std::size_t>(grid.dims[1]);
    out.source = {cell_start_.data(), sorted_.data(), row_cells, plane_cells,
                  plane_cells * static_cast<std::size_t>(grid.dims[2])};
    fill_in_blocks<std::uint8_t>(n, out, fill);
    return;
  }
  out.runs = {};
  out.first_cell = {};
  // In the form of the last build's lists; narrow lists that do not fit are made again wide, and
  // wide lists that would fit make the next build try narrow ones. The form changes no entry.
  if (!wide_last_) {
    if (fill_in_blocks<std::int16_t>(n, out, fill)) return;
    wide_last_ = true;
  }
  wide_last_ = !fill_in_blocks<std::uint32_t>(n, out, fill);
}

void filter_neighbours(const NeighbourLists& wide, std::span<const Vec3> positions, double radius,
                       NeighbourLists& out) {
  const double r2 = radius * radius;
  const auto filter = [&]<class Entry>(EntryBuffer<Entry>& kept, std::size_t begin,
                                       std::size_t end) {
    // Never more than the wide lists of the block hold (room not written costs no memory).
    kept.reserve(end > begin ? wide.offset[end] - wide.offset[begin] : 0);
    Entry* write = kept.data();
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 xi = positions[i];
      const Entry* const before = write;
      const Entry* const from = raw_list<Entry>(wide, i);
      const std::size_t count = wide.count(i);
      const auto self = static_cast<std::uint32_t>(i);
      // Branch-free, as in the build: most pairs are kept, but which ones is not predictable.
      for (std::size_t k = 0; k < count; ++k) {
        const Entry e = from[k];
        *write = e;
        std::uint32_t j = 0;
        if constexpr (std::is_same_v<Entry, std::int16_t>) {
          j = self + static_cast<std::uint32_t>(std::int32_t{e});
        } else {
          j = e;
        }
        write += static_cast<int>((positions[j] - xi).squaredNorm() < r2);
      }
      out.offset[i + 1] = static_cast<std::uint32_t>(write - before);
    }
    kept.set_size(static_cast<std::size_t>(write - kept.data()));  // keeps its room
    return true;
  };
  if (wide.compact) throw std::logic_error("filter_neighbours: compact lists are cut in place");
  // A subset of lists keeps their form.
  if (wide.narrow) {
    fill_in_blocks<std::int16_t>(positions.size(), out, filter);
  } else {
    fill_in_blocks<std::uint32_t>(positions.size(), out, filter);
  }
}

void NeighbourGrid::cut(std::span<const Vec3> positions, double radius,
                        NeighbourLists& lists) const {
  const std::size_t n = positions.size();
  if (lists.offset.size() != n + 1 || slot_.size() != n) {
    throw std::logic_error("NeighbourGrid::cut: lists of another build");
  }
  // Fresh from the build, each row is its list; from then on the rows stay as built and the
  // lists' offsets hold the pairs kept.
  if (lists.row.empty()) lists.row = lists.offset;
  // The offsets as counts (count(i) in offset[i + 1]) while each particle's is replaced; summed
  // again after.
  for (std::size_t i = n; i > 0; --i) lists.offset[i] -= lists.offset[i - 1];
  const double r2 = radius * radius;
  const bool avx2 = pair_code() == PairCode::avx2;
  const auto cut_all = [&]<class Entry>(Entry* const* block_data) {
#pragma omp parallel
    {
      std::vector<Entry> merged, dropped;  // a row being put back in order: reused
      std::size_t b = 0;
      const auto ni = static_cast<std::int64_t>(n);
#pragma omp for schedule(static)
      for (std::int64_t ii = 0; ii < ni; ++ii) {
        const auto i = static_cast<std::size_t>(ii);
        if (i < lists.first[b]) b = 0;
        while (i >= lists.first[b + 1]) ++b;
        Entry* const e = block_data[b] + lists.start(b, i);
        const std::size_t size = lists.row[i + 1] - lists.row[i];
        const std::size_t before = lists.offset[i + 1];
        const Vec3 xi = positions[i];
        const auto self = static_cast<std::uint32_t>(i);
        const auto index = [&](Entry v) {
          if constexpr (std::is_same_v<Entry, std::int16_t>) {
            return self + static_cast<std::uint32_t>(std::int32_t{v});
          } else {
            return v;
          }
        };
        const auto within = [&](std::size_t k) {
          return static_cast<std::size_t>((positions[index(e[k])] - xi).squaredNorm() < r2);
        };
        if (dropped.size() < size) dropped.resize(size);
        std::size_t kept = 0, cut_off = 0;
        if (before == size) {
          // Fresh from the build: one run, in order. Branch-free, as the build: most pairs are
          // kept, but which ones is not predictable. Kept ones move down in place.
          for (std::size_t k = 0; k < size; ++k) {
            const Entry v = e[k];
            const std::size_t in = within(k);
            e[kept] = v;
            dropped[cut_off] = v;
            kept += in;
            cut_off += 1 - in;
          }
        } else {
          // Counted only (no stores): most rows keep the same pairs from step to step.
          // Pairs within the radius before and after `before`.
          const std::uint32_t origin = std::is_same_v<Entry, std::int16_t> ? self : 0;
          const auto count = avx2 ? count_within_avx2<Entry> : count_within<Entry>;
          const std::size_t front = count(e, 0, before, origin, positions, xi, r2);
          const std::size_t back = count(e, before, size, origin, positions, xi, r2);
          if (front == before && back == 0) continue;  // the same pairs: the row is right
          // The two runs, each in the build's order (ascending slot), merged back into it
          // while each entry goes to the kept or the cut off.
          if (merged.size() < size) merged.resize(size);
          std::size_t a = 0, c = before;
          while (a < before || c < size) {
            const bool first_run =
                c == size || (a < before && slot_[index(e[a])] < slot_[index(e[c])]);
            const std::size_t k = first_run ? a++ : c++;
            const Entry v = e[k];
            const std::size_t in = within(k);
            merged[kept] = v;
            dropped[cut_off] = v;
            kept += in;
            cut_off += 1 - in;
          }
          std::copy(merged.begin(), merged.begin() + static_cast<std::ptrdiff_t>(kept), e);
        }
        std::copy(dropped.begin(), dropped.begin() + static_cast<std::ptrdiff_t>(cut_off),
                  e + kept);
        lists.offset[i + 1] = static_cast<std::uint32_t>(kept);
      }
    }
  };
  if (lists.compact) {
    cut_compact(positions, r2, lists);
    for (std::size_t i = 0; i < n; ++i) lists.offset[i + 1] += lists.offset[i];
    return;
  }
  std::vector<std::int16_t*> narrow_data;
  std::vector<std::uint32_t*> wide_data;
  for (NeighbourLists::Block& block : lists.blocks) {
    narrow_data.push_back(block.narrow.data());
    wide_data.push_back(block.wide.data());
  }
  if (lists.narrow) {
    cut_all(narrow_data.data());
  } else {
    cut_all(wide_data.data());
  }
  for (std::size_t i = 0; i < n; ++i) lists.offset[i + 1] += lists.offset[i];
}

// NeighbourGrid::cut for compact lists, lists.offset[i + 1] holding count(i) (and given back so):
// as for the other forms, but the two runs merged are those of each of the 9 runs of slots in
// turn, their order the order of the one-byte entries.
void NeighbourGrid::cut_compact(std::span<const Vec3> positions, double r2,
                                NeighbourLists& lists) const {
  const std::size_t n = positions.size();
  constexpr std::size_t kRuns = CompactSource::kRuns;
#pragma omp parallel
  {
    std::vector<std::uint8_t> merged, dropped;  // a row being put back in order: reused
    std::size_t b = 0;
    const auto ni = static_cast<std::int64_t>(n);
#pragma omp for schedule(static)
    for (std::int64_t ii = 0; ii < ni; ++ii) {
      const auto i = static_cast<std::size_t>(ii);
      if (i < lists.first[b]) b = 0;
      while (i >= lists.first[b + 1]) ++b;
      std::uint8_t* const e = lists.blocks[b].slots.data() + lists.start(b, i);
      const std::size_t size = lists.row[i + 1] - lists.row[i];
      const std::size_t before = lists.offset[i + 1];
      RunCounts& rc = lists.runs[i];
      const std::array<const std::uint32_t*, kRuns> base =
          lists.source.run_bases(lists.first_cell[i]);
      const Vec3 xi = positions[i];
      const auto within = [&](std::size_t r, std::uint8_t v) {
        return static_cast<std::size_t>((positions[base[r][v]] - xi).squaredNorm() < r2);
      };
      // Counted only (no stores): most rows keep the same pairs from step to step.
      std::size_t front = 0, back = 0;  // pairs within the radius in the list and after it
      std::size_t k = 0;
      for (std::size_t r = 0; r < kRuns; ++r)
        for (std::size_t q = 0; q < rc.kept[r]; ++q, ++k) front += within(r, e[k]);
      for (std::size_t r = 0; r < kRuns; ++r)
        for (std::size_t q = rc.kept[r]; q < rc.total[r]; ++q, ++k) back += within(r, e[k]);
      if (front == before && back == 0) continue;  // the same pairs: the row is right
      if (merged.size() < size) merged.resize(size), dropped.resize(size);
      std::size_t kept = 0, cut_off = 0;
      std::size_t a = 0, c = before;  // the run's entries in the list and after it
      for (std::size_t r = 0; r < kRuns; ++r) {
        const std::size_t a_end = a + rc.kept[r], c_end = c + (rc.total[r] - rc.kept[r]);
        const std::size_t kept_before = kept;
        while (a < a_end || c < c_end) {
          const bool first_run = c == c_end || (a < a_end && e[a] < e[c]);
          const std::uint8_t v = e[first_run ? a++ : c++];
          const std::size_t in = within(r, v);
          merged[kept] = v;
          dropped[cut_off] = v;
          kept += in;
          cut_off += 1 - in;
        }
        rc.kept[r] = static_cast<std::uint8_t>(kept - kept_before);
      }
      std::copy(merged.begin(), merged.begin() + static_cast<std::ptrdiff_t>(kept), e);
      std::copy(dropped.begin(), dropped.begin() + static_cast<std::ptrdiff_t>(cut_off), e + kept);
      lists.offset[i + 1] = static_cast<std::uint32_t>(kept);
    }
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
