// cli/export: `droplet export` writes every frame field into PLY, legacy VTK and CSV files that
// read back to the frame's values (PLY's reals as float, the others exact); and end to end,
// run -> export -> measure: binary frames measure as ascii frames do (float64 to the bit,
// float32 within what rounding the positions to float can move), and exports of the two runs
// agree. VTK's own readers are tried on the same files by tests/test_vtk_frames.py.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "cli/export.h"
#include "io/frame_io.h"
#include "tests/cli_process.h"

namespace {

namespace fs = std::filesystem;
using namespace droplet::cli_test;
using droplet::ExportFormat;
using droplet::Particles;
using droplet::Vec3;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Three particles with values of every kind a field holds: negative zero, a denormal, integers
// at their types' ends, a particle far from every wall (+infinity, -1 in the files).
Particles sample_particles() {
  Particles p;
  for (int i = 0; i < 3; ++i) p.add(Vec3::Zero(), Vec3::Zero(), 20.0, 1e-9);
  p.position = {Vec3(-0.0, 1e-3, 0.01), Vec3(0.1 + 0.2, -1.0 / 3.0, 4.9406564584124654e-324),
                Vec3(1e22, -7.25, 3e-5)};
  p.velocity = {Vec3(0.5, -0.25, 0.125), Vec3::Zero(), Vec3(1.0 / 7.0, 2e-300, -3.0)};
  p.density = {998.2071, 1000.0000000000001, 1e-300};
  p.pressure = {-1234.5678, 0.0, 1e15};
  p.temperature = {20.0, -273.15, 99.99999999999999};
  p.neighbour_count = {0, 59, 2147483647};
  const double wall_neighbours[] = {0.0, 12.345678901234567, 1.5};
  const double wall_distance[] = {kInf, 0.000165, 1e-300};
  const Vec3 wall_normal[] = {Vec3::Zero(), Vec3(0.5, -0.0, std::sqrt(0.75)), Vec3(-1.0, 0.0, 0.0)};
  const int wall_surface[] = {-1, 0, 2147483647};
  for (std::size_t i = 0; i < 3; ++i) {
    p.set_wall_neighbours(i, wall_neighbours[i]);
    p.set_wall_distance(i, wall_distance[i]);
    p.set_wall_normal(i, wall_normal[i]);
    p.set_wall_surface(i, wall_surface[i]);
  }
  p.in_contact = {0, 1, 255};
  p.tension = {Vec3(1e-9, -2e-9, 3e-9), Vec3::Zero(), Vec3(-0.0, 0.0, 1.0)};
  p.drop_label = {0, 1, -2147483647 - 1};
  p.id = {0, 7, 4294967295u};
  return p;
}

// The values a frame holds for one particle, in the order the exports write them: x, y, z,
// then every other field's components in frame order (wall_distance +inf as -1).
std::vector<double> row_of(const Particles& p, std::size_t i) {
  std::vector<double> row = {p.position[i].x(), p.position[i].y(), p.position[i].z()};
  droplet::for_each_frame_field(p, [&](const droplet::ParticleField& field, const auto& array) {
    using V = droplet::FrameValue<typename std::remove_cvref_t<decltype(array)>::value_type>;
    if (field.coordinates()) return;
    for (int k = 0; k < V::components; ++k)
      row.push_back(static_cast<double>(droplet::frame_component(field, array[i], k)));
  });
  return row;
}

class Export : public CliTest {};

TEST_F(Export, FormatNamesAndTheirErrors) {
  EXPECT_EQ(droplet::export_format("ply"), ExportFormat::ply);
  EXPECT_EQ(droplet::export_format("vtk"), ExportFormat::vtk);
  EXPECT_EQ(droplet::export_format("csv"), ExportFormat::csv);
  try {
    droplet::export_format("vtp");
    FAIL() << "vtp is no export format";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "--format vtp: expected ply, vtk or csv");
  }
}

