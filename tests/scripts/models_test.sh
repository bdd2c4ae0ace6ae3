#!/usr/bin/env bash
# Shipped policies (models/, `areq export`; docs/training.md "Shipped policies"):
#  - export round trip: a small run exported to a policy folder (config.yaml, one checkpoint's
#    agent.pt and trainer_state.json, model.json) evaluates exactly like the run's own checkpoint,
#    and its recorded episodes replay into the HTML viewer; an export into a non-empty folder
#    is refused;
#  - every folder under models/ loads (`eval --run`) and reproduces the success rate and goals
#    found that its model.json records, on the same test episodes, within two episodes' worth
#    (other builds may round differently).
# Usage: models_test.sh AREQ_BINARY SOURCE_DIR
set -euo pipefail
areq="$1"
root="$2"
py=/usr/bin/python3
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
source "$(dirname "$0")/lib.sh"

"$areq" train "${tiny_run[@]}" --set final_test_nepisode=4 --out "$out/run" >/dev/null
"$areq" export --run "$out/run" --out "$out/model" --episodes 8 >"$out/export.json"
[ -f "$out/model/model.json" ] && [ -f "$out/model/config.yaml" ] || fail "no model.json/config.yaml"
[ ! -e "$out/model/checkpoints/"*/optimizer.pt ] || fail "the export holds the optimizer"
[ "$(ls "$out/model/checkpoints" | wc -l)" = 1 ] || fail "the export holds more than one checkpoint"
strip_run() { "$py" -c 'import json,sys; j=json.loads(sys.stdin.read()); j.pop("run",None); print(json.dumps(j,sort_keys=True))'; }
a=$("$areq" eval --run "$out/run" --episodes 8 | strip_run)
b=$("$areq" eval --run "$out/model" --episodes 8 | strip_run)
[ "$a" = "$b" ] || fail "the export evaluates differently: '$b' vs the run's '$a'"
"$py" - "$out/model/model.json" "$b" <<'PY' || fail "model.json does not hold the export's figure"
import json, sys
m = json.load(open(sys.argv[1])); e = json.loads(sys.argv[2])
assert m["episodes"] == 8 and m["test_success_rate"] == e["test_success_rate"], (m, e)
assert m["test_goals_found_mean"] == e["test_goals_found_mean"], (m, e)
PY
"$areq" eval --run "$out/model" --episodes 2 --record "$out/rec.jsonl" >/dev/null
"$areq" replay "$out/rec.jsonl" -o "$out/viewer.html" >/dev/null
[ -s "$out/viewer.html" ] || fail "no viewer from the export's episodes"
if "$areq" export --run "$out/run" --out "$out/model" >/dev/null 2>"$out/err.txt"; then
  fail "an export into a non-empty folder was accepted"
fi
grep -q "exists and is not empty" "$out/err.txt" || fail "unclear error: $(cat "$out/err.txt")"

shipped=0
for m in "$root"/models/*/model.json; do
  [ -f "$m" ] || continue
  dir=$(dirname "$m")
  n=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["episodes"])' "$m")
  got=$("$areq" eval --run "$dir" --episodes "$n")
  "$py" - "$m" "$got" <<'PY' || fail "$dir does not reproduce its model.json: $got"
import json, sys
m = json.load(open(sys.argv[1])); e = json.loads(sys.argv[2]); n = m["episodes"]
assert abs(e["test_success_rate"] - m["test_success_rate"]) <= 2.0 / n, (e, m)
assert abs(e["test_goals_found_mean"] - m["test_goals_found_mean"]) <= 2.0 * 10 / n, (e, m)
PY
  echo "ok: $dir reproduces success $("$py" -c 'import json,sys; print(json.loads(sys.argv[1])["test_success_rate"])' "$got") on $n test episodes"
  shipped=$((shipped + 1))
done
echo "export round trip ok; $shipped shipped model(s) reproduced"
