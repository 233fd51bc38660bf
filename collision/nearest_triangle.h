// Internal to the collision module: the exact narrow phase that every ContactBackend shares.
// A backend only finds candidate triangles near a point (its broad phase: FCL, Bullet, ...);
// the closest point on each triangle, the angle-weighted pseudo-normals and the sign all come
// from here, so two backends that find the same candidates give bit-identical answers.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "collision/contact.h"
#include "collision/triangle_mesh.h"

namespace droplet::collision::detail {

// Which part of a triangle holds the closest point; the sign test needs the pseudo-normal of
// exactly that part.
enum class Feature { vertex_a, vertex_b, vertex_c, edge_ab, edge_bc, edge_ca, face };

struct ClosestPoint {
  Vec3 point;
  Feature feature;
};

// Ericson, Real-Time Collision Detection, 5.1.5, with the Voronoi region reported.
ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// One mesh with the angle-weighted pseudo-normals of Bærentzen & Aanæs (2005): the sign of
// (p - q) . n at the closest point q is right for every feature of a closed mesh, where the
// face normal alone is wrong near edges and vertices.
struct SurfaceGeometry {
  TriangleMesh mesh;
  std::vector<Vec3> face_normals;
  std::vector<std::array<Vec3, 3>> edge_normals;  // per triangle: edges ab, bc, ca
  std::vector<Vec3> vertex_normals;
  double scale = 0;  // bounding-box diagonal, for the "too close to define a direction" test
  bool open =
      false;  // some edge has only one triangle: a shell with no inside (SurfaceProbe::open)

  const Vec3& pseudo_normal(int triangle, Feature feature) const;
  // The exact closest point of `p` on one triangle.
  ClosestPoint closest_point(int triangle, const Vec3& p) const;
};

// Checks the mesh (throws MeshError naming it: no triangles, non-finite vertices, indices out
// of range, zero-area triangles) and computes its pseudo-normals.
SurfaceGeometry make_surface_geometry(TriangleMesh mesh);

// The nearest point among the triangles offered, if within range. One per query (it is the
// only mutable state of a query, so concurrent queries share nothing mutable).
class NearestTriangle {
 public:
  NearestTriangle(const std::vector<SurfaceGeometry>& surfaces, const Vec3& point, double range)
      : surfaces_(surfaces), point_(point), range_(range) {}

  // Returns the triangle's distance, within the range or not.
  double offer(int surface, int triangle);
  SurfaceProbe result() const;
  // The distance of the nearest triangle offered so far within the range (infinity: none).
  double distance() const { return distance_; }

