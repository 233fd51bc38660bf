#include "cli/frame_io.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>
#include <system_error>

namespace droplet {

std::string format_number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string format_number_or_nan(double value) {
  return std::isnan(value) ? "nan" : format_number(value);
}

namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw FrameError(path.string() + ": " + what);
}

// Frames of droplet's own runs: a 10 million particle frame is about 6 GB of text.
constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t(16) << 30;

std::string read_whole_file(const std::filesystem::path& path) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) fail(path, "file not found");
  if (std::filesystem::is_directory(status)) fail(path, "is a folder, not a file");
  // A FIFO or a device would block the reader or never end.
  if (!std::filesystem::is_regular_file(status))
    fail(path, "is not a regular file (a FIFO, socket or device?)");
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error) fail(path, "cannot read its size: " + error.message());
  if (size > kMaxFileBytes)
    fail(path, "is " + std::to_string(size) + " bytes, more than the " +
                   std::to_string(kMaxFileBytes >> 30) + " GiB a droplet output file can be");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open for reading: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "read failed");
  return text.str();
}

// Sets `value` to the ` name="..."` of a tag (the text from '<' to '>'); false if it has none.
bool attribute(std::string_view tag, std::string_view name, std::string& value) {
  std::string key(1, ' ');
  key.append(name).append("=\"");
  const std::size_t at = tag.find(key);
  if (at == std::string_view::npos) return false;
  const std::size_t begin = at + key.size();
  const std::size_t end = tag.find('"', begin);
  if (end == std::string_view::npos) return false;
  value.assign(tag.substr(begin, end - begin));
  return true;
}

// The whole tag starting at `at` (text[at] == '<'), up to and including '>'.
std::string_view tag_at(const std::filesystem::path& path, std::string_view text, std::size_t at) {
  const std::size_t end = text.find('>', at);
  if (end == std::string_view::npos) fail(path, "unterminated tag (file truncated?)");
  return text.substr(at, end - at + 1);
}

template <typename T>
bool parse_whole(std::string_view token, T& value) {
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  return result.ec == std::errc() && result.ptr == token.data() + token.size();
}

struct Array {
  std::string type;  // Float64, Int32, UInt32, UInt8, ...
  int components = 1;
  std::vector<double> values;  // integers are exact in a double up to 2^53
};

bool integer_type(const std::string& type) {
  return type.starts_with("Int") || type.starts_with("UInt");
}

// The numbers of one DataArray body. Integer arrays must hold integers in the type's range.
void parse_values(const std::filesystem::path& path, const std::string& name, std::string_view body,
                  Array& a) {
  const bool integer = integer_type(a.type);
  long long lo = std::numeric_limits<long long>::min(), hi = std::numeric_limits<long long>::max();
  if (a.type == "Int32")
    lo = std::numeric_limits<std::int32_t>::min(), hi = std::numeric_limits<std::int32_t>::max();
  if (a.type == "UInt32") lo = 0, hi = std::numeric_limits<std::uint32_t>::max();
  if (a.type == "UInt8") lo = 0, hi = std::numeric_limits<std::uint8_t>::max();
  std::size_t i = 0;
  while (true) {
    while (i < body.size() && std::isspace(static_cast<unsigned char>(body[i]))) ++i;
    if (i == body.size()) break;
    std::size_t j = i;
    while (j < body.size() && !std::isspace(static_cast<unsigned char>(body[j]))) ++j;
    const std::string_view token = body.substr(i, j - i);
    auto bad = [&](const char* expected) {
      fail(path, "point array '" + name + "': value " + std::to_string(a.values.size()) + " '" +
                     std::string(token) + "' is not " + expected);
    };
    if (integer) {
      long long v = 0;
      if (!parse_whole(token, v)) bad("an integer");
      if (v < lo || v > hi) bad(("in the range of " + a.type).c_str());
      a.values.push_back(static_cast<double>(v));
    } else {
      double v = 0.0;
      if (!parse_whole(token, v)) bad("a number");
      a.values.push_back(v);
    }
    i = j;
  }
}

