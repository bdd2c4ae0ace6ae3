// Replay frames as indexed images (see replay_raster.h).
#include "viz/replay_raster.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "viz/bitmap_font.h"

namespace areq {

const std::vector<Rgb>& replay_palette() {
  static const std::vector<Rgb> palette = {
      {255, 255, 255},  // background
      {20, 20, 20},     // text
      {242, 242, 242},  // free
      {64, 64, 64},     // wall
      {214, 214, 214},  // grid line
      {200, 222, 255},  // free, in the field of view
      {40, 56, 96},     // wall, in the field of view
      {48, 96, 200},    // field-of-view border
      {230, 168, 0},    // goal
      {230, 0, 0},      // collision
      // agents (tab10 without red, which marks collisions)
      {31, 119, 180},
      {255, 127, 14},
      {44, 160, 44},
      {148, 103, 189},
      {140, 86, 75},
      {227, 119, 194},
      {188, 189, 34},
      {23, 190, 207},
      // trails: the agent colours blended halfway with white
      {143, 187, 218},
      {255, 191, 135},
      {150, 208, 150},
      {202, 179, 222},
      {198, 171, 165},
      {241, 187, 225},
      {222, 222, 145},
      {139, 223, 231},
  };
  return palette;
}

std::string to_hex(const Rgb& c) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

namespace {
std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}
}  // namespace

std::string status_line(const Frame& f, int steps, int goals) {
  return "T " + std::to_string(f.t) + "/" + std::to_string(steps) + " R " + number(f.reward) +
         " C " + std::to_string(f.collisions.size()) + " G " + std::to_string(f.goals_found) + "/" +
         std::to_string(goals);
}

void validate_style(const ReplayStyle& s, const EpisodeRecord& r) {
  if (s.cell < 2 || s.cell > 64)
    throw std::invalid_argument("cell size " + std::to_string(s.cell) + " px is not in 2..64");
  if (s.fov < 1 || s.fov % 2 == 0)
    throw std::invalid_argument("field of view " + std::to_string(s.fov) +
                                " is not an odd number >= 1");
  if (s.fov_agent < -1 || s.fov_agent >= static_cast<int>(r.agents.size()))
    throw std::invalid_argument("field-of-view agent " + std::to_string(s.fov_agent) +
                                " does not exist: the episode has agents 0.." +
                                std::to_string(r.agents.size() - 1) + " (-1 for none)");
  if (s.trail < 0 || s.trail > 50)
    throw std::invalid_argument("trail length " + std::to_string(s.trail) + " is not in 0..50");
}

FrameLayout frame_layout(const EpisodeRecord& r, const std::vector<Frame>& frames,
                         const ReplayStyle& s) {
  FrameLayout l;
  l.cell = s.cell;
  const int pad = 3 * l.text_scale;
  int text_w = 0;
  for (const Frame& f : frames)
    text_w = std::max(text_w, text_width(status_line(f, static_cast<int>(r.steps.size()),
                                                     static_cast<int>(r.goals.size())),
                                         l.text_scale));
  const int grid_w = r.cols() * s.cell;
  l.width = std::max(grid_w, text_w + 2 * pad);
  l.text_y = pad;
  l.grid_x = (l.width - grid_w) / 2;
  l.grid_y = kGlyphHeight * l.text_scale + 2 * pad;
  l.height = l.grid_y + r.rows() * s.cell;
  return l;
}

IndexedImage render_frame(const EpisodeRecord& r, const std::vector<Frame>& frames, int t,
                          const ReplayStyle& s, const FrameLayout& l) {
  const Frame& f = frames.at(static_cast<size_t>(t));
  IndexedImage img(l.width, l.height, kBackground);
  const std::string status =
      status_line(f, static_cast<int>(r.steps.size()), static_cast<int>(r.goals.size()));
  draw_text(img, (l.width - text_width(status, l.text_scale)) / 2, l.text_y, status, l.text_scale,
            kText);

  const int c = l.cell;
  const int gap = c >= 4 ? 1 : 0;  // grid line on the right and bottom of each cell
  const int radius = s.fov / 2;
  const bool fov_on = s.fov_agent >= 0;
  const Cell centre = fov_on ? f.agents[static_cast<size_t>(s.fov_agent)] : Cell{};
  auto in_fov = [&](int row, int col) {
    return fov_on && std::abs(row - centre.row) <= radius && std::abs(col - centre.col) <= radius;
  };
  img.fill_rect(l.grid_x, l.grid_y, r.cols() * c, r.rows() * c, kGridLine);
  for (int row = 0; row < r.rows(); ++row)
    for (int col = 0; col < r.cols(); ++col) {
      const bool wall = r.grid[static_cast<size_t>(row)][static_cast<size_t>(col)] == '#';
      const bool fov = in_fov(row, col);
      const uint8_t colour = wall ? (fov ? kWallFov : kWall) : (fov ? kFreeFov : kFree);
      img.fill_rect(l.x(col), l.y(row), c - gap, c - gap, colour);
    }
  if (fov_on) {
    const int r0 = std::max(centre.row - radius, 0),
              r1 = std::min(centre.row + radius, r.rows() - 1);
    const int c0 = std::max(centre.col - radius, 0),
              c1 = std::min(centre.col + radius, r.cols() - 1);
    img.outline_rect(l.x(c0), l.y(r0), (c1 - c0 + 1) * c, (r1 - r0 + 1) * c, 1, kFovBorder);
  }

  const int goal_inset = c / 4;
  for (size_t k = 0; k < r.goals.size(); ++k)
    if (f.goal_alive[k])
      img.fill_rect(l.x(r.goals[k].col) + goal_inset, l.y(r.goals[k].row) + goal_inset,
                    c - gap - 2 * goal_inset, c - gap - 2 * goal_inset, kGoal);

  const int n = static_cast<int>(f.agents.size());
  const int trail_inset = c / 3;
  for (int back = std::min(s.trail, t); back >= 1; --back)
    for (int i = 0; i < n; ++i) {
      const Cell& p = frames[static_cast<size_t>(t - back)].agents[static_cast<size_t>(i)];
      img.fill_rect(l.x(p.col) + trail_inset, l.y(p.row) + trail_inset, c - gap - 2 * trail_inset,
                    c - gap - 2 * trail_inset, static_cast<uint8_t>(kTrail0 + i % kAgentColours));
    }

  std::vector<bool> collided(static_cast<size_t>(n), false);
  for (int i : f.collisions) collided[static_cast<size_t>(i)] = true;
  const int agent_inset = c >= 6 ? 1 : 0;
  const int ring = std::max(2, c / 6);
  for (int i = 0; i < n; ++i) {
    const Cell& a = f.agents[static_cast<size_t>(i)];
    const int x = l.x(a.col) + agent_inset, y = l.y(a.row) + agent_inset;
    const int w = c - gap - 2 * agent_inset;
    img.fill_rect(x, y, w, w, static_cast<uint8_t>(kAgent0 + i % kAgentColours));
    if (collided[static_cast<size_t>(i)]) img.outline_rect(x, y, w, w, ring, kCollision);
    if (s.agent_ids && c >= 12 && i < 10)
      draw_text(img, x + (w - kGlyphWidth) / 2, y + (w - kGlyphHeight) / 2, std::to_string(i), 1,
                kBackground);
  }
  return img;
}

}  // namespace areq
