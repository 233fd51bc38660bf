// libFuzzer harness: the scene reader with `--set` overrides (scenes/scene.cpp).
// Input: YAML text, then optionally \x01 and overrides separated by \x01 ("key=value" each).
// Bad input must end in a SceneError; any other exception, a crash, a leak, undefined behaviour
// or a hang is a finding. A scene that reads must write (to_yaml) a text that reads back to the
// same text (the scene.yaml of every run is read again by droplet run, measure and resume).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "scenes/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t split = input.find('\x01');
  const std::string yaml = input.substr(0, split);
  std::vector<std::string> sets;
  for (std::size_t at = split; at != std::string::npos && at < input.size();) {
    const std::size_t next = input.find('\x01', at + 1);
    sets.push_back(
        input.substr(at + 1, next == std::string::npos ? std::string::npos : next - at - 1));
    at = next;
  }
  using namespace droplet::scenes;
  std::string written;
  try {
    const Scene scene = parse_scene(yaml, "fuzz.yaml", parse_overrides(sets));
    written = to_yaml(scene);
  } catch (const SceneError&) {
    return 0;
  }
  // What droplet wrote, it reads back, to the same text.
  try {
    if (to_yaml(parse_scene(written, "fuzz.yaml")) != written) std::abort();
  } catch (const SceneError&) {
    std::abort();
  }
  return 0;
}
