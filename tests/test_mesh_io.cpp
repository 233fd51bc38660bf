#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "collision/child_process.h"
#include "collision/contact.h"
#include "collision/mesh_io_detail.h"
#include "collision/triangle_mesh.h"

namespace droplet::collision {
namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

// The unit cube [lo, lo + 1]: corner i has x, y, z from bits 0, 1, 2 of i.
const Vec3 lo(0.5, 1.5, 2.5);
Vec3 corner(int i) { return lo + Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1); }
// Outward, counter-clockwise quads and the triangles they split into.
const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                         {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
std::vector<Eigen::Vector3i> cube_triangles() {
  std::vector<Eigen::Vector3i> t;
  for (const auto& q : quads) {
    t.emplace_back(q[0], q[1], q[2]);
    t.emplace_back(q[0], q[2], q[3]);
  }
  return t;
}

class MeshIo : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / (std::string("droplet_mesh_io_") + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& bytes) const {
    const fs::path path = dir_ / name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }

  fs::path dir_;
};

std::string cube_obj() {
  // Two objects, so the loader has to flatten several meshes and weld across them.
  std::ostringstream s;
  for (int i = 0; i < 8; ++i) s << "v " << corner(i).transpose() << "\n";
  for (int f = 0; f < 6; ++f) {
    if (f == 0) s << "o bottom_half\n";
    if (f == 3) s << "o top_half\n";
    s << "f " << quads[f][0] + 1 << " " << quads[f][1] + 1 << " " << quads[f][2] + 1 << " "
      << quads[f][3] + 1 << "\n";
  }
  return s.str();
}

std::string cube_ascii_stl() {
  std::ostringstream s;
  s << "solid cube\n";
  for (const Eigen::Vector3i& t : cube_triangles()) {
    s << "facet normal 0 0 0\nouter loop\n";
    for (int k = 0; k < 3; ++k) s << "vertex " << corner(t[k]).transpose() << "\n";
    s << "endloop\nendfacet\n";
  }
  s << "endsolid cube\n";
  return s.str();
}

std::string binary_stl(const std::vector<std::array<Vec3, 3>>& triangles) {
  std::string s(80, ' ');
  s.replace(0, 11, "binary cube");
  auto put = [&s](const auto& value) {
    s.append(reinterpret_cast<const char*>(&value), sizeof(value));
  };
  put(std::uint32_t(triangles.size()));
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) put(0.0f);  // normal
    for (const Vec3& v : t)
      for (int k = 0; k < 3; ++k) put(float(v[k]));
    put(std::uint16_t(0));
  }
  return s;
}

std::string cube_binary_stl() {
  std::vector<std::array<Vec3, 3>> triangles;
  for (const Eigen::Vector3i& t : cube_triangles())
    triangles.push_back({corner(t[0]), corner(t[1]), corner(t[2])});
  return binary_stl(triangles);
}

std::string cube_ascii_ply() {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty "
       "float z\n"
       "element face 6\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 8; ++i) s << corner(i).transpose() << "\n";
  for (const auto& q : quads)
    s << "4 " << q[0] << " " << q[1] << " " << q[2] << " " << q[3] << "\n";
  return s.str();
}

void expect_unit_cube(const TriangleMesh& mesh) {
  EXPECT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.triangles.size(), 12u);
  EXPECT_LT((mesh.bounds_min() - lo).norm(), 1e-12);
  EXPECT_LT((mesh.bounds_max() - (lo + Vec3::Ones())).norm(), 1e-12);

  // The winding survived loading if signs come out right at faces, edges and corners.
  const auto backend = make_fcl_backend({mesh});
  const Vec3 centre = lo + Vec3::Constant(0.5);
  const double range = 1.0;
  EXPECT_NEAR(backend->probe(centre, range).signed_distance, -0.5, 1e-12);
  EXPECT_NEAR(backend->probe(centre + Vec3(0.3, 0.1, 0), range).signed_distance, -0.2, 1e-12);
  EXPECT_NEAR(backend->probe(centre + Vec3(0, 0, 0.7), range).signed_distance, 0.2, 1e-12);
  EXPECT_NEAR(backend->probe(centre + Vec3(0.6, -0.6, 0), range).signed_distance,
              0.1 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(backend->probe(centre + Vec3(0.6, 0.6, 0.6), range).signed_distance,
              0.1 * std::sqrt(3.0), 1e-12);
  EXPECT_LT((backend->probe(centre + Vec3(0, 0, 0.7), range).normal - Vec3::UnitZ()).norm(), 1e-12);
}

TEST_F(MeshIo, ObjCube) {
  const TriangleMesh mesh = load_mesh(write("cube.obj", cube_obj()));
  EXPECT_EQ(mesh.name, "cube");
  expect_unit_cube(mesh);
}

TEST_F(MeshIo, AsciiStlCube) { expect_unit_cube(load_mesh(write("cube.stl", cube_ascii_stl()))); }

