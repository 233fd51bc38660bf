#include "engine/measure.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <vector>

#include "engine/sph.h"

namespace droplet {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMinSpherePoints = 8;  // a sphere has 4 parameters; ask for twice that
constexpr std::size_t kMinCirclePoints = 3;  // the front/rear circle has 2 (its centre)

double degrees(double radians) { return radians * 180.0 / std::numbers::pi; }

// Angle inside the liquid where a sphere (circle) of radius r whose centre is z_c above the
// base meets it: cos(theta) = -z_c / r, clamped to [0, 180] degrees.
double cap_angle_deg(double z_c, double r) {
  return degrees(std::acos(std::clamp(-z_c / r, -1.0, 1.0)));
}

struct Sphere {
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;
  double rms = 0.0;
  bool ok = false;
};

double sphere_cost(const std::vector<Vec3>& q, const Vec3& c, double r) {
  double cost = 0.0;
  for (const Vec3& x : q) {
    const double e = (x - c).norm() - r;
    cost += e * e;
  }
  return cost;
}

// Least-squares sphere through the points: Kasa's algebraic fit |x|^2 = 2 c.x + k, then
// Gauss-Newton on the geometric residuals |x - c| - R (Kasa alone shrinks shallow caps).
Sphere fit_sphere(const std::vector<Vec3>& points) {
  Sphere s;
  const std::size_t n = points.size();
  if (n < kMinSpherePoints) return s;
  Vec3 mean = Vec3::Zero();
  for (const Vec3& x : points) mean += x;
  mean /= static_cast<double>(n);
  std::vector<Vec3> q(n);
  double scale = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = points[i] - mean;
    scale = std::max(scale, q[i].norm());
  }
  if (!(scale > 0.0)) return s;
  for (Vec3& x : q) x /= scale;  // unit size, for conditioning

  Eigen::MatrixXd a(static_cast<Eigen::Index>(n), 4);
  Eigen::VectorXd b(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    a(r, 0) = 2.0 * q[i].x();
    a(r, 1) = 2.0 * q[i].y();
    a(r, 2) = 2.0 * q[i].z();
    a(r, 3) = 1.0;
    b(r) = q[i].squaredNorm();
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  qr.setThreshold(1e-10);
  if (qr.rank() < 4) return s;  // coplanar or collinear points: no sphere
  const Eigen::Vector4d kasa = qr.solve(b);
  Vec3 c = kasa.head<3>();
  const double r2 = kasa(3) + c.squaredNorm();
  if (!(r2 > 0.0)) return s;
  double r = std::sqrt(r2);

  double cost = sphere_cost(q, c, r);
  for (int iteration = 0; iteration < 50; ++iteration) {
    Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero();
    Eigen::Vector4d jtr = Eigen::Vector4d::Zero();
    for (const Vec3& x : q) {
      const Vec3 d = x - c;
      const double len = d.norm();
      if (len == 0.0) continue;
      Eigen::Vector4d j;
      j << -d / len, -1.0;
      const double e = len - r;
      jtj += j * j.transpose();
      jtr += j * e;
    }
    const Eigen::Vector4d step = jtj.ldlt().solve(-jtr);
    if (!step.allFinite()) break;
    // Halve the step until the cost does not grow (Gauss-Newton can overshoot on short arcs).
    double t = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 20; ++halving, t *= 0.5) {
      const Vec3 c_new = c + t * step.head<3>();
      const double r_new = r + t * step(3);
      const double cost_new = sphere_cost(q, c_new, r_new);
      if (r_new > 0.0 && cost_new <= cost) {
        c = c_new;
        r = r_new;
        cost = cost_new;
        accepted = true;
        break;
      }
    }
    if (!accepted || t * step.norm() < 1e-13) break;
  }
  s.centre = mean + scale * c;
  s.radius = scale * r;
  s.rms = scale * std::sqrt(cost / static_cast<double>(n));
  s.ok = std::isfinite(s.radius) && s.centre.allFinite();
  return s;
}

