#include "collision/nearest_triangle.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

namespace droplet::collision::detail {

ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {a, Feature::vertex_a};

  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {b, Feature::vertex_b};

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {a + d1 / (d1 - d3) * ab, Feature::edge_ab};

  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {c, Feature::vertex_c};

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {a + d2 / (d2 - d6) * ac, Feature::edge_ca};

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return {b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b), Feature::edge_bc};

  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), Feature::face};
}

const Vec3& SurfaceGeometry::pseudo_normal(int triangle, Feature feature) const {
  const Eigen::Vector3i& t = mesh.triangles[triangle];
  switch (feature) {
    case Feature::vertex_a:
      return vertex_normals[t[0]];
    case Feature::vertex_b:
      return vertex_normals[t[1]];
    case Feature::vertex_c:
      return vertex_normals[t[2]];
    case Feature::edge_ab:
      return edge_normals[triangle][0];
    case Feature::edge_bc:
      return edge_normals[triangle][1];
    case Feature::edge_ca:
      return edge_normals[triangle][2];
    case Feature::face:
      break;
  }
  return face_normals[triangle];
}

ClosestPoint SurfaceGeometry::closest_point(int triangle, const Vec3& p) const {
  const Eigen::Vector3i& t = mesh.triangles[triangle];
  return closest_point_on_triangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]],
                                   mesh.vertices[t[2]]);
}

SurfaceGeometry make_surface_geometry(TriangleMesh mesh) {
  const auto fail = [&](const std::string& what) {
    throw MeshError("surface '" + mesh.name + "': " + what);
  };
  if (mesh.triangles.empty()) fail("has no triangles");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite())
      fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
  const int vertex_count = int(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    if ((t.array() < 0).any() || (t.array() >= vertex_count).any())
      fail("triangle " + std::to_string(i) + " refers to a vertex that does not exist");
  }

  SurfaceGeometry s;
  s.scale = (mesh.bounds_max() - mesh.bounds_min()).norm();
  const std::size_t n = mesh.triangles.size();
  s.face_normals.resize(n);
  s.edge_normals.resize(n);
  s.vertex_normals.assign(mesh.vertices.size(), Vec3::Zero());

  std::map<std::pair<int, int>, Vec3> edge_sums;  // keyed by the sorted vertex pair
  std::map<std::pair<int, int>, int> edge_faces;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    const Vec3 cross = (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                           .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    if (cross.norm() == 0) fail("triangle " + std::to_string(i) + " has zero area");
    const Vec3 normal = cross.normalized();
    s.face_normals[i] = normal;
    for (int k = 0; k < 3; ++k) {
      edge_sums.try_emplace(std::minmax(t[k], t[(k + 1) % 3]), Vec3::Zero()).first->second +=
          normal;
      ++edge_faces[std::minmax(t[k], t[(k + 1) % 3])];
      const Vec3 e1 = (mesh.vertices[t[(k + 1) % 3]] - mesh.vertices[t[k]]).normalized();
      const Vec3 e2 = (mesh.vertices[t[(k + 2) % 3]] - mesh.vertices[t[k]]).normalized();
      s.vertex_normals[t[k]] += std::acos(std::clamp(e1.dot(e2), -1.0, 1.0)) * normal;
    }
  }
  // A boundary edge of an open mesh has one face, so its sum is just that face's normal.
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    for (int k = 0; k < 3; ++k)
      s.edge_normals[i][k] = edge_sums.at(std::minmax(t[k], t[(k + 1) % 3])).normalized();
  }
  for (Vec3& v : s.vertex_normals) v.normalize();
  s.open = std::any_of(edge_faces.begin(), edge_faces.end(),
                       [](const auto& e) { return e.second == 1; });
  s.mesh = std::move(mesh);
  return s;
}

double NearestTriangle::offer(int surface, int triangle) {
  const ClosestPoint cp = surfaces_[surface].closest_point(triangle, point_);
  const double distance = (point_ - cp.point).norm();
  // Broad phases are conservative (or, like FCL's sphere test, have a small tolerance); keep
  // the documented range exact.
  // Exact ties (a point nearest an edge shared by two triangles) go to the lower (surface,
  // triangle), so the answer does not depend on the order a broad phase reports them in: FCL
  // and Bullet then give the same bits.
  const bool closer =
      distance < distance_ ||
      (distance == distance_ && std::pair(surface, triangle) < std::pair(surface_, triangle_));
  if (distance <= range_ && closer) {
    distance_ = distance;
    surface_ = surface;
    triangle_ = triangle;
    feature_ = cp.feature;
    closest_ = cp.point;
  }
  return distance;
}

bool segment_crosses_triangle(const Vec3& from, const Vec3& to, const Vec3& a, const Vec3& b,
                              const Vec3& c, double& fraction, Vec3& normal) {
  const Vec3 n = (b - a).cross(c - a);
  const double d0 = (from - a).dot(n), d1 = (to - a).dot(n);
  if (!((d0 > 0 && d1 <= 0) || (d0 < 0 && d1 >= 0))) return false;
  // The side of the line from -> to that each edge passes on; all the same (or zero) = inside.
  const Vec3 e = to - from;
  const Vec3 fa = a - from, fb = b - from, fc = c - from;
  const double sab = e.dot(fa.cross(fb)), sbc = e.dot(fb.cross(fc)), sca = e.dot(fc.cross(fa));
  const bool inside = (sab >= 0 && sbc >= 0 && sca >= 0) || (sab <= 0 && sbc <= 0 && sca <= 0);
  if (!inside) return false;
  fraction = d0 / (d0 - d1);
  normal = (d0 > 0 ? n : Vec3(-n)).normalized();
  return true;
}

void FirstCrossing::offer(int surface, int triangle) {
  const SurfaceGeometry& s = surfaces_[surface];
  if (!s.open) return;
  const Eigen::Vector3i& t = s.mesh.triangles[triangle];
  double fraction = 0;
  Vec3 normal;
  if (!segment_crosses_triangle(from_, to_, s.mesh.vertices[t[0]], s.mesh.vertices[t[1]],
                                s.mesh.vertices[t[2]], fraction, normal))
    return;
  const bool first = fraction < best_.fraction || best_.surface < 0 ||
                     (fraction == best_.fraction &&
                      std::pair(surface, triangle) < std::pair(best_.surface, best_.triangle));
  if (first) best_ = {surface, triangle, fraction, normal};
}

SurfaceProbe NearestTriangle::result() const {
  SurfaceProbe best;
  if (surface_ < 0) return best;
  const SurfaceGeometry& s = surfaces_[surface_];
  const Vec3& pseudo = s.pseudo_normal(triangle_, feature_);
  const Vec3 offset = point_ - closest_;
  const double sign = offset.dot(pseudo) < 0 ? -1.0 : 1.0;
  best.surface = surface_;
  best.open = s.open;
  best.signed_distance = sign * distance_;
  // On the surface itself the offset has no direction; the pseudo-normal stands in for it.
  best.normal = distance_ > 1e-12 * s.scale ? Vec3(sign * offset / distance_) : pseudo;
  return best;
}

}  // namespace droplet::collision::detail
