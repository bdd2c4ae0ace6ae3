#!/usr/bin/env bash
# The paper's figure-3 experiments (ICCAS 2023 §6, fig. 3; issue 4): every preset of the three
# panels x seeds, several runs at a time, resumable, then the three panels and a summary table.
#   (a) ablation:   areq, areq_wo_atten, areq_wo_sgeo
#   (b) UTD:        areq (UTD 3), areq_wo_re (UTD 3), areq_wo_re_utd1 (4x the env steps)
#   (c) comparison: areq, qplex, areq_wo_re (labelled QMIX), areq_vdn
#
# Usage: scripts/reproduce_fig3.sh [--scale smoke|quick|paper] [--seeds N] [--jobs J]
#                                  [--out DIR] [--presets a,b,...] [--build DIR]
#   --scale  quick (default): 150k env steps per run (600k for UTD 1); paper: 1.5M (6M);
#            smoke: the small scenario, a few hundred steps (a test of the script itself).
#   --seeds  seeds 0..N-1 (default 3); --jobs runs at a time (default: the number of cores;
#            each run uses one torch and one BLAS thread).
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
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "reproduce_fig3.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$scale" in
  smoke) t_max=800 t_max_utd1=1600 common=(--scenario small --set test_interval=400
           --set test_nepisode=4 --set log_interval=400 --set save_interval=400
           --set batch_size=4 --set buffer_size=64) ;;
  quick) t_max=150000 t_max_utd1=600000 common=(--set save_interval=50000) ;;
  paper) t_max=1500000 t_max_utd1=6000000 common=(--set save_interval=100000) ;;
  *) echo "reproduce_fig3.sh: --scale must be smoke, quick or paper, not '$scale'" >&2; exit 2 ;;
esac
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || { echo "reproduce_fig3.sh: --seeds must be >= 1, not '$seeds'" >&2; exit 2; }
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || { echo "reproduce_fig3.sh: --jobs must be >= 1, not '$jobs'" >&2; exit 2; }
out="${out:-results/fig3-$scale}"
areq="$build/areq"
[ -x "$areq" ] || { echo "reproduce_fig3.sh: no binary at $areq (run scripts/build.sh first)" >&2; exit 2; }
all_presets=(areq areq_wo_atten areq_wo_sgeo areq_wo_re areq_wo_re_utd1 qplex areq_vdn)
if [ -n "$presets" ]; then IFS=, read -r -a run_presets <<<"$presets"; else run_presets=("${all_presets[@]}"); fi
mkdir -p "$out"

# One run: skip if done, resume if it has a checkpoint, else start (again) from scratch.
run_one() {
  local preset="$1" seed="$2" dir="$out/$1__seed$2" steps="$t_max"
  [ "$preset" = areq_wo_re_utd1 ] && steps="$t_max_utd1"
  if [ -e "$dir/DONE" ]; then echo "done already: $dir"; return 0; fi
  local cmd
  if compgen -G "$dir/checkpoints/*/trainer_state.json" >/dev/null; then
    cmd=("$areq" train --resume "$dir" --quiet)
  else
    rm -rf "$dir"
    cmd=("$areq" train --config "$preset" --seed "$seed" --out "$dir" --quiet "${common[@]}"
         --set "t_max=$steps" --set torch_threads=1 --set blas_threads=1)
  fi
  echo "start: $dir"
  local start=$SECONDS
  if "${cmd[@]}" >>"$out/${preset}__seed$seed.log" 2>&1; then
    echo "$((SECONDS - start))" >"$dir/DONE"
    echo "finished: $dir ($((SECONDS - start)) s)"
  else
    echo "FAILED: $dir (log: $out/${preset}__seed$seed.log)" >&2
    return 1
  fi
}

failed=0
running=0
for seed in $(seq 0 $((seeds - 1))); do
  for preset in "${run_presets[@]}"; do
    if [ "$running" -ge "$jobs" ]; then wait -n || failed=1; running=$((running - 1)); fi
    run_one "$preset" "$seed" &
    running=$((running + 1))
  done
done
while [ "$running" -gt 0 ]; do wait -n || failed=1; running=$((running - 1)); done
[ "$failed" -eq 0 ] || { echo "reproduce_fig3.sh: some runs failed; rerun to retry them" >&2; exit 1; }
echo "all runs finished in $out"

# The three panels (each drawn from the presets of it that were run) and the summary table.
runs_of() {  # the finished run folders of the given presets
  local p d
  for p in "$@"; do for d in "$out/$p"__seed*; do [ -e "$d/DONE" ] && echo "$d"; done; done
}
panel() {  # panel FILE TITLE PRESET... [-- PLOT OPTIONS]
  local file="$1" title="$2"; shift 2
  local presets=() extra=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do presets+=("$1"); shift; done
  [ $# -gt 0 ] && shift && extra=("$@")
  mapfile -t dirs < <(runs_of "${presets[@]}")
  [ ${#dirs[@]} -gt 0 ] || return 0
  "$areq" plot "${dirs[@]}" -o "$out/$file" --title "$title" "${extra[@]}" >/dev/null
  echo "figure: $out/$file"
}
panel fig3a_ablation.png "(a) ablation ($scale)" areq areq_wo_atten areq_wo_sgeo
panel fig3b_utd.png "(b) UTD ($scale)" areq areq_wo_re areq_wo_re_utd1
qmix_label=()
[ -n "$(runs_of areq_wo_re)" ] && qmix_label=(--label "areq_wo_re=QMIX (areq_wo_re)")
panel fig3c_comparison.png "(c) comparison ($scale)" areq qplex areq_wo_re areq_vdn \
  -- "${qmix_label[@]}"
mapfile -t all_dirs < <(runs_of "${run_presets[@]}")
"$areq" summary "${all_dirs[@]}" >"$out/summary.md.tmp" && mv "$out/summary.md.tmp" "$out/summary.md"
echo "summary: $out/summary.md"
cat "$out/summary.md"
