#include "render/raster.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace droplet::render {

namespace {

// Light from the upper left, a little in front of the camera; in camera coordinates (x right,
// y up, z away from the eye), pointing towards the light.
const Vec3 kLight = Vec3(-0.45, 0.65, -0.6).normalized();
constexpr double kAmbient = 0.3;  // share of the colour seen in shadow

std::uint8_t channel(double v) {
  return static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
}

Rgb scaled(Rgb c, double s, double add = 0.0) {
  return {channel(c.r * s + add), channel(c.g * s + add), channel(c.b * s + add)};
}

}  // namespace

double framing_distance(double radius, double fov_deg, double aspect) {
  const double half_v = 0.5 * fov_deg * std::numbers::pi / 180.0;
  const double half_h = std::atan(std::tan(half_v) * aspect);
  return radius / std::sin(std::min(half_v, half_h));
}

Camera frame_box(const Vec3& lo, const Vec3& hi, const Vec3& direction, double fov_deg,
                 double aspect) {
  Camera camera;
  camera.fov_deg = fov_deg;
  camera.look_at = 0.5 * (lo + hi);
  // The bounding sphere fits the narrower of the two fields of view, with 10% to spare.
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-6);
  const double distance = framing_distance(1.1 * radius, fov_deg, aspect);
  camera.eye = camera.look_at + distance * direction.normalized();
  camera.up = std::abs(direction.normalized().z()) > 0.99 ? Vec3(0, 1, 0) : Vec3(0, 0, 1);
  return camera;
}

View::View(const Camera& camera, int width, int height) : eye_(camera.eye) {
  forward_ = (camera.look_at - camera.eye).normalized();
  right_ = forward_.cross(camera.up).normalized();
  if (!right_.allFinite()) right_ = forward_.unitOrthogonal();
  up_ = right_.cross(forward_);
  focal_px_ = 0.5 * height / std::tan(0.5 * camera.fov_deg * std::numbers::pi / 180.0);
  centre_x_ = 0.5 * width;
  centre_y_ = 0.5 * height;
  // Nothing nearer than a thousandth of the distance to what is looked at: keeps 1/z finite.
  near_ = 1e-3 * (camera.look_at - camera.eye).norm();
}

Vec3 View::to_camera(const Vec3& world) const {
  const Vec3 d = world - eye_;
  return {right_.dot(d), up_.dot(d), forward_.dot(d)};
}

Canvas::Canvas(const View& view, Image& image)
    : view_(view),
      image_(image),
      depth_(static_cast<std::size_t>(image.width) * image.height,
             std::numeric_limits<float>::infinity()) {}

bool Canvas::covered(int x, int y) const {
  return image_.contains(x, y) && depth_[static_cast<std::size_t>(y) * image_.width + x] <
                                      std::numeric_limits<float>::infinity();
}

void Canvas::draw_mesh(const collision::TriangleMesh& mesh, Rgb colour, double checker_m) {
  const double near = view_.near();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Vec3 w[3] = {mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]};
    const Vec3 normal = (w[1] - w[0]).cross(w[2] - w[0]);
    if (!(normal.squaredNorm() > 0.0)) continue;
    Vec3 n_camera = view_.to_camera(w[0] + normal.normalized()) - view_.to_camera(w[0]);
    // Two-sided: a plate is lit the same from either side.
    const double shade = kAmbient + (1.0 - kAmbient) * std::abs(n_camera.dot(kLight));
    int drop_axis = 0;
    normal.cwiseAbs().maxCoeff(&drop_axis);
    // Clip the triangle at the near plane (Sutherland-Hodgman against one plane) and fan it.
    Vec3 c[3], cw[3];
    for (int k = 0; k < 3; ++k) {
      c[k] = view_.to_camera(w[k]);
      cw[k] = w[k];
    }
    Vec3 poly[4], poly_world[4];
    int count = 0;
    for (int k = 0; k < 3; ++k) {
      const int next = (k + 1) % 3;
      const bool in_k = c[k].z() >= near, in_next = c[next].z() >= near;
      if (in_k) {
        poly[count] = c[k];
        poly_world[count++] = cw[k];
      }
      if (in_k != in_next) {
        const double s = (near - c[k].z()) / (c[next].z() - c[k].z());
        poly[count] = c[k] + s * (c[next] - c[k]);
        poly_world[count++] = cw[k] + s * (cw[next] - cw[k]);
      }
    }
    for (int k = 1; k + 1 < count; ++k) {
      const Vec3 world[3] = {poly_world[0], poly_world[k], poly_world[k + 1]};
      fill_triangle(poly[0], poly[k], poly[k + 1], world, colour, shade, drop_axis, checker_m);
    }
  }
}

