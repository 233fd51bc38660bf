#include "engine/measure.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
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

// ----- At the contact line (header: "Measures at the contact line") -----

struct LineMeasures {
  double footprint_radius = kNaN;  // m
  double angle_deg = kNaN;
  double advancing_deg = kNaN;
  double receding_deg = kNaN;
  double fit_rms = kNaN;  // m
};

// The cubic spline (M4) in two dimensions, support 2h, normalised over the plane.
double spline_2d(double r, double h) {
  const double q = r / h;
  const double t = std::max(0.0, 2.0 - q);
  const double s = std::max(0.0, 1.0 - q);
  return 10.0 / (7.0 * std::numbers::pi * h * h) * (0.25 * t * t * t - s * s * s);
}

// One layer of the drop (particles of heights in [k dx, (k+1) dx) above the base plane) in the
// base plane's coordinates about the footprint centre, binned on a square grid of cells of the
// kernel support so that a sample visits the 3 x 3 cells around it.
class LayerField {
 public:
  LayerField(const std::vector<Eigen::Vector2d>& xy, const std::vector<double>& z, double h)
      : h_(h), cell_(2.0 * h) {
    if (xy.empty()) return;
    Eigen::Vector2d lo = xy[0], hi = xy[0];
    for (const auto& q : xy) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
      reach_ = std::max(reach_, q.norm());
    }
    origin_ = lo;
    nx_ = static_cast<int>(std::floor((hi.x() - lo.x()) / cell_)) + 1;
    ny_ = static_cast<int>(std::floor((hi.y() - lo.y()) / cell_)) + 1;
    std::vector<std::size_t> count(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
    std::vector<std::size_t> cell_of(xy.size());
    for (std::size_t i = 0; i < xy.size(); ++i) {
      cell_of[i] = cell_index(cell_coord(xy[i].x(), origin_.x(), nx_),
                              cell_coord(xy[i].y(), origin_.y(), ny_));
      ++count[cell_of[i] + 1];
    }
    for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    start_ = count;
    xy_.resize(xy.size());
    z_.resize(xy.size());
    for (std::size_t i = 0; i < xy.size(); ++i) {  // in index order within a cell: deterministic
      const std::size_t slot = count[cell_of[i]]++;
      xy_[slot] = xy[i];
      z_[slot] = z[i];
    }
  }

  bool empty() const { return xy_.empty(); }
  double reach() const { return reach_; }   // m, the farthest particle from the centre
  double support() const { return cell_; }  // m, 2h

  // Number density sum_j W2(|q - x_j|) (1/m^2) and the kernel-weighted mean height there.
  std::pair<double, double> sample(const Eigen::Vector2d& q) const {
    if (xy_.empty()) return {0.0, kNaN};
    const int cx = static_cast<int>(std::floor((q.x() - origin_.x()) / cell_));
    const int cy = static_cast<int>(std::floor((q.y() - origin_.y()) / cell_));
    double sum = 0.0, sum_z = 0.0;
    for (int y = std::max(0, cy - 1); y <= std::min(ny_ - 1, cy + 1); ++y) {
      for (int x = std::max(0, cx - 1); x <= std::min(nx_ - 1, cx + 1); ++x) {
        const std::size_t c = cell_index(x, y);
        for (std::size_t j = start_[c]; j < start_[c + 1]; ++j) {
          const double w = spline_2d((q - xy_[j]).norm(), h_);
          sum += w;
          sum_z += w * z_[j];
        }
      }
    }
    return {sum, sum > 0.0 ? sum_z / sum : kNaN};
  }

 private:
  int cell_coord(double v, double lo, int n) const {
    return std::clamp(static_cast<int>(std::floor((v - lo) / cell_)), 0, n - 1);
  }
  std::size_t cell_index(int x, int y) const { return static_cast<std::size_t>(y * nx_ + x); }

  double h_, cell_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  int nx_ = 0, ny_ = 0;
  double reach_ = 0.0;
  std::vector<std::size_t> start_;
  std::vector<Eigen::Vector2d> xy_;
  std::vector<double> z_;
};

// Where the ray from the centre in direction e last leaves the layer: the outermost r with
// sample(r e) = level, found by stepping in from outside the layer and halving. The section's
// edge there, with the height of the liquid sampled, or nothing if the ray never enters it.
struct EdgePoint {
  double radius = kNaN;  // m, from the centre
  double height = kNaN;  // m, above the base plane
};

