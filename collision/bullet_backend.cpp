// Bullet backend: a btBvhTriangleMeshShape (quantized AABB tree) per surface finds the
// triangles whose boxes overlap the query sphere's box; the exact closest point, pseudo-normal
// and sign are the shared ones (collision/nearest_triangle.h), exactly as in the FCL backend.
#include <btBulletCollisionCommon.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "collision/contact.h"
#include "collision/nearest_triangle.h"

// Headers of one precision with libraries of the other link and crash at run time; the
// top-level CMakeLists.txt takes Bullet from pkg-config bullet-float64 for that reason.
static_assert(sizeof(btScalar) == sizeof(double),
              "Bullet must be the double-precision build (pkg-config bullet-float64)");

namespace droplet::collision {

namespace {

using detail::NearestTriangle;
using detail::SurfaceGeometry;

// A BVH leaf packs (part, triangle) into one int: 2^21 triangles per part, 2^10 parts.
constexpr int kTrianglesPerPart = 1 << (31 - MAX_NUM_PARTS_IN_BITS);
constexpr int kMaxParts = 1 << MAX_NUM_PARTS_IN_BITS;

// Bullet's quantized tree pads its bounds by 1 unit and widens every leaf box thinner than
// 0.002 units, which for a millimetre-sized mesh in metres would put every triangle in every
// query. The shape therefore sees the mesh scaled by a power of two (exact, so the boxes stay
// conservative) that makes its largest extent 512 to 1024 units.
double bullet_scale(const TriangleMesh& mesh) {
  const double extent = (mesh.bounds_max() - mesh.bounds_min()).maxCoeff();
  int exponent = 0;
  std::frexp(extent, &exponent);  // extent = m * 2^exponent, m in [0.5, 1)
  return std::ldexp(1.0, 10 - exponent);
}

// The Bullet side of one surface; it reads the vertex and index arrays of `mesh` in place.
struct BulletSurface {
  std::unique_ptr<btTriangleIndexVertexArray> arrays;  // destroyed after the shape
  std::unique_ptr<btBvhTriangleMeshShape> shape;
  const btOptimizedBvh* bvh = nullptr;  // the shape's tree, queried directly for leaf indices
  std::vector<int> part_offset;  // first triangle of each part
  double scale = 1;              // mesh coordinates -> shape coordinates
  btVector3 box_min, box_max;    // the shape's bounds, in shape coordinates

  explicit BulletSurface(const TriangleMesh& mesh) {
    static_assert(sizeof(Vec3) == 3 * sizeof(double) && sizeof(Eigen::Vector3i) == 3 * sizeof(int));
    const int triangles = int(mesh.triangles.size());
    const int parts = (triangles + kTrianglesPerPart - 1) / kTrianglesPerPart;
    if (parts > kMaxParts)
      throw MeshError("surface '" + mesh.name + "': too many triangles for the Bullet backend (" +
                      std::to_string(triangles) + ")");
    arrays = std::make_unique<btTriangleIndexVertexArray>();
    for (int part = 0; part < parts; ++part) {
      const int first = part * kTrianglesPerPart;
      btIndexedMesh m;
      m.m_numTriangles = std::min(kTrianglesPerPart, triangles - first);
      m.m_triangleIndexBase = reinterpret_cast<const unsigned char*>(mesh.triangles[first].data());
      m.m_triangleIndexStride = int(sizeof(Eigen::Vector3i));
      m.m_numVertices = int(mesh.vertices.size());
      m.m_vertexBase = reinterpret_cast<const unsigned char*>(mesh.vertices.data()->data());
      m.m_vertexStride = int(sizeof(Vec3));
      m.m_vertexType = PHY_DOUBLE;
      arrays->addIndexedMesh(m, PHY_INTEGER);
      part_offset.push_back(first);
    }
    scale = bullet_scale(mesh);
    arrays->setScaling(btVector3(scale, scale, scale));
    shape = std::make_unique<btBvhTriangleMeshShape>(arrays.get(), /*useQuantizedAabbCompression=*/true);
    // The default (stackless) walk records its longest walk in a global int of Bullet's, a data
    // race between threads querying at once; the recursive walk writes nothing shared and visits
    // the leaves in the same order.
    shape->getOptimizedBvh()->setTraversalMode(btQuantizedBvh::TRAVERSAL_RECURSIVE);
    bvh = shape->getOptimizedBvh();
    box_min = shape->getLocalAabbMin();
    box_max = shape->getLocalAabbMax();
  }
};

// Collects the BVH leaves whose boxes overlap the query box. One per query: it is the only
// mutable state of a query, so concurrent queries on the shared shape share nothing mutable.
template <typename F>
class LeafCallback final : public btNodeOverlapCallback {
 public:
  LeafCallback(const BulletSurface& surface, F& f) : surface_(surface), f_(f) {}
  void processNode(int part, int triangle) override { f_(surface_.part_offset[part] + triangle); }

