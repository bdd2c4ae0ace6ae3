#!/usr/bin/env python3
"""Where greedy test episodes fail: reads episode records (`areq eval --record FILE.jsonl`,
the environment's record format, DESIGN §2) and prints one JSON object.

- `episodes`, `successes`, and `failures_by_goals_left` ({"1": count, "2": ...});
- for the failures with exactly one goal left (`one_left`): when the last collected goal fell
  (`t_last`, mean), the path distance from the nearest agent to the remaining goal at that step
  (`distance_at_t_last`, mean, by BFS on the record's grid) against the steps left
  (`steps_left`, mean); `unreachable` counts the episodes where no agent could have reached the
  goal in the steps left even on a shortest path, `reachable` the others; `approach_rate` is
  the mean over episodes of (distance at t_last - distance at the end) / steps left, i.e. how
  many path cells per step the team closed (1.0 = the nearest agent walks a shortest path);
  `start_distance_rank` counts the episodes by the remaining goal's rank among all the
  episode's goals by path distance to the nearest agent at the start (1 = the farthest), and
  `isolation_rank` by its rank by path distance to the nearest other goal (1 = the most
  isolated); a rank is 1 + the number of goals strictly farther / more isolated;
- `last_goal_phase`, over every episode's steps taken while exactly one goal is left, split by
  the episode's outcome (`solved`, `failed`) and by whether the goal lies inside the field of
  view (the record's `fov`, 11 where it has none) of the agent nearest to it by path (the
  lowest id on a tie) at the step's start (`in_view`, `out_of_view`): `steps`, and for that
  agent `shortest_path_move_rate` (the fraction of steps after which it is one path cell
  closer), `path_distance` and `manhattan_distance` (means at the step's start). A path
  distance well above the Manhattan one means the way to the goal detours around walls;
- `last_goal_in_view_by_detour`: the same steps where the goal is in that agent's view, solved
  and failed episodes together, grouped by the detour, path distance - Manhattan distance (even
  on a 4-connected grid: "0", "2", "4-6", "8+"): `steps` and `shortest_path_move_rate`.

An unsolved episode always runs to the scenario's episode_limit, so its number of steps is the
limit; no scenario is needed.

Usage: scripts/failures.py RECORDS.jsonl
"""
import argparse
import collections
import json
import sys


def fail(message):
    """One line on stderr and exit code 2 (bad input), as every areq command."""
    print(f"failures.py: {message}", file=sys.stderr)
    sys.exit(2)


def is_cell(value, rows, cols):
    return (isinstance(value, list) and len(value) == 2
            and all(isinstance(x, int) and not isinstance(x, bool) for x in value)
            and 0 <= value[0] < rows and 0 <= value[1] < cols)


def record_problem(record):
    """What makes a parsed JSON value not an episode record this script can read, or None."""
    if not isinstance(record, dict):
        return "expected a JSON object"
    for key in ("grid", "agents", "goals", "steps"):
        if not isinstance(record.get(key), list):
            return f"'{key}' is missing or not a list"
    grid = record["grid"]
    if not grid or not all(isinstance(r, str) and r and len(r) == len(grid[0])
                           and set(r) <= {"#", "."} for r in grid):
        return "'grid' must be equal-length strings of '#' and '.'"
    rows, cols = len(grid), len(grid[0])
    agents, goals = record["agents"], record["goals"]
    for key, cells in (("agents", agents), ("goals", goals)):
        if not cells or not all(is_cell(c, rows, cols) for c in cells):
            return f"'{key}' must be [row, col] cells inside the {rows}x{cols} grid"
    for t, step in enumerate(record["steps"], 1):
        if not isinstance(step, dict):
            return f"step {t} is not an object"
        if (not isinstance(step.get("agents"), list) or len(step["agents"]) != len(agents)
                or not all(is_cell(c, rows, cols) for c in step["agents"])):
            return f"step {t}: 'agents' must be {len(agents)} cells inside the grid"
        collected = step.get("collected")
        if (not isinstance(collected, list) or not all(
                isinstance(g, int) and not isinstance(g, bool) and 0 <= g < len(goals)
                for g in collected)):
            return f"step {t}: 'collected' must be goal ids in [0, {len(goals)})"
    if "fov" in record and not (isinstance(record["fov"], int) and record["fov"] >= 1):
        return "'fov' must be an integer >= 1"
    return None


def path_distances(grid, source):
    """BFS over free cells ('#' is a wall) from source; returns {(row, col): steps}."""
    rows, cols = len(grid), len(grid[0])
    dist = {source: 0}
    queue = collections.deque([source])
    while queue:
        r, c = queue.popleft()
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = (r + dr, c + dc)
            if 0 <= n[0] < rows and 0 <= n[1] < cols and grid[n[0]][n[1]] != "#" and n not in dist:
                dist[n] = dist[(r, c)] + 1
                queue.append(n)
    return dist


def counts(values):
    """{"value": how often} in increasing order of the (integer) values."""
    return {str(k): v for k, v in sorted(collections.Counter(values).items())}


