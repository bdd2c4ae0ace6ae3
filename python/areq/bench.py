"""``python -m areq.bench``: agent-steps/s through the Python EnvPool beside the C++ figure of
``areq bench env`` (DESIGN §2 EnvPool, §7; docs/benchmarks.md "Python pool").

Both sides do the same work: a pool of `--envs` envs stepped with random actions from a
pre-drawn table of 257 joint actions, next-step auto-reset, resets included in the time, and
only transitions counted (steps that start a new episode are not). For each (scenario, threads)
the C++ benchmark (a subprocess, `--no-naive`) and the Python loop run in turns, `--repeats`
times, so that a slow spell of a shared machine hits both. Reported: the medians, the median of
the per-turn ratios (each Python run over the C++ run just before it), and the CPU time of a
call that steps no env (`overhead_us_per_call`, thread CPU time, which other processes do not
inflate: the Python call, the checks, the GIL hand-off, plus the C++ pool's own per-call work —
its action-check loop over B x n entries and, with several threads, the workers' fork/join).
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import areq


def python_rate(scenario: str, envs: int, threads: int, seconds: float, seed: int) -> float:
    """Agent-steps/s of a Python loop over areq.EnvPool.step."""
    pool = areq.EnvPool(scenario, envs, threads, seed)
    n = pool.n_agents
    table = np.random.default_rng(seed + 1).integers(0, 5, size=(257, envs, n), dtype=np.int32)
    _, info = pool.reset()
    episode_index = info["episode_index"]  # a view: it follows every call
    step = pool.step
    i = 0
    warm_end = time.perf_counter() + min(0.2, seconds / 4)
    while time.perf_counter() < warm_end:
        step(table[i % 257])
        i += 1
    episodes_before = episode_index.copy()
    calls = 0
    start = time.perf_counter()
    while True:
        step(table[i % 257])
        i += 1
        calls += 1
        if time.perf_counter() - start >= seconds:
            break
    elapsed = time.perf_counter() - start
    # Each step that reset an env raised its episode_index by one and moved no agent.
    resets = int((episode_index - episodes_before).sum())
    return (calls * envs - resets) * n / elapsed


def overhead_us_per_call(scenario: str, envs: int, threads: int, seed: int) -> float:
    """CPU time (of the calling thread) of one EnvPool.step call with every env inactive."""
    pool = areq.EnvPool(scenario, envs, threads, seed)
    pool.reset()
    actions = np.zeros((envs, pool.n_agents), np.int32)
    inactive = np.zeros(envs, bool)
    step = pool.step
    best = float("inf")
    for _ in range(5):
        start = time.thread_time()
        for _ in range(2000):
            step(actions, inactive)
        best = min(best, (time.thread_time() - start) / 2000 * 1e6)
    return best


def cpp_rate(areq_bin: str, scenario: str, envs: int, threads: int, seconds: float,
             seed: int) -> float:
    """Agent-steps/s of `areq bench env` (its fast path) for the same configuration."""
    cmd = [areq_bin, "bench", "env", "--scenario", scenario, "--threads", str(threads),
           "--envs", str(envs), "--seconds", str(seconds), "--seed", str(seed), "--no-naive"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    line = next(x for x in map(json.loads, out.splitlines()) if x["impl"] == "fast")
    return float(line["agent_steps_per_s"])


def default_areq_bin() -> str:
    """$AREQ_BIN, else the `areq` binary of the build tree this package was imported from."""
    if os.environ.get("AREQ_BIN"):
        return os.environ["AREQ_BIN"]
    here = os.path.dirname(os.path.abspath(areq.__file__))  # BUILD/python/areq
    return os.path.normpath(os.path.join(here, "..", "..", "areq"))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m areq.bench",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--scenario", action="append",
                   help="scenario (repeatable; default: default, huge)")
    p.add_argument("--threads", action="append", type=int,
                   help="worker threads (repeatable; default: 1, 2)")
    p.add_argument("--envs", type=int, default=64, help="envs in the pool (default 64)")
    p.add_argument("--seconds", type=float, default=2.0, help="timed seconds per run (default 2)")
    p.add_argument("--repeats", type=int, default=3, help="turns of C++ and Python (default 3)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--areq-bin", default=default_areq_bin(),
                   help="the areq binary for the C++ figure (default: $AREQ_BIN or BUILD/areq)")
    p.add_argument("--no-cpp", action="store_true", help="skip the C++ figure")
    args = p.parse_args(argv)
    scenarios = args.scenario or ["default", "huge"]
    threads_list = args.threads or [1, 2]
    if not args.no_cpp and not os.path.isfile(args.areq_bin):
        p.error(f"no areq binary at {args.areq_bin}: pass --areq-bin PATH or --no-cpp")

    rows = []
    for scenario in scenarios:
        for threads in threads_list:
            py, cpp = [], []
            for _ in range(args.repeats):
                if not args.no_cpp:
                    cpp.append(cpp_rate(args.areq_bin, scenario, args.envs, threads, args.seconds,
                                        args.seed))
                py.append(python_rate(scenario, args.envs, threads, args.seconds, args.seed))
            row = {"bench": "python_pool", "scenario": scenario, "threads": threads,
                   "envs": args.envs, "repeats": args.repeats,
                   "python_agent_steps_per_s": statistics.median(py),
                   "python_runs": [round(r) for r in py]}
            if cpp:
                row["cpp_agent_steps_per_s"] = statistics.median(cpp)
                row["cpp_runs"] = [round(r) for r in cpp]
                row["python_vs_cpp"] = statistics.median(py) / statistics.median(cpp)
                row["python_vs_cpp_pairs_median"] = statistics.median(
                    a / b for a, b in zip(py, cpp))
            row["overhead_us_per_call"] = overhead_us_per_call(scenario, args.envs, threads,
                                                               args.seed)
            row["loadavg_1m"] = os.getloadavg()[0]
            print(json.dumps(row), flush=True)
            rows.append(row)

    def fmt(row, key, spec):
        return format(row[key], spec) if key in row else "-"

    print(f"\n{'scenario':<9} {'threads':>7} {'envs':>5} {'python':>11} {'C++':>11} "
          f"{'py/C++':>6} {'pairs':>6} {'us/call':>7}")
    for r in rows:
        print(f"{r['scenario']:<9} {r['threads']:>7} {r['envs']:>5} "
              f"{fmt(r, 'python_agent_steps_per_s', ',.0f'):>11} "
              f"{fmt(r, 'cpp_agent_steps_per_s', ',.0f'):>11} {fmt(r, 'python_vs_cpp', '.3f'):>6} "
              f"{fmt(r, 'python_vs_cpp_pairs_median', '.3f'):>6} "
              f"{fmt(r, 'overhead_us_per_call', '.1f'):>7}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
