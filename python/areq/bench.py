"""``python -m areq.bench``: agent-steps/s through the Python EnvPool beside the C++ figure of
``areq bench env`` (DESIGN §2 EnvPool, §7; docs/benchmarks.md "Python").

Both sides do the same work: a pool of `--envs` envs stepped with random actions from a
pre-drawn table of 257 joint actions, next-step auto-reset, resets included in the time, and
only transitions counted (steps that start a new episode are not). For each (scenario, threads)
the C++ benchmark (a subprocess, `--no-naive`) and the Python loop run in turns, `--repeats`
times, so that a slow spell of a shared machine hits both; the medians are reported, and the
median of the per-turn ratios (each Python run over the C++ run just before it).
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
    """Agent-steps/s of the Python loop over areq.EnvPool.step."""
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


def cpp_rate(areq_bin: str, scenario: str, envs: int, threads: int, seconds: float,
             seed: int) -> float:
    """Agent-steps/s of `areq bench env` (the fast path) for the same configuration."""
    cmd = [areq_bin, "bench", "env", "--scenario", scenario, "--threads", str(threads),
           "--envs", str(envs), "--seconds", str(seconds), "--seed", str(seed), "--no-naive"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    lines = [json.loads(line) for line in out.splitlines() if line.startswith("{")]
    return float(next(x for x in lines if x["impl"] == "fast")["agent_steps_per_s"])


def default_areq_bin() -> str:
    """$AREQ_BIN, else the `areq` binary of the build tree this package was imported from."""
    if os.environ.get("AREQ_BIN"):
        return os.environ["AREQ_BIN"]
    here = os.path.dirname(os.path.abspath(areq.__file__))  # BUILD/python/areq
    return os.path.join(here, "..", "..", "areq")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m areq.bench", description=__doc__.split("\n")[0])
    p.add_argument("--scenario", action="append", help="scenario (repeatable; default: default huge)")
    p.add_argument("--threads", action="append", type=int, help="worker threads (repeatable; default: 1 2)")
    p.add_argument("--envs", type=int, default=64, help="envs in the pool (default 64)")
    p.add_argument("--seconds", type=float, default=2.0, help="measuring time per run (default 2)")
    p.add_argument("--repeats", type=int, default=3, help="turns of C++ and Python runs (default 3)")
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
            py_rates, cpp_rates = [], []
            for _ in range(args.repeats):
                if not args.no_cpp:
                    cpp_rates.append(cpp_rate(args.areq_bin, scenario, args.envs, threads,
                                              args.seconds, args.seed))
                py_rates.append(python_rate(scenario, args.envs, threads, args.seconds, args.seed))
            row = {
                "bench": "python_pool",
                "scenario": scenario,
                "threads": threads,
                "envs": args.envs,
                "repeats": args.repeats,
                "python_agent_steps_per_s": statistics.median(py_rates),
                "python_runs": [round(r) for r in py_rates],
            }
            if cpp_rates:
                row["cpp_agent_steps_per_s"] = statistics.median(cpp_rates)
                row["cpp_runs"] = [round(r) for r in cpp_rates]
                row["python_vs_cpp"] = row["python_agent_steps_per_s"] / row["cpp_agent_steps_per_s"]
                # Each Python run against the C++ run just before it: robust to slow drifts in
                # the machine's load.
                row["python_vs_cpp_pairs_median"] = statistics.median(
                    p / c for p, c in zip(py_rates, cpp_rates))
            row["loadavg_1m"] = os.getloadavg()[0]
            print(json.dumps(row), flush=True)
            rows.append(row)

    print(f"\n{'scenario':<10} {'threads':>7} {'envs':>5} {'python':>12} {'C++':>12} "
          f"{'py/C++':>7} {'pairs':>7}")
    for r in rows:
        cpp = f"{r['cpp_agent_steps_per_s']:,.0f}" if "cpp_agent_steps_per_s" in r else "-"
        ratio = f"{r['python_vs_cpp']:.3f}" if "python_vs_cpp" in r else "-"
        pairs = f"{r['python_vs_cpp_pairs_median']:.3f}" if "python_vs_cpp" in r else "-"
        print(f"{r['scenario']:<10} {r['threads']:>7} {r['envs']:>5} "
              f"{r['python_agent_steps_per_s']:>12,.0f} {cpp:>12} {ratio:>7} {pairs:>7}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
