#!/usr/bin/env bash
# `areq sweep run --backend local` and `areq sweep status` (DESIGN §9, docs/cluster.md) with a
# stand-in for `areq train` (a bash script with train's exit codes and run-folder files), so that
# it runs in every build: finished runs are DONE and skipped, a run that fails the same way twice
# is FAILED with its log path and not retried until --retry-failed, Ctrl-C (SIGINT) stops every
# run resumably (exit 75) and the same command resumes them, bad input names the value.
# Usage: sweep_local_test.sh AREQ
set -euo pipefail
areq="$(realpath "$1")"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$tmp"

# train --config P --seed S --out DIR --set t_max=N ... | train --resume DIR: one metrics row and
# checkpoint per 400 env steps (0.1 s each); SIGINT/SIGTERM/SIGUSR1 -> checkpoint, exit 75;
# FAKE_FAIL_SEED=S makes seed S fail with exit 74. Test success is 0.5, for areq_vdn 0.8S.
fake="$tmp/fake_areq"
cat >"$fake" <<'FAKE'
#!/bin/bash
# `--help` lists a train subcommand, as a LibTorch build's does (sweep run checks for it).
[ "$1" = --help ] && { printf 'SUBCOMMANDS:\n  train                       Train\n'; exit 0; }
[ "$1" = train ] || exit 2
shift
[ "$1" = --help ] && exit 0
resume="" out="" seed="" tmax="" preset=""
while [ $# -gt 0 ]; do
  case "$1" in
    --resume) resume=1 out="$2" ;;
    --out) out="$2" ;;
    --seed) seed="$2" ;;
    --config) preset="$2" ;;
    --set) case "$2" in t_max=*) tmax="${2#t_max=}" ;; esac ;;
  esac
  shift 2
done
if [ -n "$resume" ]; then
  read -r seed tmax <"$out/fake_run"
  t="$(ls "$out/checkpoints" | sort -n | tail -n 1)"
  awk -F, -v t="$t" 'NR == 1 || $1 <= t' "$out/metrics.csv" >"$out/m.tmp"
  mv "$out/m.tmp" "$out/metrics.csv"
  echo "resumed at t_env $t"
else
  [ "${FAKE_FAIL_SEED:-}" = "$seed" ] && { echo "areq: error: disk full" >&2; exit 74; }
  [ ! -e "$out/config.yaml" ] || { echo "areq: error: $out holds a run" >&2; exit 2; }
  mkdir -p "$out"
  echo "$seed $tmax" >"$out/fake_run"
  echo "name: $preset" >"$out/config.yaml"
  # provenance.json as train writes it (run/provenance.h), for areq_vdn's runs only
  [ "$preset" != areq_vdn ] ||
    echo '[{"commit": "0123456789abcdef0123456789abcdef01234567", "build_type": "Release"}]' \
      >"$out/provenance.json"
  echo "t_env,test_success_rate,test_goals_found_mean" >"$out/metrics.csv"
  echo "0,0,0" >>"$out/metrics.csv"
  t=0
fi
success=0.5
[ "$preset" = areq_vdn ] && success="0.8$seed"
stop=0
trap 'stop=1' INT TERM USR1
while [ "$t" -lt "$tmax" ]; do
  sleep 0.1
  t=$((t + 400))
  echo "$t,$success,1.5" >>"$out/metrics.csv"
  mkdir -p "$out/checkpoints/$t"
  echo '{}' >"$out/checkpoints/$t/trainer_state.json"
  if [ "$stop" = 1 ]; then echo "areq: stopped at t_env $t"; exit 75; fi
done
echo '{"run": "done"}'
FAKE
chmod +x "$fake"

out="$tmp/s1"
sweep=("$areq" sweep run --presets areq,qplex --seeds 2 --set t_max=1600 --jobs 2 --out "$out"
       --areq "$fake")
