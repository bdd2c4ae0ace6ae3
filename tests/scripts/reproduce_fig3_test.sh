#!/usr/bin/env bash
# scripts/reproduce_fig3.sh (`areq sweep run --sweep fig3`) at --scale smoke: runs finish and are
# marked DONE; the panels, summary.md and claims.md are drawn; a second call skips them; a run whose last
# checkpoint and DONE marker are gone (as if killed after its first checkpoint) resumes from the
# checkpoint it has and ends with one metrics row per evaluation.
# Usage: reproduce_fig3_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1" build="$2"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
sweep=("$src/scripts/reproduce_fig3.sh" --scale smoke --seeds 1 --jobs 2
       --presets areq,areq_wo_re_utd1 --out "$out" --build "$build")
fail() { echo "FAIL: $*" >&2; exit 1; }

"${sweep[@]}" >"$out/first.txt"
for run in areq__seed0 areq_wo_re_utd1__seed0; do
  [ -e "$out/$run/DONE" ] || fail "$run has no DONE marker"
done
# smoke: areq evaluates at t_env 0, 400, 800; the UTD-1 run has twice the steps (0 ... 1600).
[ "$(tail -n +2 "$out/areq__seed0/metrics.csv" | cut -d, -f1 | tr '\n' ' ')" = "0 400 800 " ] ||
  fail "areq t_env column: $(cut -d, -f1 "$out/areq__seed0/metrics.csv" | tr '\n' ' ')"
[ "$(tail -n +2 "$out/areq_wo_re_utd1__seed0/metrics.csv" | cut -d, -f1 | tr '\n' ' ')" = \
  "0 400 800 1200 1600 " ] || fail "utd1 t_env column"

# Panels with the presets that ran (a: areq; b: areq and the UTD-1 run; c: areq), the summary.
for fig in fig3a_ablation.png fig3b_utd.png fig3c_comparison.png; do
  [ "$(head -c 4 "$out/$fig" | tail -c 3)" = PNG ] || fail "$fig is not a PNG"
done
grep -q "'(b) UTD (smoke)'" "$out/fig3b_utd.gp" || fail "panel b has no title"
grep -q 'areq_wo_re_utd1 (1 run)' "$out/fig3b_utd.gp" || fail "panel b lacks the UTD-1 run"
grep -q '^| areq | 1 | 800 |' "$out/summary.md" || fail "summary: $(cat "$out/summary.md")"
grep -q '^| areq_wo_re_utd1 | 1 | 1600 |' "$out/summary.md" || fail "summary lacks the UTD-1 run"
# The paper's five claim checks, one seed each: none is supported; the ensemble claim reads the
# UTD-1 run at areq's 800 env steps, not at its own end.
[ "$(grep -c '^  [1-5]\. not supported: .*(last three evaluations: not supported)$' "$out/first.txt")" = 5 ] || fail "claims: $(cat "$out/first.txt")"
grep -qF "first evaluation at or after 800 env steps" "$out/claims.md" || fail "claims.md: $(cat "$out/claims.md")"
grep -q '^| areq_wo_re_utd1 | 1 of 1 | ' "$out/claims.md" || fail "claims.md lacks the UTD-1 run"

"${sweep[@]}" >"$out/second.txt"
[ "$(grep -c '^done already' "$out/second.txt")" = 2 ] || fail "second call re-ran: $(cat "$out/second.txt")"

# Simulate a kill after the first checkpoint: drop DONE and the final checkpoint. Only the newest
# checkpoint holds the replay buffer, so this run (a folder of its own) saves none.
kill=("$src/scripts/reproduce_fig3.sh" --scale smoke --seeds 1 --jobs 2 --presets areq
      --out "$out/kill" --build "$build" -- --set save_buffer=false)
"${kill[@]}" >"$out/kill_first.txt"
rm "$out/kill/areq__seed0/DONE"
rm -r "$out/kill/areq__seed0/checkpoints/800"
touch "$out/kill/areq__seed0/checkpoints/400/kept"  # survives only if the run is resumed, not redone
"${kill[@]}" >"$out/third.txt"
grep -q '^start: .*areq__seed0 (resume from the checkpoint at t_env 400)' "$out/third.txt" ||
  fail "areq was not resumed: $(cat "$out/third.txt")"
[ -e "$out/kill/areq__seed0/checkpoints/400/kept" ] || fail "areq was started again, not resumed"
[ -d "$out/kill/areq__seed0/checkpoints/800" ] || fail "resumed run wrote no final checkpoint"
[ -e "$out/kill/areq__seed0/DONE" ] || fail "resumed run not marked DONE"
[ "$(tail -n +2 "$out/kill/areq__seed0/metrics.csv" | cut -d, -f1 | tr '\n' ' ')" = "0 400 800 " ] ||
  fail "after resume, t_env column: $(cut -d, -f1 "$out/kill/areq__seed0/metrics.csv" | tr '\n' ' ')"

# Bad arguments name the value.
if "$src/scripts/reproduce_fig3.sh" --scale huge 2>"$out/err.txt"; then fail "--scale huge accepted"; fi
grep -q "'huge'" "$out/err.txt" || fail "error does not name the scale: $(cat "$out/err.txt")"
echo "reproduce_fig3 smoke sweep: ok"
