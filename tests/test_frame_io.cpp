// io/frame_io: a frame written by io/output.cpp's writer reads back to the same particles, bit
// for bit, awkward values included, from an ascii or a float64 binary frame, and to the doubles
// rounded to float from a float32 one; a broken frame (text or compressed bytes) or .pvd is an
// error naming the file and what is wrong.
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "io/frame_io.h"
#include "io/output.h"
#include "tests/cli_process.h"

namespace {

constexpr double kAnyMass = 1e-9;  // kg, a particle's mass where nothing here depends on it

namespace fs = std::filesystem;
using droplet::FrameError;
using droplet::Particles;
using droplet::Vec3;

constexpr double kInf = std::numeric_limits<double>::infinity();

using droplet::cli_test::read_text;
using droplet::cli_test::write_text;
using droplet::scenes::FrameFormat;
using droplet::scenes::FramePrecision;
using droplet::scenes::OutputSpec;

const OutputSpec kAscii{FrameFormat::ascii, FramePrecision::float64};
const OutputSpec kFloat64{FrameFormat::binary, FramePrecision::float64};
const OutputSpec kFloat32{FrameFormat::binary, FramePrecision::float32};

const char* name_of(const OutputSpec& how) {
  if (how.frames == FrameFormat::ascii) return "ascii";
  return how.precision == FramePrecision::float64 ? "binary float64" : "binary float32";
}

// The same double, to the bit (-0 differs from 0, every NaN payload counts).
::testing::AssertionResult same_bits(double a, double b) {
  if (std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b))
    return ::testing::AssertionSuccess();
  std::ostringstream text;
  text.precision(17);
  text << a << " and " << b << " differ in their bits";
  return ::testing::AssertionFailure() << text.str();
}

void expect_same(const Vec3& a, const Vec3& b, const std::string& what) {
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(same_bits(a[k], b[k])) << what << "[" << k << "]";
}

class FrameIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("droplet-test-frame-io-" + std::string(info->name()) + "-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  fs::path dir_;
};

// Four particles with the values a shortest-text writer and reader could get wrong.
Particles awkward_particles() {
  Particles p;
  for (int i = 0; i < 4; ++i) p.add(Vec3::Zero(), Vec3::Zero(), 20.0, kAnyMass);
  p.position[0] = Vec3(-0.0, 1e-300, -1e300);
  p.position[1] = Vec3(0.1 + 0.2, std::nextafter(1.0, 2.0), 4.9406564584124654e-324);  // a denormal
  p.position[2] = Vec3(-1.7976931348623157e308, 2.2250738585072014e-308, 123456789.123456789);
  p.position[3] = Vec3(1.0 / 3.0, -2.0 / 3.0, 1e22);
  p.velocity[0] = Vec3(-0.0, 0.0, -1e-17);
  p.velocity[3] = Vec3(3e-5, -7.25, 100000.0);
  p.density = {998.2071, -0.0, 1e-300, 1000.0000000000001};
  p.pressure = {-0.0, -1234.5678, 1e15, 5e-324};
  p.temperature = {20.0, -273.15, 99.99999999999999, 1e-7};
  p.neighbour_count = {0, 59, 60, 2147483647};
  const double wall_neighbours[] = {0.0, 12.345678901234567, -0.0, 1e-300};
  const double wall_distance[] = {kInf, 0.000165, 1e-300, kInf};
  const Vec3 wall_normal[] = {Vec3::Zero(), Vec3(0.5, -0.0, std::sqrt(0.75)), Vec3(-1.0, 0.0, 0.0),
                              Vec3(0.0, 0.0, 1.0)};
  const int wall_surface[] = {-1, 0, 7, -1};
  for (std::size_t i = 0; i < 4; ++i) {
    p.set_wall_neighbours(i, wall_neighbours[i]);
    p.set_wall_distance(i, wall_distance[i]);
    p.set_wall_normal(i, wall_normal[i]);
    p.set_wall_surface(i, wall_surface[i]);
  }
  p.in_contact = {0, 1, 1, 0};
  p.tension[2] = Vec3(1e-300, -1e-300, -0.0);
  p.drop_label = {0, 3, 2147483647, 0};
  // Ids a shortest double would write as 1e+05 / 4.294967295e+09 / 1e+09.
  p.id = {100000, 4294967295u, 1000000000, 0};
  p.next_id = 0;  // a written frame does not say; read_frame sets one past the largest id
  return p;
}