EdgePoint outer_edge(const LayerField& f, const Eigen::Vector2d& e, double level, double step) {
  EdgePoint edge;
  if (f.empty()) return edge;
  double r_out = f.reach() + f.support() + step;
  double r_in = r_out;
  bool found = false;
  while (r_out > 0.0) {
    r_in = std::max(0.0, r_out - step);
    if (f.sample(r_in * e).first >= level) {
      found = true;
      break;
    }
    r_out = r_in;
  }
  if (!found) return edge;
  for (int halving = 0; halving < 40; ++halving) {
    const double mid = 0.5 * (r_in + r_out);
    (f.sample(mid * e).first >= level ? r_in : r_out) = mid;
  }
  edge.radius = 0.5 * (r_in + r_out);
  edge.height = f.sample(edge.radius * e).second;
  return edge;
}

// A circular arc of the meridian plane leaving the solid at radius r_c with the angle theta
// inside the liquid and curving by kappa (> 0 towards the liquid, 0 a straight line); lengths in
// spacings. Only the start of the fit below.
struct Arc {
  double contact_radius = kNaN;
  double angle = kNaN;  // rad
  double curvature = 0.0;
};

// Signed distance from q to the arc (r_c, theta, kappa), written so that it holds for kappa = 0
// (a line) without dividing by kappa.
double arc_distance(const Eigen::Vector2d& q, const Eigen::Vector3d& arc) {
  const Eigen::Vector2d w = q - Eigen::Vector2d(arc(0), 0.0);
  const Eigen::Vector2d inward(-std::sin(arc(1)), -std::cos(arc(1)));  // towards the liquid
  const double kappa = arc(2);
  return (kappa * w.squaredNorm() - 2.0 * w.dot(inward)) / (1.0 + (kappa * w - inward).norm());
}

// Least squares (Levenberg-Marquardt) of the arc through the points (radius, height); the line
// through the lowest two to start, and for two points.
Arc fit_arc(const std::vector<Eigen::Vector2d>& q) {
  Arc out;
  const std::size_t n = q.size();
  if (n < 2) return out;
  const double slope = (q[1].x() - q[0].x()) / (q[1].y() - q[0].y());  // d radius / d height
  Eigen::Vector3d arc(q[0].x() - slope * q[0].y(), std::atan2(1.0, -slope), 0.0);
  if (n >= 3) {
    auto cost_of = [&](const Eigen::Vector3d& a) {
      double c = 0.0;
      for (const auto& x : q) c += std::pow(arc_distance(x, a), 2);
      return c;
    };
    double cost = cost_of(arc);
    double lambda = 1e-3;
    for (int iteration = 0; iteration < 200; ++iteration) {
      Eigen::MatrixXd jac(static_cast<Eigen::Index>(n), 3);
      Eigen::VectorXd res(static_cast<Eigen::Index>(n));
      for (std::size_t i = 0; i < n; ++i) {
        const auto r = static_cast<Eigen::Index>(i);
        res(r) = arc_distance(q[i], arc);
        for (int k = 0; k < 3; ++k) {
          Eigen::Vector3d plus = arc, minus = arc;
          plus(k) += 1e-7;
          minus(k) -= 1e-7;
          jac(r, k) = (arc_distance(q[i], plus) - arc_distance(q[i], minus)) / 2e-7;
        }
      }
      const Eigen::Matrix3d jtj = jac.transpose() * jac;
      const Eigen::Vector3d jtr = jac.transpose() * res;
      bool accepted = false;
      Eigen::Vector3d step = Eigen::Vector3d::Zero();
      for (int tries = 0; tries < 30 && !accepted; ++tries) {
        Eigen::Matrix3d a = jtj;
        a.diagonal() += lambda * (jtj.diagonal().array() + 1e-12).matrix();
        step = a.ldlt().solve(-jtr);
        if (!step.allFinite()) return out;
        Eigen::Vector3d trial = arc + step;
        trial(1) = std::clamp(trial(1), 1e-6, std::numbers::pi - 1e-6);
        const double c = cost_of(trial);
        if (c <= cost) {
          arc = trial;
          cost = c;
          lambda = std::max(1e-12, lambda / 3.0);
          accepted = true;
        } else {
          lambda *= 4.0;
        }
      }
      if (!accepted || step.norm() < 1e-12) break;
    }
  }
  if (!arc.allFinite()) return out;
  out.contact_radius = arc(0);
  out.angle = arc(1);
  out.curvature = arc(2);
  return out;
}

