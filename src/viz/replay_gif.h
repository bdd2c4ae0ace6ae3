// `areq replay ... -o OUT.gif`: one recorded episode as an animated GIF,
// one frame per time step (t = 0 .. T) drawn by replay_raster, looping.
#pragma once

#include <string>

#include "env/episode_record.h"
#include "viz/replay_raster.h"

namespace areq {

struct ReplayGifOptions {
  ReplayStyle style;
  int delay_ms = 200;        // per frame
  int last_delay_ms = 1500;  // the final frame holds longer before the loop restarts
};

void write_replay_gif(const EpisodeRecord& record, const std::string& path,
                      const ReplayGifOptions& options);

}  // namespace areq