// The DataArrays between the tags `open` and `close` (e.g. "<PointData", "</PointData>").
std::map<std::string, Array> read_arrays(const std::filesystem::path& path, std::string_view text,
                                         std::string_view open, std::string_view close) {
  const std::size_t begin = text.find(open);
  if (begin == std::string_view::npos) fail(path, "no " + std::string(open) + ">");
  const std::size_t end = text.find(close, begin);
  if (end == std::string_view::npos) fail(path, "no " + std::string(close) + " (file truncated?)");
  std::map<std::string, Array> arrays;
  std::size_t at = begin;
  while ((at = text.find("<DataArray", at)) < end) {
    const std::string_view tag = tag_at(path, text, at);
    std::string name, format, components;
    Array a;
    if (!attribute(tag, "Name", name))
      fail(path, "a DataArray without a Name: " + std::string(tag));
    if (!attribute(tag, "type", a.type)) fail(path, "DataArray '" + name + "' has no type");
    if (!attribute(tag, "format", format) || format != "ascii")
      fail(path, "DataArray '" + name + "': only format=\"ascii\" is read (as droplet writes it)");
    if (attribute(tag, "NumberOfComponents", components) && !parse_whole(components, a.components))
      fail(path,
           "DataArray '" + name + "': NumberOfComponents=\"" + components + "\" is not an integer");
    const std::size_t body_begin = at + tag.size();
    const std::size_t body_end = text.find("</DataArray>", body_begin);
    if (body_end == std::string_view::npos || body_end > end)
      fail(path, "DataArray '" + name + "' is not closed (file truncated?)");
    parse_values(path, name, text.substr(body_begin, body_end - body_begin), a);
    if (!arrays.emplace(name, std::move(a)).second)
      fail(path, "two DataArrays named '" + name + "'");
    at = body_end;
  }
  return arrays;
}

// The array `name`, checked to hold `components` values for each of `n` points.
const Array& array(const std::filesystem::path& path, const std::map<std::string, Array>& arrays,
                   const std::string& name, const char* type, int components, std::size_t n) {
  const auto it = arrays.find(name);
  if (it == arrays.end()) {
    fail(path, "no point array '" + name +
                   "' (a frame written by an older droplet? rerun the scene to write it)");
  }
  const Array& a = it->second;
  if (a.type != type) fail(path, "point array '" + name + "' is " + a.type + ", expected " + type);
  if (a.components != components) {
    fail(path, "point array '" + name + "' has " + std::to_string(a.components) +
                   " components, expected " + std::to_string(components));
  }
  const std::size_t expected = n * static_cast<std::size_t>(components);
  if (a.values.size() != expected) {
    fail(path, "point array '" + name + "' holds " + std::to_string(a.values.size()) +
                   " values, expected " + std::to_string(expected) + " (" + std::to_string(n) +
                   " points x " + std::to_string(components) + ")");
  }
  return a;
}

}  // namespace

Particles read_frame(const std::filesystem::path& path) {
  return parse_frame(read_whole_file(path), path);
}

