// Reading back what a run wrote (cli/output.cpp): the particle frames frames/frame_NNNNN.vtp and
// the series droplet.pvd, plus the number formatting every text file of the output folder uses.
//
// The parser reads our own files only: the VTK XML PolyData layout write_particles_vtp writes
// (one Piece, ascii DataArrays, attributes in double quotes), not VTK XML in general. Numbers are
// read with std::from_chars, so a frame read back gives the doubles that were written, bit for bit.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/particles.h"

namespace droplet {

// A missing, unreadable or malformed output file; what() begins with the file's path.
struct FrameError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Shortest text that reads back to the same double (std::to_chars): exact and deterministic.
std::string format_number(double value);
// As format_number(), but an undefined value is `nan` whatever its sign bit.
std::string format_number_or_nan(double value);

// What a frame holds for wall_distance where no surface is within reach (+infinity in memory),
// so that every value in a frame is a finite number: ParaView's colour map of wall_distance gets
// a usable range, and a reader that takes only finite numbers reads it. A real wall distance is
// never negative (the contact keeps every particle at least dx/2 from a surface), so -1 is
// unambiguous; read_frame maps it back to +infinity.
constexpr double kFarFromWalls = -1.0;

// The particles of one frame. Filled from the file: position, velocity, density, pressure,
// temperature, neighbour_count, wall_neighbours, wall_distance (kFarFromWalls back to +inf),
// wall_normal, wall_surface, in_contact, tension, drop_label, id; every other field as
// Particles::add leaves it (acceleration 0, a probe cache to be looked up afresh), mass 0 (a
// frame does not hold it), and next_id one past the largest id. Throws FrameError "<path>: ..."
// naming what is missing or wrong. A FIFO, device or a file over 16 GiB is refused without
// reading it.
Particles read_frame(const std::filesystem::path& path);
// The same from the file's text; `path` only names it in messages (fuzz/fuzz_frame.cpp).
Particles parse_frame(std::string_view text, const std::filesystem::path& path);

struct SeriesFrame {
  double time = 0.0;  // s, the DataSet's timestep
  std::string file;   // as written in the .pvd: relative to its folder, e.g. frames/frame_00000.vtp
};

// The particle frames (part 0) of a droplet.pvd, in file order; the surfaces (part 1) are left
// out. Throws FrameError "<path>: ..." for a missing file or a malformed DataSet.
std::vector<SeriesFrame> read_series_pvd(const std::filesystem::path& path);
std::vector<SeriesFrame> parse_series_pvd(std::string_view text, const std::filesystem::path& path);

}  // namespace droplet
