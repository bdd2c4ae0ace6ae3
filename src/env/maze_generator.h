// The PRIMAL2 maze generator (Damani et al. 2021, the paper's [18]), reimplemented from its
// description in DESIGN §2: odd side 2*floor(size/2)+3 with a wall ring, wall seeds on
// even-coordinate cells, each grown by `wall_components` random-walk steps of length 2 that keep
// going straight with probability `go_straight`.
#pragma once

#include "env/grid.h"
#include "env/rng.h"

namespace areq {

struct MazeParams {
  int size_min = 20;
  int size_max = 20;
  double density_min = 0.2;  // the default scenario's values (configs/scenarios/default.yaml)
  double density_max = 0.4;
  int wall_components_min = 1;
  int wall_components_max = 8;
  double go_straight = 0.8;
};

// The side length the generator uses for a drawn `size`.
inline int maze_side(int size) { return 2 * (size / 2) + 3; }

// Generates one maze. Draws, in order: size, density, wall_components, then the seeds and walks.
Grid generate_maze(const MazeParams& params, Rng& rng);

}  // namespace areq