TEST_F(FrameIo, AwkwardValuesReadBackBitForBit) {
  for (const OutputSpec& how : {kAscii, kFloat64}) {
    SCOPED_TRACE(name_of(how));
    const Particles p = awkward_particles();
    const fs::path frame = dir_ / "frame.vtp";
    droplet::write_particles_vtp(frame, p, how);
    const Particles q = droplet::read_frame(frame);

    ASSERT_EQ(q.size(), p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::string at = "particle " + std::to_string(i) + ": ";
      expect_same(q.position[i], p.position[i], at + "position");
      expect_same(q.velocity[i], p.velocity[i], at + "velocity");
      expect_same(q.wall_normal(i), p.wall_normal(i), at + "wall_normal");
      expect_same(q.tension[i], p.tension[i], at + "tension");
      EXPECT_TRUE(same_bits(q.density[i], p.density[i])) << at << "density";
      EXPECT_TRUE(same_bits(q.pressure[i], p.pressure[i])) << at << "pressure";
      EXPECT_TRUE(same_bits(q.temperature[i], p.temperature[i])) << at << "temperature";
      EXPECT_TRUE(same_bits(q.wall_neighbours(i), p.wall_neighbours(i))) << at << "wall_neighbours";
      EXPECT_TRUE(same_bits(q.wall_distance(i), p.wall_distance(i))) << at << "wall_distance";
      EXPECT_EQ(q.neighbour_count[i], p.neighbour_count[i]) << at;
      EXPECT_EQ(q.wall_surface(i), p.wall_surface(i)) << at;
      EXPECT_EQ(q.in_contact[i], p.in_contact[i]) << at;
      EXPECT_EQ(q.drop_label[i], p.drop_label[i]) << at;
      EXPECT_EQ(q.id[i], p.id[i]) << at;
      // Not in a frame: as Particles::add leaves them.
      EXPECT_EQ(q.acceleration[i], Vec3::Zero()) << at;
      EXPECT_EQ(q.near_surface.candidates(i).count, 0) << at;
      EXPECT_FALSE(q.near_surface.within(i, q.position[i], 1.0))
          << at << "the first contact stage must look the triangles up afresh";
    }
    // One past the largest id, wrapping as Particles::add's next_id++ does.
    EXPECT_EQ(q.next_id, 0u);

    // Written again, the frame is the same file: nothing was lost or rounded on the way.
    droplet::write_particles_vtp(dir_ / "again.vtp", q, how);
    EXPECT_EQ(read_text(dir_ / "again.vtp"), read_text(frame));
  }
}

// Float32 frames hold every floating-point value rounded to the nearest float (a denormal double
// to 0, beyond float's range to infinity), widened back on reading; integers are exact.
TEST_F(FrameIo, Float32FramesReadBackAsTheDoublesRoundedToFloat) {
  const Particles p = awkward_particles();
  const fs::path frame = dir_ / "frame.vtp";
  droplet::write_particles_vtp(frame, p, kFloat32);
  const Particles q = droplet::read_frame(frame);
  ASSERT_EQ(q.size(), p.size());
  auto as_float = [](double v) { return static_cast<double>(static_cast<float>(v)); };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::string at = "particle " + std::to_string(i) + ": ";
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(same_bits(q.position[i][k], as_float(p.position[i][k]))) << at << "position";
      EXPECT_TRUE(same_bits(q.velocity[i][k], as_float(p.velocity[i][k]))) << at << "velocity";
      EXPECT_TRUE(same_bits(q.wall_normal(i)[k], as_float(p.wall_normal(i)[k]))) << at;
      EXPECT_TRUE(same_bits(q.tension[i][k], as_float(p.tension[i][k]))) << at << "tension";
    }
    EXPECT_TRUE(same_bits(q.density[i], as_float(p.density[i]))) << at << "density";
    EXPECT_TRUE(same_bits(q.pressure[i], as_float(p.pressure[i]))) << at << "pressure";
    EXPECT_TRUE(same_bits(q.temperature[i], as_float(p.temperature[i]))) << at;
    EXPECT_TRUE(same_bits(q.wall_neighbours(i), as_float(p.wall_neighbours(i)))) << at;
    // +infinity (no wall near) is -1 in the file, exact in a float, and +infinity again.
    EXPECT_TRUE(same_bits(q.wall_distance(i), as_float(p.wall_distance(i)))) << at;
    EXPECT_EQ(q.neighbour_count[i], p.neighbour_count[i]) << at;
    EXPECT_EQ(q.wall_surface(i), p.wall_surface(i)) << at;
    EXPECT_EQ(q.in_contact[i], p.in_contact[i]) << at;
    EXPECT_EQ(q.drop_label[i], p.drop_label[i]) << at;
    EXPECT_EQ(q.id[i], p.id[i]) << at;
  }
  EXPECT_EQ(q.wall_distance(0), kInf);
  EXPECT_EQ(q.position[2].z(), 123456792.0) << "123456789.123456789 to the nearest float";
}