 private:
  const std::vector<SurfaceGeometry>& surfaces_;
  Vec3 point_;
  double range_;
  double distance_ = std::numeric_limits<double>::infinity();
  int surface_ = -1;
  int triangle_ = -1;
  Feature feature_ = Feature::face;
  Vec3 closest_ = Vec3::Zero();
};

// The largest float not above d: a lower bound in half the space of a double.
inline float round_down(double d) {
  float f = static_cast<float>(d);
  if (double(f) > d) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

// What probe_near keeps in an overflowed list, in the slots the candidates no longer use: the
// up to kMax triangles nearest to the anchor (where it last probed the BVH) in the first
// slots, nearest first, and in the slots after them, as floats, a lower bound on the distance
// of each from the anchor and one on that of every other triangle (`others`). This keeps
// TriangleCandidates, which every step streams through, at its size.
struct KeptTriangles {
  static constexpr int kMax = 5;
  static constexpr int kSpare = TriangleCandidates::kCapacity - kMax;  // slots per array
  static_assert(2 * kSpare >= kMax + 1, "room for kMax bounds and `others`");

  // How many are kept; -1: none, the BVH not probed since the list overflowed (count -1).
  static int count(const TriangleCandidates& c) { return c.count < -1 ? -2 - c.count : -1; }
  static void set_count(TriangleCandidates& c, int n) { c.count = -2 - n; }
  // Bound k < kMax is that of kept triangle k; bound kMax is `others`.
  static float bound(const TriangleCandidates& c, int k) {
    return std::bit_cast<float>(word(c, k));
  }
  static void set_bound(TriangleCandidates& c, int k, float d) {
    word(c, k) = std::bit_cast<std::int32_t>(d);
  }

 private:
  static std::int32_t& word(TriangleCandidates& c, int k) {
    return k < kSpare ? c.surface[kMax + k] : c.triangle[kMax + k - kSpare];
  }
  static std::int32_t word(const TriangleCandidates& c, int k) {
    return k < kSpare ? c.surface[kMax + k] : c.triangle[kMax + k - kSpare];
  }
};

// The KeptTriangles::kMax triangles nearest to a point among those offered, and the distance
// of the next one.
class NearestFew {
 public:
  void add(double distance, int surface, int triangle) {
    if (count_ == kKept && !(distance < entries_[kKept - 1].distance)) return;
    int k = count_ < kKept ? count_++ : kKept - 1;
    for (; k > 0 && distance < entries_[k - 1].distance; --k) entries_[k] = entries_[k - 1];
    entries_[k] = {distance, surface, triangle};
  }
  // The distance of the (kMax + 1)-th nearest so far: no triangle farther than this can join
  // the list (infinity until that many were offered).
  double next() const {
    return count_ == kKept ? entries_[kKept - 1].distance : std::numeric_limits<double>::infinity();
  }
  // Into an overflowed list, for a search about `point` that offered every triangle within
  // min(beyond, next()) of it; `anchor` moves to `point`.
  void store(const Vec3& point, double beyond, TriangleCandidates& out, Vec3& anchor) const {
    const int n = std::min(count_, KeptTriangles::kMax);
    KeptTriangles::set_count(out, n);
    for (int k = 0; k < n; ++k) {
      out.surface[k] = entries_[k].surface;
      out.triangle[k] = entries_[k].triangle;
      KeptTriangles::set_bound(out, k, round_down(entries_[k].distance));
    }
    KeptTriangles::set_bound(out, KeptTriangles::kMax, round_down(std::min(beyond, next())));
    anchor = point;
  }

 private:
  static constexpr int kKept = KeptTriangles::kMax + 1;
  struct Entry {
    double distance;
    int surface, triangle;
  };
  std::array<Entry, kKept> entries_{};
  int count_ = 0;
};

// The nearest point among a list of candidates (which must not have overflowed): the
// probe_candidates of every backend.
inline SurfaceProbe nearest_among(const std::vector<SurfaceGeometry>& surfaces, const Vec3& point,
                                  double range, const TriangleCandidates& candidates) {
  NearestTriangle nearest(surfaces, point, range);
  for (int k = 0; k < candidates.count; ++k)
    nearest.offer(candidates.surface[k], candidates.triangle[k]);
  return nearest.result();
}

// ContactBackend::probe_near for a backend whose probe_keeping(beyond) probes the tree out
// to `beyond` and keeps the nearest triangles in `candidates` (NearestFew::store).
template <typename ProbeKeeping>
SurfaceProbe probe_near(const std::vector<SurfaceGeometry>& surfaces, const Vec3& point,
                        double range, TriangleCandidates& candidates, const Vec3& anchor,
                        ProbeKeeping&& probe_keeping) {
  if (candidates.count >= 0) return nearest_among(surfaces, point, range, candidates);
  const int kept = KeptTriangles::count(candidates);
  if (kept >= 0) {
    // A kept triangle at least d from the anchor is at least d - since from here, and so is
    // every other one with d = others. The margin is far above the round-off of the distances
    // (~1e-16 of the coordinates) and far below the range.
    const double since = (point - anchor).norm();
    const double margin = 1e-6 * range;
    NearestTriangle nearest(surfaces, point, range);
    for (int k = 0; k < kept; ++k) {
      // Nearest first: this one and the rest are beyond the range or the nearest so far.
      if (KeptTriangles::bound(candidates, k) - since >
          std::min(range, nearest.distance()) + margin)
        break;
      nearest.offer(candidates.surface[k], candidates.triangle[k]);
    }
    // If no other triangle can be as near as the nearest kept one (or as the range, when none
    // is within it), the probe's answer is this one: the same code on the same triangle.
    const double others = KeptTriangles::bound(candidates, KeptTriangles::kMax);
    if (std::min(range, nearest.distance()) + margin < others - since) return nearest.result();
  }
  // A little beyond the range, so that a probe which finds nothing there tells how far the
  // surface is and the next steps skip the tree; not much farther, since that lengthens every
  // walk. On scenes/cad_part.yaml 1.1 ranges did best of 1, 1.05, 1.1, 1.25, 1.5 and 2.
  return probe_keeping(1.1 * range);
}

// Whether the segment from -> to goes through triangle abc: `from` strictly on one side of its
// plane, `to` on the other side or on it, and the line through the triangle or its edges. The
// edge test is a triple product that changes sign exactly when an edge's ends are swapped, so
// a segment through the edge shared by two triangles of one mesh hits at least one of them (no
// leak along seams). On a hit: `fraction` along the segment, and the unit face normal towards
// `from`'s side.
bool segment_crosses_triangle(const Vec3& from, const Vec3& to, const Vec3& a, const Vec3& b,
                              const Vec3& c, double& fraction, Vec3& normal);

// The first crossing among the triangles offered (closed surfaces are skipped). One per query.
class FirstCrossing {
 public:
  FirstCrossing(const std::vector<SurfaceGeometry>& surfaces, const Vec3& from, const Vec3& to)
      : surfaces_(surfaces), from_(from), to_(to) {}
  void offer(int surface, int triangle);
  const SegmentCrossing& result() const { return best_; }

 private:
  const std::vector<SurfaceGeometry>& surfaces_;
  Vec3 from_, to_;
  SegmentCrossing best_;
};

inline SegmentCrossing first_crossing_among(const std::vector<SurfaceGeometry>& surfaces,
                                            const Vec3& from, const Vec3& to,
                                            const TriangleCandidates& candidates) {
  FirstCrossing first(surfaces, from, to);
  for (int k = 0; k < candidates.count; ++k)
    first.offer(candidates.surface[k], candidates.triangle[k]);
  return first.result();
}

// Appends one candidate, turning the list into "overflowed" (count -1) past its capacity.
inline void add_candidate(TriangleCandidates& out, int surface, int triangle) {
  if (out.count < 0) return;
  if (out.count == TriangleCandidates::kCapacity) {
    out.count = -1;
    return;
  }
  out.surface[out.count] = surface;
  out.triangle[out.count] = triangle;
  ++out.count;
}

}  // namespace droplet::collision::detail