// The meridian of a surface of revolution whose mean curvature is linear in the height,
// 2H = c0 + c1 z (a drop at rest under gravity, Young-Laplace; a cap, c1 = 0), climbing from the
// contact point (r_c, 0) at the angle theta inside the liquid. With alpha the tangent's angle
// (tangent (-cos alpha, sin alpha), alpha(0) = theta) and x the distance from the axis,
//   dx/ds = -cos(alpha),  dz/ds = sin(alpha),  dalpha/ds = -(c0 + c1 z - sin(alpha) / x),
// the meridian's curvature being 2H less the azimuthal one, sin(alpha)/x. Integrated by RK4 in
// s (step 0.05 spacings) up to the height `top`, or until it turns over. Lengths in spacings;
// params = (r_c, theta, c0, c1).
struct Meridian {
  std::vector<double> x, z, alpha;
};

Meridian climb(const Eigen::Vector4d& prm, double top) {
  Meridian out;
  constexpr double kStep = 0.05;
  auto rate = [&](const Eigen::Vector3d& y) {
    return Eigen::Vector3d(-std::cos(y(2)), std::sin(y(2)),
                           -(prm(2) + prm(3) * y(1) - std::sin(y(2)) / std::max(y(0), 1e-9)));
  };
  Eigen::Vector3d y(prm(0), 0.0, prm(1));
  out.x.push_back(y(0));
  out.z.push_back(y(1));
  out.alpha.push_back(y(2));
  for (int i = 0; i < 100000 && y(1) < top; ++i) {
    const Eigen::Vector3d k1 = rate(y);
    const Eigen::Vector3d k2 = rate(y + 0.5 * kStep * k1);
    const Eigen::Vector3d k3 = rate(y + 0.5 * kStep * k2);
    const Eigen::Vector3d k4 = rate(y + kStep * k3);
    y += kStep / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    if (!(y(2) > 0.0) || !(y(2) < std::numbers::pi) || !(y(0) > 0.0)) break;  // turned over
    out.x.push_back(y(0));
    out.z.push_back(y(1));
    out.alpha.push_back(y(2));
  }
  return out;
}

// Levenberg-Marquardt of the meridian to the points (radius, height), the first `free` of the
// four parameters free, the others held. The residual of a point: its horizontal offset from the
// meridian at its height times sin(alpha) there (its distance normal to the meridian); above
// the meridian's top, its distance to the top.
struct MeridianFit {
  Eigen::Vector4d params = Eigen::Vector4d::Zero();
  double cost = std::numeric_limits<double>::infinity();
  bool ok = false;
};