code=0
FAKE_FAIL_SEED=1 "${sweep[@]}" >"$tmp/first.txt" || code=$?
[ "$code" = 1 ] || fail "a sweep with failed runs exited $code: $(cat "$tmp/first.txt")"
for r in areq__seed0 qplex__seed0; do [ -e "$out/$r/DONE" ] || fail "$r not DONE"; done
[ "$(wc -l <"$out/areq__seed1/sweep_attempts.jsonl")" = 2 ] || fail "areq__seed1 not tried twice"
"$areq" sweep status "$out" >"$tmp/status1.txt"
grep -q '^areq__seed0   done  t_env 1600/1600  test success 0.5  built by (not recorded)$' "$tmp/status1.txt" ||
  fail "status of a done run: $(cat "$tmp/status1.txt")"
grep -qF "areq__seed1   failed  exit 74, the same failure twice (exit 74): areq: error: disk full  (log: $out/logs/areq__seed1.log)" \
  "$tmp/status1.txt" || fail "status of a failed run: $(cat "$tmp/status1.txt")"
grep -q '^4 runs: 2 done, 0 running, 0 waiting, 2 failed$' "$tmp/status1.txt" || fail "totals"
[ "$(head -c 4 "$out/curves.png" | tail -c 3)" = PNG ] || fail "no curves.png of the finished runs"
grep -q '^| areq | 1 | 1600 |' "$out/summary.md" || fail "summary: $(cat "$out/summary.md")"

# A running run (a live RUNNING marker of this host: this shell's pid) shows the training time
# left at its recent rate: (1600 - 400) env steps at 400 / 4 = 100 per second is 12 s, ~1 min.
cp -r "$out" "$tmp/s1_running"
live="$tmp/s1_running/areq__seed1"
rm -f "$live/FAILED"
printf 't_env,test_success_rate,wall_time_s\n0,0,0\n400,0.25,4\n' >"$live/metrics.csv"
printf '{"host": "%s", "pid": %d}\n' "$(hostname -s)" $$ >"$live/RUNNING"
"$areq" sweep status "$tmp/s1_running" >"$tmp/status_running.txt"
grep -qF "areq__seed1   running  t_env 400/1600  test success 0.25  ~1 min of training left at 100 env steps/s  (host $(hostname -s) pid $$)" \
  "$tmp/status_running.txt" || fail "status of a running run: $(cat "$tmp/status_running.txt")"

# Other thread settings continue the same sweep (they do not define a run); any other
# setting is another run.
code=0
"${sweep[@]}" --set blas_threads=0 >"$tmp/threads.txt" 2>&1 || code=$?
[ "$code" = 1 ] || fail "other threads: exit $code (1: the failed runs): $(cat "$tmp/threads.txt")"
[ "$(grep -c '^done already: ' "$tmp/threads.txt")" = 2 ] || fail "threads: $(cat "$tmp/threads.txt")"

# A grid: one summary row per preset and grid point, not one per preset.
out3="$tmp/s3"
"$areq" sweep run --presets areq,areq_vdn --grid "env.size=[12, 16]" --set t_max=800 --jobs 2 \
  --out "$out3" --areq "$fake" >"$tmp/grid.txt" || fail "grid sweep: $(cat "$tmp/grid.txt")"
grep -q '^| areq__env.size-12 | 1 | 800 |' "$out3/summary.md" || fail "grid: $(cat "$out3/summary.md")"
grep -q '^| areq__env.size-16 | 1 | 800 |' "$out3/summary.md" || fail "grid: $(cat "$out3/summary.md")"
# ... and a table of grid points by presets (areq's runs end at 0.5, areq_vdn's seed 0 at 0.80).
grep -q '^| grid point | areq | areq_vdn |$' "$out3/summary.md" || fail "grid table: $(cat "$out3/summary.md")"
grep -q '^| env.size-12 | 0.500 (1 run) | 0.800 (1 run) |$' "$out3/summary.md" || fail "grid table: $(cat "$out3/summary.md")"
grep -q '^| env.size-16 | 0.500 (1 run) | 0.800 (1 run) |$' "$out3/summary.md" || fail "grid table: $(cat "$out3/summary.md")"

# --grid on a key of the file's grid replaces that axis: one run, size 16, not a second axis.
"$areq" sweep plan --sweep map_size --scale smoke --presets areq_tdl --seeds 1 \
  --grid "env.size=[16]" --out "$tmp/s4" >"$tmp/narrow.txt" || fail "narrowed grid: $(cat "$tmp/narrow.txt")"