TEST_F(MeshIo, BinaryStlCube) {
  expect_unit_cube(load_mesh(write("cube_binary.stl", cube_binary_stl())));
}

TEST_F(MeshIo, AsciiPlyCube) { expect_unit_cube(load_mesh(write("cube.ply", cube_ascii_ply()))); }

// COLLADA, for its node hierarchy: `nodes` is the opening of the nested nodes (each with its
// transform elements), the geometry is instanced in the innermost one.
std::string collada(const std::vector<Vec3>& vertices,
                    const std::vector<Eigen::Vector3i>& triangles,
                    const std::vector<std::string>& nodes) {
  std::ostringstream s;
  s << R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit meter="1"/><up_axis>Y_UP</up_axis></asset>
<library_geometries><geometry id="g"><mesh>
<source id="g-pos"><float_array id="g-pos-array" count=")"
    << 3 * vertices.size() << "\">";
  for (const Vec3& v : vertices) s << v.transpose() << " ";
  s << R"(</float_array>
<technique_common><accessor source="#g-pos-array" count=")"
    << vertices.size() << R"(" stride="3">
<param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
</accessor></technique_common></source>
<vertices id="g-vtx"><input semantic="POSITION" source="#g-pos"/></vertices>
<triangles count=")"
    << triangles.size() << R"("><input semantic="VERTEX" source="#g-vtx" offset="0"/><p>)";
  for (const Eigen::Vector3i& t : triangles) s << t.transpose() << " ";
  s << "</p></triangles>\n</mesh></geometry></library_geometries>\n"
       "<library_visual_scenes><visual_scene id=\"scene\">\n";
  for (const std::string& node : nodes) s << node << "\n";
  s << "<instance_geometry url=\"#g\"/>\n";
  for (std::size_t i = 0; i < nodes.size(); ++i) s << "</node>\n";
  s << "</visual_scene></library_visual_scenes>\n<scene><instance_visual_scene "
       "url=\"#scene\"/></scene>\n</COLLADA>\n";
  return s.str();
}

TEST_F(MeshIo, NodeTransformsAccumulate) {
  const std::string dae =
      collada({Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)}, {Eigen::Vector3i(0, 1, 2)},
              {"<node id=\"parent\"><translate>10 0 0</translate>",
               "<node id=\"child\"><scale>2 2 2</scale>"});
  const TriangleMesh mesh = load_mesh(write("nested.dae", dae));
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_LT((mesh.bounds_min() - Vec3(10, 0, 0)).norm(), 1e-12);
  EXPECT_LT((mesh.bounds_max() - Vec3(12, 2, 0)).norm(), 1e-12);
}

TEST_F(MeshIo, MirroringNodeKeepsTheFrontOutside) {
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i) corners.push_back(corner(i));
  // x -> 2 - x maps the cube onto itself, mirrored.
  const std::string dae =
      collada(corners, cube_triangles(),
              {"<node id=\"mirror\"><translate>2 0 0</translate><scale>-1 1 1</scale>"});
  expect_unit_cube(load_mesh(write("mirrored.dae", dae)));
}

TEST_F(MeshIo, DegenerateTrianglesAreDropped) {
  const std::string extra = "v 9 9 9\nv 10 10 10\nv 11 11 11\nf 9 10 11\nf 1 1 2\n";
  expect_unit_cube(load_mesh(write("cube_with_slivers.obj", cube_obj() + extra)));
}

// ---------------------------------------------------------------------------------------------
// Files that cannot be used: each error names the file.

void expect_mesh_error(const fs::path& path, const std::string& reason) {
  try {
    load_mesh(path);
    ADD_FAILURE() << path << " loaded";
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), testing::StartsWith(path.string() + ": "));
    EXPECT_THAT(e.what(), HasSubstr(reason));
  }
}

std::string garbage(std::size_t size, unsigned seed) {
  std::mt19937 rng(seed);
  std::string s(size, '\0');
  for (char& c : s) c = char(rng() & 0xff);
  return s;
}

TEST_F(MeshIo, MissingFile) { expect_mesh_error(dir_ / "nowhere.stl", "file not found"); }

TEST_F(MeshIo, EmptyFiles) {
  expect_mesh_error(write("empty.obj", ""), "assimp could not read it");
  expect_mesh_error(write("empty.stl", ""), "assimp could not read it");
}

TEST_F(MeshIo, GarbageFiles) {
  expect_mesh_error(write("garbage.obj", garbage(4096, 1)), "assimp could not read it");
  expect_mesh_error(write("garbage.stl", garbage(4096, 2)), "assimp could not read it");
}