// The same particles give the same bytes, every time (same scene, same output), and the binary
// layout is what VTK's reader expects: its header and one appended block per array.
TEST_F(FrameIo, BinaryFramesAreTheSameBytesAndSayTheirLayout) {
  for (const OutputSpec& how : {kFloat32, kFloat64}) {
    SCOPED_TRACE(name_of(how));
    droplet::write_particles_vtp(dir_ / "a.vtp", awkward_particles(), how);
    droplet::write_particles_vtp(dir_ / "b.vtp", awkward_particles(), how);
    const std::string text = read_text(dir_ / "a.vtp");
    EXPECT_TRUE(text == read_text(dir_ / "b.vtp"));
    EXPECT_NE(text.find("<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
                        "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">"),
              std::string::npos);
    EXPECT_NE(text.find("<AppendedData encoding=\"raw\">\n_"), std::string::npos);
    EXPECT_TRUE(text.ends_with("\n</AppendedData>\n</VTKFile>\n"));
    const std::string real = how.precision == FramePrecision::float32 ? "Float32" : "Float64";
    EXPECT_NE(text.find("<DataArray type=\"" + real +
                        "\" Name=\"temperature\" NumberOfComponents=\"1\" format=\"appended\" "
                        "offset=\"0\"/>"),
              std::string::npos);
    EXPECT_NE(text.find("<DataArray type=\"" + real +
                        "\" Name=\"position\" NumberOfComponents=\"3\" format=\"appended\""),
              std::string::npos);
    EXPECT_NE(text.find("<DataArray type=\"UInt32\" Name=\"id\" NumberOfComponents=\"1\" "
                        "format=\"appended\""),
              std::string::npos);
    EXPECT_EQ(text.find("format=\"ascii\""), std::string::npos);
  }
}

// The writer keeps the files readable by VTK's ascii parser (ParaView): no `inf`, and integers
// as integers.
TEST_F(FrameIo, WrittenTextHasNoInfAndIntegersAsIntegers) {
  const fs::path frame = dir_ / "frame.vtp";
  droplet::write_particles_vtp(frame, awkward_particles(), kAscii);
  const std::string text = read_text(frame);
  EXPECT_EQ(text.find("inf"), std::string::npos);
  const std::size_t id = text.find("Name=\"id\"");
  ASSERT_NE(id, std::string::npos);
  const std::size_t body = text.find('>', id) + 1;
  EXPECT_EQ(text.substr(body, text.find("</DataArray>", body) - body),
            "\n100000 4294967295 1000000000 0 \n");
  // Far from every wall: the documented sentinel.
  const std::size_t distance = text.find("Name=\"wall_distance\"");
  ASSERT_NE(distance, std::string::npos);
  const std::size_t d_body = text.find('>', distance) + 1;
  EXPECT_TRUE(text.substr(d_body).starts_with("\n-1 0.000165 1e-300 -1 \n"))
      << text.substr(d_body, 40);
}

TEST_F(FrameIo, EmptyFrameReadsBackEmpty) {
  for (const OutputSpec& how : {kAscii, kFloat64, kFloat32}) {
    SCOPED_TRACE(name_of(how));
    const fs::path frame = dir_ / "empty.vtp";
    droplet::write_particles_vtp(frame, Particles{}, how);
    const Particles q = droplet::read_frame(frame);
    EXPECT_EQ(q.size(), 0u);
    EXPECT_EQ(q.id.size(), 0u);
  }
}

// The message of the FrameError that `f` throws ("" if it throws none).
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const FrameError& e) {
    return e.what();
  }
  return "";
}