Particles parse_frame(std::string_view text, const std::filesystem::path& path) {
  const std::size_t vtk = text.find("<VTKFile");
  if (vtk == std::string_view::npos) fail(path, "not a VTK XML file (no <VTKFile>)");
  std::string file_type;
  if (!attribute(tag_at(path, text, vtk), "type", file_type) || file_type != "PolyData")
    fail(path, "not VTK PolyData (VTKFile type=\"" + file_type + "\")");
  if (text.find("</VTKFile>") == std::string_view::npos)
    fail(path, "no </VTKFile> (file truncated?)");
  const std::size_t piece = text.find("<Piece");
  if (piece == std::string_view::npos) fail(path, "no <Piece>");
  if (text.find("<Piece", piece + 1) != std::string_view::npos)
    fail(path, "more than one <Piece> (droplet writes one)");
  std::string points_text;
  std::size_t n = 0;
  if (!attribute(tag_at(path, text, piece), "NumberOfPoints", points_text) ||
      !parse_whole(points_text, n))
    fail(path, "<Piece> has no valid NumberOfPoints");
  // Each point takes at least 2 bytes ("0 ") in each of its arrays: a larger count is a broken
  // file, and allocating for it would fail late (std::bad_alloc) or take all memory.
  if (n > text.size() / 2)
    fail(path, "<Piece> NumberOfPoints=\"" + points_text + "\" is more than a file of " +
                   std::to_string(text.size()) + " bytes can hold");

  const auto point_data = read_arrays(path, text, "<PointData", "</PointData>");
  const auto points = read_arrays(path, text, "<Points>", "</Points>");

  Particles p;
  p.resize(n);
  auto scalars = [&](const char* name, const char* type, auto& field) {
    const Array& a = array(path, point_data, name, type, 1, n);
    using T = typename std::decay_t<decltype(field)>::value_type;
    for (std::size_t i = 0; i < n; ++i) field[i] = static_cast<T>(a.values[i]);
  };
  auto vectors = [&](const std::map<std::string, Array>& arrays, const char* name,
                     std::vector<Vec3>& field) {
    const Array& a = array(path, arrays, name, "Float64", 3, n);
    for (std::size_t i = 0; i < n; ++i)
      field[i] = Vec3(a.values[3 * i], a.values[3 * i + 1], a.values[3 * i + 2]);
  };
  vectors(points, "position", p.position);
  vectors(point_data, "velocity", p.velocity);
  scalars("density", "Float64", p.density);
  scalars("pressure", "Float64", p.pressure);
  scalars("temperature", "Float64", p.temperature);
  scalars("neighbour_count", "Int32", p.neighbour_count);
  scalars("wall_neighbours", "Float64", p.wall_neighbours);
  scalars("wall_distance", "Float64", p.wall_distance);
  vectors(point_data, "wall_normal", p.wall_normal);
  scalars("wall_surface", "Int32", p.wall_surface);
  scalars("in_contact", "UInt8", p.in_contact);
  vectors(point_data, "tension", p.tension);
  scalars("drop_label", "Int32", p.drop_label);
  scalars("id", "UInt32", p.id);
  for (double& d : p.wall_distance)
    if (d == kFarFromWalls) d = std::numeric_limits<double>::infinity();

  for (std::size_t i = 0; i < n; ++i) {
    p.acceleration[i].setZero();
    // Far from everywhere, so a contact stage would look the triangles up afresh.
    p.probe_anchor[i] = Vec3::Constant(std::numeric_limits<double>::max());
    p.probe_candidates[i] = {};
  }
  // One past the largest id (wrapping at 2^32, as Particles::add's next_id++ does).
  if (n > 0) p.next_id = *std::max_element(p.id.begin(), p.id.end()) + 1u;
  return p;
}

std::vector<SeriesFrame> read_series_pvd(const std::filesystem::path& path) {
  return parse_series_pvd(read_whole_file(path), path);
}

std::vector<SeriesFrame> parse_series_pvd(std::string_view text,
                                          const std::filesystem::path& path) {
  const std::size_t vtk = text.find("<VTKFile");
  if (vtk == std::string_view::npos) fail(path, "not a VTK XML file (no <VTKFile>)");
  std::string type;
  if (!attribute(tag_at(path, text, vtk), "type", type) || type != "Collection")
    fail(path, "not a VTK Collection (VTKFile type=\"" + type + "\")");
  const std::size_t end = text.find("</Collection>");
  if (end == std::string_view::npos) fail(path, "no </Collection> (file truncated?)");

  std::vector<SeriesFrame> frames;
  std::size_t at = vtk;
  while ((at = text.find("<DataSet", at)) < end) {
    const std::string_view tag = tag_at(path, text, at);
    std::string timestep, part, name;
    SeriesFrame f;
    int part_number = -1;
    if (!attribute(tag, "timestep", timestep) || !parse_whole(timestep, f.time))
      fail(path, "DataSet without a valid timestep: " + std::string(tag));
    if (!attribute(tag, "part", part) || !parse_whole(part, part_number))
      fail(path, "DataSet without a valid part: " + std::string(tag));
    if (!attribute(tag, "file", f.file) || f.file.empty())
      fail(path, "DataSet without a file: " + std::string(tag));
    if (part_number == 0) frames.push_back(std::move(f));
    at += tag.size();
  }
  return frames;
}

}  // namespace droplet
