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
  std::vector<Vec3> vertices;              // m
  std::vector<Eigen::Vector3i> triangles;  // indices into vertices

  // Where each triangle came from, for imported meshes (all empty for generated ones):
  // part[t] indexes part_names and material_names, which have one entry per assimp mesh of
  // the file (its name, and the name of its material; either may be empty).
  std::vector<int> part;
  std::vector<std::string> part_names;
  std::vector<std::string> material_names;

  Vec3 bounds_min() const;
  Vec3 bounds_max() const;
};

// Thrown for any mesh that cannot be used; what() names the file and the reason.
// what() names the file; control bytes of names from the file (a part named "a\0b") are
// written as \xNN, so that no NUL cuts the message short.
struct MeshError : std::runtime_error {
  explicit MeshError(const std::string& what) : std::runtime_error(printable_text(what)) {}
  static std::string printable_text(const std::string& text);
};

// m: the largest coordinate a surface vertex may have. Distances near a vertex carry a round-off
// of about |coordinate| x 2.2e-16, 2e-10 m here: 1e-6 of a 0.1 mm particle spacing. Far beyond
// it the answers lose the precision a drop needs, and the two broad phases no longer agree (a
// 1e30 m triangle: Bullet let all 406 particles of a drop through it, FCL held them).
constexpr double kMaxSurfaceCoordinate = 1e6;

// Throws MeshError "<where>: vertex i is at (x, y, z) m, beyond +-1e6 m ..." for the first
// vertex with a coordinate beyond kMaxSurfaceCoordinate (or not finite).
void check_coordinate_range(const TriangleMesh& mesh, const std::string& where);
// The same over `vertices[i]` where `used[i]` (import_mesh: before welding, whose tolerance a
// vertex far out would blow up).
void check_coordinate_range(const std::vector<Vec3>& vertices, const std::vector<bool>& used,
                            const std::string& where);

// A rectangular plate of `length` (down-slope, x before tilting) by `width` (y), centred at
// `centre`, tilted about the y axis so that it descends towards +x by `slope_deg` degrees.
// Its front (normal) side faces up: normal = (sin a, 0, cos a). `cells` subdivides each
// side so the mesh is not just two triangles (1 gives two triangles).
TriangleMesh make_slope_plate(double slope_deg, double length, double width, const Vec3& centre,
                              int cells = 1);

// A sphere of `radius` about `centre` from a subdivided icosahedron (20 * 4^subdivisions
// triangles), outward normals.
TriangleMesh make_icosphere(double radius, int subdivisions, const Vec3& centre);

// Which axis of a file points up. Ours is z (gravity along -z); a y-up file (glTF, many
// modelling tools) is turned by +90 deg about x, (x, y, z) -> (x, -z, y), before anything else.
enum class UpAxis { y, z };

// How to read a mesh file.
struct MeshImportOptions {
  double scale = 1.0;  // metres per file unit (0.001 for a file in mm)
  UpAxis up_axis = UpAxis::z;
  std::vector<std::string> parts = {};      // assimp mesh names to keep; empty = all
  std::vector<std::string> materials = {};  // material names to keep; empty = all
  // s: assimp runs in a child process, which is stopped (and the load fails) after this long.
  double timeout_seconds = 30.0;
};

// One assimp mesh of a file.
struct MeshPart {
  std::string name;
  std::string material;
  std::size_t triangles = 0;  // kept after clean-up (0 when not selected)
  bool selected = true;       // by MeshImportOptions::parts / materials
};

// What a load found and cleaned. Holes and non-manifold edges are reported, not repaired.
struct MeshReport {
  std::size_t triangles = 0;           // kept
  std::size_t vertices = 0;            // after welding
  std::size_t welded = 0;              // file vertices merged into another one (an STL repeats
                                       // every shared corner, so most of its vertices are)
  std::size_t dropped = 0;             // degenerate (zero-area, needle) triangles removed
  std::size_t boundary_edges = 0;      // edges of only one triangle
  std::size_t holes = 0;               // loops of boundary edges; an open plate has 1, its rim
  std::size_t non_manifold_edges = 0;  // edges shared by three or more triangles
  double weld_tolerance = 0.0;         // m: vertices closer than this became one
  Vec3 bounds_min = Vec3::Zero();      // m, after scale and up axis
  Vec3 bounds_max = Vec3::Zero();      // m
  std::vector<MeshPart> parts;         // every assimp mesh of the file, in the file's order
};

// Welding tolerance relative to the diagonal of the bounding box: about 10 float round-offs
// of the largest coordinate, far below any feature a particle (~0.3 mm) could resolve.
inline constexpr double kWeldRelativeTolerance = 1e-6;

// A selection (MeshImportOptions::parts / materials) that names something the file lacks.
struct MeshSelectionError : MeshError {
  MeshSelectionError(const std::string& what, std::string field_name)
      : MeshError(what), field(std::move(field_name)) {}
  std::string field;  // "parts" or "materials"
};

// Edges, holes and bounding box of any mesh (welded, dropped and parts are left at zero).
MeshReport analyse_mesh(const TriangleMesh& mesh);

struct ImportedMesh {
  TriangleMesh mesh;
  MeshReport report;
};

// load_mesh with the report of what was found and cleaned: vertices closer than
// kWeldRelativeTolerance x the bounding-box diagonal are welded, triangles without area are
// dropped, and only the selected parts / materials are kept (a name the file does not have
// throws MeshSelectionError listing the names it has). Vertices are scaled to metres and
// turned to z up.
ImportedMesh import_mesh(const std::filesystem::path& path, const MeshImportOptions& options = {});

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