TEST_F(FrameIo, BrokenFramesAreErrorsNamingFileAndProblem) {
  const fs::path frame = dir_ / "frame.vtp";
  droplet::write_particles_vtp(frame, awkward_particles(), kAscii);
  const std::string good = read_text(frame);
  auto read = [&] { droplet::read_frame(frame); };

  const fs::path missing = dir_ / "missing.vtp";
  EXPECT_EQ(error_of([&] { droplet::read_frame(missing); }), missing.string() + ": file not found");

  // Cut anywhere: an error, never a short or garbled particle set.
  for (std::size_t length : {std::size_t{0}, std::size_t{10}, good.size() / 3, good.size() / 2,
                             good.size() - 20, good.size() - 3}) {
    write_text(frame, good.substr(0, length));
    const std::string message = error_of(read);
    EXPECT_TRUE(message.starts_with(frame.string() + ": "))
        << "cut at " << length << ": '" << message << "'";
  }

  auto edited = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    write_text(frame, text);
    return error_of(read);
  };
  EXPECT_EQ(edited("Name=\"drop_label\"", "Name=\"label\""),
            frame.string() +
                ": no point array 'drop_label' (a frame written by an older droplet? "
                "rerun the scene to write it)");
  EXPECT_EQ(edited("100000 4294967295", "1e+05 4294967295"),
            frame.string() + ": point array 'id': value 0 '1e+05' is not an integer");
  EXPECT_EQ(
      edited("100000 4294967295", "100000 4294967296"),
      frame.string() + ": point array 'id': value 1 '4294967296' is not in the range of UInt32");
  EXPECT_EQ(edited("\n-1 0.000165", "\n-1 x0.000165"),
            frame.string() + ": point array 'wall_distance': value 1 'x0.000165' is not a number");
  EXPECT_EQ(
      edited("\n-1 0.000165", "\n0.000165"),
      frame.string() + ": point array 'wall_distance' holds 3 values, expected 4 (4 points x 1)");
  EXPECT_EQ(edited("NumberOfPoints=\"4\"", "NumberOfPoints=\"four\""),
            frame.string() + ": <Piece> has no valid NumberOfPoints");
  // Was std::bad_alloc: the count is checked against the file before anything is allocated.
  const std::string huge = edited("NumberOfPoints=\"4\"", "NumberOfPoints=\"99999999999\"");
  EXPECT_TRUE(huge.starts_with(frame.string() + ": <Piece> NumberOfPoints=\"99999999999\" is more "
                                                "than a file of "))
      << huge;
}

// Many particles, so that the arrays span several 32 KiB blocks (the position array of 5000
// particles in float64 is 120000 bytes: 4 blocks, the last a partial one).
Particles many_particles(std::size_t n) {
  Particles p;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = static_cast<double>(i);
    p.add(Vec3(std::sin(x), std::cos(x), x * 1e-3), Vec3(x, -x, 0.5), 20.0 + 1e-3 * x, kAnyMass);
    p.set_wall_distance(i, i % 3 == 0 ? kInf : 1e-4 * x);
  }
  return p;
}

TEST_F(FrameIo, BinaryFramesOfManyBlocksReadBack) {
  const Particles p = many_particles(5000);
  const fs::path frame = dir_ / "frame.vtp";
  droplet::write_particles_vtp(frame, p, kFloat64);
  const Particles q = droplet::read_frame(frame);
  ASSERT_EQ(q.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    expect_same(q.position[i], p.position[i], "position " + std::to_string(i));
    expect_same(q.velocity[i], p.velocity[i], "velocity " + std::to_string(i));
    EXPECT_TRUE(same_bits(q.temperature[i], p.temperature[i])) << i;
    EXPECT_TRUE(same_bits(q.wall_distance(i), p.wall_distance(i))) << i;
    EXPECT_EQ(q.id[i], p.id[i]);
  }
}

