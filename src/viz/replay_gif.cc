// Episode record -> animated GIF (see replay_gif.h).
#include "viz/replay_gif.h"

#include <stdexcept>

#include "viz/gif_writer.h"

namespace areq {

void write_replay_gif(const EpisodeRecord& record, const std::string& path,
                      const ReplayGifOptions& options) {
  validate_style(options.style, record);
  for (int ms : {options.delay_ms, options.last_delay_ms})
    if (ms < 10 || ms > 60000)
      throw std::invalid_argument("frame delay " + std::to_string(ms) + " ms is not in 10..60000");
  const std::vector<Frame> frames = episode_frames(record);
  const FrameLayout layout = frame_layout(record, frames, options.style);
  std::vector<IndexedImage> images;
  images.reserve(frames.size());
  for (size_t t = 0; t < frames.size(); ++t)
    images.push_back(render_frame(record, frames, static_cast<int>(t), options.style, layout));
  std::vector<GifFrame> gif_frames;
  for (size_t t = 0; t < images.size(); ++t) {
    const int ms = t + 1 == images.size() ? options.last_delay_ms : options.delay_ms;
    gif_frames.push_back(GifFrame{&images[t], (ms + 5) / 10});
  }
  write_gif(path, replay_palette(), gif_frames, true);
}

}  // namespace areq