MeridianFit fit_meridian(const std::vector<Eigen::Vector2d>& q, const Eigen::Vector4d& start,
                         int free) {
  MeridianFit fit;
  const auto n = static_cast<Eigen::Index>(q.size());
  if (n < free || !start.allFinite()) return fit;
  double top = 0.0;
  for (const auto& p : q) top = std::max(top, p.y());
  auto residuals = [&](const Eigen::Vector4d& a, Eigen::VectorXd& res) {
    const Meridian m = climb(a, top + 0.1);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector2d& p = q[static_cast<std::size_t>(i)];
      const auto it = std::lower_bound(m.z.begin(), m.z.end(), p.y());
      if (it == m.z.begin()) {
        res(i) = p.x() - m.x.front();
      } else if (it == m.z.end()) {
        res(i) = (p - Eigen::Vector2d(m.x.back(), m.z.back())).norm();
      } else {
        const auto k = static_cast<std::size_t>(it - m.z.begin());
        const double f = (p.y() - m.z[k - 1]) / (m.z[k] - m.z[k - 1]);
        const double x = m.x[k - 1] + f * (m.x[k] - m.x[k - 1]);
        const double alpha = m.alpha[k - 1] + f * (m.alpha[k] - m.alpha[k - 1]);
        res(i) = (p.x() - x) * std::sin(alpha);
      }
    }
  };
  Eigen::Vector4d prm = start;
  Eigen::VectorXd res(n), trial_res(n), plus_res(n), minus_res(n);
  residuals(prm, res);
  double cost = res.squaredNorm();
  double lambda = 1e-3;
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(n, 4);
  for (int iteration = 0; iteration < 100; ++iteration) {
    for (int k = 0; k < free; ++k) {
      Eigen::Vector4d plus = prm, minus = prm;
      plus(k) += 1e-6;
      minus(k) -= 1e-6;
      residuals(plus, plus_res);
      residuals(minus, minus_res);
      jac.col(k) = (plus_res - minus_res) / 2e-6;
    }
    const Eigen::Matrix4d jtj = jac.transpose() * jac;
    const Eigen::Vector4d jtr = jac.transpose() * res;
    bool accepted = false;
    Eigen::Vector4d step = Eigen::Vector4d::Zero();
    for (int tries = 0; tries < 30 && !accepted; ++tries) {
      Eigen::Matrix4d a = jtj;
      a.diagonal() += lambda * (jtj.diagonal().array() + 1e-12).matrix();
      for (int k = free; k < 4; ++k) a(k, k) = 1.0;  // held: jtr is 0 there, so no step
      step = a.ldlt().solve(-jtr);
      if (!step.allFinite()) return fit;
      Eigen::Vector4d trial = prm + step;
      trial(1) = std::clamp(trial(1), 1e-6, std::numbers::pi - 1e-6);
      residuals(trial, trial_res);
      const double c = trial_res.squaredNorm();
      if (c <= cost) {
        prm = trial;
        res = trial_res;
        cost = c;
        lambda = std::max(1e-12, lambda / 3.0);
        accepted = true;
      } else {
        lambda *= 4.0;
      }
    }
    if (!accepted || step.norm() < 1e-10) break;
  }
  fit.params = prm;
  fit.cost = cost;
  // A fit that ran to the bound of the angle (0 or 180 degrees, to half a degree) found no
  // meridian through the points, only the edge of the range: no angle. It happens where the
  // lowest layer is pulled in under the drop so far that the profile turns back (docs/model.md).
  constexpr double kAngleBound = 0.5 * std::numbers::pi / 180.0;
  fit.ok = prm.allFinite() && prm(0) > 0.0 && prm(1) > kAngleBound &&
           prm(1) < std::numbers::pi - kAngleBound;
  return fit;
}

// The meridian through the points (radius, height, in spacings from the solid up), from the
// starts given and from arcs through all the points and through their lower half (nearer the
// tangent at the line where gravity bends the profile); the best of these. Four parameters
// free from four points on, c1 held at 0 with three, c0 too (a straight profile) with two.
MeridianFit best_meridian(const std::vector<Eigen::Vector2d>& q,
                          std::vector<Eigen::Vector4d> starts) {
  MeridianFit best;
  if (q.size() < 2) return best;
  auto start_from = [](const Arc& arc) {
    return Eigen::Vector4d(arc.contact_radius, arc.angle,
                           arc.curvature + std::sin(arc.angle) / arc.contact_radius, 0.0);
  };
  const int free = q.size() >= 4 ? 4 : q.size() == 3 ? 3 : 2;
  const Arc all = fit_arc(q);
  if (std::isfinite(all.angle) && all.contact_radius > 0.0) {
    Eigen::Vector4d s = start_from(all);
    if (free == 2) s(2) = std::sin(s(1)) / s(0);  // the line through the two
    starts.push_back(s);
  }
  if (q.size() >= 6) {
    const Arc lower =
        fit_arc({q.begin(), q.begin() + static_cast<std::ptrdiff_t>((q.size() + 1) / 2)});
    if (std::isfinite(lower.angle) && lower.contact_radius > 0.0)
      starts.push_back(start_from(lower));
  }
  for (Eigen::Vector4d s : starts) {
    if (free < 4) s(3) = 0.0;
    const MeridianFit f = fit_meridian(q, s, free);
    if (f.ok && f.cost < best.cost) best = f;
  }
  return best;
}

// The edges of the lowest layers of a drop on rays out from the centre of its contact
// particles, in the frame (e1, e2) of the solid's plane: edges[j][k] is the edge of layer k on
// ray j (at angle j dphi from e1), from the solid up to the first layer the ray misses.
struct LineRays {
  int layers = 0;
  int rays = 0;
  double dphi = 0.0;
  std::vector<std::vector<EdgePoint>> edges;

