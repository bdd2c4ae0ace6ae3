// `areq replay`: recorded episodes as an animated GIF or an offline HTML viewer
// (viz/replay_gif.h, viz/replay_html.h).
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/commands.h"
#include "viz/replay_episodes.h"
#include "viz/replay_gif.h"
#include "viz/replay_html.h"

namespace areq {

namespace {

constexpr int kDefaultFov = 11;  // the paper's 11x11 view, for records that do not say

struct ReplayArgs {
  std::string file;
  std::string out;
  int episode = -1;  // -1: every episode (HTML) or the first (GIF)
  int fov = 0;       // 0: each record's own "fov" (11 for records without one)
  int fov_agent = -1;
  int cell = 12;
  int trail = 3;
  int delay_ms = 200;
};

int run_replay(const ReplayArgs& a) {
  const std::string ext = std::filesystem::path(a.out).extension().string();
  if (ext != ".gif" && ext != ".html")
    throw std::invalid_argument("output '" + a.out + "': expected a .gif or .html file name");
  if (a.fov > 0 && a.fov % 2 == 0)
    throw std::invalid_argument("--fov " + std::to_string(a.fov) +
                                ": expected an odd field-of-view side (11 for an 11x11 view)");
  std::vector<LoadedEpisode> episodes = load_replay_episodes(a.file);
  // The field-of-view side: --fov when given, else the record's, else the paper's 11.
  for (LoadedEpisode& e : episodes) {
    if (a.fov > 0) e.record.fov = a.fov;
    if (e.record.fov <= 0) e.record.fov = kDefaultFov;
  }
  if (a.episode >= static_cast<int>(episodes.size()))
    throw std::invalid_argument("--episode " + std::to_string(a.episode) + ": '" + a.file +
                                "' holds episodes 0.." + std::to_string(episodes.size() - 1));
  if (ext == ".gif") {
    const int k = a.episode < 0 ? 0 : a.episode;
    ReplayGifOptions o;
    o.style.cell = a.cell;
    o.style.fov = episodes[static_cast<size_t>(k)].record.fov;
    o.style.fov_agent = a.fov_agent;
    o.style.trail = a.trail;
    o.delay_ms = a.delay_ms;
    write_replay_gif(episodes[static_cast<size_t>(k)].record, a.out, o);
    std::cout << "wrote " << a.out << ": episode " << k << " of " << episodes.size() << ", "
              << episodes[static_cast<size_t>(k)].record.steps.size() + 1 << " frames\n";
    return 0;
  }
  std::vector<int> indices;
  if (a.episode >= 0) {
    indices.push_back(a.episode);
  } else {
    for (int k = 0; k < static_cast<int>(episodes.size()); ++k) indices.push_back(k);
  }
  ReplayHtmlOptions o;
  o.source = std::filesystem::path(a.file).filename().string();
  o.fov = kDefaultFov;  // the page's fallback; every record carries its own side now
  o.fov_agent = a.fov_agent;
  o.trail = a.trail;
  o.delay_ms = a.delay_ms;
  write_viewer_html(a.out, episodes, indices, o);
  std::cout << "wrote " << a.out << ": " << indices.size() << " episode(s)\n";
  return 0;
}

}  // namespace

Command add_replay_command(CLI::App& app) {
  auto a = std::make_shared<ReplayArgs>();
  CLI::App* sub = app.add_subcommand(
      "replay", "Recorded episodes (rollout --out, eval --record) as a GIF or an HTML viewer");
  sub->add_option("file", a->file, "Episode records, one JSON object per line (.jsonl)")
      ->required();
  sub->add_option("-o,--out", a->out, "OUT.gif (one episode) or OUT.html (viewer)")->required();
  sub->add_option("--episode", a->episode,
                  "0-based episode (line order) to show; GIF default 0, HTML default all")
      ->check(CLI::Range(0, 1 << 30));
  sub->add_option("--fov", a->fov,
                  "Field-of-view side (odd); default: each record's own, 11 where it has none")
      ->check(CLI::PositiveNumber);
  sub->add_option("--fov-agent", a->fov_agent,
                  "Agent whose field of view is shown (-1: none; the HTML viewer can switch)")
      ->capture_default_str();
  sub->add_option("--cell", a->cell, "GIF: pixels per grid cell (2..64)")->capture_default_str();
  sub->add_option("--trail", a->trail, "Previous cells drawn behind each agent")
      ->capture_default_str();
  sub->add_option("--delay-ms", a->delay_ms, "Milliseconds per step")->capture_default_str();
  return [a] { return run_replay(*a); };
}

}  // namespace areq