TEST_F(MeshIo, NonFiniteCoordinates) {
  expect_mesh_error(write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"),
                    "vertex 2 has a non-finite coordinate");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  expect_mesh_error(write("nan.stl", binary_stl({{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, nan, 0)}})),
                    "non-finite coordinate");
  expect_mesh_error(write("inf.stl", binary_stl({{Vec3(0, 0, 0), Vec3(inf, 0, 0), Vec3(0, 1, 0)}})),
                    "non-finite coordinate");
}

TEST_F(MeshIo, CoordinatesBeyondTheRangeAreRefusedAfterScaling) {
  const std::string far = "v -1e30 0 0\nv 1e30 0 0\nv 0 1 0\nf 1 2 3\n";
  // assimp reads floats: 1e30 as the nearest float.
  expect_mesh_error(write("far.obj", far),
                    "vertex 0 is at (-1.0000000150474662e+30, 0, 0) m, beyond +-1000000 m");
  // 2e6 mm is 2 km: within the range once scaled to metres.
  const std::string mm = "v -2e6 0 0\nv 2e6 0 0\nv 0 1 0\nf 1 2 3\n";
  MeshImportOptions options;
  options.scale = 0.001;
  EXPECT_EQ(import_mesh(write("mm.obj", mm), options).mesh.triangles.size(), 1u);
  expect_mesh_error(write("m.obj", mm), "beyond +-1000000 m");
}

// Found by fuzz/fuzz_mesh.cpp (fuzz/corpus/mesh/weld-hash-overflow.msg): a signed integer
// overflow in the weld's cell hash (UBSan), from a mesh much smaller than its distance from the
// origin. It is imported (welded exactly) or refused; under the sanitizers, without a report.
TEST(MeshImportMessage, FuzzFindingsImportOrFailCleanly) {
  const fs::path corpus = fs::path(DROPLET_SOURCE_DIR) / "fuzz" / "corpus" / "mesh";
  for (const std::string name : {"weld-hash-overflow.msg"}) {
    std::ifstream in(corpus / name, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    const std::string input = bytes.str();
    ASSERT_GT(input.size(), 1u) << name;
    MeshImportOptions options;  // the option byte is 0: metres, z up, everything
    try {
      const ImportedMesh m = detail::import_from_message("x.obj", input.substr(1), options);
      EXPECT_EQ(m.report.triangles, m.mesh.triangles.size()) << name;
    } catch (const MeshError& e) {
      EXPECT_TRUE(std::string(e.what()).starts_with("x.obj: ")) << e.what();
    }
  }
}

TEST_F(MeshIo, NoTriangles) {
  expect_mesh_error(write("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1\nl 1 2\nl 2 3\n"),
                    "contains no triangles");
  // assimp itself rejects a mesh without faces.
  expect_mesh_error(write("vertices_only.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
                    "assimp could not read it");
  expect_mesh_error(write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"),
                    "contains no triangles");
}

// ---------------------------------------------------------------------------------------------
// The importer runs in a child process: whatever it does, this process gets an answer.

TEST(ChildProcess, HandsBackWhatTheChildWrote) {
  const ChildOutcome out =
      run_in_child([](int fd) { write_all(fd, std::string(300000, 'x')); }, 10.0);
  EXPECT_EQ(out.end, ChildOutcome::End::exited);
  EXPECT_EQ(out.code, 0);
  EXPECT_EQ(out.data, std::string(300000, 'x'));  // more than a pipe buffer holds
}

TEST(ChildProcess, ACrashIsReportedWithItsSignal) {
  const ChildOutcome segv = run_in_child([](int) { std::raise(SIGSEGV); }, 10.0);
  EXPECT_EQ(segv.end, ChildOutcome::End::signalled);
  EXPECT_EQ(signal_name(segv.code), "SIGSEGV");
  const ChildOutcome abrt = run_in_child(
      [](int fd) {
        write_all(fd, "half");
        std::abort();
      },
      10.0);
  EXPECT_EQ(abrt.end, ChildOutcome::End::signalled);
  EXPECT_EQ(signal_name(abrt.code), "SIGABRT");
  EXPECT_EQ(abrt.data, "half");
}

TEST(ChildProcess, AHangIsStoppedAtTheTimeout) {
  const auto start = std::chrono::steady_clock::now();
  const ChildOutcome out =
      run_in_child([](int) { std::this_thread::sleep_for(std::chrono::seconds(30)); }, 0.3);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(out.end, ChildOutcome::End::timed_out);
  EXPECT_GE(seconds, 0.3);
  EXPECT_LT(seconds, 5.0);
  // Also when the child closes its end of the pipe and then hangs.
  const ChildOutcome closed = run_in_child(
      [](int fd) {
        ::close(fd);
        std::this_thread::sleep_for(std::chrono::seconds(30));
      },
      0.3);
  EXPECT_EQ(closed.end, ChildOutcome::End::timed_out);
}

TEST(ChildProcess, AThrowingChildExitsWithCode2) {
  const ChildOutcome out = run_in_child([](int) { throw std::runtime_error("no"); }, 10.0);
  EXPECT_EQ(out.end, ChildOutcome::End::exited);
  EXPECT_EQ(out.code, 2);
}

// What the child sends back is checked before it is used: garbage is a MeshError too.
TEST(ChildProcess, GarbageFromTheImporterIsAMeshError) {
  auto bytes = [](const auto&... values) {
    std::string s;
    (s.append(reinterpret_cast<const char*>(&values), sizeof values), ...);
    return s;
  };
  const std::uint32_t magic = 0x4d525044, end = 0x21444e45;
  auto error_of = [](const std::string& data) {
    try {
      detail::decode_import_message("x.obj", data);
    } catch (const MeshError& e) {
      return std::string(e.what());
    }
    return std::string("decoded");
  };
  // A well-formed message: one part "a"/"m", three vertices, one triangle.
  const std::string head = bytes(magic, std::uint8_t(0), std::uint32_t(1), std::uint32_t(1)) + "a" +
                           bytes(std::uint32_t(1)) + "m" + bytes(std::uint64_t(3));
  std::string verts;
  for (double c : {0., 0., 0., 1., 0., 0., 0., 1., 0.}) verts += bytes(c);
  const std::string good = head + verts +
                           bytes(std::uint64_t(1), std::uint32_t(0), std::uint32_t(1),
                                 std::uint32_t(2), std::uint32_t(0), end);
  EXPECT_EQ(detail::decode_import_message("x.obj", good), 1u);
  EXPECT_EQ(error_of(""), "x.obj: the importer sent back malformed data (no header)");
  EXPECT_EQ(error_of(garbage(1000, 5)), "x.obj: the importer sent back malformed data (no header)");
  EXPECT_EQ(error_of(bytes(magic, std::uint8_t(7))),
            "x.obj: the importer sent back malformed data (unknown status 7)");
  EXPECT_EQ(error_of(bytes(magic, std::uint8_t(1), std::uint32_t(4)) + "bad!"), "x.obj: bad!");
  EXPECT_EQ(error_of(bytes(magic, std::uint8_t(1), std::uint32_t(400)) + "bad!"),
            "x.obj: the importer sent back malformed data (truncated error message)");
  EXPECT_EQ(error_of(bytes(magic, std::uint8_t(0), std::uint32_t(0xffffffff))),
            "x.obj: the importer sent back malformed data (part count)");
  for (std::size_t cut = 0; cut < good.size(); ++cut)
    EXPECT_THAT(error_of(good.substr(0, cut)),
                testing::StartsWith("x.obj: the importer sent back malformed data"))
        << cut;
  EXPECT_EQ(error_of(good + "x"), "x.obj: the importer sent back malformed data (trailing bytes)");
  const std::string out_of_range = head + verts +
                                   bytes(std::uint64_t(1), std::uint32_t(0), std::uint32_t(1),
                                         std::uint32_t(3), std::uint32_t(0), end);
  EXPECT_EQ(error_of(out_of_range),
            "x.obj: the importer sent back malformed data (an index out of range)");
  std::string nan_vertex = good;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  nan_vertex.replace(head.size(), 8, bytes(nan));
  EXPECT_EQ(error_of(nan_vertex),
            "x.obj: the importer sent back malformed data (a non-finite vertex)");
}

// Files made to break importers: each is a MeshError naming the file, and this process lives.
void expect_any_mesh_error(const fs::path& path) {
  try {
    load_mesh(path);
    ADD_FAILURE() << path << " loaded";
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), testing::StartsWith(path.string() + ": ")) << e.what();
  }
}

