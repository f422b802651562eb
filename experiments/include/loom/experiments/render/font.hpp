#pragma once
// A 5x7 bitmap font (printable ASCII, our own glyphs) for labels in images and plots.
// Each glyph cell is 6x8 pixels at scale 1 (one column and one row of spacing).
#include <string>

#include "loom/experiments/render/image.hpp"

namespace loom::experiments::render {

constexpr int kGlyphWidth = 5;
constexpr int kGlyphHeight = 7;

// The 7 row masks of a character (bit 4 = leftmost column); '?' for characters outside 32..126.
const unsigned char* glyph_rows(char c);

// Width in pixels of `text` drawn at `scale` (no trailing spacing column); 0 for "".
int text_width(const std::string& text, int scale = 1);
inline int text_height(int scale = 1) { return kGlyphHeight * scale; }

enum class TextDirection { Horizontal, Up };  // Up: rotated 90° counter-clockwise (y-axis labels)

// Draws `text` with its top-left corner at (x, y) (for Up: bottom-left corner of the rotated
// run, text reading upwards from y). Pixels outside the image are clipped.
void draw_text(Image& img, int x, int y, const std::string& text, const Colour& c, int scale = 1,
               TextDirection dir = TextDirection::Horizontal);

}  // namespace loom::experiments::render
