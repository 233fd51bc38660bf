#include "engine/sato_drag.h"

#include <algorithm>
#include <cmath>

#include "engine/parallel.h"

namespace droplet {

namespace {

bool on_contact_line(int neighbour_threshold, const Particles& p, std::size_t i) {
  return p.in_contact[i] && p.tension[i].squaredNorm() > 0.0 &&
         p.neighbour_count[i] + p.wall_neighbours(i) < neighbour_threshold;
}

}  // namespace

bool in_pinning_band(double particle_spacing, int neighbour_threshold, const Particles& p,
                     std::size_t i) {
  return p.wall_distance(i) < kPinningBandHeight * particle_spacing &&
         p.tension[i].squaredNorm() > 0.0 &&
         p.neighbour_count[i] + p.wall_neighbours(i) < neighbour_threshold;
}

double pin_line_velocity(const Vec3& wall_normal, const Vec3& tension, double max_change, Vec3& v) {
  const Vec3 across = tension - tension.dot(wall_normal) * wall_normal;  // towards the drop
  const double length = across.norm();
  if (max_change <= 0.0 || length <= 1e-3 * tension.norm()) return 0.0;
  const Vec3 inward = across / length;
  const double u = v.dot(inward);  // < 0: the line moves outwards (advances), > 0: recedes
  const double cut = std::min(std::abs(u), max_change);
  v -= std::copysign(cut, u) * inward;
  return cut;
}

void spread_contact_line_friction(const DragParams& params, const CubicSplineKernel& kernel,
                                  double particle_spacing, int neighbour_threshold,
                                  const NeighbourLists& nl, Particles& p,
                                  std::vector<double>& scratch) {
  // Off, line_friction is never read (apply_sato_drag): nothing to do in the step.
  if (params.contact_line_friction <= 0.0) return;
  const auto n = static_cast<std::int64_t>(p.size());
  const double eps2 = params.velocity_epsilon * params.velocity_epsilon;
  const double self_weight = kernel.value(0.0);
  // Pass 1: each line particle's share of line, dx |v_i . f_i|, divided by the kernel weight it
  // is spread over, S_i = W(0) + sum_k W(r_ik). Zero off the line.
  scratch.assign(p.size(), 0.0);
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    if (!on_contact_line(neighbour_threshold, p, i)) continue;
    const Vec3& v = p.velocity[i];
    const double cos_angle =
        std::abs(v.dot(p.tension[i])) / (std::sqrt(v.squaredNorm() + eps2) * p.tension[i].norm());
    double weight = self_weight;
    for (std::uint32_t k : nl.of(i)) weight += kernel.value((p.position[k] - p.position[i]).norm());
    scratch[i] = particle_spacing * cos_angle / weight;
  }
  // Pass 2, gathered so that each particle sums in its own neighbour order (deterministic):
  // particle j gets sum over line particles i near it of share_i W_ij / S_i; what one line
  // particle hands out sums to its share.
#pragma omp parallel for schedule(static)
  for (std::int64_t jj = 0; jj < n; ++jj) {
    const auto j = static_cast<std::size_t>(jj);
    double line_length = scratch[j] * self_weight;  // m of contact line this particle stands for
    for (std::uint32_t i : nl.of(j)) {
      if (scratch[i] > 0.0)
        line_length += scratch[i] * kernel.value((p.position[i] - p.position[j]).norm());
    }
    p.line_friction[j] = params.contact_line_friction * line_length;
  }
}

void apply_sato_drag(const DragParams& params, double particle_spacing, int neighbour_threshold,
                     double dt, Particles& p, DragUpdate update) {
  const bool friction = params.contact_line_friction > 0.0;
  const bool pinning = params.pinning > 0.0;
  if (params.k_r <= 0.0 && params.contact_line_k <= 0.0 && !friction && !pinning) return;
  // Pinning: each band particle stands for dx^2 / h of line (h = the band's height), so it is
  // held with at most pinning * dx^2 / h, and its speed across the line changes by at most
  // that force times dt / m_i in this update.
  const double pin_impulse = params.pinning * particle_spacing * particle_spacing /
                             (kPinningBandHeight * particle_spacing) * dt;  // N s
  const double line_k = params.contact_line_k * particle_spacing;           // N per line particle
  const double eps2 = params.velocity_epsilon * params.velocity_epsilon;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) if (n >= kLightLoopParallelMin)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    Vec3& v = p.velocity[i];
    const double mass = p.mass[i];
    double gamma = friction ? p.line_friction[i] / mass : 0.0;  // 1/s
    const double f = p.tension[i].norm();
    if (update == DragUpdate::exact) {
      const double u = v.norm();
      if (u > 0.0) {
        double u_new = u * std::exp(-dt * gamma);  // the linear friction
        const bool pulled = f > 0.0;               // Sato's term needs a tension direction
        if (pulled) {
          const double k = params.k_r + (on_contact_line(neighbour_threshold, p, i) ? line_k : 0.0);
          const double decel = k * std::abs(v.dot(p.tension[i])) / (u * f) / mass;  // A
          // u - eps^2 / u falls by A dt; u_new is the positive root of u^2 - C u - eps^2 = 0,
          // written without the cancellation of C + sqrt(C^2 + 4 eps^2) for C < 0.
          const double c = u_new - eps2 / u_new - decel * dt;
          const double root = std::sqrt(c * c + 4.0 * eps2);
          if (decel > 0.0) u_new = c >= 0.0 ? 0.5 * (c + root) : 2.0 * eps2 / (root - c);
        }
        v *= u_new / u;
      }
      if (pinning && in_pinning_band(particle_spacing, neighbour_threshold, p, i))
        pin_line_velocity(p.wall_normal(i), p.tension[i], pin_impulse / mass, v);
      continue;
    }
    if (f > 0.0) {
      const double speed_reg = std::sqrt(v.squaredNorm() + eps2);
      const double cos_angle = std::abs(v.dot(p.tension[i])) / (speed_reg * f);
      const double k =
          params.k_r + (on_contact_line(neighbour_threshold, p, i) ? line_k : 0.0);  // N
      gamma += k * cos_angle / (mass * speed_reg);
    }
    if (gamma > 0.0) v /= 1.0 + dt * gamma;
    if (pinning && in_pinning_band(particle_spacing, neighbour_threshold, p, i))
      pin_line_velocity(p.wall_normal(i), p.tension[i], pin_impulse / mass, v);
  }
}

}  // namespace droplet
