#include "collision/contact.h"

#include <cmath>

namespace droplet::collision {

SurfaceProbe ContactBackend::probe_near(const Vec3& point, double range, double moved,
                                        TriangleCandidates& candidates) const {
  if (candidates.count >= 0) return probe_candidates(point, range, candidates);
  // Far above the round-off of the distances (~1e-16 of the coordinates), far below the range.
  const double margin = 1e-6 * range;
  // No surface was within `nearest` of where the list was found, so none is within
  // nearest - moved of the point now: beyond the range, the probe finds nothing.
  if (candidates.nearest - moved > range + margin) return {};
  // Every triangle but the one found nearest at the last BVH probe was at least `others` from
  // there, so at least others - since from here: if that one is nearer still, it is the
  // nearest, and its answer alone is the probe's (the same code on the same triangle).
  const double since = (point - candidates.probed_at).norm();
  if (candidates.probed_surface < 0 && candidates.others - since > range + margin) return {};
  if (candidates.probed_surface >= 0) {
    TriangleCandidates last;
    last.count = 1;
    last.surface[0] = candidates.probed_surface;
    last.triangle[0] = candidates.probed_triangle;
    const SurfaceProbe answer = probe_candidates(point, range, last);
    if (answer.surface >= 0 && std::abs(answer.signed_distance) + margin < candidates.others - since)
      return answer;
  }
  // Out to twice the range, so that a probe that finds nothing tells how far it is to go.
  const NearestTwo two = probe_two(point, range, 2 * range);
  candidates.probed_at = point;
  candidates.probed_surface = two.probe.surface;
  candidates.probed_triangle = two.triangle;
  candidates.others = two.others;
  return two.probe;
}

}  // namespace droplet::collision
