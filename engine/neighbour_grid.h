// Fixed-radius neighbour search on a uniform grid of cells as wide as the search radius.
// Particles are counting-sorted by cell, then each particle scans the 27 cells around it
// (skipping rows and end cells that lie wholly beyond the radius) without a branch per slot;
// neighbour lists come out in a fixed order (cell by cell, ascending index within a cell), so the
// sums taken over them do not depend on the thread count.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <iterator>
#include <memory>
#include <span>
#include <vector>

#include "engine/model.h"

namespace droplet {

// An array of list entries that grows without writing its room: the room a block keeps for
// longer lists is not resident until a build writes into it, so it costs no memory (a
// std::vector writes zeros into all of it). Moves, never copies.
template <class T>
class EntryBuffer {
 public:
  // Entries allocated past the capacity, never written: a branch-free read of a few entries
  // past the last stays within the allocation (NeighbourLists::compact_of).
  static constexpr std::size_t kSlack = 16;
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  // Room for at least `want` entries, the first size() kept.
  void reserve(std::size_t want) {
    if (want <= capacity_) return;
    std::unique_ptr<T[]> grown = std::make_unique_for_overwrite<T[]>(want + kSlack);
    for (std::size_t k = 0; k < size_; ++k) grown[k] = data_[k];
    data_ = std::move(grown);
    capacity_ = want;
  }
  void set_size(std::size_t n) { size_ = n; }  // n <= capacity()
  void release() {
    data_.reset();
    size_ = capacity_ = 0;
  }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

// The neighbours of one particle i, as NeighbourLists stores them: each j as j - i in 16 bits
// when every entry of the lists fits (narrow), else as j in 32 bits.
class NeighbourList {
 public:
  // How many entries copy_indices takes at a time in the pair passes (whole groups of 4).
  static constexpr std::size_t kChunk = 64;

  NeighbourList(const std::int16_t* narrow, const std::uint32_t* wide, std::uint32_t i,
                std::size_t size)
      : narrow_(narrow), wide_(wide), base_(i), size_(size) {}

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  std::uint32_t operator[](std::size_t k) const { return entry(narrow_, wide_, base_, k); }
  // f(entries, origin) with the entries as stored, so that a loop over them tests the form once,
  // not per entry: j = origin + static_cast<std::uint32_t>(entries[k]) (unsigned, so a narrow
  // entry's negative j - i wraps to j), with entries a const std::int16_t* and origin i, or a
  // const std::uint32_t* and origin 0.
  template <class F>
  decltype(auto) with_entries(F&& f) const {
    return wide_ != nullptr ? f(wide_, std::uint32_t{0}) : f(narrow_, base_);
  }
  // The same by hand, for code built for another instruction set (which with_entries cannot
  // inline): the narrow entries (null when wide) with origin i, else the wide ones with origin 0.
  const std::int16_t* narrow_entries() const { return narrow_; }
  const std::uint32_t* wide_entries() const { return wide_; }
  std::uint32_t origin() const { return wide_ != nullptr ? 0 : base_; }
  // f(j) for each neighbour j in order.
  template <class F>
  void for_each(F&& f) const {
    with_entries([&](const auto* entries, std::uint32_t origin) {
      for (std::size_t k = 0; k < size_; ++k) f(origin + static_cast<std::uint32_t>(entries[k]));
    });
  }
  // Entries s .. s + count - 1 as indices j into out: the pair passes take them a chunk at a
  // time, with the form's branch outside the loop (which then vectorises).
  void copy_indices(std::size_t s, std::size_t count, std::uint32_t* out) const {
    if (wide_ != nullptr) {
      for (std::size_t k = 0; k < count; ++k) out[k] = wide_[s + k];
    } else {
      for (std::size_t k = 0; k < count; ++k)
        out[k] = base_ + static_cast<std::uint32_t>(std::int32_t{narrow_[s + k]});
    }
  }
  // Entry k of a list (unsigned arithmetic: i + (j - i) wraps to j).
  static std::uint32_t entry(const std::int16_t* narrow, const std::uint32_t* wide, std::uint32_t i,
                             std::size_t k) {
    return wide != nullptr ? wide[k] : i + static_cast<std::uint32_t>(std::int32_t{narrow[k]});
  }

  // Holds the view's pointers by value: valid while the lists are, not only the view.
  class iterator {
   public:
    using iterator_category = std::input_iterator_tag;
    using value_type = std::uint32_t;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = std::uint32_t;
    iterator() = default;
    iterator(const std::int16_t* narrow, const std::uint32_t* wide, std::uint32_t base,
             std::size_t k)
        : narrow_(narrow), wide_(wide), base_(base), k_(k) {}
    std::uint32_t operator*() const { return entry(narrow_, wide_, base_, k_); }
    iterator& operator++() {
      ++k_;
      return *this;
    }
    iterator operator++(int) {
      iterator before = *this;
      ++k_;
      return before;
    }
    bool operator==(const iterator& other) const { return k_ == other.k_; }

