// Line plots drawn with the rasteriser: axes with ticks and numbers, axis titles with units, a
// legend. Points with a NaN coordinate are gaps in their line.
#pragma once

#include <string>
#include <vector>

#include "render/image.h"

namespace droplet::render {

struct PlotSeries {
  std::string label;  // in the legend; empty: not listed
  std::vector<double> x, y;
  Rgb colour{31, 119, 180};
};

struct PlotPanel {
  std::string title;
  std::string x_title, y_title;  // with units: "time (s)"
  std::vector<PlotSeries> series;
};

// The integer scale of the 5x7 font (render/text.h) in a plot of `width` x `height` pixels:
// 2 (14 px letters) at 1280x720, 1 below about 640x360.
int plot_text_scale(int width, int height);

// Draws `panel` into the rectangle [x0, x1) x [y0, y1) of `image`, its text at `text_scale`
// (0: plot_text_scale of the rectangle). Axis ranges are the data's, padded by 5%; a panel with
// no finite point says so.
void draw_plot(Image& image, int x0, int y0, int x1, int y1, const PlotPanel& panel,
               int text_scale = 0);

// A white image of `width` x `height` with the panels stacked from top to bottom, their text at
// the whole image's plot_text_scale (a panel of two stacked ones had 7 px letters at 1280x720).
Image plot_image(int width, int height, const std::vector<PlotPanel>& panels);

// Distinct line colours (Tableau 10), by series index.
Rgb series_colour(int index);

}  // namespace droplet::render
