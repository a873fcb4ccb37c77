// A tiny built-in 5x7 bitmap font (upper-case letters, digits, a few signs; lower case is drawn
// as upper case, unknown characters as a box) for labels and overlays.
#pragma once

#include <string>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::viz {

inline constexpr int kGlyphW = 5, kGlyphH = 7, kGlyphAdvance = 6;

/// Lit pixels of `text` at scale 1, (x right, y down) from the top-left of the first glyph.
struct TextPixel {
  int x = 0, y = 0;
};
[[nodiscard]] std::vector<TextPixel> text_pixels(const std::string& text);
/// Size in pixels of `text` drawn at `scale`.
[[nodiscard]] int text_width(const std::string& text, int scale);
[[nodiscard]] inline int text_height(int scale) { return kGlyphH * scale; }

/// Draws `text` into `img` with its top-left at (x, y), clipped to the image.
void draw_text(ColorImage& img, int x, int y, const std::string& text, int scale, Rgb8 color);

}  // namespace objrecon::viz
