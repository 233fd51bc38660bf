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
#include "collision/contact_query.h"
#include "collision/nearest_triangle.h"

// Headers of one precision with libraries of the other link and crash at run time; the
// top-level CMakeLists.txt takes Bullet from pkg-config bullet-float64 for that reason.
static_assert(sizeof(btScalar) == sizeof(double),
              "Bullet must be the double-precision build (pkg-config bullet-float64)");

namespace droplet::collision {

namespace {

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
  const btOptimizedBvh* bvh = nullptr;       // the shape's tree, queried directly for leaf indices
  const btQuantizedBvhNode* root = nullptr;  // its nodes, walked directly by the nearest search
  btVector3 quantized_origin, quantum;       // a quantized box corner q is at origin + q * quantum
  std::vector<int> part_offset;              // first triangle of each part
  double scale = 1;                          // mesh coordinates -> shape coordinates
  btVector3 box_min, box_max;                // the shape's bounds, in shape coordinates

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
    shape = std::make_unique<btBvhTriangleMeshShape>(arrays.get(),
                                                     /*useQuantizedAabbCompression=*/true);
    // The default (stackless) walk records its longest walk in a global int of Bullet's, a data
    // race between threads querying at once; the recursive walk writes nothing shared and visits
    // the leaves in the same order.
    shape->getOptimizedBvh()->setTraversalMode(btQuantizedBvh::TRAVERSAL_RECURSIVE);
    bvh = shape->getOptimizedBvh();
    root = &shape->getOptimizedBvh()->getQuantizedNodeArray()[0];
    // Read back through unQuantize (Bullet keeps them protected); exact up to round-off, which
    // the margin of the nearest search covers.
    const unsigned short zero[3] = {0, 0, 0}, top[3] = {0xfffe, 0xfffe, 0xfffe};
    quantized_origin = bvh->unQuantize(zero);
    quantum = (bvh->unQuantize(top) - quantized_origin) / btScalar(0xfffe);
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

// The broad phase of detail::ContactQuery (collision/contact_query.h): the triangles whose BVH
// boxes come near a point (a nearest search of our own over Bullet's nodes) or overlap a box.
class BulletBroadPhase {
 public:
  explicit BulletBroadPhase(const std::vector<SurfaceGeometry>& surfaces) {
    bullet_.reserve(surfaces.size());
    for (const SurfaceGeometry& s : surfaces)
      bullet_.push_back(std::make_unique<BulletSurface>(s.mesh));
  }

  // Within limit() and a margin for round-off relative to `scale`, re-read as it shrinks.
  template <typename Limit, typename F>
  void near(const Vec3& point, double scale, Limit&& limit, F&& f) const {
    const double margin = kMargin * scale;
    for_each_within(
        point, [&] { return limit() + margin; }, f);
  }

  void candidates(const std::vector<SurfaceGeometry>& surfaces, const Vec3& point, double radius,
                  TriangleCandidates& out) const {
    for_each_within(
        point, [&] { return radius * (1 + kMargin); },
        [&](int surface, int triangle) {
          if (out.count < 0) return;
          // Only the triangles the sphere itself touches, as FCL reports them.
          const Vec3 closest = surfaces[surface].closest_point(triangle, point).point;
          if ((point - closest).norm() <= radius) detail::add_candidate(out, surface, triangle);
        });
  }

  // The segment's own box; the exact test decides.
  template <typename F>
  void along(const Vec3& from, const Vec3& to, F&& f) const {
    if (from == to) return;
    for_each_box(from.cwiseMin(to), from.cwiseMax(to), f);
  }

 private:
  // Far above the round-off of the distances (~1e-16 of the coordinates), far below a range.
  static constexpr double kMargin = 1e-6;

  // Calls f(surface, triangle) for every triangle whose BVH box lies within limit() (m) of
  // `point`, the nearer boxes first. limit() may shrink as triangles are reported (a nearest
  // search). Every triangle lies in its leaf's box, and Bullet rounds the boxes outwards, so a
  // triangle left out is farther than the limit less round-off: a limit with a margin above
  // the distances wanted leaves out none of them, not even exact ties.
  template <typename Limit, typename F>
  void for_each_within(const Vec3& point, Limit&& limit, F&& f) const {
    for (std::size_t si = 0; si < bullet_.size(); ++si) {
      const BulletSurface& b = *bullet_[si];
      const btVector3 p =
          (btVector3(point.x(), point.y(), point.z()) * b.scale - b.quantized_origin) / b.quantum;
      auto limit2 = [&] {
        const double l = limit() * b.scale;
        return l * l;
      };
      auto leaf = [&](int part, int triangle) { f(int(si), b.part_offset[part] + triangle); };
      if (box_distance2(b, *b.root, p) <= limit2()) walk_nearest(b, b.root, p, limit2, leaf);
    }
  }

  // Calls leaf(part, triangle) for the leaves under `node` whose boxes lie within
  // sqrt(limit2()) of `point` (in quanta, see box_distance2), nearer child first so that a
  // shrinking limit shrinks early. The caller has checked the node's own box.
  template <typename Limit, typename Leaf>
  static void walk_nearest(const BulletSurface& b, const btQuantizedBvhNode* node,
                           const btVector3& point, Limit& limit2, Leaf& leaf) {
    if (node->isLeafNode()) {
      leaf(node->getPartId(), node->getTriangleIndex());
      return;
    }
    // Bullet's layout: the left child follows its parent, the right one follows the left subtree.
    const btQuantizedBvhNode* near = node + 1;
    const btQuantizedBvhNode* far = near->isLeafNode() ? near + 1 : near + near->getEscapeIndex();
    double near_distance = box_distance2(b, *near, point),
           far_distance = box_distance2(b, *far, point);
    if (far_distance < near_distance) {
      std::swap(near, far);
      std::swap(near_distance, far_distance);
    }
    if (near_distance > limit2()) return;
    walk_nearest(b, near, point, limit2, leaf);
    if (far_distance <= limit2()) walk_nearest(b, far, point, limit2, leaf);
  }

  // The squared distance from a point to the box of `node`, in shape coordinates; `point` is
  // in quanta (BulletSurface::quantized_origin, quantum), as the box is.
  static double box_distance2(const BulletSurface& b, const btQuantizedBvhNode& node,
                              const btVector3& point) {
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      const double lo = node.m_quantizedAabbMin[k], hi = node.m_quantizedAabbMax[k];
      const double d = std::max({lo - point[k], 0.0, point[k] - hi}) * b.quantum[k];
      sum += d * d;
    }
    return sum;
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

  std::vector<std::unique_ptr<BulletSurface>> bullet_;  // one per surface
};

}  // namespace

std::unique_ptr<ContactBackend> make_bullet_backend(std::vector<TriangleMesh> surfaces) {
  return std::make_unique<detail::ContactQuery<BulletBroadPhase>>(std::move(surfaces));
}

}  // namespace droplet::collision
