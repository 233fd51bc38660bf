#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <cmath>
#include <map>
#include <string>

#include "collision/triangle_mesh.h"

namespace droplet::collision {

namespace {

struct Loader {
  std::string where;  // the file path, which starts every error message
  TriangleMesh mesh;
  std::map<std::array<double, 3>, int> index_of;  // exact weld across all meshes and nodes

  [[noreturn]] void fail(const std::string& what) const { throw MeshError(where + ": " + what); }

  void check_finite(const aiScene& scene) const {
    int index = 0;  // counted through all meshes in assimp's order
    for (unsigned m = 0; m < scene.mNumMeshes; ++m) {
      for (unsigned i = 0; i < scene.mMeshes[m]->mNumVertices; ++i, ++index) {
        const aiVector3D& v = scene.mMeshes[m]->mVertices[i];
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
          fail("vertex " + std::to_string(index) + " has a non-finite coordinate");
      }
    }
  }

  int weld(const Vec3& v) {
    const auto [it, inserted] = index_of.try_emplace({v.x(), v.y(), v.z()}, int(mesh.vertices.size()));
    if (inserted) mesh.vertices.push_back(v);
    return it->second;
  }

  void add(const aiMesh& m, const aiNode& node, const Eigen::Matrix4d& to_world) {
    std::vector<Vec3> world(m.mNumVertices);
    for (unsigned i = 0; i < m.mNumVertices; ++i) {
      const aiVector3D& v = m.mVertices[i];
      world[i] = (to_world * Vec3(v.x, v.y, v.z).homogeneous()).head<3>();
      // Also keeps NaN out of the weld map, whose ordering NaN would break.
      if (!world[i].allFinite())
        fail("node '" + std::string(node.mName.C_Str()) + "' moves a vertex to a non-finite coordinate");
    }
    // A mirroring transform turns the winding, and with it the front side, inside out.
    const bool mirrored = to_world.topLeftCorner<3, 3>().determinant() < 0;
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      // Points and lines (including triangles FindDegenerates collapsed) are not surfaces.
      if (face.mNumIndices != 3) continue;
      const Vec3& a = world[face.mIndices[0]];
      const Vec3& b = world[face.mIndices[1]];
      const Vec3& c = world[face.mIndices[2]];
      const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
      // Twice the area against the longest edge squared: zero-area and needle triangles whose
      // height is below round-off of the coordinates have no usable normal.
      if (!((b - a).cross(c - a).norm() > 1e-12 * longest)) continue;
      const int ia = weld(a), ib = weld(b), ic = weld(c);
      mesh.triangles.emplace_back(ia, mirrored ? ic : ib, mirrored ? ib : ic);
    }
  }

  void add(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent) {
    Eigen::Matrix4d local;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) local(r, c) = node.mTransformation[r][c];
    const Eigen::Matrix4d to_world = parent * local;
    for (unsigned i = 0; i < node.mNumMeshes; ++i) add(*scene.mMeshes[node.mMeshes[i]], node, to_world);
    for (unsigned i = 0; i < node.mNumChildren; ++i) add(scene, *node.mChildren[i], to_world);
  }
};

}  // namespace

TriangleMesh load_mesh(const std::filesystem::path& path) {
  Loader loader{.where = path.string(), .mesh = {}, .index_of = {}};
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) loader.fail("file not found");
  if (!std::filesystem::is_regular_file(path, ec)) loader.fail("not a regular file");

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_ValidateDataStructure);
  if (scene == nullptr || scene->mRootNode == nullptr)
    loader.fail(std::string("assimp could not read it: ") + importer.GetErrorString());
  // Checked before post-processing: JoinIdenticalVertices merges a NaN vertex into a finite one.
  loader.check_finite(*scene);

  // Normals are removed rather than generated: generated normals split the welded vertices.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS);
  scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                       aiProcess_RemoveComponent | aiProcess_FindDegenerates |
                                       aiProcess_SortByPType);
  if (scene == nullptr) loader.fail(std::string("assimp could not process it: ") + importer.GetErrorString());

  loader.add(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity());
  if (loader.mesh.triangles.empty()) loader.fail("contains no triangles");
  loader.mesh.name = path.stem().string();
  return std::move(loader.mesh);
}

}  // namespace droplet::collision
