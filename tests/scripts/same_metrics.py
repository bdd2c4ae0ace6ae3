#!/usr/bin/env python3
"""Whether two runs logged the same metrics: every row and every column of RUN_A/metrics.csv and
RUN_B/metrics.csv but the timing ones (steps_per_s, updates_per_s, wall_time_s, time_*), cell
for cell as written. Also checks that each file's t_env column strictly increases (no row
duplicated by a resume). Exit 0 when equal; else one line naming the first difference, exit 1.

Usage: same_metrics.py RUN_A RUN_B
"""
import csv
import os
import sys


def rows(run):
    with open(os.path.join(run, "metrics.csv"), newline="") as f:
        table = list(csv.reader(f))
    header, body = table[0], table[1:]
    keep = [i for i, name in enumerate(header)
            if name not in ("steps_per_s", "updates_per_s", "wall_time_s")
            and not name.startswith("time_")]
    t = [float(r[0]) for r in body]
    if any(b <= a for a, b in zip(t, t[1:])):
        sys.exit(f"same_metrics.py: {run}/metrics.csv: t_env does not strictly increase: {t}")
    return [header[i] for i in keep], [[r[i] for i in keep] for r in body]


def main():
    (ha, ra), (hb, rb) = rows(sys.argv[1]), rows(sys.argv[2])
    if ha != hb:
        sys.exit(f"same_metrics.py: other columns: {ha} vs {hb}")
    if len(ra) != len(rb):
        sys.exit(f"same_metrics.py: {len(ra)} rows vs {len(rb)} "
                 f"(t_env {[r[0] for r in ra]} vs {[r[0] for r in rb]})")
    for n, (a, b) in enumerate(zip(ra, rb)):
        for name, x, y in zip(ha, a, b):
            if x != y:
                sys.exit(f"same_metrics.py: row {n + 1} (t_env {a[0]}) column {name}: {x} vs {y}")


if __name__ == "__main__":
    main()
