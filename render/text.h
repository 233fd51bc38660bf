// Text in pictures: a built-in 5x7 bitmap font (printable ASCII), drawn at an integer scale.
// A font file or FreeType would be one more dependency for a few labels and numbers.
#pragma once

#include <string_view>

#include "render/image.h"

namespace droplet::render {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7, kGlyphAdvance = 6;  // font pixels

// Width and height in image pixels of `text` drawn at `scale` (one line).
int text_width(std::string_view text, int scale);
inline int text_height(int scale) { return kGlyphHeight * scale; }

// Draws `text` with its top-left corner at (x, y). Characters outside printable ASCII are drawn
// as '?'.
void draw_text(Image& image, int x, int y, std::string_view text, int scale, Rgb colour);
// As draw_text, rotated 90 degrees counter-clockwise (reads bottom to top), for a y axis label;
// (x, y) is the bottom-left corner of the rotated text.
void draw_text_vertical(Image& image, int x, int y, std::string_view text, int scale, Rgb colour);

}  // namespace droplet::render
