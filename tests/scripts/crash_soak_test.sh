#!/usr/bin/env bash
# Crash soak (DESIGN §8): a short `small` run is killed with SIGKILL at random moments (KILLS
# times, 12 by default), resumed after each kill, and must end complete with metrics equal, row
# for row, to the same run uninterrupted (save_buffer: true) — no row duplicated or missing.
# Bounded: at most 5 minutes of kills. The kill times come from $RANDOM seeded with SEED.
# Usage: crash_soak_test.sh AREQ_BINARY SOURCE_DIR [KILLS] [SEED]
set -euo pipefail
areq="$1" src="$2" kills="${3:-12}"
RANDOM="${4:-1}"
out="$(mktemp -d)"
trap 'kill -9 $(jobs -p) 2>/dev/null || true; rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
run=(--config areq --scenario small --quiet --set t_max=12000 --set batch_size=4
     --set buffer_size=64 --set test_nepisode=4 --set final_test_nepisode=8
     --set test_interval=400 --set log_interval=400 --set save_interval=200
     --set save_buffer=true --set keep_checkpoints=3 --set plot_curves=false
     --set torch_threads=1 --set blas_threads=1)

start=$SECONDS
"$areq" train "${run[@]}" --out "$out/ref" >/dev/null

# A run killed before it wrote its config.yaml is started again with the same command, as a user
# (or a sweep task) would; after that, it is resumed.
# (exec: the background job's pid is the areq process itself, which the kill must reach.)
next() {
  if [ -e "$out/run/config.yaml" ]; then
    exec "$areq" train --resume "$out/run" --quiet
  else
    exec "$areq" train "${run[@]}" --out "$out/run"
  fi
}
killed=0
while [ "$killed" -lt "$kills" ] && [ $((SECONDS - start)) -lt 300 ]; do
  next >>"$out/log" 2>&1 &
  pid=$!
  # A moment 0.2 to 1.7 s after the start: start-up, collection, updates, evaluations and
  # checkpoint writes all get hit, and the run is far from its end when the kills are done.
  sleep "$(awk -v r="$RANDOM" 'BEGIN { printf "%.2f", 0.2 + (r / 32768) * 1.5 }')"
  if kill -9 "$pid" 2>/dev/null; then killed=$((killed + 1)); fi
  wait "$pid" 2>/dev/null || true
  [ -e "$out/run/DONE" ] && break  # finished before the kill landed: nothing left to kill
done
[ "$killed" -ge 1 ] || fail "no kill landed"
(next) >>"$out/log" 2>&1 || fail "last resume: $(tail -n 3 "$out/log")"
[ -e "$out/run/DONE" ] || fail "the run did not complete"
/usr/bin/python3 "$src/tests/scripts/same_metrics.py" "$out/ref" "$out/run" ||
  fail "after $killed kills the metrics differ from the uninterrupted run"
cmp -s "$out/ref/final_eval.json" "$out/run/final_eval.json" || fail "final_eval.json differs"
ls "$out/run/checkpoints" | grep -q '\.tmp$' && fail "a temporary checkpoint folder is left"
echo "crash soak: $killed SIGKILLs, resumed each time, metrics equal to the uninterrupted run"
[ "$killed" -ge "$kills" ] || echo "crash soak: note: only $killed of $kills kills landed (the run finished first)"
