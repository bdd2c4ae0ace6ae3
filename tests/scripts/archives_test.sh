#!/usr/bin/env bash
# The sweep archives kept in git (docs/data/*/, `areq sweep archive`; docs/cluster.md
# "Archiving"): each is a sweep folder whose archived runs `sweep status` counts as done and from
# which `sweep report` draws its summary, and each archived run's final figure (final_eval.json,
# 512 test episodes of the last checkpoint) is the last row of its eval_512.csv, the same
# checkpoint on the same episodes, and the figure `sweep status` shows for the run. Run on
# copies, so the source tree is not written.
# Usage: archives_test.sh AREQ_BINARY SOURCE_DIR
set -euo pipefail
areq="$1"
root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "$0")/lib.sh"

count=0
for archive in "$root"/docs/data/*/; do
  [ -f "$archive/sweep.json" ] || fail "$archive has no sweep.json"
  name="$(basename "$archive")"
  cp -r "$archive" "$tmp/$name"
  "$areq" sweep status "$tmp/$name" >"$tmp/status.txt"
  done_runs=0
  for run in "$tmp/$name"/*/; do
    [ -f "$run/DONE" ] || continue
    done_runs=$((done_runs + 1))
    [ ! -e "$run/checkpoints" ] || fail "$name/$(basename "$run") holds checkpoints"
    for f in config.yaml metrics.csv final_eval.json eval_512.csv; do
      [ -f "$run/$f" ] || fail "$name/$(basename "$run") has DONE but no $f"
    done
    final="$(grep -o '"test_success_rate": *[0-9.]*' "$run/final_eval.json" | grep -o '[0-9.]*$')"
    last="$(tail -n 1 "$run/eval_512.csv" | cut -d, -f4)"
    [ "$(head -n 1 "$run/eval_512.csv" | cut -d, -f4)" = test_success_rate ] ||
      fail "$name/$(basename "$run")/eval_512.csv: column 4 is not test_success_rate"
    # Compared as numbers: the JSON writes 1.0 where the CSV writes 1.
    awk -v a="$final" -v b="$last" 'BEGIN { exit !(a != "" && b != "" && a + 0 == b + 0) }' ||
      fail "$name/$(basename "$run"): final_eval.json $final, eval_512.csv's last row $last"
    # status prints that figure (to 6 digits) on the run's line.
    shown="$(grep "^$(basename "$run") " "$tmp/status.txt" | grep -o ', [0-9.]* on 512 episodes' |
      grep -o '[0-9.]*' | head -n 1)"
    awk -v a="$shown" -v b="$final" 'BEGIN { d = a - b; exit !(a != "" && d < 5e-6 && d > -5e-6) }' ||
      fail "$name/$(basename "$run"): status shows '$shown' on 512 episodes, final_eval.json $final"
  done
  [ "$done_runs" -gt 0 ] || fail "$name holds no finished run"
  grep -q " runs: $done_runs done, 0 running, " "$tmp/status.txt" ||
    fail "$name: status: $(tail -n 1 "$tmp/status.txt") ($done_runs finished run folders)"
  "$areq" sweep report "$tmp/$name" >"$tmp/report.txt" || fail "$name: report: $(cat "$tmp/report.txt")"
  [ -s "$tmp/$name/summary.md" ] || fail "$name: no summary.md"
  count=$((count + 1))
done
[ "$count" -gt 0 ] || fail "no archive under $root/docs/data"
echo "archives ok: $count"
