// Breadth-first distance fields (DESIGN §2, s_geodesic).
#include "env/distance_field.h"

#include <algorithm>

namespace areq {

void bfs_distance_field(const Grid& grid, Cell source, std::vector<int32_t>& dist,
                        std::vector<int32_t>& queue) {
  const int n = grid.num_cells();
  const int cols = grid.cols();
  dist.assign(static_cast<size_t>(n), kUnreachable);
  if (grid.blocked(source)) return;
  queue.resize(static_cast<size_t>(n));
  const uint8_t* blocked = grid.blocked_cells().data();
  size_t head = 0, tail = 0;
  const int start = grid.index(source);
  dist[start] = 0;
  queue[tail++] = start;
  while (head < tail) {
    const int idx = queue[head++];
    const int next = dist[idx] + 1;
    const int row = idx / cols, col = idx - row * cols;
    // Neighbours up, down, left, right; bounds checked explicitly (maps need not have a wall ring).
    if (row > 0 && !blocked[idx - cols] && dist[idx - cols] < 0) {
      dist[idx - cols] = next;
      queue[tail++] = idx - cols;
    }
    if (row + 1 < grid.rows() && !blocked[idx + cols] && dist[idx + cols] < 0) {
      dist[idx + cols] = next;
      queue[tail++] = idx + cols;
    }
    if (col > 0 && !blocked[idx - 1] && dist[idx - 1] < 0) {
      dist[idx - 1] = next;
      queue[tail++] = idx - 1;
    }
    if (col + 1 < cols && !blocked[idx + 1] && dist[idx + 1] < 0) {
      dist[idx + 1] = next;
      queue[tail++] = idx + 1;
    }
  }
}

}  // namespace areq
