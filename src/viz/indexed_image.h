// A palette-indexed raster image (one byte per pixel) and the drawing primitives the replay
// frames need: filled rectangles and rectangle outlines, clipped to the image (GIF frames are
// indexed images).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace areq {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
};

class IndexedImage {
 public:
  IndexedImage(int width, int height, uint8_t fill = 0);

  int width() const { return width_; }
  int height() const { return height_; }
  uint8_t at(int x, int y) const { return pixels_[static_cast<size_t>(y) * width_ + x]; }
  void set(int x, int y, uint8_t colour);
  const uint8_t* row(int y) const { return pixels_.data() + static_cast<size_t>(y) * width_; }

  // Fills [x, x + w) x [y, y + h), clipped to the image.
  void fill_rect(int x, int y, int w, int h, uint8_t colour);
  // The border of that rectangle, `thickness` pixels wide, inside it.
  void outline_rect(int x, int y, int w, int h, int thickness, uint8_t colour);

 private:
  int width_, height_;
  std::vector<uint8_t> pixels_;
};

}  // namespace areq
