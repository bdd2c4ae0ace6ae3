// Loading, checking and expanding episode records for replays (DESIGN §2).
#include "viz/replay_episodes.h"

#include <cstdlib>
#include <stdexcept>

namespace areq {

namespace {

std::string cell_str(const Cell& c) {
  return "[" + std::to_string(c.row) + ", " + std::to_string(c.col) + "]";
}

void check_free(const EpisodeRecord& r, const Cell& c, const std::string& what) {
  if (c.row < 0 || c.row >= r.rows() || c.col < 0 || c.col >= r.cols())
    throw std::invalid_argument(what + " is at " + cell_str(c) + ", outside the " +
                                std::to_string(r.rows()) + "x" + std::to_string(r.cols()) +
                                " grid");
  if (r.grid[static_cast<size_t>(c.row)][static_cast<size_t>(c.col)] != '.')
    throw std::invalid_argument(what + " is at " + cell_str(c) + ", a wall");
}

}  // namespace

void validate_episode(const EpisodeRecord& r, const std::string& where) {
  try {
    const int n = static_cast<int>(r.agents.size());
    const int g = static_cast<int>(r.goals.size());
    if (r.rows() == 0 || r.cols() == 0) throw std::invalid_argument("the grid is empty");
    if (n == 0) throw std::invalid_argument("the episode has no agents");
    for (int i = 0; i < n; ++i) check_free(r, r.agents[i], "agent " + std::to_string(i));
    for (int k = 0; k < g; ++k) check_free(r, r.goals[k], "goal " + std::to_string(k));
    std::vector<bool> alive(static_cast<size_t>(g), true);
    std::vector<Cell> prev = r.agents;
    for (size_t s = 0; s < r.steps.size(); ++s) {
      const StepRecord& step = r.steps[s];
      const std::string at = "steps[" + std::to_string(s) + "] (t=" + std::to_string(s + 1) + ")";
      for (int i = 0; i < n; ++i) {
        const int32_t a = step.actions[static_cast<size_t>(i)];
        if (a < 0 || a > 4)
          throw std::invalid_argument(at + ": agent " + std::to_string(i) + " has action " +
                                      std::to_string(a) + ", expected 0..4");
        const Cell& c = step.agents[static_cast<size_t>(i)];
        check_free(r, c, at + ": agent " + std::to_string(i));
        const Cell& p = prev[static_cast<size_t>(i)];
        if (std::abs(c.row - p.row) + std::abs(c.col - p.col) > 1)
          throw std::invalid_argument(at + ": agent " + std::to_string(i) + " jumps from " +
                                      cell_str(p) + " to " + cell_str(c) +
                                      ", expected a move of at most one cell");
      }
      for (int k : step.collected) {
        if (k < 0 || k >= g)
          throw std::invalid_argument(at + ": collected goal " + std::to_string(k) +
                                      ", expected a goal id in 0.." + std::to_string(g - 1));
        if (!alive[static_cast<size_t>(k)])
          throw std::invalid_argument(at + ": goal " + std::to_string(k) +
                                      " is collected a second time");
        alive[static_cast<size_t>(k)] = false;
      }
      for (int i : step.collisions)
        if (i < 0 || i >= n)
          throw std::invalid_argument(at + ": collision of agent " + std::to_string(i) +
                                      ", expected an agent id in 0.." + std::to_string(n - 1));
      prev = step.agents;
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": not a playable episode: " + e.what());
  }
}

std::vector<LoadedEpisode> load_replay_episodes(const std::string& path) {
  std::vector<LoadedEpisode> out;
  for (NumberedRecord& r : load_numbered_records(path)) {
    validate_episode(r.record, path + ":" + std::to_string(r.line));
    out.push_back(std::move(r));
  }
  if (out.empty())
    throw std::invalid_argument("episode file '" + path +
                                "' holds no episode (expected one JSON episode record per line)");
  return out;
}

std::vector<Frame> episode_frames(const EpisodeRecord& r) {
  std::vector<Frame> frames;
  frames.reserve(r.steps.size() + 1);
  Frame f;
  f.agents = r.agents;
  f.goal_alive.assign(r.goals.size(), true);
  frames.push_back(f);
  for (const StepRecord& s : r.steps) {
    f.t += 1;
    f.agents = s.agents;
    f.actions = s.actions;
    f.collected = s.collected;
    f.collisions = s.collisions;
    for (int k : s.collected) f.goal_alive[static_cast<size_t>(k)] = false;
    f.goals_found += static_cast<int>(s.collected.size());
    f.reward = s.reward;
    f.episode_return += s.reward;
    frames.push_back(f);
  }
  return frames;
}

}  // namespace areq
