// Greedy nearest-goal heuristic (see greedy.h).
#include "plan/greedy.h"

#include "env/distance_field.h"

namespace areq {

void greedy_actions(const GapEnv& env, int32_t* actions) {
  static const int kDr[kNumActions] = {0, -1, 1, 0, 0};
  static const int kDc[kNumActions] = {0, 0, 0, -1, 1};
  const Grid& grid = env.grid();
  const int g = env.spec().n_goals;
  for (int i = 0; i < env.spec().n_agents; ++i) {
    const Cell me = env.agent_cells()[i];
    const int here = grid.index(me);
    int target = -1;
    int32_t best = 0;
    for (int k = 0; k < g; ++k) {
      if (env.goal_collected()[k]) continue;
      const int32_t d = env.geodesic(here, k);
      if (d != kUnreachable && (target < 0 || d < best)) target = k, best = d;
    }
    actions[i] = kStay;
    if (target < 0) continue;
    for (int a = kUp; a <= kRight; ++a) {
      const int r = me.row + kDr[a], c = me.col + kDc[a];
      if (!grid.blocked(r, c) && env.geodesic(grid.index(r, c), target) == best - 1) {
        actions[i] = a;
        break;
      }
    }
  }
}

}  // namespace areq