TEST_F(FrameIo, BrokenBinaryFramesAreErrorsNamingFileAndProblem) {
  const fs::path frame = dir_ / "frame.vtp";
  droplet::write_particles_vtp(frame, many_particles(2000), kFloat32);
  const std::string good = read_text(frame);
  auto read = [&] { droplet::read_frame(frame); };
  const std::size_t data = good.find("<AppendedData encoding=\"raw\">\n_") + 30;

  // Cut anywhere, in the XML or in the compressed bytes: an error, never a short particle set.
  for (std::size_t length : {std::size_t{10}, data / 2, data + 5, data + 100,
                             (data + good.size()) / 2, good.size() - 30, good.size() - 3}) {
    write_text(frame, good.substr(0, length));
    const std::string message = error_of(read);
    EXPECT_TRUE(message.starts_with(frame.string() + ": "))
        << "cut at " << length << " of " << good.size() << ": '" << message << "'";
  }
  // A byte of an array read back changed, in a compressed block or in the header before the
  // blocks: zlib's check sum (or the header check) finds it. (The Verts, not read, are VTK's.)
  auto offset_of = [&](const std::string& name) {
    const std::size_t tag = good.find("Name=\"" + name + "\"");
    const std::size_t at = good.find("offset=\"", tag) + 8;
    return data + std::stoul(good.substr(at, good.find('"', at) - at));
  };
  for (std::size_t at : {data + 200, offset_of("position") + 100, offset_of("position") + 5000,
                         offset_of("id") + 1, offset_of("id") + 17}) {
    std::string text = good;
    text[at] = static_cast<char>(text[at] ^ 0x5a);
    write_text(frame, text);
    const std::string message = error_of(read);
    EXPECT_TRUE(message.starts_with(frame.string() + ": DataArray '")) << at << ": " << message;
  }
  auto edited = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    write_text(frame, text);
    return error_of(read);
  };
  // More points than the arrays hold: refused before the particles are allocated.
  EXPECT_EQ(edited("NumberOfPoints=\"2000\"", "NumberOfPoints=\"99999999999\""),
            frame.string() +
                ": point array 'temperature' holds 2000 values, expected 99999999999 (99999999999 "
                "points x 1)");
  EXPECT_EQ(edited(" compressor=\"vtkZLibDataCompressor\"", ""),
            frame.string() +
                ": appended data without compressor=\"vtkZLibDataCompressor\" (as droplet writes "
                "it)");
  EXPECT_EQ(edited("Name=\"id\" NumberOfComponents=\"1\" format=\"appended\" offset=\"",
                   "Name=\"id\" NumberOfComponents=\"1\" format=\"appended\" offset=\"9"),
            frame.string() +
                ": DataArray 'id': offset past the appended data (file truncated or "
                "not droplet's?)");
  const std::string type = edited("type=\"UInt32\" Name=\"id\"", "type=\"Float32\" Name=\"id\"");
  EXPECT_EQ(type, frame.string() + ": point array 'id' is Float32, expected UInt32");
}

TEST_F(FrameIo, SeriesPvdListsTheParticleFramesInOrder) {
  const fs::path pvd = dir_ / "droplet.pvd";
  write_text(
      pvd,
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n"
      "<DataSet timestep=\"0\" part=\"0\" file=\"frames/frame_00000.vtp\"/>\n"
      "<DataSet timestep=\"0.010017121455171241\" part=\"0\" file=\"frames/frame_00001.vtp\"/>\n"
      "<DataSet timestep=\"0\" part=\"1\" file=\"surfaces.vtp\"/>\n"
      "</Collection>\n</VTKFile>\n");
  const auto frames = droplet::read_series_pvd(pvd);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].time, 0.0);
  EXPECT_EQ(frames[0].file, "frames/frame_00000.vtp");
  EXPECT_TRUE(same_bits(frames[1].time, 0.010017121455171241));
  EXPECT_EQ(frames[1].file, "frames/frame_00001.vtp");

  write_text(
      pvd,
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n"
      "<DataSet timestep=\"soon\" part=\"0\" file=\"frames/frame_00000.vtp\"/>\n");
  EXPECT_EQ(error_of([&] { droplet::read_series_pvd(pvd); }),
            pvd.string() + ": no </Collection> (file truncated?)");
  write_text(
      pvd,
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n"
      "<DataSet timestep=\"soon\" part=\"0\" file=\"frames/frame_00000.vtp\"/>\n"
      "</Collection>\n</VTKFile>\n");
  EXPECT_TRUE(error_of([&] {
                droplet::read_series_pvd(pvd);
              }).starts_with(pvd.string() + ": DataSet without a valid timestep"));
  const fs::path missing = dir_ / "none.pvd";
  EXPECT_EQ(error_of([&] { droplet::read_series_pvd(missing); }),
            missing.string() + ": file not found");
}

