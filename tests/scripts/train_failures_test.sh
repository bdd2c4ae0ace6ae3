#!/usr/bin/env bash
# The failure contract of `areq` from the command line (DESIGN §8, docs/training.md "Exit codes"):
# SIGTERM / SIGINT stop `train` with a checkpoint and exit 75 and the resumed run logs the rows of
# the uninterrupted one; a second signal exits at once and the run still resumes; a folder in use
# is locked; a complete run is left alone; a damaged checkpoint, bad arguments and a scenario
# whose episodes cannot start are one-line errors (exit 2) that leave nothing behind; a
# diverging run exits 3; an unwritable --csv fails (exit 74) before evaluating anything.
# Usage: train_failures_test.sh AREQ_BINARY SOURCE_DIR
set -euo pipefail
areq="$1" src="$2"
out="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
same_metrics() { /usr/bin/python3 "$src/tests/scripts/same_metrics.py" "$@"; }
# expect CODE PATTERN CMD...: CMD exits with CODE and its stderr has one line matching PATTERN.
expect() {
  local code="$1" pattern="$2" rc=0
  shift 2
  "$@" >"$out/stdout" 2>"$out/stderr" || rc=$?
  [ "$rc" = "$code" ] || fail "$* exited $rc, expected $code: $(cat "$out/stderr")"
  grep -q -- "$pattern" "$out/stderr" || fail "$*: stderr lacks '$pattern': $(cat "$out/stderr")"
}
small=(--config areq --scenario small --quiet --set batch_size=4 --set buffer_size=64
       --set test_nepisode=4 --set final_test_nepisode=4 --set test_interval=400
       --set log_interval=400 --set save_interval=0 --set save_buffer=true --set plot_curves=false
       --set torch_threads=1 --set blas_threads=1)
# wait_for FILE: until FILE exists; wait_for_line TEXT FILE: until FILE has TEXT (60 s at most).
# A signal is sent only once the command is past its start-up (its handlers are installed).
wait_for() { for _ in $(seq 600); do [ -e "$1" ] && return 0; sleep 0.1; done; fail "no $1"; }
wait_for_line() {
  for _ in $(seq 600); do grep -q "$1" "$2" 2>/dev/null && return 0; sleep 0.1; done
  fail "no '$1' in $2: $(cat "$2")"
}

"$areq" train "${small[@]}" --set t_max=1600 --out "$out/ref" >/dev/null

# SIGTERM and SIGINT while training: exit 75, a checkpoint, one line saying how to continue.
"$areq" train "${small[@]}" --set t_max=1600 --out "$out/run" >/dev/null 2>"$out/run.err" &
pid=$!
wait_for "$out/run/metrics.csv"
kill -TERM "$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" = 75 ] || fail "SIGTERM: exit $rc, expected 75: $(cat "$out/run.err")"
grep -q "^areq: stopped by SIGTERM at t_env [0-9]*: the last good checkpoint is .*; continue with: areq train --resume $out/run$" "$out/run.err" ||
  fail "SIGTERM message: $(cat "$out/run.err")"
[ -n "$(ls "$out/run/checkpoints")" ] || fail "SIGTERM left no checkpoint"
"$areq" train --resume "$out/run" >/dev/null 2>"$out/run.err" &
pid=$!
wait_for_line "resumed at t_env" "$out/run.err"
kill -INT "$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" = 75 ] || [ "$rc" = 0 ] || fail "SIGINT: exit $rc: $(cat "$out/run.err")"
[ "$rc" = 0 ] || grep -q "stopped by SIGINT" "$out/run.err" || fail "SIGINT message: $(cat "$out/run.err")"

# A folder in use is locked: a second --resume fails at once naming the holder (a long run).
# (It checkpoints every 400 steps, and the signals wait for its first complete checkpoint, so that
# the resume below always has one: a double SIGTERM before any checkpoint leaves none to resume.)
"$areq" train "${small[@]}" --set t_max=1000000 --set save_interval=400 --out "$out/long" \
  >/dev/null 2>"$out/long.err" &
pid=$!
wait_for "$out/long/metrics.csv"
for _ in $(seq 600); do compgen -G "$out/long/checkpoints/*/trainer_state.json" >/dev/null && break; sleep 0.1; done
compgen -G "$out/long/checkpoints/*/trainer_state.json" >/dev/null || fail "no checkpoint of $out/long"
expect 2 "is in use by process $pid on " "$areq" train --resume "$out/long" --quiet
# Two signals at once: the second exits at once (143); nothing is corrupted, the run resumes.
kill -TERM "$pid"; kill -TERM "$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" = 143 ] || [ "$rc" = 75 ] || fail "double SIGTERM: exit $rc: $(cat "$out/long.err")"
"$areq" train --resume "$out/long" >/dev/null 2>"$out/long.err" &
pid=$!
wait_for_line "resumed at t_env" "$out/long.err"
kill -TERM "$pid"
rc=0; wait "$pid" || rc=$?
[ "$rc" = 75 ] || fail "resume after a double SIGTERM: exit $rc: $(cat "$out/long.err")"

