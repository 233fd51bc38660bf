// Fixed-radius neighbour search on a uniform grid of cells as wide as the search radius.
// Particles are counting-sorted by cell, then each particle scans the 27 cells around it
// (skipping rows and end cells that lie wholly beyond the radius) without a branch per slot;
// neighbour lists come out in a fixed order (cell by cell, ascending index within a cell), so the
// sums taken over them do not depend on the thread count.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/model.h"

namespace droplet {

// Neighbour lists in compressed rows: offset[i] .. offset[i + 1] is where the list of i lies in
// the lists of all particles taken in order; i itself is never listed. They are stored in blocks
// of consecutive particles, one per thread of the build (block b holds the lists of particles
// first[b] .. first[b + 1] - 1), so that no thread has to copy its lists into one array: that
// copy held the lists twice over at the memory peak of a step.
struct NeighbourLists {
  std::vector<std::uint32_t> offset;  // size n + 1
  std::vector<std::vector<std::uint32_t>> blocks;
  std::vector<std::size_t> first;  // size blocks + 1

  std::span<const std::uint32_t> of(std::size_t i) const {
    std::size_t b = 0;
    while (i >= first[b + 1]) ++b;
    const std::uint32_t* list = blocks[b].data() + (offset[i] - offset[first[b]]);
    return {list, list + count(i)};
  }
  std::size_t count(std::size_t i) const { return offset[i + 1] - offset[i]; }
  std::size_t total() const { return offset.empty() ? 0 : offset.back(); }

  // All lists in one array, in particle order (for tests and tools).
  std::vector<std::uint32_t> joined() const;
  // Sets the lists from one joined array (one block).
  void assign(std::vector<std::uint32_t> joined_offset, std::vector<std::uint32_t> joined_index);
};

class NeighbourGrid {
 public:
  // Finds, for every position, all other positions closer than `radius` (m, strictly less).
  void build(std::span<const Vec3> positions, double radius, NeighbourLists& out);

 private:
  std::vector<std::uint32_t> cell_of_;     // cell index of each particle
  std::vector<std::uint32_t> cell_start_;  // first sorted slot of each cell, size cells + 1
  std::vector<std::uint32_t> sorted_;      // particle indices sorted by cell
  std::vector<Vec3> sorted_position_;      // their positions, in the same order
  std::vector<std::uint32_t> fill_;        // next free slot of each cell while sorting
};

// The pairs of `wide` closer than `radius` (m, strictly less), each list in the order of
// `wide`'s: Verlet lists, built with a larger radius, cut down to the one a step needs
// (FluidParams::neighbour_skin). `positions` are the current ones.
void filter_neighbours(const NeighbourLists& wide, std::span<const Vec3> positions, double radius,
                       NeighbourLists& out);

// The same answer by checking every pair: the reference the grid is tested against.
void brute_force_neighbours(std::span<const Vec3> positions, double radius, NeighbourLists& out);

}  // namespace droplet
