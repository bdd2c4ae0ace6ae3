#!/usr/bin/env python3
"""scripts/failures.py on hand-made episode records with hand-counted answers, on a bad line,
and on random-policy records written by `areq rollout` (the counts must add up).

Usage: failures_test.py SOURCE_DIR AREQ_BINARY
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

SOURCE_DIR, AREQ = sys.argv[1], sys.argv[2]
SCRIPT = os.path.join(SOURCE_DIR, "scripts", "failures.py")

# 5 x 7: a corridor loop around a wall block.
GRID = ["#######",
        "#.....#",
        "#.###.#",
        "#.....#",
        "#######"]


def record(goals, positions, collected_at):
    """One agent starting at (1, 1); positions[t] is where it is after step t + 1;
    collected_at maps a step number (1-based) to the goal ids collected then."""
    steps = [{"actions": [0], "agents": [list(p)], "collected": collected_at.get(t + 1, []),
              "collisions": [], "reward": -1.0} for t, p in enumerate(positions)]
    return {"seed": 0, "rows": 5, "cols": 7, "grid": GRID, "agents": [[1, 1]],
            "goals": goals, "steps": steps,
            "terminated": sum(len(v) for v in collected_at.values()) == len(goals)}


def run(lines):
    with tempfile.NamedTemporaryFile("w", suffix=".jsonl", delete=False) as f:
        f.write("\n".join(lines) + "\n")
    try:
        return subprocess.run([sys.executable, SCRIPT, f.name], capture_output=True,
                              text=True)
    finally:
        os.unlink(f.name)


class Failures(unittest.TestCase):
    def test_hand_counted_episodes(self):
        episodes = [
            # solved at step 1
            record([[1, 2]], [(1, 2)], {1: [0]}),
            # goal 1 left at (3, 5): 5 path cells from (1, 2) with 3 steps left (limit 4):
            # unreachable (an unsolved episode's length is the limit); the agent walks (1,3), (1,4), (1,5), ending 2 cells away: rate 1
            record([[1, 2], [3, 5]], [(1, 2), (1, 3), (1, 4), (1, 5)], {1: [0]}),
            # goal 1 left at (3, 1): 3 cells from (1, 2), 3 steps left: reachable; the agent
            # dithers and ends 3 cells away: rate 0
            record([[1, 2], [3, 1]], [(1, 2), (1, 2), (1, 3), (1, 2)], {1: [0]}),
            # two goals left
            record([[1, 2], [3, 1], [3, 5]], [(1, 2), (1, 2), (1, 2), (1, 2)], {1: [0]}),
            # goals 0 and 2 collected (steps 1 and 6), goal 1 at (3, 1) left, 4 cells from (3, 5)
            # with 2 steps left (limit 8): unreachable; the agent ends at (3, 3), 2 away: rate 1.
            # From the start (1, 1) the goals are 1, 2 and 6 cells away: goal 1 ranks 2nd
            # farthest. Nearest other goal: goal 0 3 cells (goal 1), goal 1 3 (goal 0), goal 2 4
            # (goal 1): goal 1 ranks 2nd most isolated.
            record([[1, 2], [3, 1], [3, 5]],
                   [(1, 2), (1, 3), (1, 4), (1, 5), (2, 5), (3, 5), (3, 4), (3, 3)],
                   {1: [0], 6: [2]}),
        ]
        out = run([json.dumps(e) for e in episodes])
        self.assertEqual(out.returncode, 0, out.stderr)
        got = json.loads(out.stdout)
        self.assertEqual(got["episodes"], 5)
        self.assertEqual(got["successes"], 1)
        self.assertEqual(got["failures_by_goals_left"], {"1": 3, "2": 1})
        one = got["one_left"]
        self.assertEqual(one["episodes"], 3)
        self.assertEqual(one["unreachable"], 2)
        self.assertEqual(one["reachable"], 1)
        self.assertAlmostEqual(one["t_last"], 8 / 3)  # (1 + 1 + 6) / 3
        self.assertAlmostEqual(one["distance_at_t_last"], 4.0)  # (5 + 3 + 4) / 3
        self.assertAlmostEqual(one["steps_left"], 8 / 3)  # (3 + 3 + 2) / 3
        self.assertAlmostEqual(one["approach_rate"], 2 / 3)  # (1 + 0 + 1) / 3
        # Two-goal episodes: the left goal is the farther (6 and 2 cells against 1) and, the
        # pair's distances being equal, ties for the most isolated.
        self.assertEqual(one["start_distance_rank"], {"1": 2, "2": 1})
        self.assertEqual(one["isolation_rank"], {"1": 2, "2": 1})

    def test_last_goal_phase(self):
        # With a 3x3 view (radius 1). Failed: goal 1 at (3, 1) left after step 1; the agent
        # starts steps 2, 3, 4 at (1, 2), (1, 2), (1, 3): path 3, 3, 4 (Manhattan 3, 3, 4), all
        # out of view; only step 4 ((1, 3) -> (1, 2)) brings it closer: rate 1/3.
        failed = record([[1, 2], [3, 1]], [(1, 2), (1, 2), (1, 3), (1, 2)], {1: [0]})
        # Solved: it walks (1, 2) -> (1, 1) -> (2, 1) -> (3, 1), path 3, 2, 1 at the starts of
        # steps 2-4, each step one closer; only at (2, 1) is the goal in view.
        solved = record([[1, 2], [3, 1]], [(1, 2), (1, 1), (2, 1), (3, 1)], {1: [0], 4: [1]})
        # A second agent farther from the last goal is not the one followed: it stays at (1, 5)
        # (path 6 to (3, 1)) while agent 0 walks as in `solved`.
        two = record([[1, 2], [3, 1]], [(1, 2), (1, 1), (2, 1), (3, 1)], {1: [0], 4: [1]})
        two["agents"].append([1, 5])
        for s in two["steps"]:
            s["agents"].append([1, 5])
            s["actions"].append(0)
        for e in (failed, solved, two):
            e["fov"] = 3
        out = run([json.dumps(e) for e in (failed, solved, two)])
        self.assertEqual(out.returncode, 0, out.stderr)
        phase = json.loads(out.stdout)["last_goal_phase"]
        self.assertEqual(set(phase), {"solved", "failed"})
        f = phase["failed"]["out_of_view"]
        self.assertEqual(f["steps"], 3)
        self.assertAlmostEqual(f["shortest_path_move_rate"], 1 / 3)
        self.assertAlmostEqual(f["path_distance"], 10 / 3)
        self.assertAlmostEqual(f["manhattan_distance"], 10 / 3)
        self.assertNotIn("in_view", phase["failed"])
        so, si = phase["solved"]["out_of_view"], phase["solved"]["in_view"]
        self.assertEqual((so["steps"], si["steps"]), (4, 2))  # two episodes each
        self.assertEqual((so["shortest_path_move_rate"], si["shortest_path_move_rate"]), (1, 1))
        self.assertAlmostEqual(so["path_distance"], 2.5)  # 3 and 2, twice
        self.assertAlmostEqual(si["manhattan_distance"], 1.0)
        # In view only at (2, 1), path 1 = Manhattan 1, in `solved` and `two`: detour 0, 2 steps.
        self.assertEqual(json.loads(out.stdout)["last_goal_in_view_by_detour"],
                         {"0": {"steps": 2, "shortest_path_move_rate": 1.0}})

    def test_detour_groups(self):
        # With the default 11x11 view every cell of the 5x7 map is in view; goal 1 at (3, 3)
        # lies below the wall block, so paths to it detour around the block. Nobody collects it.
        e = record([[1, 2], [3, 3]], [(1, 2), (1, 3), (1, 4), (1, 3)], {1: [0]})
        out = run([json.dumps(e)])
        self.assertEqual(out.returncode, 0, out.stderr)
        got = json.loads(out.stdout)["last_goal_in_view_by_detour"]
        # Starts of steps 2, 3, 4: (1, 2) path 5 / Manhattan 3 (detour 2, moves to (1, 3): path
        # 6, not closer); (1, 3) path 6 / Manhattan 2 (detour 4, to (1, 4): path 5, closer);
        # (1, 4) path 5 / Manhattan 3 (detour 2, back to (1, 3): not closer).
        self.assertEqual(got, {"2": {"steps": 2, "shortest_path_move_rate": 0.0},
                               "4-6": {"steps": 1, "shortest_path_move_rate": 1.0}})

    def test_a_bad_line_is_named(self):
        good = json.dumps(record([[1, 2]], [(1, 2)], {1: [0]}))
        out = run([good, '{"grid": ["#"]'])
        self.assertNotEqual(out.returncode, 0)
        self.assertIn("line 2 is not an episode record", out.stderr)

    def test_bad_input_exits_2_with_one_line(self):
        good = record([[1, 2]], [(1, 2)], {1: [0]})
        wall_goal = dict(good, goals=[[0, 0], [9, 9]])  # (9, 9) lies outside the 5 x 7 grid
        bad_collected = dict(good, steps=[dict(good["steps"][0], collected=[3])])
        cases = {
            "no episode records": [""],
            "'goals' must be [row, col] cells inside the 5x7 grid": [json.dumps(wall_goal)],
            "step 1: 'collected' must be goal ids in [0, 1)": [json.dumps(bad_collected)],
            "expected a JSON object": ["[1, 2, 3]"],
        }
        for message, lines in cases.items():
            out = run(lines)
            self.assertEqual(out.returncode, 2, (message, out.stderr))
            self.assertIn(message, out.stderr)
            self.assertEqual(len(out.stderr.strip().splitlines()), 1, out.stderr)

    def test_binary_garbage_is_named_not_a_traceback(self):
        with tempfile.NamedTemporaryFile("wb", suffix=".jsonl", delete=False) as f:
            f.write(bytes(range(256)) * 4)
        try:
            out = subprocess.run([sys.executable, SCRIPT, f.name], capture_output=True, text=True)
        finally:
            os.unlink(f.name)
        self.assertEqual(out.returncode, 2, out.stderr)
        self.assertIn("is not a text file of episode records", out.stderr)
        self.assertNotIn("Traceback", out.stderr)

    def test_random_policy_records_add_up(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "r.jsonl")
            subprocess.run([AREQ, "rollout", "--scenario", "small", "--episodes", "20", "--seed",
                            "3", "--out", path], check=True, capture_output=True)
            out = subprocess.run([sys.executable, SCRIPT, path], capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        got = json.loads(out.stdout)
        self.assertEqual(got["episodes"], 20)
        self.assertEqual(got["successes"] + sum(got["failures_by_goals_left"].values()), 20)
        if "one_left" in got:
            one = got["one_left"]
            self.assertEqual(one["episodes"], got["failures_by_goals_left"]["1"])
            self.assertEqual(one["reachable"] + one["unreachable"], one["episodes"])
            self.assertLessEqual(abs(one["approach_rate"]), 1.0 + 1e-9)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
