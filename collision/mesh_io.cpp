// Mesh files through assimp, read in a child process (collision/child_process.h): Debian's
// assimp segfaults or aborts on some malformed files, and a user's file must never crash the
// program. The child flattens the node hierarchy and sends the triangles back through a pipe;
// this process checks what comes back and never holds any assimp state.
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <unordered_map>

#include "collision/child_process.h"
#include "collision/mesh_io_detail.h"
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
  std::vector<std::string> part_names;                  // per assimp mesh (aiScene::mMeshes order)
  std::vector<std::string> material_names;              // per assimp mesh: its material's name
  std::vector<Vec3> vertices;                           // file units, node transforms applied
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
        error = "node '" + std::string(node.mName.C_Str()) +
                "' moves a vertex to a non-finite coordinate";
      raw.vertices.push_back(w);
    }
    // A mirroring transform turns the winding, and with it the front side, inside out.
    const bool mirrored = to_world.topLeftCorner<3, 3>().determinant() < 0;
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines are not surfaces
      const std::uint32_t a = base + face.mIndices[0], b = base + face.mIndices[1],
                          c = base + face.mIndices[2];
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
  for (const auto& t : flat.raw.triangles)
    e.out.append(reinterpret_cast<const char*>(t.data()), 16);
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
  // The importer's tree and the triangles sent back each take several times the file.
  constexpr std::uintmax_t kMaxMeshBytes = std::uintmax_t(2) << 30;
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (!ec && bytes > kMaxMeshBytes)
    fail(where, "is " + std::to_string(bytes) + " bytes, more than the 2 GiB a mesh file can be");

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
      fail(where, "the importer (assimp) crashed (" + signal_name(child.code) + ") reading " +
                      where + "; the file is malformed or uses something assimp cannot read");
    case ChildOutcome::End::exited:
      break;
  }
  if (child.code != 0)
    fail(where,
         "the importer (assimp) exited with code " + std::to_string(child.code) + " reading it");
  return decode(where, child.data);
}

std::string quoted_list(const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "\"" : ", \"") + n + "\"";
  return list.empty() ? "(none)" : list;
}

// Grid hashing with cells of the tolerance: a vertex joins the first earlier one within
// `tol` found among the 27 cells around it.
class Welder {
 public:
  explicit Welder(double tol) : tol_(tol) {}

  // Index (into points()) of the vertex v becomes.
  int add(const Vec3& v) {
    if (tol_ <= 0) return add_exact(v);
    const Key k = key(v);
    if (const int found = find_in(k, v); found >= 0) return found;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          if (const int found = find_in({k[0] + dx, k[1] + dy, k[2] + dz}, v); found >= 0)
            return found;
        }
    const int index = int(points_.size());
    points_.push_back(v);
    next_.push_back(-1);
    auto [it, inserted] = head_.try_emplace(k, index);
    if (!inserted) {
      next_[index] = it->second;
      it->second = index;
    }
    return index;
  }
  const std::vector<Vec3>& points() const { return points_; }

 private:
  using Key = std::array<std::int64_t, 3>;
  struct Hash {
    std::size_t operator()(const Key& k) const {
      // Unsigned: the products wrap (a signed overflow here was undefined behaviour, found by
      // fuzz/fuzz_mesh.cpp).
      return std::size_t(std::uint64_t(k[0]) * 73856093u ^ std::uint64_t(k[1]) * 19349663u ^
                         std::uint64_t(k[2]) * 83492791u);
    }
  };
  Key key(const Vec3& v) const {
    return {std::int64_t(std::floor(v.x() / tol_)), std::int64_t(std::floor(v.y() / tol_)),
            std::int64_t(std::floor(v.z() / tol_))};
  }
  int find_in(const Key& k, const Vec3& v) const {
    const auto it = head_.find(k);
    if (it == head_.end()) return -1;
    for (int i = it->second; i >= 0; i = next_[std::size_t(i)])
      if ((points_[std::size_t(i)] - v).squaredNorm() <= tol_ * tol_) return i;
    return -1;
  }
  int add_exact(const Vec3& v) {
    const Key k{std::bit_cast<std::int64_t>(v.x()), std::bit_cast<std::int64_t>(v.y()),
                std::bit_cast<std::int64_t>(v.z())};
    const auto [it, inserted] = head_.try_emplace(k, int(points_.size()));
    if (inserted) points_.push_back(v);
    return it->second;
  }

  double tol_;
  std::vector<Vec3> points_;
  std::vector<int> next_;
  std::unordered_map<Key, int, Hash> head_;
};

}  // namespace

