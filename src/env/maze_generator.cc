// PRIMAL2-style maze generation (DESIGN §2 steps 1-3).
#include "env/maze_generator.h"

#include <cmath>
#include <vector>

namespace areq {

namespace {
// Directions: 0 up, 1 down, 2 left, 3 right. reverse(d) = d ^ 1.
const int kDr[4] = {-1, 1, 0, 0};
const int kDc[4] = {0, 0, -1, 1};
}  // namespace

Grid generate_maze(const MazeParams& params, Rng& rng) {
  const int size = static_cast<int>(rng.uniform_int(params.size_min, params.size_max));
  const double density = params.density_min == params.density_max
                             ? params.density_min
                             : rng.uniform_real(params.density_min, params.density_max);
  const int components =
      static_cast<int>(rng.uniform_int(params.wall_components_min, params.wall_components_max));

  const int side = maze_side(size);
  Grid grid(side, side);
  for (int i = 0; i < side; ++i) {
    grid.set_blocked(0, i, true);
    grid.set_blocked(side - 1, i, true);
    grid.set_blocked(i, 0, true);
    grid.set_blocked(i, side - 1, true);
  }

  // Even coordinates 0, 2, ..., side-1 (side is odd, so side-1 is even).
  const int even_count = (side - 1) / 2 + 1;
  const int seeds = static_cast<int>(std::floor(side * side * density / components));
  for (int s = 0; s < seeds; ++s) {
    int row = 2 * static_cast<int>(rng.below(static_cast<uint64_t>(even_count)));
    int col = 2 * static_cast<int>(rng.below(static_cast<uint64_t>(even_count)));
    grid.set_blocked(row, col, true);
    int last_dir = -1;
    for (int step = 0; step < components; ++step) {
      int dir;
      if (last_dir < 0) {
        dir = static_cast<int>(rng.below(4));
      } else if (rng.uniform01() < params.go_straight) {
        dir = last_dir;
      } else {
        // One of the two perpendicular directions, uniformly (never the reverse).
        const int turn = static_cast<int>(rng.below(2));
        dir = last_dir < 2 ? 2 + turn : turn;
      }
      last_dir = dir;
      const int r2 = row + 2 * kDr[dir], c2 = col + 2 * kDc[dir];
      if (!grid.in_bounds(r2, c2) || grid.blocked(r2, c2)) continue;  // spent in place
      grid.set_blocked(row + kDr[dir], col + kDc[dir], true);
      grid.set_blocked(r2, c2, true);
      row = r2;
      col = c2;
    }
  }
  return grid;
}

}  // namespace areq
