// The one question the engine asks of the solid: where is the nearest surface point?
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "collision/triangle_mesh.h"

namespace droplet::collision {

// The answer for one point.
struct SurfaceProbe {
  int surface = -1;            // index of the nearest surface; -1: none within the range asked
  double signed_distance = 0;  // m, to the nearest surface point; > 0 on the front side
  Vec3 normal = Vec3::Zero();  // unit; from the surface towards the front side at that point
                               // (for a point on the back side it still points to the front)
  // The surface is an open shell (it has boundary edges): it has no inside, and fluid may sit
  // on either side. signed_distance and normal still use the front-side convention above;
  // seen_from turns them into the two-sided answer.
  bool open = false;
};

// The probe of `point` as the engine uses it. For a closed surface: unchanged (behind the
// front side is inside the solid). For an open one the side a point is on is the side it came
// from, `previous` (its position one step before, or `point` itself): while `previous` lies on
// the same side of the tangent plane at the closest point q as `point`, the distance is
// +|point - q| and the normal points from q towards the point (the wall is below a drop under a
// plate too); when the step went through that plane the distance is -|point - q| and the
// normal points back towards the side it came from, so the push-out returns it there.
inline SurfaceProbe seen_from(const SurfaceProbe& probe, const Vec3& point, const Vec3& previous) {
  if (!probe.open || probe.surface < 0) return probe;
  const double distance = std::abs(probe.signed_distance);
  const Vec3 away = probe.signed_distance < 0 ? Vec3(-probe.normal) : probe.normal;  // q -> point
  const Vec3 closest = point - distance * away;
  const bool stayed = (previous - closest).dot(away) >= 0;
  SurfaceProbe out = probe;
  out.signed_distance = stayed ? distance : -distance;
  out.normal = stayed ? away : Vec3(-away);
  return out;
}

// Where a straight step first goes through an open surface (the swept test of the engine).
struct SegmentCrossing {
  int surface = -1;  // -1: the segment goes through no open surface
  int triangle = -1;
  double fraction = 1;         // where along from -> to the crossing is, in (0, 1]
  Vec3 normal = Vec3::Zero();  // unit face normal of that triangle, towards `from`'s side
};

// The triangles that come within some radius of a point, found once through the BVH and then
// reused while the point stays near where they were found (a Verlet list for triangles): a
// point that moved by delta from there has every triangle within (radius - delta) in the list.
struct TriangleCandidates {
  static constexpr int kCapacity = 8;
  std::array<std::int32_t, kCapacity> surface{};
  std::array<std::int32_t, kCapacity> triangle{};
  // -1: more than kCapacity triangles; probe the BVH instead. Below -1: overflowed too, and
  // the slots hold what ContactBackend::probe_near keeps to answer without the BVH
  // (detail::KeptTriangles in collision/nearest_triangle.h).
  std::int32_t count = 0;
};

// Answers probes against a fixed set of surfaces (one TriangleMesh each). `probe` is const and
// thread-safe: the engine calls it from several threads at once. Implemented once, by
// detail::ContactQuery (collision/contact_query.h), over each backend's broad phase.
class ContactBackend {
 public:
  virtual ~ContactBackend() = default;
  // Nearest surface point to `point` among all surfaces, if any lies within `range` (m).
  virtual SurfaceProbe probe(const Vec3& point, double range) const = 0;
  // The triangles within `radius` of `point` (count -1 when more than the capacity).
  virtual void find_candidates(const Vec3& point, double radius, TriangleCandidates& out) const = 0;
  // As probe, but only among `candidates` (which must not have overflowed).
  virtual SurfaceProbe probe_candidates(const Vec3& point, double range,
                                        const TriangleCandidates& candidates) const = 0;
  // Exactly probe(point, range), for a point that lies within (radius - range) of `anchor`,
  // where `candidates` were found: from the list when it did not overflow; for an overflowed
  // one, from the triangles it keeps while they provably hold the nearest point (or show that
  // none is within range), else by probing the BVH and keeping the triangles nearest to
  // `point`, which moves `anchor` there (what it keeps is measured from there). Not
  // thread-safe for one `candidates`.
  virtual SurfaceProbe probe_near(const Vec3& point, double range, TriangleCandidates& candidates,
                                  Vec3& anchor) const = 0;
  virtual std::size_t surface_count() const = 0;
  // Whether any surface is open (SurfaceProbe::open); only those are swept.
  virtual bool has_open_surfaces() const = 0;
  // The first point where the segment from -> to goes through a triangle of an open surface
  // (exact segment-triangle test over the triangles the broad phase finds near the segment;
  // the lowest fraction wins, exact ties the lower (surface, triangle)). A segment that starts
  // exactly on a triangle's plane does not cross it; one that ends on it does.
  virtual SegmentCrossing first_crossing(const Vec3& from, const Vec3& to) const = 0;
  // As first_crossing, but only among `candidates` (not overflowed; every point of the segment
  // must be within the radius they were found with of where they were found).
  virtual SegmentCrossing first_crossing_candidates(const Vec3& from, const Vec3& to,
                                                    const TriangleCandidates& candidates) const = 0;
};

// FCL backend: an OBBRSS BVH per mesh, a sphere of radius `range` per query (fcl::collide
// finds the candidate triangles; the exact closest point and sign are computed here, since
// FCL's distance query is wrong for penetrating spheres).
std::unique_ptr<ContactBackend> make_fcl_backend(std::vector<TriangleMesh> surfaces);

// Bullet backend: the same answers as FCL's (shared exact code); a quantized
// btBvhTriangleMeshShape per mesh finds the candidate triangles by their boxes.
std::unique_ptr<ContactBackend> make_bullet_backend(std::vector<TriangleMesh> surfaces);

}  // namespace droplet::collision
