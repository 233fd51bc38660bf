// The contact query both backends are (collision/fcl_backend.cpp, collision/bullet_backend.cpp):
// the surfaces with their exact geometry, the exact narrow phase (collision/nearest_triangle.h)
// and the candidate cache, over a broad phase that a backend supplies. Private to collision/.
//
// A BroadPhase is built from the surfaces (which stay in place for its lifetime: a tree may keep
// pointers into their arrays) and answers, const and thread-safe:
//   near(point, scale, limit, f)  f(surface, triangle) for every triangle within limit() (m) of
//                                 point, and maybe others; limit() may shrink between calls of
//                                 f (a nearest search; a broad phase may read it only once).
//                                 `scale` (m) is the size of the query, for a round-off margin
//   candidates(surfaces, point, radius, out)  the triangles within radius (> 0) of point into
//                                 `out` (add_candidate; count -1 when more than fit)
//   along(from, to, f)             f(surface, triangle) for every triangle the segment may touch
// The order of the triangles never matters: every answer is a minimum over the triangles
// offered, exact ties to the lower (surface, triangle).
#pragma once

#include <algorithm>
#include <utility>
#include <vector>

#include "collision/contact.h"
#include "collision/nearest_triangle.h"

namespace droplet::collision::detail {

// The surfaces' geometry (make_surface_geometry checks each mesh).
inline std::vector<SurfaceGeometry> surface_geometries(std::vector<TriangleMesh> meshes) {
  std::vector<SurfaceGeometry> surfaces;
  surfaces.reserve(meshes.size());
  for (TriangleMesh& m : meshes) surfaces.push_back(make_surface_geometry(std::move(m)));
  return surfaces;
}

template <class BroadPhase>
class ContactQuery final : public ContactBackend {
 public:
  explicit ContactQuery(std::vector<TriangleMesh> meshes)
      : surfaces_(surface_geometries(std::move(meshes))),
        broad_(surfaces_),
        open_(std::any_of(surfaces_.begin(), surfaces_.end(),
                          [](const SurfaceGeometry& s) { return s.open; })) {}
  ContactQuery(const ContactQuery&) = delete;  // the broad phase points into surfaces_
  ContactQuery& operator=(const ContactQuery&) = delete;

  SurfaceProbe probe(const Vec3& point, double range) const override {
    NearestTriangle nearest(surfaces_, point, range);
    if (!(range > 0)) return nearest.result();  // nothing lies within such a range
    // Beyond the range or the nearest triangle so far, no triangle is one `offer` would keep.
    broad_.near(
        point, range, [&] { return std::min(range, nearest.distance()); },
        [&](int surface, int triangle) { nearest.offer(surface, triangle); });
    return nearest.result();
  }

  void find_candidates(const Vec3& point, double radius, TriangleCandidates& out) const override {
    out.count = 0;
    if (!(radius > 0)) return;  // nothing lies within a radius that is not positive
    broad_.candidates(surfaces_, point, radius, out);
  }

  SurfaceProbe probe_candidates(const Vec3& point, double range,
                                const TriangleCandidates& candidates) const override {
    return nearest_among(surfaces_, point, range, candidates);
  }

  SurfaceProbe probe_near(const Vec3& point, double range, TriangleCandidates& candidates,
                          Vec3& anchor) const override {
    return detail::probe_near(surfaces_, point, range, candidates, anchor, [&](double beyond) {
      return probe_keeping(point, range, beyond, candidates, anchor);
    });
  }

  std::size_t surface_count() const override { return surfaces_.size(); }

  bool has_open_surfaces() const override { return open_; }

  SegmentCrossing first_crossing(const Vec3& from, const Vec3& to) const override {
    FirstCrossing first(surfaces_, from, to);
    if (!open_) return first.result();
    broad_.along(from, to, [&](int surface, int triangle) { first.offer(surface, triangle); });
    return first.result();
  }

  SegmentCrossing first_crossing_candidates(const Vec3& from, const Vec3& to,
                                            const TriangleCandidates& candidates) const override {
    return first_crossing_among(surfaces_, from, to, candidates);
  }

 private:
  // As probe, and keeps in the overflowed list `out` the triangles nearest to `point`, looked
  // for out to `beyond` (>= range), with `anchor` moved to `point`.
  SurfaceProbe probe_keeping(const Vec3& point, double range, double beyond,
                             TriangleCandidates& out, Vec3& anchor) const {
    NearestTriangle nearest(surfaces_, point, range);
    NearestFew few;
    // As probe, but out to the triangle after the ones kept, which holds the nearest too.
    if (range > 0)
      broad_.near(
          point, range, [&] { return std::min(beyond, few.next()); },
          [&](int surface, int triangle) {
            few.add(nearest.offer(surface, triangle), surface, triangle);
          });
    few.store(point, range > 0 ? beyond : 0, out, anchor);
    return nearest.result();
  }

  const std::vector<SurfaceGeometry> surfaces_;
  const BroadPhase broad_;  // after surfaces_: built from them
  const bool open_;         // some surface is open
};

}  // namespace droplet::collision::detail