void Canvas::fill_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3 world[3],
                           Rgb colour, double shade, int drop_axis, double checker_m) {
  const double ax = view_.pixel_x(a), ay = view_.pixel_y(a);
  const double bx = view_.pixel_x(b), by = view_.pixel_y(b);
  const double cx = view_.pixel_x(c), cy = view_.pixel_y(c);
  const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  if (!(std::abs(area) > 1e-12)) return;
  const int x0 = std::max(0, static_cast<int>(std::floor(std::min({ax, bx, cx}))));
  const int x1 = std::min(image_.width - 1, static_cast<int>(std::ceil(std::max({ax, bx, cx}))));
  const int y0 = std::max(0, static_cast<int>(std::floor(std::min({ay, by, cy}))));
  const int y1 = std::min(image_.height - 1, static_cast<int>(std::ceil(std::max({ay, by, cy}))));
  const double inv_z[3] = {1.0 / a.z(), 1.0 / b.z(), 1.0 / c.z()};
  const int u_axis = (drop_axis + 1) % 3, v_axis = (drop_axis + 2) % 3;
  const Rgb lit = scaled(colour, shade);
  const Rgb lit_dark = scaled(colour, shade * 0.93);
  for (int y = y0; y <= y1; ++y) {
    const double py = y + 0.5;
    for (int x = x0; x <= x1; ++x) {
      const double px = x + 0.5;
      // Barycentric weights from the signed areas (edge functions).
      const double wa = ((bx - px) * (cy - py) - (by - py) * (cx - px)) / area;
      const double wb = ((cx - px) * (ay - py) - (cy - py) * (ax - px)) / area;
      const double wc = 1.0 - wa - wb;
      if (wa < 0 || wb < 0 || wc < 0) continue;
      // Depth is linear in 1/z across the screen, not in z.
      const double iz = wa * inv_z[0] + wb * inv_z[1] + wc * inv_z[2];
      const float z = static_cast<float>(1.0 / iz);
      float& d = depth_[static_cast<std::size_t>(y) * image_.width + x];
      if (z >= d) continue;
      d = z;
      Rgb out = lit;
      if (checker_m > 0.0) {
        const Vec3 p =
            (wa * inv_z[0] * world[0] + wb * inv_z[1] * world[1] + wc * inv_z[2] * world[2]) / iz;
        const long u = static_cast<long>(std::floor(p[u_axis] / checker_m));
        const long v = static_cast<long>(std::floor(p[v_axis] / checker_m));
        if ((u + v) % 2 != 0) out = lit_dark;
      }
      image_.set(x, y, out);
    }
  }
}

void Canvas::draw_spheres(std::span<const Vec3> centres, std::span<const Rgb> colours,
                          double radius_m) {
  const Vec3 half = (kLight + Vec3(0, 0, -1)).normalized();  // Blinn half vector, eye along -z
  for (std::size_t i = 0; i < centres.size(); ++i) {
    const Vec3 c = view_.to_camera(centres[i]);
    if (c.z() - radius_m < view_.near()) continue;
    const double sx = view_.pixel_x(c), sy = view_.pixel_y(c);
    const double r_px = std::max(view_.focal_px() * radius_m / c.z(), 0.7);
    const int x0 = std::max(0, static_cast<int>(std::floor(sx - r_px)));
    const int x1 = std::min(image_.width - 1, static_cast<int>(std::ceil(sx + r_px)));
    const int y0 = std::max(0, static_cast<int>(std::floor(sy - r_px)));
    const int y1 = std::min(image_.height - 1, static_cast<int>(std::ceil(sy + r_px)));
    const Rgb base = colours[i];
    for (int y = y0; y <= y1; ++y) {
      const double v = (sy - (y + 0.5)) / r_px;  // up
      for (int x = x0; x <= x1; ++x) {
        const double u = (x + 0.5 - sx) / r_px;
        const double d2 = u * u + v * v;
        if (d2 > 1.0) continue;
        const double nz = std::sqrt(1.0 - d2);
        const float z = static_cast<float>(c.z() - radius_m * nz);
        float& d = depth_[static_cast<std::size_t>(y) * image_.width + x];
        if (z >= d) continue;
        d = z;
        const Vec3 n(u, v, -nz);
        const double diffuse = std::max(0.0, n.dot(kLight));
        const double specular = std::pow(std::max(0.0, n.dot(half)), 40.0);
        image_.set(x, y, scaled(base, kAmbient + (1.0 - kAmbient) * diffuse, 110.0 * specular));
      }
    }
  }
}

void draw_line(Image& image, double x0, double y0, double x1, double y1, double width_px,
               Rgb colour) {
  const double half = 0.5 * width_px;
  const int bx0 = static_cast<int>(std::floor(std::min(x0, x1) - half - 1));
  const int bx1 = static_cast<int>(std::ceil(std::max(x0, x1) + half + 1));
  const int by0 = static_cast<int>(std::floor(std::min(y0, y1) - half - 1));
  const int by1 = static_cast<int>(std::ceil(std::max(y0, y1) + half + 1));
  const double dx = x1 - x0, dy = y1 - y0;
  const double length2 = dx * dx + dy * dy;
  for (int y = std::max(by0, 0); y <= std::min(by1, image.height - 1); ++y) {
    for (int x = std::max(bx0, 0); x <= std::min(bx1, image.width - 1); ++x) {
      const double px = x + 0.5 - x0, py = y + 0.5 - y0;
      const double s = length2 > 0 ? std::clamp((px * dx + py * dy) / length2, 0.0, 1.0) : 0.0;
      const double distance = std::hypot(px - s * dx, py - s * dy);
      // Coverage of a pixel by the line's edge, as a 1-pixel ramp.
      image.blend(x, y, colour, std::clamp(half + 0.5 - distance, 0.0, 1.0));
    }
  }
}

void fill_gradient(Image& image, Rgb top, Rgb bottom) {
  for (int y = 0; y < image.height; ++y) {
    const double s = image.height > 1 ? static_cast<double>(y) / (image.height - 1) : 0.0;
    const Rgb c{channel(top.r + s * (bottom.r - top.r)), channel(top.g + s * (bottom.g - top.g)),
                channel(top.b + s * (bottom.b - top.b))};
    image.fill_rect(0, y, image.width, y + 1, c);
  }
}

}  // namespace droplet::render