   private:
    const std::int16_t* narrow_ = nullptr;
    const std::uint32_t* wide_ = nullptr;
    std::uint32_t base_ = 0;
    std::size_t k_ = 0;
  };
  iterator begin() const { return {narrow_, wide_, base_, 0}; }
  iterator end() const { return {narrow_, wide_, base_, size_}; }

 private:
  const std::int16_t* narrow_;
  const std::uint32_t* wide_;
  std::uint32_t base_;
  std::size_t size_;
};

// The cells of one grid build, as wide as the radius, over the particles' bounding box.
struct CellGrid {
  Vec3 lo = Vec3::Zero();
  double inv_cell = 0.0;
  std::array<std::int64_t, 3> dims{};

  std::int64_t coord(const Vec3& x, int a) const {
    return std::min<std::int64_t>(static_cast<std::int64_t>((x[a] - lo[a]) * inv_cell),
                                  dims[a] - 1);
  }
  // Computed twice, to count and to place, rather than kept: 4 bytes a particle less at the
  // memory peak.
  std::uint32_t cell_of(const Vec3& x) const {
    return static_cast<std::uint32_t>((coord(x, 2) * dims[1] + coord(x, 1)) * dims[0] +
                                      coord(x, 0));
  }
  // The first cell of row (y, z).
  std::size_t row(std::int64_t z, std::int64_t y) const {
    return static_cast<std::size_t>((z * dims[1] + y) * dims[0]);
  }
};

// Compact lists (NeighbourGrid::compact_lists) list the neighbours of i by their sorted slot in
// the grid of the build, in 9 runs: one for each row of cells (z, y) around i's cell, from
// z0 = max(z - 1, 0) and y0 = max(y - 1, 0) on (run 3 (z' - z0) + (y' - y0)), each the slots of
// the three cells x0 = max(x - 1, 0) .. x + 1 of that row. A run spans at most 256 slots, so an
// entry is one byte: the slot less the run's first. What reading them needs from the grid that
// built them.
struct CompactSource {
  static constexpr int kRuns = 9;
  // Slots the grid's particle array holds past the last: a run read a few entries past its end
  // (a branch-free decode) reads at most 255 slots past its first.
  static constexpr std::size_t kPad = 256;
  const std::uint32_t* cell_start = nullptr;  // first sorted slot of each cell
  const std::uint32_t* sorted = nullptr;      // particle of each sorted slot, then kPad more
  std::size_t row_cells = 0, plane_cells = 0, cells = 0;
  // The particles of the first slot of each run of a particle whose first run starts at cell
  // `first_cell` (cell (x0, y0, z0) above); a run off the grid (which lists none) gets a valid
  // pointer into the grid all the same.
  std::array<const std::uint32_t*, kRuns> run_bases(std::uint32_t first_cell) const {
    std::array<const std::uint32_t*, kRuns> base;
    for (std::size_t dz = 0; dz < 3; ++dz)
      for (std::size_t dy = 0; dy < 3; ++dy)
        base[3 * dz + dy] =
            sorted + cell_start[std::min(first_cell + dz * plane_cells + dy * row_cells, cells)];
    return base;
  }
};
// Entries of each run of i: all of them, and those of the list (the pairs kept by the last cut).
struct RunCounts {
  std::uint8_t total[CompactSource::kRuns];
  std::uint8_t kept[CompactSource::kRuns];
};

// Neighbour lists in compressed rows: offset[i] .. offset[i + 1] is where the list of i lies in
// the lists of all particles taken in order; i itself is never listed. They are stored in blocks
// of consecutive particles, one per thread of the build (block b holds the lists of particles
// first[b] .. first[b + 1] - 1), so that no thread has to copy its lists into one array: that
// copy held the lists twice over at the memory peak of a step.
//
// The entries are j - i in 16 bits (narrow) when every pair of the lists has |j - i| < 2^15,
// else j in 32 bits: half the bytes of the largest arrays of a step, and of what the pair passes
// stream from memory. A drop seeded in lattice order lists neighbours a few planes of sites away
// (about 25,000 indices at 10^6 particles), so only much larger or much mixed drops are wide.
// Which form a build takes depends on the lists alone, never on the thread count.
struct NeighbourLists {
  struct Block {
    EntryBuffer<std::int16_t> narrow;  // used when NeighbourLists::narrow
    EntryBuffer<std::uint32_t> wide;   // used when neither narrow nor compact
    EntryBuffer<std::uint8_t> slots;   // used when NeighbourLists::compact
  };
  std::vector<std::uint32_t> offset;  // size n + 1
  std::vector<Block> blocks;
  std::vector<std::size_t> first;  // size blocks + 1
  bool narrow = true;
  // Rows longer than the lists, when the lists were cut in place (NeighbourGrid::cut): the row
  // of i holds row[i + 1] - row[i] entries at row[i] - row[first[b]] of its block, its list the
  // first count(i) of them, the pairs cut off after them. Empty: each row is its list.
  std::vector<std::uint32_t> row;
  // Compact form (NeighbourGrid::compact_lists): each entry is a slot in one of the 9 runs of
  // CompactSource, one byte, half the bytes of a narrow entry. A row holds its list (the kept
  // entries of run 0, then of run 1, ...) and after it the pairs cut off (in the same run
  // order); within a run, ascending slot, so that the list is the narrow form's entry for entry.
  // The view of() gives is then of indices decoded into a buffer of the calling thread, one of
  // kDecodeBuffers used in turn: valid until that many more of() calls of the thread. Valid
  // while the grid that built them keeps that build.
  bool compact = false;
  CompactSource source;
  std::vector<RunCounts> runs;            // per particle, compact form only
  std::vector<std::uint32_t> first_cell;  // per particle: the cell its first run starts at
  static constexpr std::size_t kDecodeBuffers = 4;

