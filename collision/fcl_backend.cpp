#include <fcl/fcl.h>
#include <algorithm>
#include <memory>
#include <utility>

#include "collision/contact.h"
#include "collision/contact_query.h"
#include "collision/nearest_triangle.h"

namespace droplet::collision {

namespace {

using detail::SurfaceGeometry;

// Far more triangles than a probe sphere should touch; FCL stops reporting beyond this.
constexpr std::size_t kMaxContacts = 100000;

std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> make_bvh(const TriangleMesh& mesh) {
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  auto bvh = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  bvh->beginModel(int(mesh.triangles.size()), int(mesh.vertices.size()));
  bvh->addSubModel(mesh.vertices, triangles);
  bvh->endModel();
  return bvh;
}

// The broad phase of detail::ContactQuery (collision/contact_query.h): triangles FCL finds
// touching a sphere.
class FclBroadPhase {
 public:
  explicit FclBroadPhase(const std::vector<SurfaceGeometry>& surfaces) {
    bvhs_.reserve(surfaces.size());
    for (const SurfaceGeometry& s : surfaces) bvhs_.push_back(make_bvh(s.mesh));
  }

  // A sphere of radius limit() as it is at the start (FCL's test decides; the narrow phase
  // then the exact distance).
  template <typename Limit, typename F>
  void near(const Vec3& point, double /*scale*/, Limit&& limit, F&& f) const {
    for_each_triangle_near(point, limit(), kMaxContacts, f);
  }

  void candidates(const std::vector<SurfaceGeometry>& /*surfaces*/, const Vec3& point,
                  double radius, TriangleCandidates& out) const {
    // One more than fits is enough to know the list overflowed; FCL stops there. It reports in
    // traversal order, so the first kCapacity are the ones a longer search would list first.
    for (std::size_t si = 0; si < bvhs_.size() && out.count >= 0; ++si)
      for_each_triangle_near_in(
          si, point, radius, TriangleCandidates::kCapacity + 1 - out.count,
          [&](int surface, int triangle) { detail::add_candidate(out, surface, triangle); });
  }

  // The sphere through both ends about the middle, a little larger so that a triangle
  // touching an end is not lost to round-off; the exact test decides.
  template <typename F>
  void along(const Vec3& from, const Vec3& to, F&& f) const {
    const double radius = 0.5 * (to - from).norm() * (1 + 1e-9);
    for_each_triangle_near(0.5 * (from + to), radius, kMaxContacts, f);
  }

 private:
  // Calls f(surface, triangle) for every triangle FCL finds touching a sphere of `radius`
  // (at most `max_triangles` per surface).
  template <typename F>
  void for_each_triangle_near(const Vec3& point, double radius, std::size_t max_triangles,
                              F&& f) const {
    for (std::size_t si = 0; si < bvhs_.size(); ++si)
      for_each_triangle_near_in(si, point, radius, max_triangles, f);
  }

  // The same on one surface.
  template <typename F>
  void for_each_triangle_near_in(std::size_t si, const Vec3& point, double radius,
                                 std::size_t max_triangles, F&& f) const {
    // FCL cannot build a sphere of no size, and nothing lies within a radius that is not positive.
    if (!(radius > 0)) return;
    const fcl::Sphered sphere(radius);
    fcl::Transform3d at_point = fcl::Transform3d::Identity();
    at_point.translation() = point;
    const fcl::Transform3d identity = fcl::Transform3d::Identity();
    const fcl::BVHModel<fcl::OBBRSSd>* bvh = bvhs_[si].get();
    // Per call, so that concurrent probes share nothing mutable; the BVH is only read.
    const fcl::CollisionRequestd request(max_triangles, true);
    fcl::CollisionResultd result;
    fcl::collide(bvh, identity, &sphere, at_point, request, result);
    for (std::size_t ci = 0; ci < result.numContacts(); ++ci) {
      const fcl::Contactd& contact = result.getContact(ci);
      f(int(si), int(contact.o1 == bvh ? contact.b1 : contact.b2));
    }
  }

  std::vector<std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>>> bvhs_;  // one per surface
};

}  // namespace

std::unique_ptr<ContactBackend> make_fcl_backend(std::vector<TriangleMesh> surfaces) {
  return std::make_unique<detail::ContactQuery<FclBroadPhase>>(std::move(surfaces));
}

}  // namespace droplet::collision
