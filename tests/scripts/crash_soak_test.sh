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
run=(--config areq --scenario small --quiet --set t_max=2400 --set batch_size=4
     --set buffer_size=64 --set test_nepisode=4 --set final_test_nepisode=8
     --set test_interval=400 --set log_interval=400 --set save_interval=200
     --set save_buffer=true --set keep_checkpoints=3 --set plot_curves=false
     --set torch_threads=1 --set blas_threads=1)

start=$SECONDS
"$areq" train "${run[@]}" --out "$out/ref" >/dev/null
ref_seconds=$((SECONDS - start))

killed=0 started=0
while [ "$killed" -lt "$kills" ] && [ $((SECONDS - start)) -lt 300 ]; do
  if [ "$started" = 0 ]; then
    "$areq" train "${run[@]}" --out "$out/run" >>"$out/log" 2>&1 &
    started=1
  else
    "$areq" train --resume "$out/run" --quiet >>"$out/log" 2>&1 &
  fi
  pid=$!
  # A moment between 0.2 s and the reference run's length (startup and final phase included).
  sleep "$(awk -v r="$RANDOM" -v s="$ref_seconds" 'BEGIN { printf "%.2f", 0.2 + (r / 32768) * s }')"
  if kill -9 "$pid" 2>/dev/null; then killed=$((killed + 1)); fi
  wait "$pid" 2>/dev/null || true
  [ -e "$out/run/DONE" ] && break  # finished before the kill landed: nothing left to kill
done
[ "$killed" -ge 1 ] || fail "no kill landed"
"$areq" train --resume "$out/run" --quiet >>"$out/log" 2>&1 || fail "last resume: $(tail -n 3 "$out/log")"
[ -e "$out/run/DONE" ] || fail "the run did not complete"
/usr/bin/python3 "$src/tests/scripts/same_metrics.py" "$out/ref" "$out/run" ||
  fail "after $killed kills the metrics differ from the uninterrupted run"
cmp -s "$out/ref/final_eval.json" "$out/run/final_eval.json" || fail "final_eval.json differs"
ls "$out/run/checkpoints" | grep -q '\.tmp$' && fail "a temporary checkpoint folder is left"
echo "crash soak: $killed SIGKILLs, resumed each time, metrics equal to the uninterrupted run"
[ "$killed" -ge "$kills" ] || echo "crash soak: note: only $killed of $kills kills landed (the run finished first)"
