// libFuzzer harness: the frame and series readers of `droplet measure` (io/frame_io.cpp).
// Input: the text of a frame_NNNNN.vtp, or, after a first byte 'P', of a droplet.pvd.
// Bad input must end in a FrameError; any other exception (std::bad_alloc from a count the file
// cannot hold included), a crash, undefined behaviour or a hang is a finding. A frame that reads
// has every field of every particle (Particles::size() in each array).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "io/frame_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    if (!text.empty() && text[0] == 'P') {
      droplet::parse_series_pvd(text.substr(1), "fuzz.pvd");
      return 0;
    }
    const droplet::Particles p = droplet::parse_frame(text, "fuzz.vtp");
    const std::size_t n = p.size();
    if (p.velocity.size() != n || p.temperature.size() != n || p.id.size() != n ||
        p.near_surface.size() != n)
      std::abort();
  } catch (const droplet::FrameError&) {
  }
  return 0;
}