grep -q '^1 runs ' "$tmp/narrow.txt" || fail "narrowed grid: $(cat "$tmp/narrow.txt")"
grep -q '/areq_tdl__env.size-16__seed0 ' "$tmp/narrow.txt" || fail "narrowed grid: $(cat "$tmp/narrow.txt")"

# A sweep file with claims: claims.md holds each claim's values and verdict (docs/cluster.md
# "Claims"): areq_vdn's 0.80 / 0.81 / 0.82 lie above qplex's three 0.5 (p = 1/20), and
# qplex's spread (none) is below areq_vdn's, which contradicts "steadier". The last three
# evaluations (0, s, s) give means 0.533-0.547 against 0.333: the same verdicts.
cat >"$tmp/claims.yaml" <<'YAML'
presets: [areq_vdn, qplex]
seeds: 3
set: {t_max: 800}
claims:
  - {claim: "VDN beats QPLEX", higher: areq_vdn, than: [qplex]}
  - {claim: "VDN is steadier", steadier: areq_vdn, than: [qplex]}
YAML
out4="$tmp/s4"
"$areq" sweep run --sweep "$tmp/claims.yaml" --jobs 2 --out "$out4" --areq "$fake" \
  >"$tmp/claims.txt" || fail "claims sweep: $(cat "$tmp/claims.txt")"
grep -q '^  1\. holds: VDN beats QPLEX (last three evaluations: holds)$' "$tmp/claims.txt" ||
  fail "claims: $(cat "$tmp/claims.txt")"
grep -q '^  2\. contradicted: VDN is steadier (last three evaluations: contradicted)$' \
  "$tmp/claims.txt" || fail "claims: $(cat "$tmp/claims.txt")"
grep -qF '| areq_vdn | 3 of 3 | 0.800 / 0.810 / 0.820 | 0.810 ± 0.010 |' "$out4/claims.md" ||
  fail "claims.md: $(cat "$out4/claims.md")"
grep -qF 'p = 0.050' "$out4/claims.md" || fail "claims.md: $(cat "$out4/claims.md")"
# The builds behind the runs: provenance.json's, or "not recorded" (qplex's fake runs have none).
grep -qF '| 0123456789 Release (3) |' "$out4/summary.md" || fail "summary.md: $(cat "$out4/summary.md")"
grep -qF '| not recorded (3) |' "$out4/summary.md" || fail "summary.md: $(cat "$out4/summary.md")"
"$areq" sweep status "$out4" >"$tmp/status4.txt"
grep -q '^areq_vdn__seed2  done  .*  built by 0123456789 Release$' "$tmp/status4.txt" ||
  fail "status with provenance: $(cat "$tmp/status4.txt")"

# An archive (docs/cluster.md "Archiving") holds no checkpoints, reports the same verdicts, and
# a sweep run into it trains nothing.
"$areq" sweep archive "$out4" --out "$tmp/a4" >"$tmp/archive.txt" || fail "archive: $(cat "$tmp/archive.txt")"
grep -q "^6 of 6 runs archived in $tmp/a4\$" "$tmp/archive.txt" || fail "archive: $(cat "$tmp/archive.txt")"
[ -z "$(find "$tmp/a4" -name checkpoints)" ] || fail "the archive holds checkpoints"
cmp -s "$out4/areq_vdn__seed0/provenance.json" "$tmp/a4/areq_vdn__seed0/provenance.json" ||
  fail "the archive lacks provenance.json"
"$areq" sweep report "$tmp/a4" >"$tmp/archive_report.txt" || fail "report of the archive"
grep -q '^  1\. holds: VDN beats QPLEX (last three evaluations: holds)$' "$tmp/archive_report.txt" || fail "archive report: $(cat "$tmp/archive_report.txt")"
cmp -s "$out4/claims.md" "$tmp/a4/claims.md" || fail "claims.md differs: $(diff "$out4/claims.md" "$tmp/a4/claims.md")"
"$areq" sweep run --sweep "$tmp/claims.yaml" --jobs 2 --out "$tmp/a4" --areq "$fake" >"$tmp/a4run.txt" ||
  fail "sweep run into the archive: $(cat "$tmp/a4run.txt")"