  // The mean profile of a window of rays (weights 1 - |phi - phi_c| / half, or all rays alike
  // when half <= 0), in spacings: per layer the rms edge radius (the radius of a section of the
  // same area) and the mean height, up to the first layer a ray of the window misses.
  std::vector<Eigen::Vector2d> window_points(double phi_c, double half, double dx) const {
    std::vector<Eigen::Vector2d> pts;
    for (int k = 0; k < layers; ++k) {
      double w_sum = 0.0, r2 = 0.0, z = 0.0;
      bool complete = true;
      for (int j = 0; j < rays && complete; ++j) {
        double w = 1.0;
        if (half > 0.0) {
          const double d = std::abs(std::remainder(j * dphi - phi_c, 2.0 * std::numbers::pi));
          w = 1.0 - d / half;
          if (w <= 0.0) continue;
        }
        const auto& ray = edges[static_cast<std::size_t>(j)];
        if (static_cast<int>(ray.size()) <= k) {
          complete = false;
          break;
        }
        const EdgePoint& e = ray[static_cast<std::size_t>(k)];
        w_sum += w;
        r2 += w * e.radius * e.radius;
        z += w * e.height;
      }
      if (!complete || !(w_sum > 0.0)) break;
      pts.emplace_back(std::sqrt(r2 / w_sum) / dx, z / w_sum / dx);
    }
    return pts;
  }

  // The footprint's perimeter over that of the circle of its area (at least 1), from the bottom
  // layer's edge smoothed to Fourier order 4 (a jagged outline would lengthen it).
  double perimeter_ratio() const {
    std::vector<double> r0(static_cast<std::size_t>(rays));
    double r2 = 0.0;
    for (int j = 0; j < rays; ++j) {
      r0[static_cast<std::size_t>(j)] = edges[static_cast<std::size_t>(j)][0].radius;
      r2 += r0[static_cast<std::size_t>(j)] * r0[static_cast<std::size_t>(j)];
    }
    constexpr int kOrder = 4;
    double a[kOrder + 1] = {}, b[kOrder + 1] = {};
    for (int m = 0; m <= kOrder; ++m) {
      for (int j = 0; j < rays; ++j) {
        a[m] += r0[static_cast<std::size_t>(j)] * std::cos(m * j * dphi);
        b[m] += r0[static_cast<std::size_t>(j)] * std::sin(m * j * dphi);
      }
      a[m] *= (m == 0 ? 1.0 : 2.0) / rays;
      b[m] *= 2.0 / rays;
    }
    double perimeter = 0.0;
    const int samples = 720;
    for (int i = 0; i < samples; ++i) {
      const double phi = 2.0 * std::numbers::pi * (i + 0.5) / samples;
      double r = a[0], dr = 0.0;
      for (int m = 1; m <= kOrder; ++m) {
        r += a[m] * std::cos(m * phi) + b[m] * std::sin(m * phi);
        dr += m * (-a[m] * std::sin(m * phi) + b[m] * std::cos(m * phi));
      }
      perimeter += std::hypot(r, dr) * 2.0 * std::numbers::pi / samples;
    }
    const double equivalent = std::sqrt(r2 / rays);
    if (equivalent > 0.0) return std::max(1.0, perimeter / (2.0 * std::numbers::pi * equivalent));
    return 1.0;
  }
};

