// A small software rasteriser: a pinhole camera, a depth buffer, flat-shaded triangles and
// sphere impostors (a disc per particle whose depth and normal are those of a sphere), plus
// anti-aliased 2D lines for plots and overlays. Enough for ~10^5 particles per frame on one core.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "collision/triangle_mesh.h"
#include "render/image.h"

namespace droplet::render {

using Vec3 = Eigen::Vector3d;

// Where the picture is taken from. up need not be orthogonal to look_at - eye.
struct Camera {
  Vec3 eye{0.0, -0.02, 0.01};   // m
  Vec3 look_at{0.0, 0.0, 0.0};  // m
  Vec3 up{0.0, 0.0, 1.0};
  double fov_deg = 30.0;  // deg, vertical field of view
};

// The direction auto-framed cameras look from (from the target towards the eye): the side of a
// drop sliding towards +x (down the default slope), raised 30 degrees, a little ahead of it so
// that the front and the back contact line are both seen.
inline Vec3 default_view_direction() { return Vec3(0.35, -1.0, 0.65).normalized(); }

// The distance from which a sphere of `radius` just fits the narrower of the two fields of view
// of a camera with vertical field `fov_deg` and `aspect` = width / height.
double framing_distance(double radius, double fov_deg, double aspect);

// A camera from `direction` (target towards eye) that sees the whole box [lo, hi] in an image of
// `aspect` = width / height, with a margin.
Camera frame_box(const Vec3& lo, const Vec3& hi, const Vec3& direction, double fov_deg,
                 double aspect);

// A camera set up for one image size: world to pixels.
class View {
 public:
  View(const Camera& camera, int width, int height);
  // Camera coordinates: x right, y up, z along the view (depth, m).
  Vec3 to_camera(const Vec3& world) const;
  // Pixel coordinates (x right, y down; pixel centres at +0.5) of a camera-space point, z > 0.
  double pixel_x(const Vec3& c) const { return centre_x_ + focal_px_ * c.x() / c.z(); }
  double pixel_y(const Vec3& c) const { return centre_y_ - focal_px_ * c.y() / c.z(); }
  double focal_px() const { return focal_px_; }
  double near() const { return near_; }
  const Vec3& forward() const { return forward_; }

 private:
  Vec3 eye_, right_, up_, forward_;
  double focal_px_, centre_x_, centre_y_, near_;
};

// An image with a depth buffer (camera depth in metres, +inf where nothing is drawn yet).
class Canvas {
 public:
  Canvas(const View& view, Image& image);

  // Two-sided flat-shaded triangles of `colour`, with a faint 1-`checker_m` checker pattern (in
  // the two world axes most across the triangle) so that motion over a plain plate is seen;
  // checker_m <= 0: none. Clipped at the near plane.
  void draw_mesh(const collision::TriangleMesh& mesh, Rgb colour, double checker_m = 0.0);
  // Shaded spheres of `radius_m` (m) at `centres`, one colour each.
  void draw_spheres(std::span<const Vec3> centres, std::span<const Rgb> colours, double radius_m);
  // True if something has been drawn at the pixel.
  bool covered(int x, int y) const;

 private:
  void fill_triangle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3 world[3], Rgb colour,
                     double shade, int drop_axis, double checker_m);

  const View& view_;
  Image& image_;
  std::vector<float> depth_;
};

// An anti-aliased line of `width_px` from (x0, y0) to (x1, y1) in pixel coordinates.
void draw_line(Image& image, double x0, double y0, double x1, double y1, double width_px,
               Rgb colour);

// A vertical gradient from `top` to `bottom` over the whole image.
void fill_gradient(Image& image, Rgb top, Rgb bottom);

}  // namespace droplet::render