std::size_t detail::decode_import_message(const std::string& where, const std::string& data) {
  return decode(where, data).triangles.size();
}

MeshReport analyse_mesh(const TriangleMesh& mesh) {
  MeshReport r;
  r.triangles = mesh.triangles.size();
  r.vertices = mesh.vertices.size();
  if (!mesh.vertices.empty()) {
    r.bounds_min = mesh.bounds_min();
    r.bounds_max = mesh.bounds_max();
  }
  // Every edge as (low, high) vertex index, sorted: equal edges end up side by side.
  std::vector<std::uint64_t> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const auto a = std::uint32_t(t[k]), b = std::uint32_t(t[(k + 1) % 3]);
      edges.push_back(std::uint64_t(std::min(a, b)) << 32 | std::max(a, b));
    }
  }
  std::sort(edges.begin(), edges.end());
  // Boundary loops: connected groups of boundary edges (union-find over their vertices).
  std::vector<int> parent(mesh.vertices.size(), -1);
  auto root = [&parent](int v) {
    while (parent[std::size_t(v)] != v)
      v = parent[std::size_t(v)] = parent[std::size_t(parent[std::size_t(v)])];
    return v;
  };
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    const std::size_t count = j - i;
    if (count == 1) {
      ++r.boundary_edges;
      const int a = int(edges[i] >> 32), b = int(edges[i] & 0xffffffffu);
      for (const int v : {a, b})
        if (parent[std::size_t(v)] < 0) parent[std::size_t(v)] = v;
      const int ra = root(a), rb = root(b);
      if (ra != rb) parent[std::size_t(ra)] = rb;
    } else if (count > 2) {
      ++r.non_manifold_edges;
    }
    i = j;
  }
  for (std::size_t v = 0; v < parent.size(); ++v)
    if (parent[v] >= 0 && root(int(v)) == int(v)) ++r.holes;
  return r;
}

namespace {

ImportedMesh finish_import(RawScene raw, const std::string& where,
                           const MeshImportOptions& options);

}  // namespace

ImportedMesh detail::import_from_message(const std::string& where, const std::string& data,
                                         const MeshImportOptions& options) {
  return finish_import(decode(where, data), where, options);
}

std::string detail::import_message_in_process(const std::filesystem::path& path) {
  return import_in_child(path.string());
}

ImportedMesh import_mesh(const std::filesystem::path& path, const MeshImportOptions& options) {
  ImportedMesh out =
      finish_import(import_raw(path, options.timeout_seconds), path.string(), options);
  out.mesh.name = path.stem().string();
  return out;
}

namespace {

ImportedMesh finish_import(RawScene raw, const std::string& where,
                           const MeshImportOptions& options) {
  if (!(options.scale > 0) || !std::isfinite(options.scale))
    fail(where, "the scale must be a positive finite number");

  // Which parts to keep; a name the file lacks is an error that lists what it has.
  const std::size_t parts = raw.part_names.size();
  std::vector<bool> keep(parts, true);
  auto select = [&](const std::vector<std::string>& wanted, const std::vector<std::string>& have,
                    const char* field, const char* what) {
    if (wanted.empty()) return;
    for (const std::string& w : wanted) {
      if (std::find(have.begin(), have.end(), w) == have.end()) {
        std::vector<std::string> unique;
        for (const std::string& h : have)
          if (std::find(unique.begin(), unique.end(), h) == unique.end()) unique.push_back(h);
        throw MeshSelectionError(where + ": has no " + what + " named \"" + w +
                                     "\"; expected one of: " + quoted_list(unique),
                                 field);
      }
    }
    for (std::size_t p = 0; p < parts; ++p)
      if (std::find(wanted.begin(), wanted.end(), have[p]) == wanted.end()) keep[p] = false;
  };
  select(options.parts, raw.part_names, "parts", "mesh (part)");
  select(options.materials, raw.material_names, "materials", "material");

  // To metres and z up.
  Eigen::Matrix3d to_ours = options.scale * Eigen::Matrix3d::Identity();
  if (options.up_axis == UpAxis::y)
    to_ours = options.scale * Eigen::Matrix3d{{1, 0, 0}, {0, 0, -1}, {0, 1, 0}};
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  std::vector<bool> used(raw.vertices.size(), false);
  for (const auto& t : raw.triangles) {
    if (!keep[t[3]]) continue;
    for (int k = 0; k < 3; ++k) used[t[std::size_t(k)]] = true;
  }
  for (std::size_t v = 0; v < raw.vertices.size(); ++v) {
    raw.vertices[v] = to_ours * raw.vertices[v];
    if (!raw.vertices[v].allFinite()) fail(where, "a vertex is not finite after scaling to metres");
    if (used[v]) lo = lo.cwiseMin(raw.vertices[v]), hi = hi.cwiseMax(raw.vertices[v]);
  }
  check_coordinate_range(raw.vertices, used, where);

  ImportedMesh out;
  MeshReport& report = out.report;
  TriangleMesh& mesh = out.mesh;
  mesh.part_names = raw.part_names;
  mesh.material_names = raw.material_names;
  const double diagonal = std::isfinite(lo.x()) ? (hi - lo).norm() : 0.0;
  report.weld_tolerance = kWeldRelativeTolerance * diagonal;
  // Cells of the tolerance must be countable in 62 bits for every vertex (the cast of a larger
  // cell index to an integer is undefined): a mesh far smaller than its distance from the
  // origin has nothing to weld within round-off, so it is welded exactly (found by fuzz_mesh).
  const double reach =
      std::isfinite(lo.x()) ? std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()) : 0.0;
  if (!(reach / report.weld_tolerance < 0x1p62)) report.weld_tolerance = 0.0;

