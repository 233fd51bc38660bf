#include "render/plot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "render/colormap.h"
#include "render/raster.h"
#include "render/text.h"

namespace droplet::render {

namespace {
constexpr Rgb kInk{30, 30, 30}, kGrid{225, 225, 225};

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(hi >= lo); }
};
}  // namespace

Rgb series_colour(int index) {
  constexpr Rgb kTableau[10] = {{31, 119, 180},  {214, 39, 40}, {44, 160, 44},   {255, 127, 14},
                                {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127},
                                {188, 189, 34},  {23, 190, 207}};
  return kTableau[((index % 10) + 10) % 10];
}

int plot_text_scale(int width, int height) {
  return std::max(1, std::min(width, 2 * height) / 500);
}

void draw_plot(Image& image, int x0, int y0, int x1, int y1, const PlotPanel& panel,
               int text_scale) {
  const int scale = text_scale > 0 ? text_scale : plot_text_scale(x1 - x0, y1 - y0);
  const int th = text_height(scale);
  // Plot area: room for the title above, numbers and the title below and on the left.
  const int left = x0 + 16 * scale + th + 44 * scale, right = x1 - 16 * scale;
  const int top = y0 + 3 * th, bottom = y1 - 2 * th - 14 * scale;
  if (right - left < 20 || bottom - top < 20) return;
  draw_text(image, left, y0 + th / 2, panel.title, scale + 1 > 2 ? scale + 1 : scale, kInk);

  Range xr, yr;
  for (const PlotSeries& s : panel.series) {
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) {
        xr.add(s.x[i]);
        yr.add(s.y[i]);
      }
    }
  }
  image.fill_rect(left, top, right, bottom, {255, 255, 255});
  if (xr.empty()) {
    draw_text(image, left + 10 * scale, (top + bottom) / 2, "no data", scale, kInk);
    xr.lo = 0;
    xr.hi = 1;
    yr.lo = 0;
    yr.hi = 1;
  }
  usable_range(xr.lo, xr.hi);
  usable_range(yr.lo, yr.hi);
  const double y_pad = 0.05 * (yr.hi - yr.lo);
  yr.lo -= y_pad;
  yr.hi += y_pad;
  auto px = [&](double x) { return left + (x - xr.lo) / (xr.hi - xr.lo) * (right - left); };
  auto py = [&](double y) { return bottom - (y - yr.lo) / (yr.hi - yr.lo) * (bottom - top); };

  const std::vector<double> xt = nice_ticks(xr.lo, xr.hi, 8), yt = nice_ticks(yr.lo, yr.hi, 6);
  const double x_step = xt.size() > 1 ? xt[1] - xt[0] : xr.hi - xr.lo;
  const double y_step = yt.size() > 1 ? yt[1] - yt[0] : yr.hi - yr.lo;
  for (double t : xt) {
    const int x = static_cast<int>(std::lround(px(t)));
    image.fill_rect(x, top, x + 1, bottom, kGrid);
    image.fill_rect(x, bottom, x + 1, bottom + 4 * scale, kInk);
    const std::string label = tick_label(t, x_step);
    draw_text(image, x - text_width(label, scale) / 2, bottom + 6 * scale, label, scale, kInk);
  }
  int widest = 0;
  for (double t : yt) {
    const int y = static_cast<int>(std::lround(py(t)));
    image.fill_rect(left, y, right, y + 1, kGrid);
    image.fill_rect(left - 4 * scale, y, left, y + 1, kInk);
    const std::string label = tick_label(t, y_step);
    widest = std::max(widest, text_width(label, scale));
    draw_text(image, left - 6 * scale - text_width(label, scale), y - th / 2, label, scale, kInk);
  }
  // Axes.
  image.fill_rect(left, bottom, right, bottom + 1, kInk);
  image.fill_rect(left, top, left + 1, bottom, kInk);
  draw_text(image, (left + right - text_width(panel.x_title, scale)) / 2, bottom + 8 * scale + th,
            panel.x_title, scale, kInk);
  draw_text_vertical(image, std::max(x0 + 2, left - 10 * scale - widest - th),
                     (top + bottom + text_width(panel.y_title, scale)) / 2, panel.y_title, scale,
                     kInk);

  // Lines, clipped to the plot area by drawing into a copy of it.
  Image area(right - left, bottom - top, {255, 255, 255});
  for (int y = 0; y < area.height; ++y)
    for (int x = 0; x < area.width; ++x) area.set(x, y, image.at(left + x, top + y));
  for (const PlotSeries& s : panel.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      const bool here = std::isfinite(s.x[i]) && std::isfinite(s.y[i]);
      if (!here) continue;
      const bool next = i + 1 < n && std::isfinite(s.x[i + 1]) && std::isfinite(s.y[i + 1]);
      const bool previous = i > 0 && std::isfinite(s.x[i - 1]) && std::isfinite(s.y[i - 1]);
      if (next) {
        draw_line(area, px(s.x[i]) - left, py(s.y[i]) - top, px(s.x[i + 1]) - left,
                  py(s.y[i + 1]) - top, 2.0 * scale, s.colour);
      } else if (!previous) {  // an isolated point between gaps: a dot
        draw_line(area, px(s.x[i]) - left, py(s.y[i]) - top, px(s.x[i]) - left, py(s.y[i]) - top,
                  4.0 * scale, s.colour);
      }
    }
  }
  for (int y = 0; y < area.height; ++y)
    for (int x = 0; x < area.width; ++x) image.set(left + x, top + y, area.at(x, y));

  // Legend in the top-right corner of the plot area.
  int rows = 0, legend_width = 0;
  for (const PlotSeries& s : panel.series) {
    if (s.label.empty()) continue;
    ++rows;
    legend_width = std::max(legend_width, text_width(s.label, scale));
  }
  if (rows > 0) {
    const int row_h = th + 6 * scale, sample = 20 * scale;
    const int lw = legend_width + sample + 16 * scale, lh = rows * row_h + 6 * scale;
    const int lx = right - lw - 8 * scale, ly = top + 8 * scale;
    image.fill_rect(lx, ly, lx + lw, ly + lh, {255, 255, 255});
    image.fill_rect(lx, ly, lx + lw, ly + 1, kInk);
    image.fill_rect(lx, ly + lh - 1, lx + lw, ly + lh, kInk);
    image.fill_rect(lx, ly, lx + 1, ly + lh, kInk);
    image.fill_rect(lx + lw - 1, ly, lx + lw, ly + lh, kInk);
    int row = 0;
    for (const PlotSeries& s : panel.series) {
      if (s.label.empty()) continue;
      const int ry = ly + 6 * scale + row * row_h;
      draw_line(image, lx + 6 * scale, ry + th / 2.0, lx + 6 * scale + sample, ry + th / 2.0,
                2.0 * scale, s.colour);
      draw_text(image, lx + 10 * scale + sample, ry, s.label, scale, kInk);
      ++row;
    }
  }
}

Image plot_image(int width, int height, const std::vector<PlotPanel>& panels) {
  Image image(width, height);
  const int n = std::max<int>(1, static_cast<int>(panels.size()));
  for (int i = 0; i < static_cast<int>(panels.size()); ++i) {
    draw_plot(image, 0, i * height / n, width, (i + 1) * height / n, panels[i],
              plot_text_scale(width, height));
  }
  return image;
}

}  // namespace droplet::render