 private:
  const BulletSurface& surface_;
  F& f_;
};

class BulletBackend final : public ContactBackend {
 public:
  explicit BulletBackend(std::vector<TriangleMesh> meshes) {
    surfaces_.reserve(meshes.size());
    for (TriangleMesh& m : meshes) {
      surfaces_.push_back(detail::make_surface_geometry(std::move(m)));
      open_ = open_ || surfaces_.back().open;
    }
    // After every surface is in place: Bullet keeps pointers into the mesh arrays.
    bullet_.reserve(surfaces_.size());
    for (const SurfaceGeometry& s : surfaces_) bullet_.push_back(std::make_unique<BulletSurface>(s.mesh));
  }

  SurfaceProbe probe(const Vec3& point, double range) const override {
    NearestTriangle nearest(surfaces_, point, range);
    // The box test is conservative; `offer` keeps only what lies within the range.
    for_each_box_near(point, range, [&](int surface, int triangle) { nearest.offer(surface, triangle); });
    return nearest.result();
  }

  void find_candidates(const Vec3& point, double radius, TriangleCandidates& out) const override {
    out.count = 0;
    for_each_box_near(point, radius, [&](int surface, int triangle) {
      if (out.count < 0) return;
      // Only the triangles the sphere itself touches, as FCL reports them.
      const Vec3 closest = surfaces_[surface].closest_point(triangle, point).point;
      if ((point - closest).norm() <= radius) detail::add_candidate(out, surface, triangle);
    });
  }

  SurfaceProbe probe_candidates(const Vec3& point, double range,
                                const TriangleCandidates& candidates) const override {
    return detail::nearest_among(surfaces_, point, range, candidates);
  }

  std::size_t surface_count() const override { return surfaces_.size(); }

  bool has_open_surfaces() const override { return open_; }

  SegmentCrossing first_crossing(const Vec3& from, const Vec3& to) const override {
    detail::FirstCrossing first(surfaces_, from, to);
    if (!open_ || from == to) return first.result();
    // The segment's own box; the exact test decides.
    for_each_box(from.cwiseMin(to), from.cwiseMax(to),
                 [&](int surface, int triangle) { first.offer(surface, triangle); });
    return first.result();
  }

  SegmentCrossing first_crossing_candidates(const Vec3& from, const Vec3& to,
                                            const TriangleCandidates& candidates) const override {
    return detail::first_crossing_among(surfaces_, from, to, candidates);
  }

 private:
  // Calls f(surface, triangle) for every triangle whose BVH box overlaps the box of the
  // sphere of `radius` about `point` (a superset of the triangles the sphere touches).
  template <typename F>
  void for_each_box_near(const Vec3& point, double radius, F&& f) const {
    if (!(radius > 0)) return;  // as FCL: nothing lies within a radius that is not positive
    for_each_box(point.array() - radius, point.array() + radius, f);
  }

  // Calls f(surface, triangle) for every triangle whose BVH box overlaps the box [lo, hi].
  template <typename F>
  void for_each_box(const Vec3& box_min, const Vec3& box_max, F&& f) const {
    for (std::size_t si = 0; si < bullet_.size(); ++si) {
      const BulletSurface& b = *bullet_[si];
      const double s = b.scale;
      const Vec3 lo = box_min * s, hi = box_max * s;
      const btVector3 box_lo(lo.x(), lo.y(), lo.z()), box_hi(hi.x(), hi.y(), hi.z());
      // The tree clamps a query box to its bounds, so one outside them would still visit the
      // leaves along the border.
      if (!TestAabbAgainstAabb2(box_lo, box_hi, b.box_min, b.box_max)) continue;
      auto g = [&](int triangle) { f(int(si), triangle); };
      LeafCallback<decltype(g)> callback(b, g);
      b.bvh->reportAabbOverlappingNodex(&callback, box_lo, box_hi);
    }
  }

  std::vector<SurfaceGeometry> surfaces_;
  std::vector<std::unique_ptr<BulletSurface>> bullet_;  // one per surface
  bool open_ = false;  // some surface is open
};

}  // namespace

std::unique_ptr<ContactBackend> make_bullet_backend(std::vector<TriangleMesh> surfaces) {
  return std::make_unique<BulletBackend>(std::move(surfaces));
}

}  // namespace droplet::collision
