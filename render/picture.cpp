#include "render/picture.h"

#include <algorithm>
#include <cstdio>

#include "render/colormap.h"
#include "render/text.h"

namespace droplet::render {

namespace {
constexpr Rgb kSolid{196, 198, 202};
constexpr Rgb kSkyTop{250, 251, 253}, kSkyBottom{214, 222, 232};
constexpr Rgb kInk{30, 30, 30};
}  // namespace

int text_scale_for(int height) { return std::max(1, height / 360); }

std::string time_text(double time_s) {
  char text[48];
  std::snprintf(text, sizeof text, "t = %.3f s", time_s);
  return text;
}

Image draw_particles(const PictureSettings& settings, std::span<const Vec3> positions,
                     std::span<const double> values,
                     const std::vector<collision::TriangleMesh>& surfaces) {
  Image image(settings.width, settings.height);
  fill_gradient(image, kSkyTop, kSkyBottom);
  const View view(settings.camera, settings.width, settings.height);
  Canvas canvas(view, image);
  for (const collision::TriangleMesh& mesh : surfaces)
    canvas.draw_mesh(mesh, kSolid, settings.checker_m);

  double lo = settings.value_min, hi = settings.value_max;
  usable_range(lo, hi);
  std::vector<Rgb> colours(positions.size());
  for (std::size_t i = 0; i < positions.size(); ++i) colours[i] = colour_of(values[i], lo, hi);
  canvas.draw_spheres(positions, colours, settings.particle_radius);

  const int scale = text_scale_for(settings.height);
  const int bar_width = 12 * scale, bar_height = settings.height / 2;
  const int bar_x = settings.width - bar_width - 48 * scale;
  const int bar_y = (settings.height - bar_height) / 2;
  draw_colour_bar(image, bar_x, bar_y, bar_width, bar_height, lo, hi, settings.value_title, scale);
  draw_text(image, 8 * scale, 8 * scale, time_text(settings.time), scale + 1, kInk);
  char count[48];
  std::snprintf(count, sizeof count, "%zu particles", positions.size());
  draw_text(image, 8 * scale, 8 * scale + text_height(scale + 1) + 4 * scale, count, scale, kInk);
  return image;
}

}  // namespace droplet::render
