// The one question the engine asks of the solid: where is the nearest surface point?
#pragma once

#include <Eigen/Core>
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
};

// Answers probes against a fixed set of surfaces (one TriangleMesh each). `probe` is const and
// thread-safe: the engine calls it from several threads at once.
class ContactBackend {
 public:
  virtual ~ContactBackend() = default;
  // Nearest surface point to `point` among all surfaces, if any lies within `range` (m).
  virtual SurfaceProbe probe(const Vec3& point, double range) const = 0;
  virtual std::size_t surface_count() const = 0;
};

// FCL backend: an OBBRSS BVH per mesh, a sphere of radius `range` per query (fcl::collide
// finds the candidate triangles; the exact closest point and sign are computed here, since
// FCL's distance query is wrong for penetrating spheres).
std::unique_ptr<ContactBackend> make_fcl_backend(std::vector<TriangleMesh> surfaces);

}  // namespace droplet::collision
