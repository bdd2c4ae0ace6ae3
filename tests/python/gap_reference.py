"""An independent NumPy/pure-Python reading of DESIGN §2's observation and state, computed from
an episode record's grid, positions and goals (not from the env's arrays), for the tests."""

import math
from collections import deque

import numpy as np


def sector_of(drow: int, dcol: int) -> int:
    """Sector k covers [45k, 45k+45) degrees of atan2(-drow, dcol)."""
    angle = math.degrees(math.atan2(-drow, dcol)) % 360.0
    if drow == 0 or dcol == 0 or abs(drow) == abs(dcol):  # exactly on a boundary
        return int(round(angle / 45.0)) % 8
    return int(angle // 45.0)


def bfs(grid, start):
    """Shortest path lengths from `start` over free cells; -1 where unreachable."""
    rows, cols = len(grid), len(grid[0])
    dist = np.full((rows, cols), -1, dtype=np.int64)
    dist[start] = 0
    queue = deque([start])
    while queue:
        r, c = queue.popleft()
        for nr, nc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= nr < rows and 0 <= nc < cols and grid[nr][nc] == "." and dist[nr, nc] < 0:
                dist[nr, nc] = dist[r, c] + 1
                queue.append((nr, nc))
    return dist


class Reference:
    """Observations and state of one episode's map; call with the current positions."""

    def __init__(self, grid, goals, fov=11, max_local_goals=16):
        self.grid, self.goals = grid, [tuple(g) for g in goals]
        self.rows, self.cols = len(grid), len(grid[0])
        self.fov, self.R, self.K = fov, fov // 2, max_local_goals
        self.fields = [bfs(grid, g) for g in self.goals]

    def _blocked(self, r, c):
        return not (0 <= r < self.rows and 0 <= c < self.cols) or self.grid[r][c] != "."

    def _view(self, i, agents, collected, channels):
        R, f = self.R, self.fov
        out = np.zeros((channels, f, f), dtype=np.float32)
        r0, c0 = agents[i]
        for dr in range(-R, R + 1):
            for dc in range(-R, R + 1):
                out[0, dr + R, dc + R] = self._blocked(r0 + dr, c0 + dc)
        for j, (r, c) in enumerate(agents):
            if j != i and abs(r - r0) <= R and abs(c - c0) <= R:
                out[1, r - r0 + R, c - c0 + R] = 1
        if channels == 3:
            for k, (r, c) in enumerate(self.goals):
                if k not in collected and abs(r - r0) <= R and abs(c - c0) <= R:
                    out[2, r - r0 + R, c - c0 + R] = 1
        return out

    def observation(self, agents, collected):
        """(local_map, local_goals, local_goals_count, goal_dist) for every agent."""
        agents = [tuple(a) for a in agents]
        n, R, K = len(agents), self.R, self.K
        local_map = np.stack([self._view(i, agents, collected, 2) for i in range(n)])
        local_goals = np.zeros((n, K, 2), dtype=np.float32)
        count = np.zeros(n, dtype=np.int32)
        goal_dist = np.full((n, 8), -1.0)
        diagonal = math.hypot(self.rows, self.cols)
        for i, (r0, c0) in enumerate(agents):
            seen = []
            for k, (r, c) in enumerate(self.goals):
                if k in collected:
                    continue
                dr, dc = r - r0, c - c0
                if abs(dr) <= R and abs(dc) <= R:
                    seen.append((dr * dr + dc * dc, k, dr, dc))
                s, d = sector_of(dr, dc), math.hypot(dr, dc) / diagonal
                if goal_dist[i, s] < 0 or d < goal_dist[i, s]:
                    goal_dist[i, s] = d
            seen.sort()
            for slot, (_, _, dr, dc) in enumerate(seen[:K]):
                local_goals[i, slot] = (dr / R, dc / R)
            count[i] = min(len(seen), K)
        return local_map, local_goals, count, goal_dist.astype(np.float32)

    def state(self, agents, collected):
        """[s_geodesic (n*g), s_map (n*3*fov*fov)]."""
        agents = [tuple(a) for a in agents]
        scale = self.rows + self.cols  # GapEnv's geodesic_scale
        geo = np.array(
            [[-1.0 if k in collected else self.fields[k][a] / scale for k in range(len(self.goals))]
             for a in agents])
        maps = np.stack([self._view(i, agents, collected, 3) for i in range(len(agents))])
        return np.concatenate([geo.ravel(), maps.ravel()]).astype(np.float32)


def assert_observation(obs_by_agent, agent_names, reference, agents, collected):
    """Checks a GapEnv observation dict against the reference."""
    local_map, local_goals, count, goal_dist = reference.observation(agents, collected)
    for i, name in enumerate(agent_names):
        o = obs_by_agent[name]
        np.testing.assert_array_equal(o["local_map"], local_map[i], err_msg=f"{name} local_map")
        np.testing.assert_allclose(o["local_goals"], local_goals[i], rtol=0, atol=1e-6,
                                   err_msg=f"{name} local_goals")
        assert int(o["local_goals_count"]) == count[i], f"{name} local_goals_count"
        np.testing.assert_allclose(o["goal_dist"], goal_dist[i], rtol=0, atol=1e-6,
                                   err_msg=f"{name} goal_dist")
