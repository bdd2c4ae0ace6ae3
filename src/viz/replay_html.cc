// The offline HTML replay viewer (see replay_html.h).
#include "viz/replay_html.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace areq {

using nlohmann::json;

std::string viewer_data_json(const std::vector<LoadedEpisode>& episodes,
                             const std::vector<int>& indices, const ReplayHtmlOptions& o) {
  if (indices.empty()) throw std::invalid_argument("the viewer needs at least one episode");
  json eps = json::array();
  size_t max_agents = 0;
  for (int k : indices) {
    if (k < 0 || k >= static_cast<int>(episodes.size()))
      throw std::invalid_argument("episode " + std::to_string(k) +
                                  " does not exist (the file has " +
                                  std::to_string(episodes.size()) + ")");
    const LoadedEpisode& e = episodes[static_cast<size_t>(k)];
    max_agents = std::max(max_agents, e.record.agents.size());
    eps.push_back(
        {{"index", k}, {"line", e.line}, {"record", json::parse(to_json_line(e.record))}});
  }
  ReplayStyle style;
  style.trail = o.trail;
  style.fov_agent = o.fov_agent;
  for (int k : indices) {
    const EpisodeRecord& record = episodes[static_cast<size_t>(k)].record;
    style.fov = record.fov > 0 ? record.fov : o.fov;  // the side the viewer draws (rec.fov || fov)
    validate_style(style, record);
  }
  if (o.delay_ms < 10 || o.delay_ms > 60000)
    throw std::invalid_argument("frame delay " + std::to_string(o.delay_ms) +
                                " ms is not in 10..60000");
  const std::vector<Rgb>& p = replay_palette();
  json agents = json::array(), trails = json::array();
  for (int i = 0; i < kAgentColours; ++i) {
    agents.push_back(to_hex(p[kAgent0 + i]));
    trails.push_back(to_hex(p[kTrail0 + i]));
  }
  const json palette = {{"background", to_hex(p[kBackground])},
                        {"text", to_hex(p[kText])},
                        {"free", to_hex(p[kFree])},
                        {"wall", to_hex(p[kWall])},
                        {"grid_line", to_hex(p[kGridLine])},
                        {"free_fov", to_hex(p[kFreeFov])},
                        {"wall_fov", to_hex(p[kWallFov])},
                        {"fov_border", to_hex(p[kFovBorder])},
                        {"goal", to_hex(p[kGoal])},
                        {"collision", to_hex(p[kCollision])},
                        {"agents", agents},
                        {"trails", trails}};
  const json data = {{"title", o.title},         {"source", o.source}, {"fov", o.fov},
                     {"fov_agent", o.fov_agent}, {"trail", o.trail},   {"delay_ms", o.delay_ms},
                     {"palette", palette},       {"episodes", eps}};
  return data.dump();
}

std::string viewer_html(const std::vector<LoadedEpisode>& episodes, const std::vector<int>& indices,
                        const ReplayHtmlOptions& options) {
  std::string data = viewer_data_json(episodes, indices, options);
  // Inside <script>, "</script>" or "<!--" would end or confuse the element. '<' occurs in JSON
  // text only inside strings, where \u003c means the same character.
  std::string escaped;
  escaped.reserve(data.size());
  for (char ch : data) {
    if (ch == '<')
      escaped += "\\u003c";
    else
      escaped += ch;
  }
  std::string page = kViewerTemplate;
  const std::string placeholder = kViewerDataPlaceholder;
  const size_t at = page.find(placeholder);
  if (at == std::string::npos || page.find(placeholder, at + 1) != std::string::npos)
    throw std::logic_error("the viewer template must hold the data placeholder exactly once");
  page.replace(at, placeholder.size(), escaped);
  return page;
}

void write_viewer_html(const std::string& path, const std::vector<LoadedEpisode>& episodes,
                       const std::vector<int>& indices, const ReplayHtmlOptions& options) {
  const std::string page = viewer_html(episodes, indices, options);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc | std::ios::binary);
    if (!out) throw std::runtime_error("cannot write '" + tmp + "'");
    out << page;
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw std::runtime_error("write to '" + tmp + "' failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
}

}  // namespace areq
