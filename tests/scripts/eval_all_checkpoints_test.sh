#!/usr/bin/env bash
# `areq eval --all-checkpoints`: one JSON line per complete checkpoint, oldest first, each equal
# to what `areq eval --checkpoint T` prints for it; an unfinished checkpoint (no
# trainer_state.json) is skipped; combining it with --checkpoint or --record is an error.
# `--csv FILE` writes the same metrics as CSV rows (t_env = the checkpoint), which `areq plot
# --metrics-file` reads.
# Usage: eval_all_checkpoints_test.sh AREQ_BINARY
set -euo pipefail
areq="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
source "$(dirname "$0")/lib.sh"

"$areq" train "${tiny_run[@]}" --set final_test_nepisode=0 --out "$out/run" >/dev/null
mkdir "$out/run/checkpoints/999999"  # an unfinished write: no trainer_state.json
steps=$(ls "$out/run/checkpoints" | grep -v 999999 | sort -n)
[ "$(echo "$steps" | wc -l)" -ge 3 ] || fail "expected >= 3 checkpoints, got: $steps"

"$areq" eval --run "$out/run" --all-checkpoints --episodes 4 >"$out/all.jsonl"
[ "$(wc -l <"$out/all.jsonl")" = "$(echo "$steps" | wc -l)" ] || fail "one line per checkpoint"
i=0
for t in $steps; do
  i=$((i + 1))
  "$areq" eval --run "$out/run" --checkpoint "$t" --episodes 4 >"$out/one.jsonl"
  [ "$(sed -n "${i}p" "$out/all.jsonl")" = "$(cat "$out/one.jsonl")" ] ||
    fail "checkpoint $t: '$(sed -n "${i}p" "$out/all.jsonl")' vs '$(cat "$out/one.jsonl")'"
  grep -q "\"checkpoint\":\"$t\"" "$out/one.jsonl" || fail "checkpoint $t not named"
done

for extra in "--checkpoint 100" "--record $out/r.jsonl"; do
  if "$areq" eval --run "$out/run" --all-checkpoints $extra 2>"$out/err.txt"; then
    fail "--all-checkpoints $extra accepted"
  fi
  grep -q "drop --checkpoint and --record" "$out/err.txt" || fail "$extra: $(cat "$out/err.txt")"
done
# --csv: a header and one row per checkpoint with the JSON lines' values, readable by plot.
"$areq" eval --run "$out/run" --all-checkpoints --episodes 4 --csv "$out/run/eval_4.csv" >"$out/all2.jsonl"
cmp -s "$out/all.jsonl" "$out/all2.jsonl" || fail "--csv changed the JSON lines"
[ ! -e "$out/run/eval_4.csv.tmp" ] || fail "the temporary file was left behind"
python3 - "$out/all.jsonl" "$out/run/eval_4.csv" <<'PY' || fail "CSV does not match the JSON lines"
import csv, json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == len(lines), (len(rows), len(lines))
assert list(rows[0].keys()) == ["t_env", "test_episodes", "test_goals_found_mean", "test_success_rate",
                                "test_return_mean", "test_ep_length_mean", "test_collisions_mean"]
for row, line in zip(rows, lines):
    assert int(row["t_env"]) == int(line["checkpoint"]), (row, line)
    assert int(row.pop("test_episodes")) == line["episodes"] == 4, (row, line)
    for key, value in row.items():
        if key != "t_env":
            # The CSV has 10 significant digits ("%.10g", as metrics.csv).
            assert abs(float(value) - line[key]) <= 1e-9 * max(1.0, abs(line[key])), (key, row, line)
PY
"$areq" plot "$out/run" --metrics-file eval_4.csv -o "$out/eval.png" >/dev/null ||
  fail "plot --metrics-file eval_4.csv"
[ -s "$out/eval.png" ] || fail "no image"
# --metrics-file is the file read: a hand-made one with its own t_env and values (one run: std 0).
printf 't_env,test_goals_found_mean,test_success_rate\n150,1,0.25\n250,2,0.75\n' >"$out/run/hand.csv"
"$areq" plot "$out/run" --metrics-file hand.csv -o "$out/hand.png" >/dev/null || fail "plot hand.csv"
for row in "150 0.25 0" "250 0.75 0" "150 1 0" "250 2 0"; do
  grep -q "^$row\$" "$out/hand.dat" || fail "no '$row' row in $(cat "$out/hand.dat")"
done
# summary reads it too: the first row at or above 0.5 is t_env 250, the last row's success 0.75.
"$areq" summary "$out/run" --metrics-file hand.csv --threshold 0.5 --format json >"$out/sum.jsonl"
python3 - "$out/sum.jsonl" <<'PY' || fail "summary --metrics-file hand.csv: $(cat "$out/sum.jsonl")"
import json, sys
j = json.loads(open(sys.argv[1]).read())
assert j["t_env_first_reach_mean"] == 250, j
assert j["test_success_rate_mean"] == 0.75, j
PY
if "$areq" plot "$out/run" --metrics-file nope.csv -o "$out/x.png" 2>"$out/err.txt"; then
  fail "a missing --metrics-file accepted"
fi
grep -q "nope.csv" "$out/err.txt" || fail "the error does not name the file: $(cat "$out/err.txt")"
echo "ok"
