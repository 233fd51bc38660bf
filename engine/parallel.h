// How the loops over particles and pairs are split: among the threads, and into blocks of
// neighbours for the vectorised pair sums.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace droplet {

// Loops doing a few nanoseconds of work per particle (kicks, flags, checks) run on one thread
// below this many particles: starting the other threads costs microseconds, tens of them when
// idle threads sleep (OMP_WAIT_POLICY=PASSIVE), more than such a loop over a small drop takes
// (docs/performance.md). The pair loops always run in parallel. Either way the result is the
// same bits.
inline constexpr std::int64_t kLightLoopParallelMin = 16384;

// Neighbours per block of a vectorised pair sum: a particle's neighbours' fields are gathered
// into stack arrays this long, then summed two or more pairs per instruction.
inline constexpr std::size_t kPairBlock = 64;

// A pass's scratch of n doubles (at least), returned as its first: what it held before is not
// kept (each pass writes what it reads), so that growing it never holds the old buffer and the
// new one at once (the memory peak of a step).
inline double* fresh_scratch(std::vector<double>& scratch, std::size_t n) {
  if (scratch.size() < n) {
    std::vector<double>().swap(scratch);
    scratch.resize(n);
  }
  return scratch.data();
}

}  // namespace droplet
