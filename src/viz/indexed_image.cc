// Palette-indexed images (see indexed_image.h).
#include "viz/indexed_image.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace areq {

IndexedImage::IndexedImage(int width, int height, uint8_t fill) : width_(width), height_(height) {
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw std::invalid_argument("image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is not in 1..16384");
  pixels_.assign(static_cast<size_t>(width) * height, fill);
}

void IndexedImage::set(int x, int y, uint8_t colour) {
  if (x >= 0 && x < width_ && y >= 0 && y < height_)
    pixels_[static_cast<size_t>(y) * width_ + x] = colour;
}

void IndexedImage::fill_rect(int x, int y, int w, int h, uint8_t colour) {
  const int x0 = std::max(x, 0), x1 = std::min(x + w, width_);
  const int y0 = std::max(y, 0), y1 = std::min(y + h, height_);
  for (int yy = y0; yy < y1; ++yy)
    std::fill(pixels_.begin() + static_cast<std::ptrdiff_t>(yy) * width_ + x0,
              pixels_.begin() + static_cast<std::ptrdiff_t>(yy) * width_ + x1, colour);
}

void IndexedImage::outline_rect(int x, int y, int w, int h, int thickness, uint8_t colour) {
  fill_rect(x, y, w, thickness, colour);
  fill_rect(x, y + h - thickness, w, thickness, colour);
  fill_rect(x, y, thickness, h, colour);
  fill_rect(x + w - thickness, y, thickness, h, colour);
}

}  // namespace areq
