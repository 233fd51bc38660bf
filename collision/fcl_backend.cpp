#include <fcl/fcl.h>
#include <algorithm>
#include <memory>
#include <utility>

#include "collision/contact.h"
#include "collision/nearest_triangle.h"

namespace droplet::collision {

namespace {

using detail::NearestTriangle;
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

// The broad phase is FCL's; the exact closest point and sign are the shared ones
// (collision/nearest_triangle.h).
class FclBackend final : public ContactBackend {
 public:
  explicit FclBackend(std::vector<TriangleMesh> meshes) {
    surfaces_.reserve(meshes.size());
    bvhs_.reserve(meshes.size());
    for (TriangleMesh& m : meshes) {
      surfaces_.push_back(detail::make_surface_geometry(std::move(m)));
      bvhs_.push_back(make_bvh(surfaces_.back().mesh));
      open_ = open_ || surfaces_.back().open;
    }
  }

  SurfaceProbe probe(const Vec3& point, double range) const override {
    NearestTriangle nearest(surfaces_, point, range);
    for_each_triangle_near(point, range, kMaxContacts,
                           [&](int surface, int triangle) { nearest.offer(surface, triangle); });
    return nearest.result();
  }

  SurfaceProbe probe_near(const Vec3& point, double range, TriangleCandidates& candidates,
                          Vec3& anchor) const override {
    return detail::probe_near(surfaces_, point, range, candidates, anchor, [&](double beyond) {
      return probe_keeping(point, range, beyond, candidates, anchor);
    });
  }

  void find_candidates(const Vec3& point, double radius, TriangleCandidates& out) const override {
    out.count = 0;
    // One more than fits is enough to know the list overflowed; FCL stops there. It reports in
    // traversal order, so the first kCapacity are the ones a longer search would list first.
    for (std::size_t si = 0; si < bvhs_.size() && out.count >= 0; ++si)
      for_each_triangle_near_in(
          si, point, radius, TriangleCandidates::kCapacity + 1 - out.count,
          [&](int surface, int triangle) { detail::add_candidate(out, surface, triangle); });
  }

  SurfaceProbe probe_candidates(const Vec3& point, double range,
                                const TriangleCandidates& candidates) const override {
    return detail::nearest_among(surfaces_, point, range, candidates);
  }

  std::size_t surface_count() const override { return surfaces_.size(); }

  bool has_open_surfaces() const override { return open_; }

  SegmentCrossing first_crossing(const Vec3& from, const Vec3& to) const override {
    detail::FirstCrossing first(surfaces_, from, to);
    if (!open_) return first.result();
    // The sphere through both ends about the middle, a little larger so that a triangle
    // touching an end is not lost to round-off; the exact test decides.
    const double radius = 0.5 * (to - from).norm() * (1 + 1e-9);
    for_each_triangle_near(0.5 * (from + to), radius, kMaxContacts,
                           [&](int surface, int triangle) { first.offer(surface, triangle); });
    return first.result();
  }

  SegmentCrossing first_crossing_candidates(const Vec3& from, const Vec3& to,
                                            const TriangleCandidates& candidates) const override {
    return detail::first_crossing_among(surfaces_, from, to, candidates);
  }

 private:
  // As probe, and keeps in the overflowed list `out` the triangles nearest to `point`, looked
  // for out to `beyond` (>= range), with `anchor` moved to `point`.
  SurfaceProbe probe_keeping(const Vec3& point, double range, double beyond,
                             TriangleCandidates& out, Vec3& anchor) const {
    NearestTriangle nearest(surfaces_, point, range);
    detail::NearestFew few;
    // Every triangle FCL leaves out is farther than `beyond`.
    if (range > 0)
      for_each_triangle_near(point, beyond, kMaxContacts, [&](int surface, int triangle) {
        few.add(nearest.offer(surface, triangle), surface, triangle);
      });
    few.store(point, range > 0 ? beyond : 0, out, anchor);
    return nearest.result();
  }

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

  std::vector<SurfaceGeometry> surfaces_;
  std::vector<std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>>> bvhs_;  // one per surface
  bool open_ = false;                                               // some surface is open
};

}  // namespace

std::unique_ptr<ContactBackend> make_fcl_backend(std::vector<TriangleMesh> surfaces) {
  return std::make_unique<FclBackend>(std::move(surfaces));
}

}  // namespace droplet::collision
