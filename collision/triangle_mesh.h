// Triangle meshes of solid surfaces: what the collision module is built on.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace droplet::collision {

using Vec3 = Eigen::Vector3d;

// A surface as a triangle soup with shared vertices. Positions in metres.
// Triangles are counter-clockwise seen from the front side; the front side is where the
// signed distance is positive (the side the fluid is meant to be on).
struct TriangleMesh {
  std::string name;
  std::vector<Vec3> vertices;                 // m
  std::vector<Eigen::Vector3i> triangles;     // indices into vertices

  Vec3 bounds_min() const;
  Vec3 bounds_max() const;
};

// Thrown for any mesh that cannot be used; what() names the file and the reason.
struct MeshError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A rectangular plate of `length` (down-slope, x before tilting) by `width` (y), centred at
// `centre`, tilted about the y axis so that it descends towards +x by `slope_deg` degrees.
// Its front (normal) side faces up: normal = (sin a, 0, cos a). `cells` subdivides each
// side so the mesh is not just two triangles (1 gives two triangles).
TriangleMesh make_slope_plate(double slope_deg, double length, double width, const Vec3& centre,
                              int cells = 1);

// A sphere of `radius` about `centre` from a subdivided icosahedron (20 * 4^subdivisions
// triangles), outward normals.
TriangleMesh make_icosphere(double radius, int subdivisions, const Vec3& centre);

// How to read a mesh file.
struct MeshImportOptions {
  // s: assimp runs in a child process, which is stopped (and the load fails) after this long.
  double timeout_seconds = 30.0;
};

// Loads every triangle of a mesh file through assimp (OBJ, STL, PLY and whatever else it
// reads), flattening the node hierarchy, welding duplicate vertices and dropping degenerate
// triangles. Throws MeshError naming `path` when the file is missing, unreadable, holds no
// triangles or has non-finite coordinates, and when the importer crashes, hangs past the
// timeout or sends back garbage (it runs in a child process, so none of that harms this one).
TriangleMesh load_mesh(const std::filesystem::path& path, const MeshImportOptions& options = {});

// x -> rotation * (scale * x) + translation, applied to every vertex. rotation_deg are
// intrinsic rotations about x, then y, then z (degrees).
void transform_mesh(TriangleMesh& mesh, double scale, const Vec3& rotation_deg,
                    const Vec3& translation);

}  // namespace droplet::collision
