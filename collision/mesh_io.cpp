// Mesh files through assimp, read in a child process (collision/child_process.h): Debian's
// assimp segfaults or aborts on some malformed files, and a user's file must never crash the
// program. The child flattens the node hierarchy and sends the triangles back through a pipe;
// this process checks what comes back and never holds any assimp state.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <sstream>
#include <string>

#include "collision/child_process.h"
#include "collision/triangle_mesh.h"

namespace droplet::collision {

namespace {

// ---------------------------------------------------------------------------------------------
// The message from the child: magic, then either an error text or the flattened scene.
//   u32 magic, u8 status (0 ok, 1 error)
//   error: string
//   ok: u32 parts, each {string name, string material}; u64 vertices, each 3 f64 (after the
//       node transforms); u64 triangles, each 4 u32 {a, b, c, part}; u32 end marker.
// Strings are u32 length + bytes. Host byte order (the child is this program).
constexpr std::uint32_t kMagic = 0x4d525044;  // "DPRM"
constexpr std::uint32_t kEnd = 0x21444e45;    // "END!"

struct Encoder {
  std::string out;
  template <class T>
  void put(const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put_string(const std::string& s) {
    put(std::uint32_t(s.size()));
    out += s;
  }
};

struct Decoder {
  const std::string& in;
  std::size_t at = 0;
  bool ok = true;
  template <class T>
  T get() {
    T v{};
    if (!ok || in.size() - at < sizeof v) {
      ok = false;
      return v;
    }
    std::memcpy(&v, in.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint32_t>();
    if (!ok || in.size() - at < n) {
      ok = false;
      return {};
    }
    std::string s = in.substr(at, n);
    at += n;
    return s;
  }
  // Whether `count` items of `size` bytes can still follow (guards against absurd counts).
  bool room_for(std::uint64_t count, std::size_t size) {
    if (!ok || count > (in.size() - at) / size) ok = false;
    return ok;
  }
};

// What the child read, flattened into one soup of world-space vertices.
struct RawScene {
  std::vector<std::string> part_names;      // per assimp mesh (aiScene::mMeshes order)
  std::vector<std::string> material_names;  // per assimp mesh: its material's name
  std::vector<Vec3> vertices;               // file units, node transforms applied
  std::vector<std::array<std::uint32_t, 4>> triangles;  // a, b, c, part
};

std::string error_message(const std::string& what) {
  Encoder e;
  e.put(kMagic);
  e.put(std::uint8_t(1));
  e.put_string(what);
  return e.out;
}

// ---- in the child ----

struct Flattener {
  const aiScene& scene;
  RawScene raw;
  std::string error;

  void add(const aiMesh& m, unsigned part, const aiNode& node, const Eigen::Matrix4d& to_world) {
    const auto base = static_cast<std::uint32_t>(raw.vertices.size());
    for (unsigned i = 0; i < m.mNumVertices; ++i) {
      const aiVector3D& v = m.mVertices[i];
      const Vec3 w = (to_world * Vec3(v.x, v.y, v.z).homogeneous()).head<3>();
      if (!w.allFinite() && error.empty())
        error = "node '" + std::string(node.mName.C_Str()) + "' moves a vertex to a non-finite coordinate";
      raw.vertices.push_back(w);
    }
    // A mirroring transform turns the winding, and with it the front side, inside out.
    const bool mirrored = to_world.topLeftCorner<3, 3>().determinant() < 0;
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines are not surfaces
      const std::uint32_t a = base + face.mIndices[0], b = base + face.mIndices[1], c = base + face.mIndices[2];
      raw.triangles.push_back({a, mirrored ? c : b, mirrored ? b : c, part});
    }
  }

  void add(const aiNode& node, const Eigen::Matrix4d& parent) {
    Eigen::Matrix4d local;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) local(r, c) = node.mTransformation[r][c];
    const Eigen::Matrix4d to_world = parent * local;
    for (unsigned i = 0; i < node.mNumMeshes; ++i)
      add(*scene.mMeshes[node.mMeshes[i]], node.mMeshes[i], node, to_world);
    for (unsigned i = 0; i < node.mNumChildren; ++i) add(*node.mChildren[i], to_world);
  }
};

std::string import_in_child(const std::string& path) {
  Assimp::Importer importer;
  // The file's coordinates as stored; the scene says which axis is up (up_axis).
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(path, aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mRootNode == nullptr)
    return error_message(std::string("assimp could not read it: ") + importer.GetErrorString());
  {
    int index = 0;  // counted through all meshes in assimp's order
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      for (unsigned i = 0; i < scene->mMeshes[m]->mNumVertices; ++i, ++index) {
        const aiVector3D& v = scene->mMeshes[m]->mVertices[i];
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
          return error_message("vertex " + std::to_string(index) + " has a non-finite coordinate");
      }
    }
  }
  scene = importer.ApplyPostProcessing(aiProcess_Triangulate);
  if (scene == nullptr)
    return error_message(std::string("assimp could not process it: ") + importer.GetErrorString());

  Flattener flat{*scene, {}, {}};
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& mesh = *scene->mMeshes[m];
    flat.raw.part_names.emplace_back(mesh.mName.C_Str());
    aiString material;
    if (mesh.mMaterialIndex < scene->mNumMaterials &&
        scene->mMaterials[mesh.mMaterialIndex]->Get(AI_MATKEY_NAME, material) == AI_SUCCESS) {
      flat.raw.material_names.emplace_back(material.C_Str());
    } else {
      flat.raw.material_names.emplace_back();
    }
  }
  flat.add(*scene->mRootNode, Eigen::Matrix4d::Identity());
  if (!flat.error.empty()) return error_message(flat.error);

