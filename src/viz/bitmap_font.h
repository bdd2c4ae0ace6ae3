// A tiny 3x5 bitmap font for the GIF replay's status line and agent ids:
// digits, a few capitals (A C E G P R T) and - . / = : and space, drawn at an integer scale.
#pragma once

#include <cstdint>
#include <string>

#include "viz/indexed_image.h"

namespace areq {

constexpr int kGlyphWidth = 3, kGlyphHeight = 5;

// Width in pixels of `text` at `scale` (one blank column between glyphs, none after the last).
int text_width(const std::string& text, int scale);
// Draws `text` with its top-left corner at (x, y); throws std::invalid_argument on a character
// the font does not have. Lower-case letters are drawn as capitals.
void draw_text(IndexedImage& image, int x, int y, const std::string& text, int scale,
               uint8_t colour);

}  // namespace areq