TEST_F(MeshIo, CraftedBadFiles) {
  // A binary STL that promises 1000 triangles and holds 2.
  std::string stl = cube_binary_stl();
  std::uint32_t promised = 1000;
  std::memcpy(stl.data() + 80, &promised, 4);
  expect_any_mesh_error(write("truncated.stl", stl.substr(0, 84 + 2 * 50)));
  expect_any_mesh_error(write("cut.stl", cube_binary_stl().substr(0, 84 + 50 * 5 + 17)));
  // PLY headers that lie.
  expect_any_mesh_error(
      write("header.ply",
            "ply\nformat ascii 1.0\nelement vertex 99999\nproperty float x\nend_header\n1 2 3\n"));
  expect_any_mesh_error(
      write("noformat.ply",
            "ply\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"));
  expect_any_mesh_error(
      write("binary.ply",
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
            "property float y\nproperty float z\nelement face 1\n"
            "property list uchar int vertex_indices\nend_header\n" +
                garbage(20, 7)));
  expect_any_mesh_error(
      write("listbomb.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uint int vertex_indices\n"
            "end_header\n0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n"));
  // Random bytes under the extensions of several importers, and empty files.
  unsigned seed = 10;
  for (const char* ext :
       {".3mf", ".ply", ".obj", ".stl", ".glb", ".gltf", ".fbx", ".dae", ".3ds", ".off"}) {
    expect_any_mesh_error(write(std::string("random") + ext, garbage(2048, ++seed)));
    expect_any_mesh_error(write(std::string("empty") + ext, ""));
  }
  // A zip that is not a 3MF package, a glTF that points outside its buffer.
  expect_any_mesh_error(write("notzip.3mf", "PK\x03\x04" + garbage(500, 99)));
  expect_any_mesh_error(write(
      "bad.gltf",
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":1000000,"uri":"data:application/octet-stream;base64,AAAA"}],)"
      R"("bufferViews":[{"buffer":0,"byteLength":1000000}],"accessors":[{"bufferView":0,"componentType":5126,"count":83333,"type":"VEC3"}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})"));
  // An OBJ whose faces point at vertices that do not exist.
  expect_any_mesh_error(write("faces.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\nf -9 2 1\n"));
  // NaN and infinity in an OBJ.
  expect_mesh_error(write("nan2.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n"),
                    "non-finite coordinate");
  expect_mesh_error(write("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n"),
                    "non-finite coordinate");
  expect_mesh_error(write("huge.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n"),
                    "non-finite coordinate");
}