  Encoder e;
  e.put(kMagic);
  e.put(std::uint8_t(0));
  e.put(std::uint32_t(flat.raw.part_names.size()));
  for (std::size_t p = 0; p < flat.raw.part_names.size(); ++p) {
    e.put_string(flat.raw.part_names[p]);
    e.put_string(flat.raw.material_names[p]);
  }
  e.put(std::uint64_t(flat.raw.vertices.size()));
  e.out.reserve(e.out.size() + flat.raw.vertices.size() * 24 + flat.raw.triangles.size() * 16 + 16);
  for (const Vec3& v : flat.raw.vertices) {
    e.put(v.x());
    e.put(v.y());
    e.put(v.z());
  }
  e.put(std::uint64_t(flat.raw.triangles.size()));
  for (const auto& t : flat.raw.triangles) e.out.append(reinterpret_cast<const char*>(t.data()), 16);
  e.put(kEnd);
  return e.out;
}

// ---- in this process ----

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw MeshError(where + ": " + what);
}

RawScene decode(const std::string& where, const std::string& data) {
  auto garbled = [&](const std::string& what) {
    fail(where, "the importer sent back malformed data (" + what + ")");
  };
  Decoder d{data};
  if (d.get<std::uint32_t>() != kMagic || !d.ok) garbled("no header");
  const auto status = d.get<std::uint8_t>();
  if (!d.ok) garbled("no status");
  if (status == 1) {
    std::string what = d.get_string();
    if (!d.ok) garbled("truncated error message");
    fail(where, what);
  }
  if (status != 0) garbled("unknown status " + std::to_string(status));
  RawScene raw;
  const auto parts = d.get<std::uint32_t>();
  if (!d.room_for(parts, 8)) garbled("part count");
  for (std::uint32_t p = 0; p < parts; ++p) {
    raw.part_names.push_back(d.get_string());
    raw.material_names.push_back(d.get_string());
  }
  const auto vertices = d.get<std::uint64_t>();
  if (!d.room_for(vertices, 24)) garbled("vertex count");
  raw.vertices.resize(vertices);
  for (Vec3& v : raw.vertices) {
    const double x = d.get<double>(), y = d.get<double>(), z = d.get<double>();
    v = Vec3(x, y, z);
    if (!v.allFinite()) garbled("a non-finite vertex");
  }
  const auto triangles = d.get<std::uint64_t>();
  if (!d.room_for(triangles, 16)) garbled("triangle count");
  raw.triangles.resize(triangles);
  for (auto& t : raw.triangles) {
    for (auto& i : t) i = d.get<std::uint32_t>();
    if (t[0] >= vertices || t[1] >= vertices || t[2] >= vertices || t[3] >= parts)
      garbled("an index out of range");
  }
  if (d.get<std::uint32_t>() != kEnd || !d.ok) garbled("no end marker");
  if (d.at != data.size()) garbled("trailing bytes");
  return raw;
}

RawScene import_raw(const std::filesystem::path& path, double timeout_seconds) {
  const std::string where = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) fail(where, "file not found");
  if (!std::filesystem::is_regular_file(path, ec)) fail(where, "not a regular file");

  ChildOutcome child;
  try {
    child = run_in_child(
        [&where](int fd) {
          std::string message;
          try {
            message = import_in_child(where);
          } catch (const std::exception& e) {
            message = error_message(std::string("assimp failed: ") + e.what());
          }
          if (!write_all(fd, message)) throw std::runtime_error("pipe closed");
        },
        timeout_seconds);
  } catch (const std::runtime_error& e) {
    fail(where, e.what());
  }
  std::ostringstream seconds;
  switch (child.end) {
    case ChildOutcome::End::timed_out:
      seconds << timeout_seconds;
      fail(where, "the importer (assimp) did not finish within " + seconds.str() +
                      " s and was stopped; the file is malformed or far too large");
    case ChildOutcome::End::signalled:
      fail(where, "the importer (assimp) crashed (" + signal_name(child.code) + ") reading " + where +
                      "; the file is malformed or uses something assimp cannot read");
    case ChildOutcome::End::exited:
      break;
  }
  if (child.code != 0)
    fail(where, "the importer (assimp) exited with code " + std::to_string(child.code) + " reading it");
  return decode(where, child.data);
}

}  // namespace

TriangleMesh load_mesh(const std::filesystem::path& path, const MeshImportOptions& options) {
  const RawScene raw = import_raw(path, options.timeout_seconds);
  const std::string where = path.string();
  TriangleMesh mesh;
  // Exact weld across all meshes and nodes.
  std::map<std::array<double, 3>, int> index_of;
  auto weld = [&](const Vec3& v) {
    const auto [it, inserted] = index_of.try_emplace({v.x(), v.y(), v.z()}, int(mesh.vertices.size()));
    if (inserted) mesh.vertices.push_back(v);
    return it->second;
  };
  for (const auto& t : raw.triangles) {
    const Vec3& a = raw.vertices[t[0]];
    const Vec3& b = raw.vertices[t[1]];
    const Vec3& c = raw.vertices[t[2]];
    const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    // Twice the area against the longest edge squared: zero-area and needle triangles whose
    // height is below round-off of the coordinates have no usable normal.
    if (!((b - a).cross(c - a).norm() > 1e-12 * longest)) continue;
    const int ia = weld(a), ib = weld(b), ic = weld(c);
    mesh.triangles.emplace_back(ia, ib, ic);
  }
  if (mesh.triangles.empty()) fail(where, "contains no triangles");
  mesh.name = path.stem().string();
  return mesh;
}

}  // namespace droplet::collision
