// When a loop over the particles is worth splitting among the threads.
#pragma once

#include <cstdint>

namespace droplet {

// Loops doing a few nanoseconds of work per particle (kicks, flags, checks) run on one thread
// below this many particles: starting the other threads costs microseconds, tens of them when
// idle threads sleep (OMP_WAIT_POLICY=PASSIVE), more than such a loop over a small drop takes
// (docs/performance.md). The pair loops always run in parallel. Either way the result is the
// same bits.
inline constexpr std::int64_t kLightLoopParallelMin = 16384;

}  // namespace droplet
