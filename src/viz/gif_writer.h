// Animated GIF output with giflib: palette-indexed frames of one size, one
// global colour table, a per-frame delay and the NETSCAPE2.0 loop extension. The file is written
// to `path + ".tmp"` and renamed onto `path` when complete.
#pragma once

#include <string>
#include <vector>

#include "viz/indexed_image.h"

namespace areq {

struct GifFrame {
  const IndexedImage* image = nullptr;
  int delay_cs = 20;  // display time in hundredths of a second
};

// Throws std::invalid_argument on inconsistent frames (size, palette index out of range) and
// std::runtime_error naming the path when giflib cannot write the file.
void write_gif(const std::string& path, const std::vector<Rgb>& palette,
               const std::vector<GifFrame>& frames, bool loop = true);

}  // namespace areq