// ---------------------------------------------------------------------------------------------
// Provenance, clean-up and the report.

// A plate of n x n quads on [0, n]^2 at z = 0 (upward normals), minus the quads in `holes`
// (indices j * n + i), as OBJ text.
std::string plate_obj(int n, const std::vector<int>& holes = {}) {
  std::ostringstream s;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s << "v " << i << " " << j << " 0\n";
  auto v = [n](int i, int j) { return j * (n + 1) + i + 1; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      if (std::find(holes.begin(), holes.end(), j * n + i) == holes.end())
        s << "f " << v(i, j) << " " << v(i + 1, j) << " " << v(i + 1, j + 1) << " " << v(i, j + 1)
          << "\n";
  return s.str();
}

TEST_F(MeshIo, ClosedCubeHasNoBoundaryAndTheStlCornersAreWelded) {
  // An STL repeats every corner: 36 file vertices become 8, 28 welded.
  const ImportedMesh m = import_mesh(write("cube.stl", cube_ascii_stl()));
  EXPECT_EQ(m.report.triangles, 12u);
  EXPECT_EQ(m.report.vertices, 8u);
  EXPECT_EQ(m.report.welded, 28u);
  EXPECT_EQ(m.report.dropped, 0u);
  EXPECT_EQ(m.report.boundary_edges, 0u);
  EXPECT_EQ(m.report.holes, 0u);
  EXPECT_EQ(m.report.non_manifold_edges, 0u);
  EXPECT_LT((m.report.bounds_min - lo).norm(), 1e-12);
  EXPECT_LT((m.report.bounds_max - (lo + Vec3::Ones())).norm(), 1e-12);
  EXPECT_NEAR(m.report.weld_tolerance, kWeldRelativeTolerance * std::sqrt(3.0), 1e-15);
}

TEST_F(MeshIo, OpenPlateHasOneBoundaryLoopAndEachHoleAddsOne) {
  const MeshReport plate = import_mesh(write("plate.obj", plate_obj(4))).report;
  EXPECT_EQ(plate.triangles, 32u);
  EXPECT_EQ(plate.boundary_edges, 16u);
  EXPECT_EQ(plate.holes, 1u);  // the rim
  // Two interior quads removed, not touching each other or the rim: two more loops of 4 edges.
  const MeshReport holed =
      import_mesh(write("holed.obj", plate_obj(5, {1 * 5 + 1, 3 * 5 + 3}))).report;
  EXPECT_EQ(holed.triangles, 46u);
  EXPECT_EQ(holed.boundary_edges, 20u + 8u);
  EXPECT_EQ(holed.holes, 3u);
  EXPECT_EQ(holed.non_manifold_edges, 0u);
}

TEST_F(MeshIo, NonManifoldEdgesAreCountedNotRepaired) {
  // Three triangles on the edge (0,0,0)-(1,0,0): a fin.
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0.5 1 0\nv 0.5 -1 0\nv 0.5 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";
  const MeshReport r = import_mesh(write("fin.obj", obj)).report;
  EXPECT_EQ(r.triangles, 3u);
  EXPECT_EQ(r.non_manifold_edges, 1u);
  EXPECT_EQ(r.boundary_edges, 6u);
}

TEST_F(MeshIo, VerticesWithinTheToleranceAreWeldedAndFartherOnesAreNot) {
  // Two triangles meeting along x = 1; the second's copy of the shared edge is off by d.
  auto two = [](double d) {
    std::ostringstream s;
    s.precision(17);
    s << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv " << 1 + d << " " << d << " 0\nv 2 0 0\nv " << 1 + d << " "
      << 1 + d << " 0\nf 1 2 3\nf 4 5 6\n";
    return s.str();
  };
  // The documented tolerance, 1e-6 of the bounding box's diagonal (bbox 2 x 1), written out
  // rather than taken from kWeldRelativeTolerance, so that a change of the constant shows.
  const double tol = 1e-6 * std::sqrt(5.0);
  const MeshReport near = import_mesh(write("near.obj", two(0.3 * tol))).report;
  EXPECT_EQ(near.vertices, 4u);
  EXPECT_EQ(near.welded, 2u);
  EXPECT_EQ(near.boundary_edges, 4u);
  // Right at the tolerance: offsets (d, d) are sqrt(2) d apart, so 0.68 tol welds and 0.74 tol
  // (1.05 tol apart) does not.
  EXPECT_EQ(import_mesh(write("within.obj", two(0.68 * tol))).report.welded, 2u);
  EXPECT_EQ(import_mesh(write("beyond.obj", two(0.74 * tol))).report.welded, 0u);
  const MeshReport far = import_mesh(write("far.obj", two(3 * tol))).report;
  EXPECT_EQ(far.vertices, 6u);
  EXPECT_EQ(far.welded, 0u);
  EXPECT_EQ(far.boundary_edges, 6u);  // a crack: both edges stay boundary
}

// Each triangle of a 12 x 12 plate written with its own copies of its corners, each copy moved
// by up to tol/4 along each axis: copies of one corner are within tol of each other wherever
// they fall in the welder's grid of cells (many pairs straddle a cell border, in every
// direction), so every corner is welded to one vertex; corners are far apart and stay apart.
TEST_F(MeshIo, JitteredCopiesOfEachCornerWeldAcrossTheCellBorders) {
  const int n = 12;
  const double tol = 1e-6 * std::sqrt(2.0 * n * n);  // bbox n x n (to within the jitter)
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.25 * tol, 0.25 * tol);
  std::ostringstream obj;
  obj.precision(17);
  int vertex = 0;
  auto corner = [&](int i, int j) {
    obj << "v " << i + jitter(rng) << " " << j + jitter(rng) << " " << jitter(rng) << "\n";
    return ++vertex;
  };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = corner(i, j), b = corner(i + 1, j), c = corner(i + 1, j + 1);
      obj << "f " << a << " " << b << " " << c << "\n";
      const int d = corner(i, j), e = corner(i + 1, j + 1), f = corner(i, j + 1);
      obj << "f " << d << " " << e << " " << f << "\n";
    }
  const MeshReport r = import_mesh(write("jittered.obj", obj.str())).report;
  EXPECT_EQ(r.vertices, std::size_t((n + 1) * (n + 1)));
  EXPECT_EQ(r.welded, std::size_t(6 * n * n - (n + 1) * (n + 1)));
  EXPECT_EQ(r.boundary_edges, std::size_t(4 * n));
  EXPECT_EQ(r.holes, 1u);
}