def last_goal_steps(record, goals, steps, collected_at, field):
    """(outcome, view, moved closer, path distance, Manhattan distance) per step taken while
    exactly one goal is left, for the agent nearest to it by path at the step's start;
    field(g) is goal g's path-distance map."""
    radius = record.get("fov", 11) // 2
    outcome = "solved" if len(collected_at) == len(goals) else "failed"
    out = []
    positions = record["agents"]
    for t, step in enumerate(steps, 1):  # positions: where the agents start step t
        left = [g for g in range(len(goals)) if collected_at.get(g, t) >= t]
        if len(left) == 1:
            g = left[0]
            dist = field(g)
            here = [dist.get(tuple(a), float("inf")) for a in positions]
            i = min(range(len(positions)), key=lambda a: (here[a], a))
            (r, c), (gr, gc) = positions[i], goals[g]
            view = "in_view" if abs(gr - r) <= radius and abs(gc - c) <= radius else "out_of_view"
            closer = dist.get(tuple(step["agents"][i]), float("inf")) == here[i] - 1
            out.append((outcome, view, closer, here[i], abs(gr - r) + abs(gc - c)))
        positions = step["agents"]
    return out


def analyse(lines):
    goals_left = []  # per unsolved episode
    one_left = []
    phase = []  # last_goal_steps of every episode
    episodes = successes = 0
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except ValueError as e:
            fail(f"line {number} is not an episode record (not JSON: {e})")
        problem = record_problem(record)
        if problem:
            fail(f"line {number} is not an episode record ({problem})")
        grid, goals, steps = record["grid"], record["goals"], record["steps"]
        episodes += 1
        collected_at = {}
        for t, step in enumerate(steps, 1):
            for g in step["collected"]:
                collected_at[g] = t
        left = [g for g in range(len(goals)) if g not in collected_at]
        fields = {}  # goal id -> its path-distance map, computed once per record

        def field(g):
            if g not in fields:
                fields[g] = path_distances(grid, tuple(goals[g]))
            return fields[g]

        phase += last_goal_steps(record, goals, steps, collected_at, field)
        if not left:
            successes += 1
            continue
        goals_left.append(len(left))
        if len(left) != 1 or not collected_at:
            continue
        goal_dist = [field(g) for g in range(len(goals))]
        dist = goal_dist[left[0]]
        t_last = max(collected_at.values())
        def nearest(t):  # t >= 1: the path distance of the nearest agent after step t
            return min(dist.get(tuple(a), float("inf")) for a in steps[t - 1]["agents"])
        steps_left = len(steps) - t_last
        d_last, d_end = nearest(t_last), nearest(len(steps))
        start = [min(d.get(tuple(a), float("inf")) for a in record["agents"]) for d in goal_dist]
        isolation = [min((goal_dist[g].get(tuple(goals[o]), float("inf"))
                          for o in range(len(goals)) if o != g), default=float("inf"))
                     for g in range(len(goals))]
        def rank(values):  # 1 + how many goals have a strictly larger value than the left one
            return 1 + sum(v > values[left[0]] for v in values)
        one_left.append((t_last, d_last, steps_left, d_end, rank(start), rank(isolation)))
    if episodes == 0:
        fail("no episode records in the file")
    summary = {"episodes": episodes, "successes": successes,
               "failures_by_goals_left": counts(goals_left)}
    if one_left:
        n = len(one_left)
        summary["one_left"] = {
            "episodes": n,
            "t_last": sum(o[0] for o in one_left) / n,
            "distance_at_t_last": sum(o[1] for o in one_left) / n,
            "steps_left": sum(o[2] for o in one_left) / n,
            "unreachable": sum(1 for o in one_left if o[1] > o[2]),
            "reachable": sum(1 for o in one_left if o[1] <= o[2]),
            "approach_rate": sum((o[1] - o[3]) / max(o[2], 1) for o in one_left) / n,
            "start_distance_rank": counts(o[4] for o in one_left),
            "isolation_rank": counts(o[5] for o in one_left),
        }
    if phase:
        summary["last_goal_phase"] = {}
        for outcome in ("solved", "failed"):
            for view in ("in_view", "out_of_view"):
                rows = [p for p in phase if p[0] == outcome and p[1] == view]
                if not rows:
                    continue
                n = len(rows)
                summary["last_goal_phase"].setdefault(outcome, {})[view] = {
                    "steps": n,
                    "shortest_path_move_rate": sum(p[2] for p in rows) / n,
                    "path_distance": sum(p[3] for p in rows) / n,
                    "manhattan_distance": sum(p[4] for p in rows) / n,
                }
        detour = {}
        for p in phase:
            if p[1] != "in_view":
                continue
            extra = p[3] - p[4]
            key = "0" if extra == 0 else "2" if extra == 2 else "4-6" if extra <= 6 else "8+"
            steps, closer = detour.get(key, (0, 0))
            detour[key] = (steps + 1, closer + p[2])
        summary["last_goal_in_view_by_detour"] = {
            key: {"steps": detour[key][0], "shortest_path_move_rate": detour[key][1] / detour[key][0]}
            for key in ("0", "2", "4-6", "8+") if key in detour}
    return summary


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("records", help="episode records, one JSON object per line")
    args = parser.parse_args()
    try:
        with open(args.records, encoding="utf-8") as f:
            lines = f.readlines()
    except OSError as e:
        fail(f"cannot read {args.records}: {e.strerror}")
    except UnicodeDecodeError as e:
        fail(f"{args.records} is not a text file of episode records (byte {e.start}: {e.reason})")
    json.dump(analyse(lines), sys.stdout)
    print()


if __name__ == "__main__":
    main()