TEST_F(Export, CsvRowsReadBackToTheFrameValuesExactly) {
  const Particles p = sample_particles();
  const fs::path file = dir_ / "frame.csv";
  droplet::write_export(file, p, ExportFormat::csv, "a title");
  std::istringstream text(read_text(file));
  std::string line;
  ASSERT_TRUE(std::getline(text, line));
  EXPECT_EQ(line,
            "x,y,z,temperature,velocity_x,velocity_y,velocity_z,density,pressure,neighbour_count,"
            "wall_neighbours,wall_distance,wall_normal_x,wall_normal_y,wall_normal_z,wall_surface,"
            "in_contact,tension_x,tension_y,tension_z,drop_label,id,mass,vapour_flux,air_heat,"
            "line_friction");
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_TRUE(std::getline(text, line)) << "row " << i;
    std::vector<double> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) {
      double v = 0.0;
      const auto r = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      ASSERT_TRUE(r.ec == std::errc() && r.ptr == cell.data() + cell.size()) << cell;
      cells.push_back(v);
    }
    const std::vector<double> expected = row_of(p, i);
    ASSERT_EQ(cells.size(), expected.size()) << line;
    for (std::size_t c = 0; c < cells.size(); ++c)
      EXPECT_EQ(std::bit_cast<std::uint64_t>(cells[c]), std::bit_cast<std::uint64_t>(expected[c]))
          << "row " << i << " column " << c << ": " << line;
  }
  EXPECT_FALSE(std::getline(text, line)) << "one row per particle";
}

// The bytes after a header line `end` (e.g. "end_header\n") and the header's lines.
std::string body_after(const std::string& text, const std::string& end,
                       std::vector<std::string>& lines) {
  const std::size_t at = text.find(end);
  EXPECT_NE(at, std::string::npos) << "no " << end;
  if (at == std::string::npos) return {};
  std::istringstream header(text.substr(0, at));
  for (std::string line; std::getline(header, line);) lines.push_back(line);
  return text.substr(at + end.size());
}

template <class T>
T take(const std::string& bytes, std::size_t& at, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, bytes.data() + at, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  at += sizeof(T);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

TEST_F(Export, PlyIsOneFloatVertexPerParticleWithEveryField) {
  const Particles p = sample_particles();
  const fs::path file = dir_ / "frame.ply";
  droplet::write_export(file, p, ExportFormat::ply, "droplet frames/frame_00003.vtp, t = 0.1 s");
  std::vector<std::string> header;
  const std::string body = body_after(read_text(file), "end_header\n", header);
  const std::vector<std::string> expected = {"ply",
                                             "format binary_little_endian 1.0",
                                             "comment droplet frames/frame_00003.vtp, t = 0.1 s",
                                             "element vertex 3",
                                             "property float x",
                                             "property float y",
                                             "property float z",
                                             "property float temperature",
                                             "property float velocity_x",
                                             "property float velocity_y",
                                             "property float velocity_z",
                                             "property float density",
                                             "property float pressure",
                                             "property int neighbour_count",
                                             "property float wall_neighbours",
                                             "property float wall_distance",
                                             "property float wall_normal_x",
                                             "property float wall_normal_y",
                                             "property float wall_normal_z",
                                             "property int wall_surface",
                                             "property uchar in_contact",
                                             "property float tension_x",
                                             "property float tension_y",
                                             "property float tension_z",
                                             "property int drop_label",
                                             "property uint id",
                                             "property float mass",
                                             "property float vapour_flux",
                                             "property float air_heat",
                                             "property float line_friction"};
  EXPECT_EQ(header, expected);
  // 4 bytes a property but in_contact's 1: 25 * 4 + 1 = 101 a vertex.
  ASSERT_EQ(body.size(), 3u * 101u);
  std::size_t at = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::vector<double> row = row_of(p, i);
    std::size_t column = 0;
    for (std::size_t h = 4; h < header.size(); ++h, ++column) {
      const std::string type = header[h].substr(9, header[h].find(' ', 9) - 9);
      double v = 0.0;
      if (type == "float") v = take<float>(body, at, false);
      if (type == "int") v = take<std::int32_t>(body, at, false);
      if (type == "uint") v = take<std::uint32_t>(body, at, false);
      if (type == "uchar") v = take<std::uint8_t>(body, at, false);
      const double want = type == "float" ? static_cast<float>(row[column]) : row[column];
      EXPECT_EQ(v, want) << "vertex " << i << ", " << header[h];
    }
  }
}