TEST_F(MeshIo, DegenerateTrianglesAreCounted) {
  const std::string extra = "v 9 9 9\nv 10 10 10\nv 11 11 11\nf 9 10 11\nf 1 1 2\n";
  const MeshReport r = import_mesh(write("slivers.obj", cube_obj() + extra)).report;
  EXPECT_EQ(r.dropped, 2u);
  EXPECT_EQ(r.triangles, 12u);
}

std::string two_material_obj() {
  // The cube's lower three faces in material "steel" (object bottom_half), the upper three in
  // "rubber" (object top_half).
  std::string obj = cube_obj();
  obj = "mtllib two.mtl\n" + obj;
  obj.replace(obj.find("o bottom_half\n"), 14, "o bottom_half\nusemtl steel\n");
  obj.replace(obj.find("o top_half\n"), 11, "o top_half\nusemtl rubber\n");
  return obj;
}
const char* const kTwoMtl = "newmtl steel\nKd 0.5 0.5 0.5\nnewmtl rubber\nKd 0.1 0.1 0.1\n";

TEST_F(MeshIo, EachTriangleKeepsItsPartAndMaterial) {
  write("two.mtl", kTwoMtl);
  const ImportedMesh m = import_mesh(write("two.obj", two_material_obj()));
  ASSERT_EQ(m.mesh.part.size(), m.mesh.triangles.size());
  ASSERT_EQ(m.report.parts.size(), 2u);
  std::map<std::string, std::string> material_of;
  for (const MeshPart& p : m.report.parts) {
    material_of[p.name] = p.material;
    EXPECT_EQ(p.triangles, 6u) << p.name;
    EXPECT_TRUE(p.selected);
  }
  EXPECT_EQ(material_of["bottom_half"], "steel");
  EXPECT_EQ(material_of["top_half"], "rubber");
  // bottom_half holds quads 0, 1, 2: the faces z = lo.z, z = lo.z + 1 and y = lo.y.
  for (std::size_t t = 0; t < m.mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = m.mesh.triangles[t];
    const Vec3 centre =
        (m.mesh.vertices[tri[0]] + m.mesh.vertices[tri[1]] + m.mesh.vertices[tri[2]]) / 3;
    const bool steel = std::abs(centre.z() - lo.z()) < 1e-12 ||
                       std::abs(centre.z() - lo.z() - 1) < 1e-12 ||
                       std::abs(centre.y() - lo.y()) < 1e-12;
    EXPECT_EQ(m.mesh.material_names[std::size_t(m.mesh.part[t])], steel ? "steel" : "rubber") << t;
  }
}

