#include "engine/physical_tension.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Dense>

namespace droplet {

namespace {
constexpr double kSurfaceFraction = 0.2;
// A particle has a free side when the smallest eigenvalue of its kernel moment matrix
// M_i = V sum_j (x_j - x_i) (x_j - x_i)^T |W'(r_ij)| / r_ij (1 for a full neighbourhood, the
// matrix Marrone et al. 2010 detect free surfaces with) is below this. Half a kernel (a flat
// face) gives about 1/2. Measured on the free drop of R = 13 dx as it relaxes (4 and 8 ms): the
// outer layer 0.25-0.47, every particle below it 0.72-1.03; on lattice balls jittered by up to
// 0.25 dx no interior particle goes below 0.6 (tests/test_physical_tension.cpp), while up to
// 2/3 of them cross the |g| threshold alone.
constexpr double kFreeSideEigenvalue = 0.6;

// j seen in the mirror of the wall near i: the same surface, both within reach of it.
struct WallMirror {
  const Particles& p;
  double support;  // m

  bool mirrored(std::size_t i, std::size_t j) const {
    return p.wall_surface(i) >= 0 && p.wall_surface(j) == p.wall_surface(i) &&
           p.wall_distance(i) + p.wall_distance(j) < support;
  }
  Vec3 image(std::size_t j) const {
    return p.position[j] - 2.0 * p.wall_distance(j) * p.wall_normal(j);
  }
  Vec3 reflect(std::size_t j, const Vec3& v) const {
    return v - 2.0 * v.dot(p.wall_normal(j)) * p.wall_normal(j);
  }
};
}  // namespace

PhysicalTension::PhysicalTension(const CubicSplineKernel& kernel, const WallBoundary& wall,
                                 double particle_spacing)
    : kernel_(kernel),
      wall_(wall),
      dx_(particle_spacing),
      volume_(particle_spacing * particle_spacing * particle_spacing) {
  // |g| of each layer of a flat half lattice (sites z <= 0), top layer first.
  const double support = kernel_.support();
  const int m = static_cast<int>(std::ceil(support / dx_));
  for (int k = 0; k <= m; ++k) {
    double gz = 0.0;
    for (int z = -k - m; z <= 0; ++z)
      for (int y = -m; y <= m; ++y)
        for (int x = -m; x <= m; ++x) {
          const double depth = static_cast<double>(z + k);  // z_j - z_i in dx
          const double r = dx_ * std::sqrt(double(x * x + y * y) + depth * depth);
          if (r <= 0.0 || r >= support) continue;
          gz += volume_ * kernel_.derivative(r) * (-depth * dx_) / r;
        }
    layers_.push_back(std::abs(gz));
  }
  double sum = 0.0;
  for (double g : layers_) sum += g;
  surface_norm_ = dx_ * sum;
  // A particle is on the surface when its |g| is at least a fifth of the flat lattice's top
  // layer: the top two layers of a flat surface, and none of the interior, whose |g| is 0 up to
  // the seeding jitter.
  g_min_ = kSurfaceFraction * layers_.front();
}

void PhysicalTension::compute(double surface_tension, std::span<const double> contact_cos,
                              const NeighbourLists& nl, Particles& p) {
  const std::size_t count = p.size();
  gradient_.resize(count);
  normal_.resize(count);
  curvature_.resize(count);
  line_length_.resize(count);
  surface_force_.resize(count);
  gradients(nl, p);
  curvatures(nl, p);
  forces(surface_tension, contact_cos, nl, p);
}

void PhysicalTension::gradients(const NeighbourLists& nl, const Particles& p) {
  const auto n = static_cast<std::int64_t>(p.size());
  const double support = kernel_.support();
  const double V = volume_;
  const WallMirror wall{p, support};
  // 1. Colour gradient, into the liquid, over the neighbours and their images in the wall.
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const Vec3 xi = p.position[i];
    Vec3 g = Vec3::Zero();
    Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
    auto add = [&](const Vec3& xj) {
      const Vec3 d = xi - xj;
      const double r = d.norm();
      if (r <= 0.0 || r >= support) return;
      const double slope = V * kernel_.derivative(r) / r;  // < 0
      g += slope * d;
      moment.noalias() -= slope * d * d.transpose();
    };
    for (std::uint32_t j : nl.of(i)) {
      add(p.position[j]);
      if (wall.mirrored(i, j)) add(wall.image(j));
    }
    if (wall.mirrored(i, i)) add(wall.image(i));
    gradient_[i] = g;
    const double length = g.norm();
    // Surface: a strong gradient and a free side. |g| alone is not enough: in a disordered
    // interior it reaches the threshold (a free drop of R = 13 dx broke up from the false
    // surface particles inside it, docs/validation.md).
    bool surface = length > g_min_;
    if (surface) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(moment, Eigen::EigenvaluesOnly);
      surface = eig.eigenvalues()[0] < kFreeSideEigenvalue;
    }
    normal_[i] = surface ? Vec3(-g / length) : Vec3::Zero();
  }
}

