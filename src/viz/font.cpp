#include "objrecon/viz/font.hpp"

#include <cctype>
#include <cstring>

namespace objrecon::viz {

namespace {

struct Glyph {
  char c;
  const char* rows;  // 7 rows of 5 cells, 'X' = lit.
};

// clang-format off
constexpr Glyph kGlyphs[] = {
  {'A', " XXX X   XX   XXXXXXX   XX   XX   X"}, {'B', "XXXX X   XX   XXXXX X   XX   XXXXX "},
  {'C', " XXX X   XX    X    X    X   X XXX "}, {'D', "XXXX X   XX   XX   XX   XX   XXXXX "},
  {'E', "XXXXXX    X    XXXX X    X    XXXXX"}, {'F', "XXXXXX    X    XXXX X    X    X    "},
  {'G', " XXX X   XX    X XXXX   XX   X XXXX"}, {'H', "X   XX   XX   XXXXXXX   XX   XX   X"},
  {'I', " XXX   X    X    X    X    X   XXX "}, {'J', "  XXX   X    X    X    X X  X  XX  "},
  {'K', "X   XX  X X X  XX   X X  X  X X   X"}, {'L', "X    X    X    X    X    X    XXXXX"},
  {'M', "X   XXX XXX X XX   XX   XX   XX   X"}, {'N', "X   XXX  XX X XX  XXX   XX   XX   X"},
  {'O', " XXX X   XX   XX   XX   XX   X XXX "}, {'P', "XXXX X   XX   XXXXX X    X    X    "},
  {'Q', " XXX X   XX   XX   XX X XX  X  XX X"}, {'R', "XXXX X   XX   XXXXX X X  X  X X   X"},
  {'S', " XXXXX    X     XXX     X    XXXXX "}, {'T', "XXXXX  X    X    X    X    X    X  "},
  {'U', "X   XX   XX   XX   XX   XX   X XXX "}, {'V', "X   XX   XX   XX   XX   X X X   X  "},
  {'W', "X   XX   XX   XX X XX X XX X X X X "}, {'X', "X   XX   X X X   X   X X X   XX   X"},
  {'Y', "X   XX   X X X   X    X    X    X  "}, {'Z', "XXXXX    X   X   X   X   X    XXXXX"},
  {'0', " XXX X   XX  XXX X XXX  XX   X XXX "}, {'1', "  X   XX    X    X    X    X   XXX "},
  {'2', " XXX X   X    X   X   X   X   XXXXX"}, {'3', "XXXXX   X   X     X     XX   X XXX "},
  {'4', "   X   XX  X X X  X XXXXX   X    X "}, {'5', "XXXXXX    XXXX     X    XX   X XXX "},
  {'6', "  XX  X   X    XXXX X   XX   X XXX "}, {'7', "XXXXX    X   X   X   X    X    X   "},
  {'8', " XXX X   XX   X XXX X   XX   X XXX "}, {'9', " XXX X   XX   X XXXX    X   X  XX  "},
  {' ', "                                   "}, {'_', "                              XXXXX"},
  {'-', "               XXX                 "}, {'.', "                          XX   XX  "},
  {':', "      XX   XX         XX   XX      "}, {'#', " X X  X X XXXXX X X XXXXX X X  X X "},
  {'/', "    X    X   X   X   X   X    X    "}, {'(', "   X   X   X    X    X     X     X "},
  {')', " X     X     X    X    X   X   X   "}, {'=', "          XXXXX     XXXXX          "},
  {'%', "XX   XX  X   X   X   X   X  XX   XX"}, {'+', "       X    X  XXXXX  X    X       "},
  {',', "                          XX   X  X"}, {'[', " XXX  X    X    X    X    X    XXX "},
  {']', " XXX    X    X    X    X    X  XXX "}, {'?', " XXX X   X    X   X   X         X  "},
};
// clang-format on
constexpr const char* kBox = "XXXXXX   XX   XX   XX   XX   XXXXXX";

const char* rows_of(char c) {
  const char u = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  for (const auto& g : kGlyphs)
    if (g.c == u) return g.rows;
  return kBox;
}

}  // namespace

std::vector<TextPixel> text_pixels(const std::string& text) {
  std::vector<TextPixel> out;
  int x0 = 0;
  for (char c : text) {
    const char* r = rows_of(c);
    const std::size_t n = std::strlen(r);
    for (int y = 0; y < kGlyphH; ++y)
      for (int x = 0; x < kGlyphW; ++x) {
        const auto i = static_cast<std::size_t>(y * kGlyphW + x);
        if (i < n && r[i] == 'X') out.push_back({x0 + x, y});
      }
    x0 += kGlyphAdvance;
  }
  return out;
}

int text_width(const std::string& text, int scale) {
  if (text.empty()) return 0;
  return (static_cast<int>(text.size()) * kGlyphAdvance - 1) * scale;
}

void draw_text(ColorImage& img, int x, int y, const std::string& text, int scale, Rgb8 color) {
  for (const auto& p : text_pixels(text))
    for (int dy = 0; dy < scale; ++dy)
      for (int dx = 0; dx < scale; ++dx) {
        const int u = x + p.x * scale + dx, v = y + p.y * scale + dy;
        if (img.inside(u, v)) img.at(u, v) = color;
      }
}

}  // namespace objrecon::viz
