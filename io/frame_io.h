// Reading back what a run wrote (io/output.cpp): the particle frames frames/frame_NNNNN.vtp and
// the series droplet.pvd, plus the number formatting every text file of the output folder uses,
// and the arrays a frame holds (for_each_frame_field, from engine/particles.h's for_each_field).
//
// The parser reads our own files only: the VTK XML PolyData layout write_particles_vtp writes
// (one Piece, attributes in double quotes), not VTK XML in general. It reads both forms: ascii
// DataArrays (numbers read with std::from_chars, so the doubles that were written, bit for bit)
// and binary ones, appended raw and compressed by zlib as VTK's vtkZLibDataCompressor does
// (header_type UInt64 or UInt32, little-endian), in Float32 or Float64.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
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

// How an element of a frame array is stored: its scalar type, VTK type name and components.
template <class T>
struct FrameValue;
template <>
struct FrameValue<double> {
  using Scalar = double;
  static constexpr int components = 1;
  static constexpr const char* vtk_type = "Float64";  // Float32 in single-precision binary frames
};
template <>
struct FrameValue<Vec3> {
  using Scalar = double;
  static constexpr int components = 3;
  static constexpr const char* vtk_type = "Float64";
};
template <>
struct FrameValue<int> {
  static_assert(sizeof(int) == 4);
  using Scalar = std::int32_t;
  static constexpr int components = 1;
  static constexpr const char* vtk_type = "Int32";
};
template <>
struct FrameValue<std::uint8_t> {
  using Scalar = std::uint8_t;
  static constexpr int components = 1;
  static constexpr const char* vtk_type = "UInt8";
};
template <>
struct FrameValue<std::uint32_t> {
  using Scalar = std::uint32_t;
  static constexpr int components = 1;
  static constexpr const char* vtk_type = "UInt32";
};

// Whether a frame can hold an array of T (FrameValue above).
template <class T>
concept FrameElement = requires {
  FrameValue<T>::components;
};

// Every array a frame holds, in the file's order, with the Particles array it is: the fields of
// for_each_field (engine/particles.h) that say InFrames::point_data or points. The frame writers
// (ascii and binary, io/output.cpp), read_frame below, droplet export (cli/export.h) and the
// Python module's field() go through it. P is Particles or const Particles; f(const
// ParticleField&, array) gets a std::vector of double, Vec3, int, std::uint8_t or std::uint32_t.
//
// An array the model does not use (ParticleField::stored false, Particles::use) comes as one of
// its fresh value for every particle, made for the call: frames hold the same arrays whatever
// the model.
template <class P, class F>
void for_each_frame_field(P& p, F&& f) {
  for_each_field(p, [&](const ParticleField& field, auto& array, const auto& fresh) {
    using T = typename std::remove_cvref_t<decltype(array)>::value_type;
    if constexpr (FrameElement<T>) {
      if (field.frames == InFrames::no) return;
      if (field.stored) {
        f(field, array);
      } else {
        std::vector<T> filled(p.size(), fresh);
        f(field, filled);
      }
    }
  });
}

// Component k of one element as a frame holds it: wall_distance's +infinity as kFarFromWalls.
inline double frame_component(const ParticleField&, const Vec3& v, int k) { return v[k]; }
inline double frame_component(const ParticleField& field, double v, int) {
  return field.far_as_minus_one && v == std::numeric_limits<double>::infinity() ? kFarFromWalls : v;
}
template <class T>
requires std::is_integral_v<T> T frame_component(const ParticleField&, T v, int) { return v; }

// The particles of one frame. Filled from the file: every array of for_each_frame_field
// (wall_distance's kFarFromWalls back to +inf; a Float32 array widened to the doubles it holds);
// every other field fresh (for_each_field: acceleration 0, a probe cache to be looked up afresh,
// ...), and next_id one past the largest id. Throws
// FrameError "<path>: ..." naming what is missing or wrong. A FIFO, device or a file over 16 GiB
// is refused without reading it.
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
