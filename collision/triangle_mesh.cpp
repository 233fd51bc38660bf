#include "collision/triangle_mesh.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <utility>

namespace droplet::collision {

std::string MeshError::printable_text(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7f) {
      const char* digits = "0123456789abcdef";
      out += "\\x";
      out += digits[u >> 4];
      out += digits[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

void check_coordinate_range(const TriangleMesh& mesh, const std::string& where) {
  check_coordinate_range(mesh.vertices, std::vector<bool>(mesh.vertices.size(), true), where);
}

void check_coordinate_range(const std::vector<Vec3>& vertices, const std::vector<bool>& used,
                            const std::string& where) {
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (!used[i]) continue;
    const Vec3& v = vertices[i];
    if (v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxSurfaceCoordinate) continue;
    std::ostringstream text;
    text.precision(17);
    text << where << ": vertex " << i << " is at (" << v.x() << ", " << v.y() << ", " << v.z()
         << ") m, beyond +-" << kMaxSurfaceCoordinate
         << " m; expected every coordinate within it (far out, distances lose the precision a "
            "drop needs; check the mesh's units / scale, or the surface's length, width, position)";
    throw MeshError(text.str());
  }
}

namespace {

double radians(double deg) { return deg * std::numbers::pi / 180.0; }

}  // namespace

Vec3 TriangleMesh::bounds_min() const {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (const Vec3& v : vertices) lo = lo.cwiseMin(v);
  return lo;
}

Vec3 TriangleMesh::bounds_max() const {
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  for (const Vec3& v : vertices) hi = hi.cwiseMax(v);
  return hi;
}

TriangleMesh make_slope_plate(double slope_deg, double length, double width, const Vec3& centre,
                              int cells) {
  if (cells < 1) throw MeshError("slope plate: cells must be at least 1");
  // Rotating the flat plate about +y by the slope angle maps +x to (cos a, 0, -sin a), so it
  // descends towards +x, and +z to (sin a, 0, cos a), the documented normal.
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(radians(slope_deg), Vec3::UnitY()).toRotationMatrix();
  TriangleMesh mesh;
  mesh.name = "slope_plate";
  const int n = cells + 1;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const Vec3 flat(length * (double(i) / cells - 0.5), width * (double(j) / cells - 0.5), 0.0);
      mesh.vertices.push_back(centre + tilt * flat);
    }
  }
  auto index = [n](int i, int j) { return j * n + i; };
  for (int j = 0; j < cells; ++j) {
    for (int i = 0; i < cells; ++i) {
      // Counter-clockwise in the xy plane, i.e. seen from +z, the front side before tilting.
      mesh.triangles.emplace_back(index(i, j), index(i + 1, j), index(i + 1, j + 1));
      mesh.triangles.emplace_back(index(i, j), index(i + 1, j + 1), index(i, j + 1));
    }
  }
  return mesh;
}

TriangleMesh make_icosphere(double radius, int subdivisions, const Vec3& centre) {
  if (subdivisions < 0) throw MeshError("icosphere: subdivisions must not be negative");
  // Built on the unit sphere and moved into place at the end, so every vertex is normalised
  // exactly once from its unit-sphere position.
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> unit = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                            {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                            {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (Vec3& v : unit) v.normalize();
  std::vector<Eigen::Vector3i> faces = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};

  for (int level = 0; level < subdivisions; ++level) {
    // Each edge is split once and its midpoint shared by both adjacent faces.
    std::map<std::pair<int, int>, int> midpoints;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto [it, inserted] = midpoints.try_emplace(key, int(unit.size()));
      if (inserted) unit.push_back((unit[a] + unit[b]).normalized());
      return it->second;
    };
    std::vector<Eigen::Vector3i> finer;
    finer.reserve(faces.size() * 4);
    for (const Eigen::Vector3i& f : faces) {
      const int ab = midpoint(f[0], f[1]);
      const int bc = midpoint(f[1], f[2]);
      const int ca = midpoint(f[2], f[0]);
      finer.emplace_back(f[0], ab, ca);
      finer.emplace_back(f[1], bc, ab);
      finer.emplace_back(f[2], ca, bc);
      finer.emplace_back(ab, bc, ca);
    }
    faces = std::move(finer);
  }

  TriangleMesh mesh;
  mesh.name = "icosphere";
  mesh.vertices.reserve(unit.size());
  for (const Vec3& v : unit) mesh.vertices.push_back(centre + radius * v);
  mesh.triangles = std::move(faces);
  return mesh;
}

void transform_mesh(TriangleMesh& mesh, double scale, const Vec3& rotation_deg,
                    const Vec3& translation) {
  // Intrinsic x-y'-z'' rotations compose left to right: R = Rx * Ry * Rz.
  const Eigen::Matrix3d rotation = (Eigen::AngleAxisd(radians(rotation_deg.x()), Vec3::UnitX()) *
                                    Eigen::AngleAxisd(radians(rotation_deg.y()), Vec3::UnitY()) *
                                    Eigen::AngleAxisd(radians(rotation_deg.z()), Vec3::UnitZ()))
                                       .toRotationMatrix();
  for (Vec3& v : mesh.vertices) v = rotation * (scale * v) + translation;
  // A negative scale mirrors the mesh; turning the winding keeps the front side where it was.
  if (scale < 0)
    for (Eigen::Vector3i& t : mesh.triangles) std::swap(t[1], t[2]);
}

}  // namespace droplet::collision
