// One finished episode as the metrics average it (DESIGN §4): shared by the episode runner, the
// metrics rows and the checkpoint's trainer state. Plain C++.
#pragma once

namespace areq {

struct EpisodeStats {
  double episode_return = 0;
  int goals_found = 0;
  bool success = false;
  int length = 0;
  int collisions = 0;
};

}  // namespace areq