// Centre of the circle of the given radius nearest (least squares) to the 2-D points, by
// Gauss-Newton from `start`. Returns false when it does not settle to a finite centre.
bool fit_circle_centre(const std::vector<Eigen::Vector2d>& points, double radius,
                       Eigen::Vector2d& centre) {
  if (points.size() < kMinCirclePoints) return false;
  auto cost_of = [&](const Eigen::Vector2d& c) {
    double cost = 0.0;
    for (const auto& x : points) {
      const double e = (x - c).norm() - radius;
      cost += e * e;
    }
    return cost;
  };
  Eigen::Vector2d c = centre;
  double cost = cost_of(c);
  for (int iteration = 0; iteration < 50; ++iteration) {
    Eigen::Matrix2d jtj = Eigen::Matrix2d::Zero();
    Eigen::Vector2d jtr = Eigen::Vector2d::Zero();
    for (const auto& x : points) {
      const Eigen::Vector2d d = x - c;
      const double len = d.norm();
      if (len == 0.0) continue;
      const Eigen::Vector2d j = -d / len;
      jtj += j * j.transpose();
      jtr += j * (len - radius);
    }
    // A little damping: the points may span a short arc, along which the centre is weakly set.
    jtj += 1e-9 * jtj.trace() * Eigen::Matrix2d::Identity();
    const Eigen::Vector2d step = jtj.ldlt().solve(-jtr);
    if (!step.allFinite()) return false;
    double t = 1.0;
    bool accepted = false;
    for (int halving = 0; halving < 20; ++halving, t *= 0.5) {
      const Eigen::Vector2d c_new = c + t * step;
      const double cost_new = cost_of(c_new);
      if (cost_new <= cost) {
        c = c_new;
        cost = cost_new;
        accepted = true;
        break;
      }
    }
    if (!accepted || t * step.norm() < 1e-13 * radius) break;
  }
  if (!c.allFinite()) return false;
  centre = c;
  return true;
}

double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Area of the convex hull of the points grown by a disc of radius `grow` (Minkowski sum):
// A + P grow + pi grow^2; also right for one point (a disc) and collinear points (a stadium).
double grown_hull_area(std::vector<Eigen::Vector2d> pts, double grow) {
  if (pts.empty()) return kNaN;
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  std::vector<Eigen::Vector2d> hull;
  if (pts.size() < 3) {
    hull = pts;
  } else {  // Andrew's monotone chain, counter-clockwise
    hull.resize(2 * pts.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      while (k >= 2 && cross2(hull[k - 2], hull[k - 1], pts[i]) <= 0.0) --k;
      hull[k++] = pts[i];
    }
    for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
      while (k >= t && cross2(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0.0) --k;
      hull[k++] = pts[i - 1];
    }
    hull.resize(k - 1);
  }
  double area = 0.0, perimeter = 0.0;
  const std::size_t m = hull.size();
  for (std::size_t i = 0; i < m; ++i) {
    const auto& a = hull[i];
    const auto& b = hull[(i + 1) % m];
    area += a.x() * b.y() - a.y() * b.x();
    perimeter += (b - a).norm();
  }
  return 0.5 * std::abs(area) + perimeter * grow + std::numbers::pi * grow * grow;
}

}  // namespace

DropMeasures::DropMeasures()
    : contact_angle_deg(kNaN),
      base_radius(kNaN),
      height(kNaN),
      wetted_area(kNaN),
      advancing_deg(kNaN),
      receding_deg(kNaN),
      sphere_radius(kNaN),
      sphere_fit_rms(kNaN) {}

MeasureSettings measure_settings(const Model& model, const SphConstants& k) {
  MeasureSettings s;
  s.particle_spacing = model.fluid.particle_spacing;
  s.neighbour_threshold = k.neighbour_threshold;
  s.gravity = model.fluid.gravity;
  return s;
}