TEST_F(MeshIo, PartsAndMaterialsSelectTriangles) {
  write("two.mtl", kTwoMtl);
  const fs::path obj = write("two.obj", two_material_obj());
  const ImportedMesh top = import_mesh(obj, {.parts = {"top_half"}});
  EXPECT_EQ(top.report.triangles, 6u);
  EXPECT_EQ(top.report.holes, 1u);  // half a cube: one rim
  EXPECT_FALSE(top.report.parts[0].selected && top.report.parts[1].selected);
  EXPECT_EQ(import_mesh(obj, {.materials = {"steel"}}).report.triangles, 6u);
  EXPECT_EQ(import_mesh(obj, {.materials = {"steel", "rubber"}}).report.triangles, 12u);
  try {
    import_mesh(obj, {.parts = {"lid"}});
    ADD_FAILURE() << "selected a part that is not there";
  } catch (const MeshSelectionError& e) {
    EXPECT_EQ(e.field, "parts");
    EXPECT_EQ(
        std::string(e.what()),
        obj.string() +
            ": has no mesh (part) named \"lid\"; expected one of: \"bottom_half\", \"top_half\"");
  }
  try {
    import_mesh(obj, {.materials = {"glass"}});
    ADD_FAILURE() << "selected a material that is not there";
  } catch (const MeshSelectionError& e) {
    EXPECT_EQ(e.field, "materials");
    EXPECT_THAT(e.what(),
                HasSubstr("no material named \"glass\"; expected one of: \"steel\", \"rubber\""));
  }
  // Both selections at once keep what both allow: nothing here.
  try {
    import_mesh(obj, {.parts = {"top_half"}, .materials = {"steel"}});
    ADD_FAILURE() << "an empty selection loaded";
  } catch (const MeshError& e) {
    EXPECT_EQ(std::string(e.what()),
              obj.string() + ": contains no triangles in the selected parts / materials");
  }
}

TEST_F(MeshIo, UnitsAndUpAxis) {
  const fs::path obj = write("cube.obj", cube_obj());
  const MeshReport mm = import_mesh(obj, {.scale = 1e-3}).report;
  EXPECT_LT((mm.bounds_min - 1e-3 * lo).norm(), 1e-15);
  EXPECT_LT((mm.bounds_max - 1e-3 * (lo + Vec3::Ones())).norm(), 1e-15);
  // y up: (x, y, z) -> (x, -z, y).
  const ImportedMesh y = import_mesh(obj, {.up_axis = UpAxis::y});
  EXPECT_LT((y.report.bounds_min - Vec3(lo.x(), -lo.z() - 1, lo.y())).norm(), 1e-12);
  EXPECT_LT((y.report.bounds_max - Vec3(lo.x() + 1, -lo.z(), lo.y() + 1)).norm(), 1e-12);
  // A rotation keeps the winding: the turned cube still has its front outside.
  const auto backend = make_fcl_backend({y.mesh});
  const Vec3 centre = 0.5 * (y.report.bounds_min + y.report.bounds_max);
  EXPECT_NEAR(backend->probe(centre, 1.0).signed_distance, -0.5, 1e-12);
  EXPECT_NEAR(backend->probe(centre + Vec3(0, 0, 0.7), 1.0).signed_distance, 0.2, 1e-12);
}

// glTF 2.0 with two meshes in two materials under a translating parent node, the buffer as a
// data URI (`glb` false) or as the binary chunk of a GLB container.
std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n =
        std::uint32_t(std::uint8_t(bytes[i])) << 16 |
        (i + 1 < bytes.size() ? std::uint32_t(std::uint8_t(bytes[i + 1])) << 8 : 0) |
        (i + 2 < bytes.size() ? std::uint32_t(std::uint8_t(bytes[i + 2])) : 0);
    out += table[n >> 18 & 63];
    out += table[n >> 12 & 63];
    out += i + 1 < bytes.size() ? table[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? table[n & 63] : '=';
  }
  return out;
}