  // Where the entries of i start in block b (i's block).
  std::size_t start(std::size_t b, std::size_t i) const {
    const std::vector<std::uint32_t>& rows = row.empty() ? offset : row;
    return rows[i] - rows[first[b]];
  }
  NeighbourList of(std::size_t i) const {
    if (compact) return compact_of(i);
    std::size_t b = 0;
    while (i >= first[b + 1]) ++b;
    const std::size_t at = start(b, i);
    const auto self = static_cast<std::uint32_t>(i);
    return narrow ? NeighbourList(blocks[b].narrow.data() + at, nullptr, self, count(i))
                  : NeighbourList(nullptr, blocks[b].wide.data() + at, self, count(i));
  }
  std::size_t count(std::size_t i) const { return offset[i + 1] - offset[i]; }
  std::size_t total() const { return offset.empty() ? 0 : offset.back(); }

  // of(i) for the compact form.
  NeighbourList compact_of(std::size_t i) const;
  // The block of particle i.
  std::size_t block_of(std::size_t i) const {
    std::size_t b = 0;
    while (i >= first[b + 1]) ++b;
    return b;
  }

  // All lists in one array of indices j, in particle order (for tests and tools).
  std::vector<std::uint32_t> joined() const;
  // Sets the lists from one joined array of indices j (one block; narrow if they fit).
  void assign(std::vector<std::uint32_t> joined_offset, std::vector<std::uint32_t> joined_index);
};

class NeighbourGrid {
 public:
  // Finds, for every position, all other positions closer than `radius` (m, strictly less).
  void build(std::span<const Vec3> positions, double radius, NeighbourLists& out);

  // The largest squared distance (m^2) from a particle's position at the last build to its
  // position in `now` (the same particles, as many); 0 before any build. A max: the same bits
  // whatever the order.
  double largest_move2(std::span<const Vec3> now) const;
  // The positions of the last build, in particle order (a checkpoint keeps them).
  std::vector<Vec3> built_positions() const;
  std::size_t built_count() const { return slot_.size(); }
  // Whether build lists neighbours in the compact form (NeighbourLists::compact) when every run
  // of three cells holds at most 256 particles (else in the narrow or wide form, the same lists).
  // The lists then read this grid's arrays: valid until its next build. Off by default.
  void compact_lists(bool on) { compact_ = on; }

  // Verlet lists cut in place: `lists`, this grid's last build (with a larger radius) or cut
  // before, become the pairs now closer than `radius` (m, strictly less), each list in the order
  // of the build, as filter_neighbours would give them. What is cut off stays in each row after
  // the list (NeighbourLists::row), so that the next cut can take it back: no second set of
  // lists is stored. A row whose pairs within the radius are still its first count(i) is left
  // as it is; another is put back into the build's order first (ascending sorted slot), then
  // split.
  void cut(std::span<const Vec3> positions, double radius, NeighbourLists& lists) const;

 private:
  // cut for compact lists (r2: the radius squared).
  void cut_compact(std::span<const Vec3> positions, double r2, NeighbourLists& lists) const;

  std::vector<std::uint32_t> cell_start_;  // first sorted slot of each cell, size cells + 1
  std::vector<std::uint32_t> sorted_;  // particle indices sorted by cell, then CompactSource::kPad
  std::vector<Vec3> sorted_position_;  // their positions at the build, in the same order
  std::vector<std::uint32_t> fill_;    // next free slot of each cell while sorting
  std::vector<std::uint32_t> slot_;    // each particle's sorted slot (the lists' order)
  bool wide_last_ = false;             // the last build's lists did not fit narrow entries
  bool compact_ = false;               // compact_lists
};

// The pairs of `wide` closer than `radius` (m, strictly less), each list in the order of
// `wide`'s and in its form (narrow or not): Verlet lists, built with a larger radius, cut down to
// the one a step needs (FluidParams::neighbour_skin). `positions` are the current ones.
void filter_neighbours(const NeighbourLists& wide, std::span<const Vec3> positions, double radius,
                       NeighbourLists& out);

// The same answer by checking every pair: the reference the grid is tested against.
void brute_force_neighbours(std::span<const Vec3> positions, double radius, NeighbourLists& out);

}  // namespace droplet
