#!/usr/bin/env bash
# The paper's figure-3 experiments (ICCAS 2023 §6, fig. 3): `areq sweep run --sweep fig3`
# (configs/sweeps/fig3.yaml, DESIGN §9, docs/cluster.md) with the scale, seeds and folder given
# here: every preset of the three panels x seeds, several runs at a time, resumable, then the
# three panels and a summary table.
#   (a) ablation:   areq, areq_wo_atten, areq_wo_sgeo
#   (b) UTD:        areq (UTD 3), areq_wo_re (UTD 3), areq_wo_re_utd1 (4x the env steps)
#   (c) comparison: areq, qplex, areq_wo_re (labelled QMIX), areq_vdn
#
# Usage: scripts/reproduce_fig3.sh [--scale smoke|quick|paper] [--seeds N] [--jobs J]
#                                  [--out DIR] [--presets a,b,...] [--build DIR] [-- SWEEP OPTIONS]
#   --scale  quick (default): 150k env steps per run (600k for UTD 1); paper: 1.5M (6M);
#            smoke: the small scenario, a few hundred steps (a test of the sweep itself).
#   --seeds  seeds 0..N-1 (default 3); --jobs runs at a time (default: the number of cores;
#            each run uses one torch and one BLAS thread).
#   After --: more `areq sweep run` options, e.g. -- --backend slurm --partition P --time 24:00:00
# A killed sweep continues where it stopped: finished runs (a DONE file) are skipped, runs with
# a checkpoint continue from it (areq train --resume), runs without one start again.
set -euo pipefail
cd "$(dirname "$0")/.."

scale=quick seeds=3 jobs="$(nproc)" out="" presets="" build=build
while [ $# -gt 0 ]; do
  case "$1" in
    --scale) scale="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --presets) presets="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,18p' "$0"; exit 0 ;;
    *) echo "reproduce_fig3.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$scale" in
  smoke | quick | paper) ;;
  *) echo "reproduce_fig3.sh: --scale must be smoke, quick or paper, not '$scale'" >&2; exit 2 ;;
esac
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || { echo "reproduce_fig3.sh: --seeds must be >= 1, not '$seeds'" >&2; exit 2; }
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "reproduce_fig3.sh: --jobs must be >= 1, not '$jobs'" >&2; exit 2; }
areq="$build/areq"
[ -x "$areq" ] || { echo "reproduce_fig3.sh: no binary at $areq (run scripts/build.sh first)" >&2; exit 2; }
args=(sweep run --sweep fig3 --scale "$scale" --seeds "$seeds" --jobs "$jobs"
      --out "${out:-results/fig3-$scale}")
[ -z "$presets" ] || args+=(--presets "$presets")
exec "$areq" "${args[@]}" "$@"