std::string gltf(bool glb) {
  // Two unit right triangles in the z = 0 plane: "left" at x in [0, 1], "right" at x in [2, 3].
  std::string bin;
  auto put = [&bin](const auto& v) { bin.append(reinterpret_cast<const char*>(&v), sizeof v); };
  for (float x0 : {0.0f, 2.0f})
    for (const auto& p :
         {std::array{x0, 0.0f, 0.0f}, std::array{x0 + 1, 0.0f, 0.0f}, std::array{x0, 1.0f, 0.0f}})
      for (float c : p) put(c);
  std::ostringstream j;
  j << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)"
    << R"("nodes":[{"name":"root","translation":[0,0,5],"children":[1,2]},{"name":"l","mesh":0},{"name":"r","mesh":1}],)"
    << R"("materials":[{"name":"steel"},{"name":"rubber"}],)"
    << R"("meshes":[{"name":"left","primitives":[{"attributes":{"POSITION":0},"material":0}]},)"
    << R"({"name":"right","primitives":[{"attributes":{"POSITION":1},"material":1}]}],)"
    << R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},)"
    << R"({"bufferView":0,"byteOffset":36,"componentType":5126,"count":3,"type":"VEC3","min":[2,0,0],"max":[3,1,0]}],)"
    << R"("bufferViews":[{"buffer":0,"byteLength":72}],)";
  if (!glb) {
    j << R"("buffers":[{"byteLength":72,"uri":"data:application/octet-stream;base64,)"
      << base64(bin) << R"("}]})";
    return j.str();
  }
  j << R"("buffers":[{"byteLength":72}]})";
  std::string json = j.str();
  while (json.size() % 4 != 0) json += ' ';
  std::string out;
  auto put32 = [&out](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  put32(0x46546C67);  // "glTF"
  put32(2);
  put32(std::uint32_t(12 + 8 + json.size() + 8 + bin.size()));
  put32(std::uint32_t(json.size()));
  put32(0x4E4F534A);  // "JSON"
  out += json;
  put32(std::uint32_t(bin.size()));
  put32(0x004E4942);  // "BIN\0"
  out += bin;
  return out;
}

void expect_two_triangles(const ImportedMesh& m) {
  EXPECT_EQ(m.report.triangles, 2u);
  EXPECT_LT((m.report.bounds_min - Vec3(0, 0, 5)).norm(), 1e-6);  // the parent's translation
  EXPECT_LT((m.report.bounds_max - Vec3(3, 1, 5)).norm(), 1e-6);
  ASSERT_EQ(m.report.parts.size(), 2u);
  EXPECT_EQ(m.report.parts[0].name, "left");
  EXPECT_EQ(m.report.parts[0].material, "steel");
  EXPECT_EQ(m.report.parts[1].name, "right");
  EXPECT_EQ(m.report.parts[1].material, "rubber");
  EXPECT_EQ(m.report.holes, 2u);
}

TEST_F(MeshIo, GltfAndGlb) {
  expect_two_triangles(import_mesh(write("two.gltf", gltf(false))));
  expect_two_triangles(import_mesh(write("two.glb", gltf(true))));
}

// Files on which Debian's assimp 5.2.5 itself fails hard (tests/data/README.md).
const fs::path kData = fs::path(DROPLET_SOURCE_DIR) / "tests" / "data";

TEST(MeshImportIsolation, AnImporterThatAbortsIsAMeshError) {
  // assimp's 3MF reader hits ai_assert (abort) when the package names a model part it lacks.
  expect_mesh_error(
      kData / "missing_model.3mf",
      "the importer (assimp) crashed (SIGABRT) reading " + (kData / "missing_model.3mf").string());
}

TEST(MeshImportIsolation, AnImporterThatHangsIsStopped) {
  // A binary PLY face whose vertex list claims 2^31 - 1 entries: assimp reads on and on.
  const fs::path ply = kData / "endless_face_list.ply";
  const auto start = std::chrono::steady_clock::now();
  try {
    load_mesh(ply, MeshImportOptions{.timeout_seconds = 1.0});
    ADD_FAILURE() << "loaded";
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), testing::StartsWith(ply.string() +
                                              ": the importer (assimp) did not finish within 1 s"));
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
}

TEST_F(MeshIo, APlyHeaderCutShortIsStopped) {
  // assimp 5.2.5 does not return on a PLY header that ends before end_header.
  const fs::path ply = write(
      "cut_header.ply", std::string("ply\nformat ascii 1.0\nelement vertex 3\n") + "\x01\x02\x03");
  try {
    load_mesh(ply, MeshImportOptions{.timeout_seconds = 1.0});
    ADD_FAILURE() << "loaded";
  } catch (const MeshError& e) {
    EXPECT_THAT(e.what(), testing::StartsWith(ply.string() +
                                              ": the importer (assimp) did not finish within 1 s"));
  }
}

TEST(MeshImportIsolation, AThreeMfFileLoads) {
  const TriangleMesh mesh = load_mesh(kData / "triangle.3mf");
  ASSERT_EQ(mesh.triangles.size(), 1u);
  EXPECT_EQ(mesh.vertices.size(), 3u);
}

}  // namespace
}  // namespace droplet::collision
