// The naive reference for GAP observations and state (DESIGN §2): what the
// paper describes, done the direct way. s_geodesic runs one A* search per agent-goal pair on
// every call; local maps are read cell by cell with bounds checks; local goals, the sector
// distances and the goal channel come from scanning every goal, with sectors from atan2.
// It writes exactly what GapEnv::write_observations writes, so it doubles as an independent
// check of the fast path in the tests.
#pragma once

#include "env/gap_env.h"

namespace areq {

// Length of a shortest 4-connected path from `from` to `to` over free cells (A* with the
// Manhattan heuristic), or -1 when there is none.
int astar_distance(const Grid& grid, Cell from, Cell to);

// Same outputs as env.write_observations(out); needs no distance fields.
void write_observations_naive(const GapEnv& env, const ObsOut& out);

}  // namespace areq
