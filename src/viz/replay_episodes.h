// Episodes for the replay tools (DESIGN §2 episode records): loads a .jsonl
// file of episode records (`areq rollout --out`, `areq eval --record`), checks that every record
// is a playable episode (positions in bounds and free, moves of at most one cell, goal and agent
// ids in range), and expands a record into its sequence of frames, t = 0 .. T.
#pragma once

#include <string>
#include <vector>

#include "env/episode_record.h"

namespace areq {

using LoadedEpisode = NumberedRecord;  // a record and the 1-based line it came from

// Reads every episode of `path`. Throws std::invalid_argument naming the file and the line of a
// malformed, truncated or inconsistent record, or the file when it holds no episode.
std::vector<LoadedEpisode> load_replay_episodes(const std::string& path);

// Throws std::invalid_argument, prefixed with `where`, when the record cannot be replayed.
void validate_episode(const EpisodeRecord& record, const std::string& where);

// The world at time t: after step t (t = 0 is the start).
struct Frame {
  int t = 0;
  std::vector<Cell> agents;
  std::vector<bool> goal_alive;  // per goal id
  int goals_found = 0;
  // The step that led here (empty / zero at t = 0).
  std::vector<int32_t> actions;
  std::vector<int> collected;
  std::vector<int> collisions;
  double reward = 0.0;
  double episode_return = 0.0;  // sum of rewards up to t
};

// T + 1 frames of a validated record.
std::vector<Frame> episode_frames(const EpisodeRecord& record);

}  // namespace areq
