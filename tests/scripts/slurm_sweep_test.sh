#!/usr/bin/env bash
# The sweep's Slurm backend on a real one-node Slurm (scripts/slurm_local.sh; DESIGN §9,
# docs/cluster.md): the fig3 sweep at smoke scale, 2 presets x 2 seeds on the small scenario,
# submitted with --backend slurm. One task is warned mid-run (scancel --signal=USR1 --batch, what
# --signal does before a time limit): train checkpoints and exits 75, the task requeues itself and
# the requeued task resumes and finishes. Then: every run is DONE at its t_max, the dependent
# (afterany) job has drawn the three panels and summary.md, and the preempted run's metrics equal
# the same run's uninterrupted local result (save_buffer on).
# Usage: slurm_sweep_test.sh SOURCE_DIR AREQ [TRAIN_AREQ]
#   AREQ runs `sweep`; TRAIN_AREQ (default AREQ) runs `train`.
# Exits 77 (ctest: skipped) only when Slurm cannot run here: not root, or slurm-wlm / munge are
# not installed.
set -euo pipefail
src="$(cd "$1" && pwd)" areq="$(realpath "$2")" train="$(realpath "${3:-$2}")"
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "a local Slurm needs root (munged runs as the munge user, slurmd as root)"
for p in munged mungekey slurmctld slurmd sbatch scontrol squeue scancel; do
  command -v "$p" >/dev/null || skip "'$p' is not installed (scripts/setup.sh installs slurm-wlm and munge)"
done

tmp="$(mktemp -d)"
chmod 755 "$tmp"  # munged, as the munge user, must reach its socket below it
export AREQ_SLURM_DIR="$tmp/slurm"
out="$tmp/sweep"
cleanup() {
  "$src/scripts/slurm_local.sh" stop >/dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  "$areq" sweep status "$out" >&2 2>/dev/null || true
  for f in "$out"/slurm/*.out; do [ -e "$f" ] && { echo "--- $f" >&2; tail -n 8 "$f" >&2; }; done
  exit 1
}
start=$SECONDS
# wait_until SECONDS WHAT COMMAND...: polls COMMAND every 0.2 s.
wait_until() {
  local limit="$1" what="$2" i
  shift 2
  for ((i = 0; i < limit * 5; i++)); do
    if "$@" >/dev/null 2>&1; then return 0; fi
    sleep 0.2
  done
  fail "after ${limit} s still waiting for $what"
}

"$src/scripts/slurm_local.sh" start
export SLURM_CONF="$AREQ_SLURM_DIR/slurm.conf"
cd "$tmp"  # each binary reads the configs it was built with

# 15 evaluations per run (test_interval 400): long enough to be warned in the middle.
runs=(--sweep fig3 --scale smoke --set t_max=6000 --areq "$train")
"$areq" sweep run "${runs[@]}" --presets areq,areq_wo_re --seeds 2 --out "$out" --backend slurm \
  --max-running 2 --warn-seconds 60 --time 00:20:00 >"$tmp/submit.txt"
cat "$tmp/submit.txt"
job="$(sed -n 's/^submitted job array \([0-9]*\) (4 tasks).*/\1/p' "$tmp/submit.txt")"
[ -n "$job" ] || fail "no job array submitted: $(cat "$tmp/submit.txt")"
grep -q "^submitted report job [0-9]* (afterany:$job)" "$tmp/submit.txt" || fail "no report job"

# The same run uninterrupted, on this machine, meanwhile.
"$areq" sweep run "${runs[@]}" --presets areq --seeds 1 --out "$tmp/reference" --jobs 1 \
  >"$tmp/reference.txt" 2>&1 &
reference=$!

run="$out/areq__seed0"  # task 0
past_2000() { awk -F, 'NR > 1 && $1 >= 2000 { found = 1 } END { exit !found }' "$run/metrics.csv"; }
wait_until 120 "areq__seed0 to pass t_env 2000" past_2000
[ ! -e "$run/DONE" ] || fail "areq__seed0 finished before it was warned (make t_max larger)"
# scancel retries while the job changes state; the signal is delivered by then.
timeout 10 scancel --signal=USR1 --batch "${job}_0" || true
stopped() { grep -q '"exit_code":75' "$run/sweep_attempts.jsonl"; }
wait_until 60 "the warned task's train to exit 75 (stopped, resumable: the signal-handling train)" stopped
# A requeued job waits for its BeginTime (about two minutes): move it on.
pending_begin() { [ "$(squeue -h -j "${job}_0" -o %r)" = BeginTime ]; }
wait_until 30 "task ${job}_0 to be requeued" pending_begin
scontrol update jobid="${job}_0" starttime=now
queue_empty() { [ -z "$(squeue -h -o %i)" ]; }
wait_until 300 "the array and the report job to end" queue_empty
wait "$reference" || fail "the local reference run failed: $(cat "$tmp/reference.txt")"

"$areq" sweep status "$out" >"$tmp/status.txt"
cat "$tmp/status.txt"
grep -q '^4 runs: 4 done, 0 running, 0 waiting, 0 failed$' "$tmp/status.txt" || fail "not all done"
for r in areq__seed0 areq__seed1 areq_wo_re__seed0 areq_wo_re__seed1; do
  # A collection round adds up to batch_size_run episodes' steps, so a run may end past t_max.
  [ "$(tail -n 1 "$out/$r/metrics.csv" | cut -d, -f1)" -ge 6000 ] || fail "$r did not reach t_max 6000"
done
# The warned task: stopped (75), requeued by itself, resumed to the end (0).
attempts="$(sed 's/^{"action":"\([a-z]*\)".*"exit_code":\([0-9]*\).*/\1 \2/' "$run/sweep_attempts.jsonl" |
            tr '\n' ' ')"
[ "$attempts" = "start 75 resume 0 " ] || fail "attempts of areq__seed0: $attempts"
grep -q "task ${job}_0: requeued (stopped at the time-limit warning, resumes)" \
  "$out/slurm/${job}_0.out" || fail "task 0 did not requeue itself"
grep -q "start: $run (resume from the checkpoint at t_env" "$out/slurm/${job}_0.out" ||
  fail "the requeued task did not resume"

# The report job's figures and summary.
for fig in fig3a_ablation.png fig3b_utd.png fig3c_comparison.png; do
  [ "$(head -c 4 "$out/$fig" | tail -c 3)" = PNG ] || fail "$fig is not a PNG"
done
grep -q 'QMIX (areq_wo_re)' "$out/fig3c_comparison.gp" || fail "panel c lacks the QMIX label"
grep -q '^| areq | 2 | ' "$out/summary.md" || fail "summary: $(cat "$out/summary.md")"
grep -q '^| areq_wo_re | 2 | ' "$out/summary.md" || fail "summary lacks areq_wo_re"

# Exactness: every metrics.csv column but the timings (*_s) equals the uninterrupted run's.
untimed() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) keep[i] = ($i !~ /_s$/) }
           { line = ""; for (i = 1; i <= NF; i++) if (keep[i]) line = line $i ","; print line }' "$1"
}
if ! diff <(untimed "$tmp/reference/areq__seed0/metrics.csv") <(untimed "$run/metrics.csv") \
  >"$tmp/diff.txt"; then
  fail "the preempted run's metrics differ from the uninterrupted run's: $(head -n 6 "$tmp/diff.txt")"
fi
echo "slurm sweep: ok ($((SECONDS - start)) s)"
