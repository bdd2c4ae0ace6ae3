// The 3x5 bitmap font (see bitmap_font.h).
#include "viz/bitmap_font.h"

#include <cctype>
#include <stdexcept>

namespace areq {

namespace {

// Five rows of three bits each (bit 2 = left column), or nullptr when the font lacks `ch`.
const char* glyph(char ch) {
  switch (std::toupper(static_cast<unsigned char>(ch))) {
    case '0':
      return "111101101101111";
    case '1':
      return "010110010010111";
    case '2':
      return "111001111100111";
    case '3':
      return "111001111001111";
    case '4':
      return "101101111001001";
    case '5':
      return "111100111001111";
    case '6':
      return "111100111101111";
    case '7':
      return "111001001001001";
    case '8':
      return "111101111101111";
    case '9':
      return "111101111001111";
    case '-':
      return "000000111000000";
    case '.':
      return "000000000000010";
    case '/':
      return "001001010100100";
    case '=':
      return "000111000111000";
    case ':':
      return "000010000010000";
    case ' ':
      return "000000000000000";
    case 'A':
      return "010101111101101";
    case 'C':
      return "011100100100011";
    case 'E':
      return "111100110100111";
    case 'G':
      return "011100101101011";
    case 'P':
      return "110101110100100";
    case 'R':
      return "110101110101101";
    case 'T':
      return "111010010010010";
    default:
      return nullptr;
  }
}

}  // namespace

int text_width(const std::string& text, int scale) {
  if (text.empty()) return 0;
  return static_cast<int>(text.size()) * (kGlyphWidth + 1) * scale - scale;
}

void draw_text(IndexedImage& image, int x, int y, const std::string& text, int scale,
               uint8_t colour) {
  for (char ch : text) {
    const char* bits = glyph(ch);
    if (bits == nullptr)
      throw std::invalid_argument(std::string("the bitmap font has no glyph for '") + ch + "'");
    for (int r = 0; r < kGlyphHeight; ++r)
      for (int c = 0; c < kGlyphWidth; ++c)
        if (bits[r * kGlyphWidth + c] == '1')
          image.fill_rect(x + c * scale, y + r * scale, scale, scale, colour);
    x += (kGlyphWidth + 1) * scale;
  }
}

}  // namespace areq
