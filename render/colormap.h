// Pseudo-colour: values to colours, tick values for axes and colour bars, and the colour bar.
#pragma once

#include <string>
#include <vector>

#include "render/image.h"

namespace droplet::render {

// ColorBrewer's RdYlBu, reversed (cold blue, pale yellow middle, hot red): reads as cold to hot,
// stays distinct from the grey of the solid, and keeps its order in grey-scale print.
// s in [0, 1] (clamped); NaN gives the light grey of "no value".
Rgb colour_map(double s);
constexpr Rgb kNoValue{200, 200, 200};

// The colour of `value` on [lo, hi].
Rgb colour_of(double value, double lo, double hi);

// A range that can be divided by: lo < hi. Equal or reversed ends are widened around their
// middle (by 1, or 1% of the size when larger); non-finite ends give [0, 1].
void usable_range(double& lo, double& hi);

// "Nice" values (1, 2, 5 x 10^k steps) within [lo, hi], about `count` of them.
std::vector<double> nice_ticks(double lo, double hi, int count);
// Tick text with as many decimals as the step between ticks needs.
std::string tick_label(double value, double step);

// A vertical colour bar in [x, x + width) x [y, y + height), hot end at the top, with tick labels
// on its right and `title` above it.
void draw_colour_bar(Image& image, int x, int y, int width, int height, double lo, double hi,
                     const std::string& title, int text_scale);

}  // namespace droplet::render