DropMeasures measure_drop(const Particles& p, const MeasureSettings& settings) {
  DropMeasures m;
  const std::size_t n = p.size();
  if (n == 0) return m;
  const double dx = settings.particle_spacing;

  // The largest drop; without labels for every particle, all particles are one drop.
  const bool labelled = p.drop_label.size() == n;
  int chosen = 0;
  if (labelled) {
    std::map<int, std::size_t> sizes;
    for (int label : p.drop_label) ++sizes[label];
    std::size_t best = 0;
    for (const auto& [label, count] : sizes) {
      if (count > best) {
        best = count;
        chosen = label;
      }
    }
    m.drops = static_cast<int>(sizes.size());
  } else {
    m.drops = 1;
  }
  std::vector<std::size_t> drop;
  drop.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!labelled || p.drop_label[i] == chosen) drop.push_back(i);
  }

  auto exposed = [&](std::size_t i) {
    return p.neighbour_count[i] + p.wall_neighbours[i] < settings.neighbour_threshold;
  };
  auto touching = [&](std::size_t i) {
    return p.in_contact[i] != 0 && std::isfinite(p.wall_distance[i]) &&
           p.wall_normal[i].squaredNorm() > 0.0;
  };

  Vec3 velocity = Vec3::Zero();
  Vec3 normal_sum = Vec3::Zero();
  Vec3 base_sum = Vec3::Zero();
  std::size_t touching_count = 0;
  for (std::size_t i : drop) {
    m.centroid += p.position[i];
    velocity += p.velocity[i];
    m.contact_particles += p.in_contact[i] != 0;
    m.surface_particles += exposed(i);
    if (touching(i)) {
      normal_sum += p.wall_normal[i];
      base_sum += p.position[i] - p.wall_distance[i] * p.wall_normal[i];
      ++touching_count;
    }
  }
  m.particles = drop.size();
  m.volume = static_cast<double>(drop.size()) * dx * dx * dx;
  m.centroid /= static_cast<double>(drop.size());
  velocity /= static_cast<double>(drop.size());

  const double g_norm = settings.gravity.norm();
  if (touching_count > 0 && normal_sum.norm() > 0.0) {
    m.normal = normal_sum.normalized();
  } else if (g_norm > 0.0) {
    m.normal = -settings.gravity / g_norm;
  } else {
    m.normal = Vec3::UnitZ();
  }
  if (touching_count == 0) return m;  // in flight: no base plane, no contact angle
  const Vec3 nrm = m.normal;
  m.base_point = base_sum / static_cast<double>(touching_count);
  auto height_of = [&](const Vec3& x) { return (x - m.base_point).dot(nrm); };

  // Wetted area: the contact particles' hull on the base plane, grown by dx/2.
  {
    const Vec3 e1 = nrm.unitOrthogonal();
    const Vec3 e2 = nrm.cross(e1);
    std::vector<Eigen::Vector2d> footprint;
    for (std::size_t i : drop) {
      if (!touching(i)) continue;
      const Vec3 d = p.position[i] - m.base_point;
      footprint.emplace_back(d.dot(e1), d.dot(e2));
    }
    m.wetted_area = grown_hull_area(std::move(footprint), 0.5 * dx);
  }

  // Static angle: sphere through the free-surface particles above the wall layer.
  std::vector<Vec3> cap_points;
  for (std::size_t i : drop) {
    if (exposed(i) && height_of(p.position[i]) >= settings.base_exclusion * dx)
      cap_points.push_back(p.position[i]);
  }
  m.fit_points = cap_points.size();
  const Sphere sphere = fit_sphere(cap_points);
  if (!sphere.ok) return m;
  const double radius = sphere.radius + 0.5 * dx;
  const double z_c = height_of(sphere.centre);
  m.sphere_radius = radius;
  m.sphere_fit_rms = sphere.rms;
  if (z_c <= -radius) return m;  // the sphere does not reach above the solid
  m.contact_angle_deg = cap_angle_deg(z_c, radius);
  m.height = z_c + radius;
  m.base_radius = std::sqrt(std::max(0.0, radius * radius - z_c * z_c));

  // The plane of motion: down-slope, or the way the drop moves on a level surface.
  const Vec3 g_t = settings.gravity - settings.gravity.dot(nrm) * nrm;
  Vec3 s;
  if (g_norm > 0.0 && g_t.norm() > 1e-3 * g_norm) {
    s = g_t.normalized();
  } else {
    const Vec3 v_t = velocity - velocity.dot(nrm) * nrm;
    if (!(v_t.norm() >= settings.still_speed) || v_t.norm() == 0.0) return m;
    s = v_t.normalized();
  }
  const Vec3 across = nrm.cross(s);

  std::vector<std::size_t> slab;
  double u_front = -std::numeric_limits<double>::infinity();
  double u_rear = std::numeric_limits<double>::infinity();
  for (std::size_t i : drop) {
    if (std::abs((p.position[i] - m.centroid).dot(across)) >= 1.5 * dx) continue;
    slab.push_back(i);
    if (p.in_contact[i]) {
      const double u = (p.position[i] - m.base_point).dot(s);
      u_front = std::max(u_front, u);
      u_rear = std::min(u_rear, u);
    }
  }
  if (!std::isfinite(u_front)) return m;  // no contact line in the middle of the drop
  u_front += 0.5 * dx;
  u_rear -= 0.5 * dx;

  // At each contact point, the circle of the drop's radius nearest the free surface next to it;
  // the angle follows from the circle centre's height (header comment: why this window).
  const Eigen::Vector2d start((sphere.centre - m.base_point).dot(s), z_c);
  // The drop's widest radius about its axis: the sphere's above 90 degrees; below, the base
  // radius, taken from the footprint (which a flattened drop, whose fitted sphere cuts the solid
  // far outside the drop, does not overstate) if that is smaller.
  const double footprint_radius = std::sqrt(m.wetted_area / std::numbers::pi);
  const double half_width = z_c < 0.0 ? std::min(m.base_radius, footprint_radius) : radius;
  const double window =
      std::max(settings.contact_window * dx, settings.contact_window_scale * half_width);
  auto angle_at = [&](double u_contact) {
    const Eigen::Vector2d contact(u_contact, 0.0);
    std::vector<Eigen::Vector2d> near;
    for (std::size_t i : slab) {
      if (!exposed(i)) continue;
      const Vec3 d = p.position[i] - m.base_point;
      const Eigen::Vector2d x(d.dot(s), d.dot(nrm));
      if ((x - contact).norm() <= window) near.push_back(x);
    }
    Eigen::Vector2d centre = start;
    if (!fit_circle_centre(near, sphere.radius, centre)) return kNaN;
    return cap_angle_deg(centre.y(), radius);
  };
  m.advancing_deg = angle_at(u_front);
  m.receding_deg = angle_at(u_rear);
  return m;
}

}  // namespace droplet
