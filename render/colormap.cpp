#include "render/colormap.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/text.h"

namespace droplet::render {

namespace {

constexpr Rgb kRdYlBuReversed[11] = {{49, 54, 149},   {69, 117, 180},  {116, 173, 209},
                                     {171, 217, 233}, {224, 243, 248}, {255, 255, 191},
                                     {254, 224, 144}, {253, 174, 97},  {244, 109, 67},
                                     {215, 48, 39},   {165, 0, 38}};

constexpr Rgb kInk{30, 30, 30};

}  // namespace

Rgb colour_map(double s) {
  if (std::isnan(s)) return kNoValue;
  s = std::clamp(s, 0.0, 1.0) * 10.0;
  const int i = std::min(static_cast<int>(s), 9);
  const double f = s - i;
  const Rgb a = kRdYlBuReversed[i], b = kRdYlBuReversed[i + 1];
  auto mix = [f](int u, int v) { return static_cast<std::uint8_t>(std::lround(u + f * (v - u))); };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

Rgb colour_of(double value, double lo, double hi) { return colour_map((value - lo) / (hi - lo)); }

void usable_range(double& lo, double& hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
    return;
  }
  if (hi > lo) return;
  const double middle = 0.5 * (lo + hi);
  const double half = std::max(0.5, 0.005 * std::abs(middle));
  lo = middle - half;
  hi = middle + half;
}

std::vector<double> nice_ticks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo) || count < 1) return ticks;
  const double rough = (hi - lo) / count;
  const double power = std::pow(10.0, std::floor(std::log10(rough)));
  const double fraction = rough / power;
  const double step = (fraction < 1.5   ? 1.0
                       : fraction < 3.5 ? 2.0
                       : fraction < 7.5 ? 5.0
                                        : 10.0) *
                      power;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1.0) {
    ticks.push_back(std::abs(k) < 1e-9 ? 0.0 : k * step);
  }
  return ticks;
}

std::string tick_label(double value, double step) {
  char text[40];
  const double magnitude = std::max(std::abs(value), std::abs(step));
  if (magnitude >= 1e6 || (magnitude > 0 && magnitude < 1e-3)) {
    std::snprintf(text, sizeof text, "%.3g", value);
  } else {
    const int decimals =
        step > 0 ? std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6) : 2;
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
  }
  return text;
}

void draw_colour_bar(Image& image, int x, int y, int width, int height, double lo, double hi,
                     const std::string& title, int text_scale) {
  for (int row = 0; row < height; ++row) {
    const double s = 1.0 - (row + 0.5) / height;  // hot end at the top
    image.fill_rect(x, y + row, x + width, y + row + 1, colour_map(s));
  }
  // Frame.
  image.fill_rect(x - 1, y - 1, x + width + 1, y, kInk);
  image.fill_rect(x - 1, y + height, x + width + 1, y + height + 1, kInk);
  image.fill_rect(x - 1, y, x, y + height, kInk);
  image.fill_rect(x + width, y, x + width + 1, y + height, kInk);
  const std::vector<double> ticks = nice_ticks(lo, hi, 6);
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : hi - lo;
  const int tick = 4 * text_scale;
  for (double t : ticks) {
    const int ty = y + static_cast<int>(std::lround((1.0 - (t - lo) / (hi - lo)) * height));
    image.fill_rect(x + width, ty, x + width + tick, ty + std::max(1, text_scale / 2), kInk);
    draw_text(image, x + width + tick + 2 * text_scale, ty - text_height(text_scale) / 2,
              tick_label(t, step), text_scale, kInk);
  }
  const int title_x = std::max(2, std::min(x, image.width - text_width(title, text_scale) - 4));
  draw_text(image, title_x, y - text_height(text_scale) - 6 * text_scale, title, text_scale, kInk);
}

}  // namespace droplet::render
