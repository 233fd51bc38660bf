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

// Neighbour lists in compressed rows: the neighbours of i are
// index[offset[i]] .. index[offset[i + 1] - 1]; i itself is never listed.
struct NeighbourLists {
  std::vector<std::uint32_t> offset;  // size n + 1
  std::vector<std::uint32_t> index;

  std::span<const std::uint32_t> of(std::size_t i) const {
    return {index.data() + offset[i], index.data() + offset[i + 1]};
  }
  std::size_t count(std::size_t i) const { return offset[i + 1] - offset[i]; }
};

class NeighbourGrid {
 public:
  // Finds, for every position, all other positions closer than `radius` (m, strictly less).
  void build(std::span<const Vec3> positions, double radius, NeighbourLists& out);

 private:
  std::vector<std::uint32_t> cell_of_;      // cell index of each particle
  std::vector<std::uint32_t> cell_start_;   // first sorted slot of each cell, size cells + 1
  std::vector<std::uint32_t> sorted_;       // particle indices sorted by cell
  std::vector<double> sorted_x_, sorted_y_, sorted_z_;  // their positions, in the same order
  std::vector<std::uint32_t> fill_;          // next free slot of each cell while sorting
  std::vector<std::vector<std::uint32_t>> thread_found_;  // per thread > 0, its block's lists
  std::vector<std::size_t> thread_used_;     // how much of each thread_found_ holds them
};

// The same answer by checking every pair: the reference the grid is tested against.
void brute_force_neighbours(std::span<const Vec3> positions, double radius, NeighbourLists& out);

}  // namespace droplet
