// Geodesic distance fields for the centralized-training state s_geodesic (paper §4.4).
// The paper runs A* for every agent-goal pair every step; the map is static, so one BFS from
// each goal at reset gives every agent's distance by look-up (DESIGN §2).
#pragma once

#include <cstdint>
#include <vector>

#include "env/grid.h"

namespace areq {

constexpr int32_t kUnreachable = -1;

// Fills `dist` (resized to grid.num_cells()) with 4-connected shortest-path lengths from
// `source` over free cells; blocked or unreachable cells get kUnreachable. `queue` is scratch
// space, passed in so repeated calls do not allocate.
void bfs_distance_field(const Grid& grid, Cell source, std::vector<int32_t>& dist,
                        std::vector<int32_t>& queue);

}  // namespace areq