void PhysicalTension::curvatures(const NeighbourLists& nl, const Particles& p) {
  const auto n = static_cast<std::int64_t>(p.size());
  const double support = kernel_.support();
  const WallMirror wall{p, support};
  // 2. Curvature of the surface particles: trace of the least-squares tangential gradient of n,
  // over the surface neighbours and their images.
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    curvature_[i] = 0.0;
    const Vec3 ni = normal_[i];
    if (ni.squaredNorm() == 0.0) continue;
    const Vec3 xi = p.position[i];
    const Eigen::Matrix3d project = Eigen::Matrix3d::Identity() - ni * ni.transpose();
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Matrix3d b = Eigen::Matrix3d::Zero();  // sum w t dn^T
    double w_sum = 0.0;
    auto add = [&](const Vec3& xj, const Vec3& nj) {
      const Vec3 d = xj - xi;
      const double r = d.norm();
      if (r >= support) return;
      const double w = kernel_.value(r);
      const Vec3 t = project * d;
      a += w * t * t.transpose();
      b += w * t * (nj - ni).transpose();
      w_sum += w;
    };
    for (std::uint32_t j : nl.of(i)) {
      if (normal_[j].squaredNorm() == 0.0) continue;
      add(p.position[j], normal_[j]);
      if (wall.mirrored(i, j)) add(wall.image(j), wall.reflect(j, normal_[j]));
    }
    if (wall.mirrored(i, i)) add(wall.image(i), wall.reflect(i, ni));
    if (w_sum <= 0.0) continue;
    a += (a.trace() + 1e-30) * ni * ni.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a, Eigen::EigenvaluesOnly);
    const Vec3 ev = eig.eigenvalues();
    if (ev[0] < 0.05 * ev[2]) continue;
    curvature_[i] = (a.inverse() * b).trace();
  }
}

void PhysicalTension::forces(double surface_tension, std::span<const double> contact_cos,
                             const NeighbourLists& nl, Particles& p) {
  const auto n = static_cast<std::int64_t>(p.size());
  const double support = kernel_.support();
  const double V = volume_;
  const WallMirror wall{p, support};
  // 3. Forces: CSF with the curvature smoothed over the surface neighbours, and the line force.
  const double gamma = surface_tension;
  const double norm = surface_norm_;
#pragma omp parallel for schedule(static)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    p.tension[i].setZero();
    line_length_[i] = 0.0;
    surface_force_[i].setZero();
    const Vec3 g = gradient_[i];
    if (g.squaredNorm() == 0.0) continue;
    const Vec3 xi = p.position[i];
    double wk = normal_[i].squaredNorm() > 0.0 ? kernel_.value(0.0) : 0.0;
    double k_sum = wk * curvature_[i];
    auto add = [&](const Vec3& xj, double kj) {
      const double r = (xj - xi).norm();
      if (r >= support) return;
      const double w = kernel_.value(r);
      wk += w;
      k_sum += w * kj;
    };
    for (std::uint32_t j : nl.of(i)) {
      if (normal_[j].squaredNorm() == 0.0) continue;
      add(p.position[j], curvature_[j]);
      if (wall.mirrored(i, j)) add(wall.image(j), curvature_[j]);
    }
    if (normal_[i].squaredNorm() > 0.0 && wall.mirrored(i, i)) add(wall.image(i), curvature_[i]);
    const double kappa_centres = wk > 0.0 ? k_sum / wk : 0.0;
    // The surface particles' centres lie dx/2 inside the liquid's surface: its curvature.
    // A sphere through the centres, of curvature k = 2 / r, has the liquid's surface at
    // r + dx / 2, of curvature k / (1 + dx k / 4).
    const double kappa = kappa_centres / std::max(0.5, 1.0 + 0.25 * dx_ * kappa_centres);
    Vec3 force = (gamma * kappa * V / norm) * g;
    const double dw = p.wall_distance(i);
    const int s = p.wall_surface(i);
    surface_force_[i] = force;
    // The line band takes every particle of strong gradient, free side or not: with the free
    // side asked too, the lattice caps' line force fell from 0.62-0.97 to 0.47-0.73 of
    // 2 pi a gamma cos(theta_e) (docs/validation.md).
    const double g_length = g.norm();
    if (s >= 0 && dw < support && g_length > g_min_ &&
        static_cast<std::size_t>(s) < contact_cos.size()) {
      const Vec3 nw = p.wall_normal(i);
      const Vec3 outward = -g / g_length;
      const Vec3 along = outward - outward.dot(nw) * nw;
      const double length = along.norm();
      if (length > 1e-6) {
        const double cos_e = contact_cos[static_cast<std::size_t>(s)];
        const double sin_e = std::sqrt(std::max(0.0, 1.0 - cos_e * cos_e));
        // m of contact line i stands for: the two deltas, the wall's 2 G(d) and the surface's
        // |g| / D, integrate to 1 / sin(theta) over the line's cross-section.
        const double line = V * 2.0 * wall_.density_gradient(dw) * g.norm() / norm * sin_e;
        force += (gamma * cos_e * line / length) * along;
        line_length_[i] = line;
      }
    }
    p.tension[i] = force;
  }
}

void PhysicalTension::apply_line_friction(double friction, double dt, Particles& p) const {
  if (friction <= 0.0 || line_length_.size() != p.size()) return;
  const auto n = static_cast<std::int64_t>(p.size());
#pragma omp parallel for schedule(static) if (n >= 16384)
  for (std::int64_t ii = 0; ii < n; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double rate = friction * line_length_[i] / p.mass[i];
    if (rate <= 0.0 || p.wall_surface(i) < 0) continue;
    const Vec3 nw = p.wall_normal(i);
    Vec3& v = p.velocity[i];
    const Vec3 along = v - v.dot(nw) * nw;
    v -= along * (rate * dt / (1.0 + rate * dt));
  }
}

}  // namespace droplet