TEST_F(Export, LegacyVtkHoldsTheDoublesBigEndian) {
  const Particles p = sample_particles();
  const fs::path file = dir_ / "frame.vtk";
  droplet::write_export(file, p, ExportFormat::vtk, "two\nlines");
  const std::string text = read_text(file);
  ASSERT_TRUE(
      text.starts_with("# vtk DataFile Version 4.2\ntwo lines\nBINARY\n"
                       "DATASET UNSTRUCTURED_GRID\nPOINTS 3 double\n"))
      << text.substr(0, 120);
  std::size_t at = text.find("POINTS 3 double\n") + 16;
  for (std::size_t i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(std::bit_cast<std::uint64_t>(take<double>(text, at, true)),
                std::bit_cast<std::uint64_t>(p.position[i][k]))
          << "point " << i;
  EXPECT_EQ(text.substr(at, 11), "\nCELLS 3 6\n");
  const std::string distance = "SCALARS wall_distance double 1\nLOOKUP_TABLE default\n";
  at = text.find(distance);
  ASSERT_NE(at, std::string::npos);
  at += distance.size();
  EXPECT_EQ(take<double>(text, at, true), -1.0) << "far from every wall";
  EXPECT_EQ(take<double>(text, at, true), 0.000165);
  const std::string id = "SCALARS id unsigned_int 1\nLOOKUP_TABLE default\n";
  at = text.find(id);
  ASSERT_NE(at, std::string::npos);
  at += id.size();
  EXPECT_EQ(take<std::uint32_t>(text, at, true), 0u);
  EXPECT_EQ(take<std::uint32_t>(text, at, true), 7u);
  EXPECT_EQ(take<std::uint32_t>(text, at, true), 4294967295u);
  for (const char* array : {"VECTORS velocity double\n", "SCALARS neighbour_count int 1\n",
                            "SCALARS in_contact unsigned_char 1\n", "VECTORS tension double\n",
                            "VECTORS wall_normal double\n", "SCALARS drop_label int 1\n"})
    EXPECT_NE(text.find(array), std::string::npos) << "no " << array;
}

// ----- end to end: run, export, measure -----

// 0.03 s of the default scene, a frame every 0.01 s.
const std::vector<std::string> kShort = {
    "-q", "--set", "time.end=0.03", "--set", "time.output_interval=0.01", "--set", "threads=1"};

std::vector<std::string> lines_of(const fs::path& path) {
  std::istringstream text(read_text(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(text, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::istringstream row(line);
  for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
  return cells;
}

class ExportCli : public CliTest {
 protected:
  fs::path run(const std::string& name, const std::vector<std::string>& sets) {
    const fs::path out = dir_ / name;
    std::vector<std::string> args = {"run", "-o", out.string()};
    args.insert(args.end(), kShort.begin(), kShort.end());
    args.insert(args.end(), sets.begin(), sets.end());
    const Result r = droplet(args);
    EXPECT_EQ(r.exit_code, 0) << r;
    return out;
  }
};

TEST_F(ExportCli, BinaryFramesExportAndMeasureAsAsciiFramesDo) {
  const fs::path ascii = run("ascii", {"--set", "output.frames=ascii"});
  const fs::path exact = run("float64", {"--set", "output.precision=float64"});
  const fs::path single = run("float32", {});
  for (const fs::path& out : {ascii, exact, single}) {
    const Result m = droplet({"measure", out.string()});
    ASSERT_EQ(m.exit_code, 0) << m;
    const Result e = droplet({"export", out.string(), "--format", "csv"});
    ASSERT_EQ(e.exit_code, 0) << e;
    EXPECT_NE(e.out.find("exported 4 frames as .csv to " + (out / "export" / "csv").string()),
              std::string::npos)
        << e;
  }
  // The frames themselves differ (text, compressed bytes), what they hold does not.
  const std::string ascii_frame = read_text(ascii / "frames" / "frame_00003.vtp");
  const std::string binary_frame = read_text(exact / "frames" / "frame_00003.vtp");
  EXPECT_NE(ascii_frame.find("format=\"ascii\""), std::string::npos);
  EXPECT_NE(binary_frame.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_EQ(binary_frame.find("format=\"ascii\""), std::string::npos);
  EXPECT_EQ(read_text(ascii / "measures.csv"), read_text(exact / "measures.csv"));
  EXPECT_EQ(read_text(ascii / "series.csv"), read_text(exact / "series.csv")) << "the same run";
  for (int f = 0; f < 4; ++f) {
    const std::string name = "frame_0000" + std::to_string(f) + ".csv";
    EXPECT_EQ(read_text(ascii / "export" / "csv" / name),
              read_text(exact / "export" / "csv" / name))
        << name;
  }
  EXPECT_EQ(read_text(ascii / "export" / "csv" / "times.csv"),
            read_text(exact / "export" / "csv" / "times.csv"));
  EXPECT_TRUE(read_text(exact / "export" / "csv" / "times.csv")
                  .starts_with("file,time\nframe_00000.csv,0\n"));

  // Single precision: every measure within what rounding the positions (and the fields the
  // measures read) to float can move it. A coordinate moves by at most 2^-24 |x| <= 2^-24 X,
  // X the largest coordinate of the domain (0.045 m): 2.7e-9 m. The fits that make the measures
  // weigh many particles; 100 times that bound for a length, and 100 times it over the spacing
  // dx (3.3e-4 m) in radians for an angle (a layer dx thick tilted by it), leave room for their
  // conditioning and are still far below what one particle more or less in a fit would move
  // (of the order of dx / particles in it, 1e-6 m and more).
  const double coordinate = 0.045 * std::ldexp(1.0, -24);
  const double length_tolerance = 100 * coordinate;
  const double angle_tolerance_deg = 100 * coordinate / 3.3e-4 * 180.0 / M_PI;
  const std::vector<std::string> exact_rows = lines_of(exact / "measures.csv");
  const std::vector<std::string> single_rows = lines_of(single / "measures.csv");
  ASSERT_EQ(exact_rows.size(), single_rows.size());
  const std::vector<std::string> header = split(exact_rows[0]);
  EXPECT_EQ(split(single_rows[0]), header);
  std::size_t compared = 0;
  for (std::size_t row = 1; row < exact_rows.size(); ++row) {
    const std::vector<std::string> a = split(exact_rows[row]), b = split(single_rows[row]);
    ASSERT_EQ(a.size(), header.size());
    ASSERT_EQ(b.size(), header.size());
    for (std::size_t c = 0; c < header.size(); ++c) {
      const std::string& column = header[c];
      if (column == "time" || column == "particles" || column == "volume" || a[c] == "nan") {
        EXPECT_EQ(a[c], b[c]) << "row " << row << ", " << column;  // from the pvd and counts
        continue;
      }
      const double x = std::stod(a[c]), y = std::stod(b[c]);
      double tolerance = length_tolerance;
      if (column.ends_with("_deg")) tolerance = angle_tolerance_deg;
      if (column == "wetted_area")
        tolerance = length_tolerance * 2 * 2e-3 * 2;  // d(area) <= perimeter dr
      EXPECT_NEAR(x, y, tolerance) << "row " << row << ", " << column;
      ++compared;
    }
  }
  EXPECT_GT(compared, 20u) << "measures were compared, not only nan";
}

TEST_F(ExportCli, BinaryFramesAreTheSameBytesRunToRun) {
  const fs::path first = run("first", {});
  const fs::path second = run("second", {});
  for (int f = 0; f < 4; ++f) {
    const std::string name = "frames/frame_0000" + std::to_string(f) + ".vtp";
    const std::string a = read_text(first / name);
    EXPECT_GT(a.size(), 1000u) << name;
    EXPECT_TRUE(a == read_text(second / name)) << name << " differs between two runs";
  }
}

TEST_F(ExportCli, ExportOfNoRunIsAnErrorNamingThePath) {
  const Result r = droplet({"export", (dir_ / "none").string(), "--format", "ply"});
  EXPECT_EQ(r.exit_code, 1) << r;
  EXPECT_NE(r.err.find((dir_ / "none").string()), std::string::npos) << r;
  const Result f = droplet({"export", dir_.string(), "--format", "obj"});
  EXPECT_EQ(f.exit_code, 2) << f;
  EXPECT_NE(f.err.find("obj"), std::string::npos) << f;
}

}  // namespace