// Every field of the list (engine/particles.h for_each_field), whatever fields it holds: those
// it puts in frames read back as written, every other one fresh.
TEST_F(FrameIo, EveryFieldOfTheListIsWrittenAndReadBackOrStartsFresh) {
  Particles p;
  p.resize(3);
  double value = 0.5;  // a different value in every field and particle
  droplet::for_each_field(p, [&](const droplet::ParticleField&, auto& array, const auto&) {
    using T = typename std::remove_cvref_t<decltype(array)>::value_type;
    for (T& x : array) {
      value += 1.25;
      if constexpr (std::is_same_v<T, Vec3>)
        x = Vec3(value, -value / 3.0, value * 1e-7);
      else if constexpr (std::is_arithmetic_v<T>)
        x = static_cast<T>(value);
    }
  });
  for (const OutputSpec& how : {kAscii, kFloat64}) {
    SCOPED_TRACE(name_of(how));
    const fs::path frame = dir_ / "frame.vtp";
    droplet::write_particles_vtp(frame, p, how);
    const Particles q = droplet::read_frame(frame);
    ASSERT_EQ(q.size(), p.size());
    int in_frames = 0, fresh_fields = 0;
    droplet::for_each_field(q, [&](const droplet::ParticleField& f, const auto& read,
                                   const auto& fresh) {
      using T = typename std::remove_cvref_t<decltype(read)>::value_type;
      if constexpr (std::is_same_v<T, Vec3> || std::is_arithmetic_v<T>) {
        std::vector<T> written;
        droplet::for_each_field(p, [&](const droplet::ParticleField& g, const auto& array,
                                       const auto&) {
          if constexpr (std::is_same_v<typename std::remove_cvref_t<decltype(array)>::value_type,
                                       T>) {
            if (std::string(g.name) == f.name) written = array;
          }
        });
        const bool framed = f.frames != droplet::InFrames::no;
        (framed ? in_frames : fresh_fields) += 1;
        for (std::size_t i = 0; i < q.size(); ++i)
          EXPECT_EQ(read[i], framed ? written[i] : fresh) << f.name << "[" << i << "]";
      } else {
        ++fresh_fields;
        for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(read[i].count, 0) << f.name;
      }
    });
    EXPECT_GE(in_frames, 14);
    EXPECT_GE(fresh_fields, 2);  // the probe cache at least
  }
}

// Arrays a model does not read (Particles::use) are empty, stay so through resize, add and
// erase_if, and are written to frames as their fresh value (0) for every particle: the frame
// holds the same arrays as one of a model that uses them, and reads back as particles that
// store them all.
TEST_F(FrameIo, ArraysTheModelDoesNotUseAreEmptyAndFramedAsZero) {
  Particles p;
  p.use({.vapour = false, .line_friction = false});
  for (int i = 0; i < 4; ++i) p.add(Vec3(i, 0.0, 0.0), Vec3::Zero(), 20.0, kAnyMass);
  const std::uint8_t remove[] = {0, 1, 0, 0};
  EXPECT_EQ(p.erase_if(remove), 1u);
  ASSERT_EQ(p.size(), 3u);
  EXPECT_TRUE(p.vapour_flux.empty());
  EXPECT_TRUE(p.air_heat.empty());
  EXPECT_TRUE(p.line_friction.empty());
  EXPECT_EQ(p.temperature.size(), 3u);
  Particles full = p;
  full.use({});  // every array stored again: the fresh values
  ASSERT_EQ(full.vapour_flux.size(), 3u);
  full.vapour_flux[1] = 1e-9;  // a value the frame of p must not hold
  for (const OutputSpec& how : {kAscii, kFloat64}) {
    SCOPED_TRACE(name_of(how));
    const fs::path frame = dir_ / "frame.vtp";
    droplet::write_particles_vtp(frame, p, how);
    const Particles q = droplet::read_frame(frame);
    ASSERT_EQ(q.size(), 3u);
    EXPECT_EQ(q.vapour_flux, std::vector<double>(3, 0.0));
    EXPECT_EQ(q.air_heat, std::vector<double>(3, 0.0));
    EXPECT_EQ(q.line_friction, std::vector<double>(3, 0.0));
    EXPECT_EQ(q.position[2], Vec3(3.0, 0.0, 0.0));
    droplet::write_particles_vtp(dir_ / "full.vtp", full, how);
    EXPECT_EQ(droplet::read_frame(dir_ / "full.vtp").vapour_flux[1], 1e-9);
  }
}

}  // namespace