// The rays of measure_line: the layers of `drop` in the lower line_fit_fraction of its height
// (`top`: its top particle's height above base_point along nrm), each a smoothed number density
// in the plane (LayerField), and their edges on rays from `centre` (in the frame e1, e2).
LineRays line_rays(const Particles& p, const std::vector<std::size_t>& drop, const Vec3& base_point,
                   const Vec3& nrm, const Vec3& e1, const Vec3& e2, const Eigen::Vector2d& centre,
                   double top, const MeasureSettings& settings) {
  const double dx = settings.particle_spacing;
  const double h = settings.line_smoothing * dx;
  // The layers read: those whose middle lies in the lower line_fit_fraction of the drop's
  // height (its top particle's height + dx/2), at most line_max_layers.
  const double drop_height = top + 0.5 * dx;
  const int layers =
      std::clamp(static_cast<int>(std::floor(settings.line_fit_fraction * drop_height / dx + 0.5)),
                 1, std::max(1, settings.line_max_layers));
  std::vector<std::vector<Eigen::Vector2d>> xy(static_cast<std::size_t>(layers));
  std::vector<std::vector<double>> zs(static_cast<std::size_t>(layers));
  for (std::size_t i : drop) {
    const Vec3 d = p.position[i] - base_point;
    const double z = d.dot(nrm);
    const int k = std::max(0, static_cast<int>(std::floor(z / dx)));
    if (k >= layers) continue;
    xy[static_cast<std::size_t>(k)].emplace_back(d.dot(e1) - centre.x(), d.dot(e2) - centre.y());
    zs[static_cast<std::size_t>(k)].push_back(z);
  }
  std::vector<LayerField> fields;
  fields.reserve(static_cast<std::size_t>(layers));
  for (int k = 0; k < layers; ++k)
    fields.emplace_back(xy[static_cast<std::size_t>(k)], zs[static_cast<std::size_t>(k)], h);

  // A layer's edge is where its number density falls to half that of a full lattice layer
  // (1/dx^2 times the lattice sum of W2, which is not exactly 1).
  double lattice_sum = 0.0;
  const int reach = static_cast<int>(std::ceil(2.0 * h / dx));
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b) lattice_sum += spline_2d(dx * std::hypot(a, b), h);
  const double level = 0.5 * lattice_sum;

  // Rays at most half a spacing apart along the outermost edge, so that their averages see the
  // section's area rather than single lattice facets.
  double outer = 0.0;
  for (const LayerField& f : fields) outer = std::max(outer, f.reach());
  LineRays out;
  out.layers = layers;
  const int rays =
      std::max(settings.line_rays,
               8 * static_cast<int>(std::ceil(4.0 * std::numbers::pi * outer / dx / 8.0)));
  const double dphi = 2.0 * std::numbers::pi / rays;
  out.rays = rays;
  out.dphi = dphi;
  out.edges.resize(static_cast<std::size_t>(rays));
  for (int j = 0; j < rays; ++j) {
    const Eigen::Vector2d e(std::cos(j * dphi), std::sin(j * dphi));
    for (int k = 0; k < layers; ++k) {
      EdgePoint edge = outer_edge(fields[static_cast<std::size_t>(k)], e, level, 0.25 * dx);
      if (!std::isfinite(edge.radius) || !std::isfinite(edge.height)) break;
      // The half-density line of a convex section lies inside its edge by kappa E[t^2 | n = 0]/2
      // = kappa h^2 / 6 for this kernel, kappa the section's curvature, about 1 / radius.
      edge.radius += h * h / (6.0 * std::max(edge.radius, h));
      out.edges[static_cast<std::size_t>(j)].push_back(edge);
    }
  }

  return out;
}

LineMeasures measure_line(const Particles& p, const std::vector<std::size_t>& drop,
                          const Vec3& base_point, const Vec3& nrm,
                          const std::optional<Vec3>& motion, const MeasureSettings& settings) {
  LineMeasures out;
  const double dx = settings.particle_spacing;
  // The frame of the rays: e1 along the motion (ray 0 points to the front), e2 across.
  const Vec3 e1 = motion ? *motion : nrm.unitOrthogonal();
  const Vec3 e2 = nrm.cross(e1);
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  std::size_t touching = 0;
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i : drop) {
    const Vec3 d = p.position[i] - base_point;
    top = std::max(top, d.dot(nrm));
    if (p.in_contact[i] != 0 && std::isfinite(p.wall_distance(i)) &&
        p.wall_normal(i).squaredNorm() > 0.0) {
      centre += Eigen::Vector2d(d.dot(e1), d.dot(e2));
      ++touching;
    }
  }
  if (touching == 0) return out;
  centre /= static_cast<double>(touching);

  const LineRays line = line_rays(p, drop, base_point, nrm, e1, e2, centre, top, settings);

  // All round: the drop of revolution with the same section areas layer by layer.
  const std::vector<Eigen::Vector2d> mean_points = line.window_points(0.0, -1.0, dx);
  const MeridianFit rim = best_meridian(mean_points, {});
  if (!rim.ok) return out;
  // The layers' mean edges lie on the fitted profile to the lattice's noise (a layer holds a few
  // particles more or fewer than its section's area: up to ~0.1 dx on its mean edge) or they
  // lie on no drop profile of this family, and the angle read is not the liquid's at the line:
  // a contact layer pulled in under the drop (the paper's tension on the default scenes, by
  // 1.6-2.7 dx) gives a kinked profile that a meridian fits only to 0.2-0.7 dx.
  out.fit_rms = dx * std::sqrt(rim.cost / static_cast<double>(mean_points.size()));
  if (!(out.fit_rms <= settings.line_fit_tolerance * dx)) return out;
  out.footprint_radius = dx * rim.params(0);
  // Its profile leaves the solid at the angle theta_eq with cot(theta_eq) = q cot(theta), q the
  // footprint's perimeter over that of the circle of its area (1 for a circle): a section
  // offset inwards by z cot(theta) along its outline loses P z cot(theta) of area.
  const double perimeter_ratio = line.perimeter_ratio();
  const double theta_eq = rim.params(1);
  out.angle_deg = degrees(std::atan2(std::sin(theta_eq), std::cos(theta_eq) * perimeter_ratio));

  // Front and rear: the same fit to the mean profile of the rays within line_sector_deg of the
  // direction of motion (weights falling linearly to 0 there), and opposite to it.
  if (motion) {
    const double half = settings.line_sector_deg * std::numbers::pi / 180.0;
    auto sector_angle = [&](double phi_c) {
      const MeridianFit f = best_meridian(line.window_points(phi_c, half, dx), {rim.params});
      return f.ok ? degrees(f.params(1)) : kNaN;
    };
    out.advancing_deg = sector_angle(0.0);
    out.receding_deg = sector_angle(std::numbers::pi);
  }
  return out;
}