"$areq" train --resume "$out/run" --quiet >/dev/null
same_metrics "$out/ref" "$out/run" || fail "the stopped and resumed run differs from the reference"
[ -e "$out/run/DONE" ] && [ -e "$out/run/final_eval.json" ] || fail "no DONE / final_eval.json"
cmp -s "$out/ref/final_eval.json" "$out/run/final_eval.json" || fail "final_eval.json differs"
expect 0 "is complete (t_env [0-9]* >= t_max, DONE); nothing to do" "$areq" train --resume "$out/run"

# A damaged checkpoint file: exit 2, one line naming the file.
last="$(ls "$out/run/checkpoints" | sort -n | tail -n 1)"  # the one eval loads
cp -r "$out/run" "$out/damaged"
ckpt="$out/damaged/checkpoints/$last"
head -c 1000 "$ckpt/agent.pt" >"$ckpt/agent.pt.cut" && mv "$ckpt/agent.pt.cut" "$ckpt/agent.pt"
expect 2 "checkpoint file '$ckpt/agent.pt' is damaged" "$areq" eval --run "$out/damaged"
[ "$(wc -l <"$out/stderr")" = 1 ] || fail "damaged checkpoint: $(cat "$out/stderr")"
truncate -s 0 "$ckpt/agent.pt"
expect 2 "checkpoint file '$ckpt/agent.pt' is damaged" "$areq" eval --run "$out/damaged"

# Bad arguments and values are errors naming them.
expect 2 "unknown subcommand 'trian' (did you mean 'train'?)" "$areq" trian
expect 2 "checkpoint" "$areq" eval --run "$out/run" --checkpoint -1
expect 2 "episodes" "$areq" eval --run "$out/run" --episodes 0
expect 2 "episodes" "$areq" eval --run "$out/run" --episodes -5
# Negative counts are refused, not read as "unset" (--seed -3 trained with the config's seed).
expect 2 "^--seed: Value -3 not in range 0 to " "$areq" train --config areq --seed -3 --quiet
expect 2 "^--seed: Value -1 not in range 0 to " "$areq" plan --config areq --seed -1
expect 2 "^--checkpoint: Value -5 not in range 0 to " \
  "$areq" export --run "$out/run" --out "$out/exported" --checkpoint -5
expect 2 "^--jobs: Value -3 not in range 1 to 1024" \
  "$areq" sweep run --presets areq --jobs -3 --out "$out/sweep"
expect 2 "test_nepisode = 0 is invalid: expected an integer >= 1" \
  "$areq" train "${small[@]}" --set test_nepisode=0 --out "$out/never"
[ ! -e "$out/never" ] || fail "a refused config left a run folder"

# An unwritable --csv fails before any checkpoint is evaluated (no JSON line printed).
expect 74 "cannot write '$out/no/such/dir/e.csv.tmp'" \
  "$areq" eval --run "$out/run" --all-checkpoints --csv "$out/no/such/dir/e.csv"
[ ! -s "$out/stdout" ] || fail "eval evaluated before failing on --csv: $(cat "$out/stdout")"

# A map without room for the agents and goals: train leaves no folder, rollout no file.
printf '#####\n#..##\n#####\n' >"$out/tiny.txt"
printf 'name: tiny\nn_agents: 2\nn_goals: 3\nmap_file: tiny.txt\n' >"$out/tiny.yaml"
expect 2 "" "$areq" rollout --scenario "$out/tiny.yaml" --episodes 2 --out "$out/tiny.jsonl"
[ ! -e "$out/tiny.jsonl" ] && [ ! -e "$out/tiny.jsonl.tmp" ] || fail "rollout left a file"
expect 2 "" "$areq" train --config areq --scenario "$out/tiny.yaml" --out "$out/tinyrun" --quiet
[ ! -e "$out/tinyrun" ] || fail "train left a run folder: $(ls "$out/tinyrun")"

# A diverging run (lr 1e10): exit 3, one line naming t_env; no checkpoint of it.
expect 3 "^areq: diverged: non-finite .* at t_env [0-9]*" \
  "$areq" train "${small[@]}" --set t_max=4000 --set lr=1e10 --out "$out/nan"
[ -z "$(ls "$out/nan/checkpoints" 2>/dev/null)" ] || fail "a diverged run wrote a checkpoint"
echo "train failures: ok"
