#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <fcl/fcl.h>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "collision/contact.h"

namespace droplet::collision {

namespace {

// Far more triangles than a probe sphere should touch; FCL stops reporting beyond this.
constexpr std::size_t kMaxContacts = 100000;

// Which part of a triangle holds the closest point; the sign test needs the pseudo-normal of
// exactly that part.
enum class Feature { vertex_a, vertex_b, vertex_c, edge_ab, edge_bc, edge_ca, face };

struct ClosestPoint {
  Vec3 point;
  Feature feature;
};

// Ericson, Real-Time Collision Detection, 5.1.5, with the Voronoi region reported.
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

// One mesh with its BVH and the angle-weighted pseudo-normals of Bærentzen & Aanæs (2005):
// the sign of (p - q) . n at the closest point q is right for every feature of a closed
// mesh, where the face normal alone is wrong near edges and vertices.
struct Surface {
  TriangleMesh mesh;
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> bvh;
  std::vector<Vec3> face_normals;
  std::vector<std::array<Vec3, 3>> edge_normals;  // per triangle: edges ab, bc, ca
  std::vector<Vec3> vertex_normals;
  double scale = 0;  // bounding-box diagonal, for the "too close to define a direction" test

  const Vec3& pseudo_normal(int triangle, Feature feature) const {
    const Eigen::Vector3i& t = mesh.triangles[triangle];
    switch (feature) {
      case Feature::vertex_a: return vertex_normals[t[0]];
      case Feature::vertex_b: return vertex_normals[t[1]];
      case Feature::vertex_c: return vertex_normals[t[2]];
      case Feature::edge_ab: return edge_normals[triangle][0];
      case Feature::edge_bc: return edge_normals[triangle][1];
      case Feature::edge_ca: return edge_normals[triangle][2];
      case Feature::face: break;
    }
    return face_normals[triangle];
  }
};

Surface make_surface(TriangleMesh mesh) {
  const auto fail = [&](const std::string& what) { throw MeshError("surface '" + mesh.name + "': " + what); };
  if (mesh.triangles.empty()) fail("has no triangles");
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    if (!mesh.vertices[i].allFinite()) fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
  const int vertex_count = int(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    if ((t.array() < 0).any() || (t.array() >= vertex_count).any())
      fail("triangle " + std::to_string(i) + " refers to a vertex that does not exist");
  }

  Surface s;
  s.scale = (mesh.bounds_max() - mesh.bounds_min()).norm();
  const std::size_t n = mesh.triangles.size();
  s.face_normals.resize(n);
  s.edge_normals.resize(n);
  s.vertex_normals.assign(mesh.vertices.size(), Vec3::Zero());

  std::map<std::pair<int, int>, Vec3> edge_sums;  // keyed by the sorted vertex pair
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    const Vec3 cross = (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    if (cross.norm() == 0) fail("triangle " + std::to_string(i) + " has zero area");
    const Vec3 normal = cross.normalized();
    s.face_normals[i] = normal;
    for (int k = 0; k < 3; ++k) {
      edge_sums.try_emplace(std::minmax(t[k], t[(k + 1) % 3]), Vec3::Zero()).first->second += normal;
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

  std::vector<fcl::Triangle> triangles;
  triangles.reserve(n);
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  s.bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  s.bvh->beginModel(int(n), vertex_count);
  s.bvh->addSubModel(mesh.vertices, triangles);
  s.bvh->endModel();
  s.mesh = std::move(mesh);
  return s;
}

class FclBackend final : public ContactBackend {
 public:
  explicit FclBackend(std::vector<TriangleMesh> meshes) {
    surfaces_.reserve(meshes.size());
    for (TriangleMesh& m : meshes) surfaces_.push_back(make_surface(std::move(m)));
  }

  SurfaceProbe probe(const Vec3& point, double range) const override {
    Nearest nearest(point, range);
    for_each_triangle_near(point, range, [&](int surface, int triangle) { nearest.offer(*this, surface, triangle); });
    return nearest.result(*this);
  }

  void find_candidates(const Vec3& point, double radius, TriangleCandidates& out) const override {
    out.count = 0;
    for_each_triangle_near(point, radius, [&](int surface, int triangle) {
      if (out.count < 0) return;
      if (out.count == TriangleCandidates::kCapacity) {
        out.count = -1;
        return;
      }
      out.surface[out.count] = surface;
      out.triangle[out.count] = triangle;
      ++out.count;
    });
  }

  SurfaceProbe probe_candidates(const Vec3& point, double range,
                                const TriangleCandidates& candidates) const override {
    Nearest nearest(point, range);
    for (int k = 0; k < candidates.count; ++k) nearest.offer(*this, candidates.surface[k], candidates.triangle[k]);
    return nearest.result(*this);
  }

  std::size_t surface_count() const override { return surfaces_.size(); }

 private:
  // The nearest point among the triangles offered, if within range.
  class Nearest {
   public:
    Nearest(const Vec3& point, double range) : point_(point), range_(range) {}

    void offer(const FclBackend& backend, int surface, int triangle) {
      const TriangleMesh& mesh = backend.surfaces_[surface].mesh;
      const Eigen::Vector3i& t = mesh.triangles[triangle];
      const ClosestPoint cp =
          closest_point_on_triangle(point_, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
      const double distance = (point_ - cp.point).norm();
      // FCL's sphere test has a small tolerance; keep the documented range exact.
      if (distance <= range_ && distance < distance_) {
        distance_ = distance;
        surface_ = surface;
        triangle_ = triangle;
        feature_ = cp.feature;
        closest_ = cp.point;
      }
    }

    SurfaceProbe result(const FclBackend& backend) const {
      SurfaceProbe best;
      if (surface_ < 0) return best;
      const Surface& s = backend.surfaces_[surface_];
      const Vec3& pseudo = s.pseudo_normal(triangle_, feature_);
      const Vec3 offset = point_ - closest_;
      const double sign = offset.dot(pseudo) < 0 ? -1.0 : 1.0;
      best.surface = surface_;
      best.signed_distance = sign * distance_;
      // On the surface itself the offset has no direction; the pseudo-normal stands in for it.
      best.normal = distance_ > 1e-12 * s.scale ? Vec3(sign * offset / distance_) : pseudo;
      return best;
    }

   private:
    Vec3 point_;
    double range_;
    double distance_ = std::numeric_limits<double>::infinity();
    int surface_ = -1;
    int triangle_ = -1;
    Feature feature_ = Feature::face;
    Vec3 closest_ = Vec3::Zero();
  };

  // Calls f(surface, triangle) for every triangle FCL finds touching a sphere of `radius`.
  template <typename F>
  void for_each_triangle_near(const Vec3& point, double radius, F&& f) const {
    // FCL cannot build a sphere of no size, and nothing lies within a radius that is not positive.
    if (!(radius > 0)) return;
    const fcl::Sphered sphere(radius);
    fcl::Transform3d at_point = fcl::Transform3d::Identity();
    at_point.translation() = point;
    const fcl::Transform3d identity = fcl::Transform3d::Identity();
    for (std::size_t si = 0; si < surfaces_.size(); ++si) {
      const Surface& s = surfaces_[si];
      // Per call, so that concurrent probes share nothing mutable; the BVH is only read.
      const fcl::CollisionRequestd request(kMaxContacts, true);
      fcl::CollisionResultd result;
      fcl::collide(s.bvh.get(), identity, &sphere, at_point, request, result);
      for (std::size_t ci = 0; ci < result.numContacts(); ++ci) {
        const fcl::Contactd& contact = result.getContact(ci);
        f(int(si), int(contact.o1 == s.bvh.get() ? contact.b1 : contact.b2));
      }
    }
  }

  std::vector<Surface> surfaces_;
};

}  // namespace

std::unique_ptr<ContactBackend> make_fcl_backend(std::vector<TriangleMesh> surfaces) {
  return std::make_unique<FclBackend>(std::move(surfaces));
}

}  // namespace droplet::collision
