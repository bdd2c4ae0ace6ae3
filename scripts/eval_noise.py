#!/usr/bin/env python3
"""How far the 32-episode test success of a run's final policy lies from its 512-episode one.

Usage: scripts/eval_noise.py SWEEP_OR_RUN_FOLDER...

Each argument is a run folder (it holds `metrics.csv`) or a folder of run folders, such as an
archived sweep (`docs/data/fig3-paper`, `docs/data/map_size-paper`). For every run it reads

- the last 32-episode test success in `metrics.csv` (the last row with a `test_success_rate`),
- the final 512-episode test success: `final_eval.json`, or, where a run has none, the last row
  of `eval_512.csv`,

checks that the run's `config.yaml` says 32 test episodes and that both figures are of the same
checkpoint (the same `t_env`), and prints one line per run: the run, `t_env`, the two figures and
their difference (32 minus 512). Then a summary over the runs: their number, the mean, sample
std, min and max of the differences, how many are negative, zero and positive, and the standard
error of the mean (sample std / sqrt(n)).

Python 3 standard library only.
"""

import csv
import json
import math
import os
import sys


def last_test_row(path):
    """The last row of metrics.csv with a test success: (t_env, success)."""
    last = None
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            value = row.get("test_success_rate", "")
            if value != "":
                last = (int(row["t_env"]), float(value))
    if last is None:
        raise ValueError(f"{path}: no row with a test_success_rate")
    return last


def test_nepisode(run):
    """The run's test_nepisode from its config.yaml (a top-level `key: value` line)."""
    path = os.path.join(run, "config.yaml")
    with open(path) as f:
        for line in f:
            if line.startswith("test_nepisode:"):
                return int(line.split(":", 1)[1].split("#", 1)[0])
    raise ValueError(f"{path}: no test_nepisode")


def final_512(run):
    """The final 512-episode figure: (t_env, success, episodes, source file)."""
    path = os.path.join(run, "final_eval.json")
    if os.path.exists(path):
        with open(path) as f:
            d = json.load(f)
        return int(d["t_env"]), float(d["test_success_rate"]), int(d["episodes"]), path
    path = os.path.join(run, "eval_512.csv")
    last = None
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            last = row
    if last is None:
        raise ValueError(f"{path}: no rows")
    return (int(last["t_env"]), float(last["test_success_rate"]), int(last["test_episodes"]),
            path)


def run_folders(arg):
    if os.path.exists(os.path.join(arg, "metrics.csv")):
        return [arg]
    runs = sorted(os.path.join(arg, d) for d in os.listdir(arg)
                  if os.path.exists(os.path.join(arg, d, "metrics.csv")))
    if not runs:
        raise ValueError(f"{arg}: neither a run folder nor a folder of run folders")
    return runs


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0 if argv else 2
    rows = []
    for arg in argv:
        for run in run_folders(arg):
            if test_nepisode(run) != 32:
                raise ValueError(f"{run}: test_nepisode is {test_nepisode(run)}, expected 32")
            t32, s32 = last_test_row(os.path.join(run, "metrics.csv"))
            t512, s512, episodes, source = final_512(run)
            if t32 != t512:
                print(f"{run}: the last 32-episode evaluation is at t_env {t32}, "
                      f"{os.path.basename(source)} at {t512}: not the same checkpoint",
                      file=sys.stderr)
                return 1
            if episodes != 512:
                print(f"{source}: {episodes} episodes, expected 512", file=sys.stderr)
                return 1
            rows.append((run, t32, s32, s512, s32 - s512))

    print("run\tt_env\tsuccess_32\tsuccess_512\tdiff")
    for run, t, s32, s512, d in rows:
        print(f"{run}\t{t}\t{s32:.3f}\t{s512:.3f}\t{d:+.3f}")

    diffs = [r[4] for r in rows]
    n = len(diffs)
    mean = sum(diffs) / n
    std = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (n - 1)) if n > 1 else float("nan")
    print()
    print(f"runs {n}")
    print(f"mean {mean:+.3f}  std {std:.3f}  min {min(diffs):+.3f}  max {max(diffs):+.3f}")
    print(f"negative {sum(d < 0 for d in diffs)}  zero {sum(d == 0 for d in diffs)}  "
          f"positive {sum(d > 0 for d in diffs)}")
    print(f"standard error of the mean {std / math.sqrt(n):.3f}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except (OSError, ValueError, KeyError) as e:
        print(f"eval_noise.py: {e}", file=sys.stderr)
        sys.exit(2)