[ "$(grep -c '^done already: ' "$tmp/a4run.txt")" = 6 ] || fail "archive run: $(cat "$tmp/a4run.txt")"
! grep -q '^start: ' "$tmp/a4run.txt" || fail "archive run trained: $(cat "$tmp/a4run.txt")"

# Run again: finished runs skipped, failed ones not retried.
code=0
"${sweep[@]}" >"$tmp/second.txt" || code=$?
[ "$code" = 1 ] || fail "second call exited $code"
[ "$(grep -c '^done already: ' "$tmp/second.txt")" = 2 ] || fail "second call: $(cat "$tmp/second.txt")"
[ "$(grep -c '^failed already: ' "$tmp/second.txt")" = 2 ] || fail "failed runs were retried"
"${sweep[@]}" --retry-failed >"$tmp/third.txt" || fail "--retry-failed: $(cat "$tmp/third.txt")"
grep -q '^retrying: .*areq__seed1$' "$tmp/third.txt" || fail "no retry: $(cat "$tmp/third.txt")"
"$areq" sweep status "$out" | grep -q '^4 runs: 4 done, 0 running, 0 waiting, 0 failed$' ||
  fail "not all done after --retry-failed"

# SIGINT stops every run at a checkpoint (exit 75); the same command resumes them.
out2="$tmp/s2"
long=("$areq" sweep run --presets areq,qplex --set t_max=8000 --jobs 2 --out "$out2" --areq "$fake")
"${long[@]}" >"$tmp/long1.txt" &
pid=$!
rows() { [ "$(cat "$out2"/{areq,qplex}__seed0/metrics.csv 2>/dev/null | wc -l)" -ge 8 ]; }
for _ in $(seq 100); do rows && break; sleep 0.1; done
rows || fail "the long runs did not start"
kill -INT "$pid"
code=0
wait "$pid" || code=$?
[ "$code" = 75 ] || fail "a stopped sweep exited $code: $(cat "$tmp/long1.txt")"
[ "$(grep -c '^stopped: ' "$tmp/long1.txt")" = 2 ] || fail "not both stopped: $(cat "$tmp/long1.txt")"
"$areq" sweep status "$out2" >"$tmp/status2.txt"
[ "$(grep -c 'waiting  resumes from the checkpoint at t_env' "$tmp/status2.txt")" = 2 ] ||
  fail "status after the stop: $(cat "$tmp/status2.txt")"
"${long[@]}" >"$tmp/long2.txt" || fail "resume: $(cat "$tmp/long2.txt")"
[ "$(grep -c '^start: .* (resume from the checkpoint at t_env' "$tmp/long2.txt")" = 2 ] ||
  fail "not resumed: $(cat "$tmp/long2.txt")"
expected="$(seq 0 400 8000 | tr '\n' ' ')"
for r in areq__seed0 qplex__seed0; do
  [ "$(tail -n +2 "$out2/$r/metrics.csv" | cut -d, -f1 | tr '\n' ' ')" = "$expected" ] ||
    fail "$r t_env column: $(cut -d, -f1 "$out2/$r/metrics.csv" | tr '\n' ' ')"
done

# Bad input names the value.
"$areq" sweep plan --presets areq,nope 2>"$tmp/err1.txt" && fail "unknown preset accepted"
grep -q "run nope__seed0: unknown preset 'nope'" "$tmp/err1.txt" || fail "$(cat "$tmp/err1.txt")"
"$areq" sweep plan --presets areq --backend pbs 2>"$tmp/err2.txt" && fail "--backend pbs accepted"
grep -q -- "--backend pbs: expected local or slurm" "$tmp/err2.txt" || fail "$(cat "$tmp/err2.txt")"
"$areq" sweep run --presets areq --set t_max=9 --out "$out" --areq "$fake" 2>"$tmp/err3.txt" &&
  fail "a changed run was accepted"
grep -q "already has a run areq__seed0 with other settings" "$tmp/err3.txt" || fail "$(cat "$tmp/err3.txt")"
echo "sweep local backend: ok"
