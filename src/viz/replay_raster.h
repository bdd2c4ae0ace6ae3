// Draws one frame of a recorded episode as a palette-indexed image: a status
// line (step, reward, collisions, goals found), then the grid with cells as filled squares —
// walls, free cells, goals until collected, each agent in its own colour with a short trail of
// its previous cells, a red frame around agents that collided in this step, and optionally one
// agent's field of view tinted. The GIF writer and the HTML viewer share the palette.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "viz/indexed_image.h"
#include "viz/replay_episodes.h"

namespace areq {

// Palette indices. Agent i is drawn in kAgent0 + i % kAgentColours, its trail in kTrail0 + ....
enum ReplayColour : uint8_t {
  kBackground = 0,
  kText,
  kFree,
  kWall,
  kGridLine,
  kFreeFov,
  kWallFov,
  kFovBorder,
  kGoal,
  kCollision,
  kAgent0,
  kTrail0 = kAgent0 + 8,
  kNumReplayColours = kTrail0 + 8,
};
constexpr int kAgentColours = 8;

// kNumReplayColours colours, in ReplayColour order.
const std::vector<Rgb>& replay_palette();
std::string to_hex(const Rgb& c);  // "#rrggbb"

struct ReplayStyle {
  int cell = 12;          // pixels per grid cell, 2..64
  int fov = 11;           // field-of-view side (odd), as the scenario's `fov`
  int fov_agent = -1;     // agent whose field of view is tinted; -1 for none
  int trail = 3;          // previous cells drawn behind each agent
  bool agent_ids = true;  // agent index drawn in its square (when cell >= 12 and id < 10)
};

// Where things are in a frame image.
struct FrameLayout {
  int cell = 0;
  int text_scale = 2;
  int text_y = 0;  // status line, top
  int grid_x = 0;  // left edge of column 0
  int grid_y = 0;  // top edge of row 0
  int width = 0, height = 0;
  int x(int col) const { return grid_x + col * cell; }
  int y(int row) const { return grid_y + row * cell; }
};

// The status line of frame t, e.g. "T 12/50 R -1 C 0 G 3/10".
std::string status_line(const Frame& frame, int steps, int goals);
// One layout for every frame of an episode (wide enough for the longest status line).
FrameLayout frame_layout(const EpisodeRecord& record, const std::vector<Frame>& frames,
                         const ReplayStyle& style);
// Throws std::invalid_argument naming a style value out of range for this record.
void validate_style(const ReplayStyle& style, const EpisodeRecord& record);
IndexedImage render_frame(const EpisodeRecord& record, const std::vector<Frame>& frames, int t,
                          const ReplayStyle& style, const FrameLayout& layout);

}  // namespace areq