// Whether particle i is on the free surface: fewer than N neighbours, the wall's share counted.
bool free_surface(const Particles& p, std::size_t i, const MeasureSettings& settings) {
  return p.neighbour_count[i] + p.wall_neighbours(i) < settings.neighbour_threshold;
}

// The particles of the largest drop, in index order, and the number of drops; without labels
// for every particle, all particles are one drop.
std::vector<std::size_t> largest_drop(const Particles& p, int& drops) {
  const std::size_t n = p.size();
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
    drops = static_cast<int>(sizes.size());
  } else {
    drops = 1;
  }
  std::vector<std::size_t> drop;
  drop.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!labelled || p.drop_label[i] == chosen) drop.push_back(i);
  }
  return drop;
}

// The advancing and receding angles in the plane of motion `s` (unit, along the solid) of the
// drop whose cap `sphere` measure_drop has fitted (m holds its base point, normal, centroid,
// wetted and base radius): at each end of the contact line in the middle slab of the drop, the
// circle of the drop's radius nearest the free surface next to it.
void measure_motion_angles(const Particles& p, const std::vector<std::size_t>& drop,
                           const Sphere& sphere, double radius, double z_c, const Vec3& s,
                           const MeasureSettings& settings, DropMeasures& m) {
  const double dx = settings.particle_spacing;
  const Vec3 nrm = m.normal;
  auto exposed = [&](std::size_t i) { return free_surface(p, i, settings); };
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
  if (!std::isfinite(u_front)) return;  // no contact line in the middle of the drop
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
      sphere_fit_rms(kNaN),
      footprint_radius(kNaN),
      line_angle_deg(kNaN),
      line_advancing_deg(kNaN),
      line_receding_deg(kNaN),
      line_fit_rms(kNaN) {}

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

  const std::vector<std::size_t> drop = largest_drop(p, m.drops);

  auto exposed = [&](std::size_t i) { return free_surface(p, i, settings); };
  auto touching = [&](std::size_t i) {
    return p.in_contact[i] != 0 && std::isfinite(p.wall_distance(i)) &&
           p.wall_normal(i).squaredNorm() > 0.0;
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
      normal_sum += p.wall_normal(i);
      base_sum += p.position[i] - p.wall_distance(i) * p.wall_normal(i);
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

  // The plane of motion: down-slope, or the way the drop moves on a level surface.
  std::optional<Vec3> motion;
  {
    const Vec3 g_t = settings.gravity - settings.gravity.dot(nrm) * nrm;
    const Vec3 v_t = velocity - velocity.dot(nrm) * nrm;
    if (g_norm > 0.0 && g_t.norm() > 1e-3 * g_norm) {
      motion = g_t.normalized();
    } else if (v_t.norm() >= settings.still_speed && v_t.norm() > 0.0) {
      motion = v_t.normalized();
    }
  }

  // At the contact line: the footprint radius and the angles read next to the solid.
  {
    const LineMeasures line = measure_line(p, drop, m.base_point, nrm, motion, settings);
    m.footprint_radius = line.footprint_radius;
    m.line_angle_deg = line.angle_deg;
    m.line_advancing_deg = line.advancing_deg;
    m.line_receding_deg = line.receding_deg;
    m.line_fit_rms = line.fit_rms;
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

  if (motion) measure_motion_angles(p, drop, sphere, radius, z_c, *motion, settings, m);
  return m;
}

}  // namespace droplet
