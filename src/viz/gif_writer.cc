// giflib-based animated GIF writer (see gif_writer.h).
#include "viz/gif_writer.h"

#include <fcntl.h>
#include <gif_lib.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace areq {

namespace {

[[noreturn]] void fail(const std::string& path, int error) {
  const char* msg = GifErrorString(error);
  throw std::runtime_error("cannot write GIF '" + path + "': " + (msg ? msg : "unknown error"));
}

// On an error path out of write_gif: closes the half-written file and removes it.
struct GifCloser {
  GifFileType* gif;
  std::string tmp;
  ~GifCloser() {
    if (gif) {
      int err = 0;
      EGifCloseFile(gif, &err);
      std::remove(tmp.c_str());
    }
  }
};

}  // namespace

void write_gif(const std::string& path, const std::vector<Rgb>& palette,
               const std::vector<GifFrame>& frames, bool loop) {
  if (frames.empty()) throw std::invalid_argument("a GIF needs at least one frame");
  if (palette.empty() || palette.size() > 256)
    throw std::invalid_argument("a GIF palette has 1..256 colours, not " +
                                std::to_string(palette.size()));
  const int w = frames[0].image->width(), h = frames[0].image->height();
  for (const GifFrame& f : frames) {
    if (f.image->width() != w || f.image->height() != h)
      throw std::invalid_argument("GIF frames differ in size");
    if (f.delay_cs < 0 || f.delay_cs > 65535)
      throw std::invalid_argument("GIF frame delay " + std::to_string(f.delay_cs) +
                                  " cs is not in 0..65535");
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        if (f.image->row(y)[x] >= palette.size())
          throw std::invalid_argument("GIF pixel colour " + std::to_string(f.image->row(y)[x]) +
                                      " is outside the palette of " +
                                      std::to_string(palette.size()));
  }
  int bits = 1;
  while ((1 << bits) < static_cast<int>(palette.size())) ++bits;
  std::vector<GifColorType> colours(static_cast<size_t>(1) << bits, GifColorType{0, 0, 0});
  for (size_t i = 0; i < palette.size(); ++i)
    colours[i] = GifColorType{palette[i].r, palette[i].g, palette[i].b};

  const std::string tmp = path + ".tmp";
  int err = 0;
  // Opened here rather than by EGifOpenFileName, which creates files readable by the owner only.
  const int fd = open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw std::runtime_error("cannot write GIF '" + tmp + "': " + std::strerror(errno));
  GifFileType* gif = EGifOpenFileHandle(fd, &err);  // owns fd from here on
  if (gif == nullptr) {
    close(fd);
    std::remove(tmp.c_str());
    fail(tmp, err);
  }
  GifCloser closer{gif, tmp};
  ColorMapObject* map = GifMakeMapObject(1 << bits, colours.data());
  if (map == nullptr) throw std::runtime_error("cannot allocate a GIF colour map");
  EGifSetGifVersion(gif, true);  // GIF89a: delays and the loop extension
  const int put = EGifPutScreenDesc(gif, w, h, bits, 0, map);
  GifFreeMapObject(map);
  if (put == GIF_ERROR) fail(tmp, gif->Error);
  if (loop) {
    static const unsigned char kApp[] = "NETSCAPE2.0";
    static const unsigned char kLoopForever[] = {1, 0, 0};
    if (EGifPutExtensionLeader(gif, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
        EGifPutExtensionBlock(gif, 11, kApp) == GIF_ERROR ||
        EGifPutExtensionBlock(gif, 3, kLoopForever) == GIF_ERROR ||
        EGifPutExtensionTrailer(gif) == GIF_ERROR)
      fail(tmp, gif->Error);
  }
  std::vector<GifPixelType> line(static_cast<size_t>(w));
  for (const GifFrame& f : frames) {
    GraphicsControlBlock gcb;
    gcb.DisposalMode = DISPOSE_DO_NOT;
    gcb.UserInputFlag = false;
    gcb.DelayTime = f.delay_cs;
    gcb.TransparentColor = NO_TRANSPARENT_COLOR;
    GifByteType ext[4];
    const size_t len = EGifGCBToExtension(&gcb, ext);
    if (EGifPutExtension(gif, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(len), ext) == GIF_ERROR ||
        EGifPutImageDesc(gif, 0, 0, w, h, false, nullptr) == GIF_ERROR)
      fail(tmp, gif->Error);
    for (int y = 0; y < h; ++y) {
      const uint8_t* row = f.image->row(y);
      line.assign(row, row + w);
      if (EGifPutLine(gif, line.data(), w) == GIF_ERROR) fail(tmp, gif->Error);
    }
  }
  closer.gif = nullptr;
  if (EGifCloseFile(gif, &err) == GIF_ERROR) {
    std::remove(tmp.c_str());
    fail(tmp, err);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
}

}  // namespace areq
