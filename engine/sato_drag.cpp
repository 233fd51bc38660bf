#include "engine/sato_drag.h"

#include <cmath>

namespace droplet {

void apply_sato_drag(const DragParams& params, double particle_mass, double dt, Particles& p) {
  if (params.k_r <= 0.0) return;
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
    const double gamma = params.k_r * cos_angle / (particle_mass * speed_reg);  // 1/s
    v /= 1.0 + dt * gamma;
  }
}

}  // namespace droplet
