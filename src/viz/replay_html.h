// `areq replay ... -o OUT.html`: a self-contained offline viewer of recorded
// episodes — one HTML file with inline CSS and JavaScript (viz/viewer.html) and the episode
// records embedded as JSON. It draws on a canvas: walls, agents in distinct colours with trails,
// goals until collected, a selectable agent's field of view, step counter, reward and collisions;
// play/pause, step, a scrubber, an episode selector and keyboard shortcuts. For tests it exposes
// `window.viewer` (see docs/viewer.md).
#pragma once

#include <string>
#include <vector>

#include "viz/replay_episodes.h"
#include "viz/replay_raster.h"

namespace areq {

struct ReplayHtmlOptions {
  std::string title = "areq replay";
  std::string source;  // shown in the page: the file the episodes came from
  int fov = 11;        // field-of-view side for records that do not carry their own "fov"
  int fov_agent = -1;  // agent whose field of view is shown at first; -1 for none
  int trail = 3;
  int delay_ms = 200;  // playback speed
};

// The page's data: {"title", "source", "fov", "trail", "delay_ms", "fov_agent", "palette",
// "episodes": [{"index", "line", "record": <episode record>}]} as JSON text.
std::string viewer_data_json(const std::vector<LoadedEpisode>& episodes,
                             const std::vector<int>& indices, const ReplayHtmlOptions& options);
// The whole page (the template with the data spliced in; '<' escaped in the JSON).
std::string viewer_html(const std::vector<LoadedEpisode>& episodes, const std::vector<int>& indices,
                        const ReplayHtmlOptions& options);
// Writes viewer_html() to `path` (via `path + ".tmp"` and a rename).
void write_viewer_html(const std::string& path, const std::vector<LoadedEpisode>& episodes,
                       const std::vector<int>& indices, const ReplayHtmlOptions& options);

// The page template, compiled in from viz/viewer.html (defined in the generated
// viewer_template.cc); it holds the placeholder kViewerDataPlaceholder once.
extern const char* const kViewerTemplate;
extern const char* const kViewerDataPlaceholder;

}  // namespace areq