  // Weld the used vertices, then drop triangles without area.
  Welder welder(report.weld_tolerance);
  std::vector<int> welded_index(raw.vertices.size(), -1);
  std::size_t used_count = 0;
  for (std::size_t v = 0; v < raw.vertices.size(); ++v) {
    if (!used[v]) continue;
    ++used_count;
    welded_index[v] = welder.add(raw.vertices[v]);
  }
  report.welded = used_count - welder.points().size();
  const std::vector<Vec3>& points = welder.points();
  std::vector<int> final_index(points.size(), -1);
  for (const auto& t : raw.triangles) {
    if (!keep[t[3]]) continue;
    const int ia = welded_index[t[0]], ib = welded_index[t[1]], ic = welded_index[t[2]];
    const Vec3& a = points[std::size_t(ia)];
    const Vec3& b = points[std::size_t(ib)];
    const Vec3& c = points[std::size_t(ic)];
    const double longest =
        std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    // Twice the area against the longest edge squared: zero-area and needle triangles whose
    // height is below round-off of the coordinates have no usable normal.
    if (ia == ib || ib == ic || ic == ia || !((b - a).cross(c - a).norm() > 1e-12 * longest)) {
      ++report.dropped;
      continue;
    }
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      int& f = final_index[std::size_t(std::array{ia, ib, ic}[std::size_t(k)])];
      if (f < 0) {
        f = int(mesh.vertices.size());
        mesh.vertices.push_back(points[std::size_t(std::array{ia, ib, ic}[std::size_t(k)])]);
      }
      tri[k] = f;
    }
    mesh.triangles.push_back(tri);
    mesh.part.push_back(int(t[3]));
  }
  if (mesh.triangles.empty()) {
    std::string why = "contains no triangles";
    if (report.dropped > 0)
      why += " (" + std::to_string(report.dropped) + " without area were dropped)";
    if (!options.parts.empty() || !options.materials.empty())
      why += " in the selected parts / materials";
    fail(where, why);
  }

  const MeshReport edges = analyse_mesh(mesh);
  report.triangles = edges.triangles;
  report.vertices = edges.vertices;
  report.boundary_edges = edges.boundary_edges;
  report.holes = edges.holes;
  report.non_manifold_edges = edges.non_manifold_edges;
  report.bounds_min = edges.bounds_min;
  report.bounds_max = edges.bounds_max;
  for (std::size_t p = 0; p < parts; ++p)
    report.parts.push_back({raw.part_names[p], raw.material_names[p], 0, bool(keep[p])});
  for (const int p : mesh.part) ++report.parts[std::size_t(p)].triangles;
  return out;
}

}  // namespace

TriangleMesh load_mesh(const std::filesystem::path& path, const MeshImportOptions& options) {
  return import_mesh(path, options).mesh;
}

}  // namespace droplet::collision
