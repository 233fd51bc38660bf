#include "engine/sato_drag.h"

#include <cmath>

namespace droplet {

void apply_sato_drag(const DragParams& params, double particle_mass, double particle_spacing,
                     int neighbour_threshold, double dt, Particles& p) {
  if (params.k_r <= 0.0 && params.contact_line_k <= 0.0) return;
  const double line_k = params.contact_line_k * particle_spacing;  // N per line particle
  const double eps2 = params.velocity_epsilon * params.velocity_epsilon;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double f = p.tension[i].norm();
    if (f == 0.0) continue;
    Vec3& v = p.velocity[i];
    const double speed_reg = std::sqrt(v.squaredNorm() + eps2);
    const double cos_angle = std::abs(v.dot(p.tension[i])) / (speed_reg * f);
    const bool on_line =
        p.in_contact[i] && p.neighbour_count[i] + p.wall_neighbours[i] < neighbour_threshold;
    const double k = params.k_r + (on_line ? line_k : 0.0);  // N
    const double gamma = k * cos_angle / (particle_mass * speed_reg);  // 1/s
    v /= 1.0 + dt * gamma;
  }
}

}  // namespace droplet
