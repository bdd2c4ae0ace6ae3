#!/usr/bin/env bash
# `areq replay` draws each record's own field of view: episodes recorded on a scenario with a
# 7x7 view carry "fov": 7, the GIF drawn without --fov equals the one drawn with --fov 7 and
# differs from --fov 11, a given --fov overrides the records in the HTML viewer's data, and an
# even --fov is an error.
# Usage: replay_fov_test.sh AREQ_BINARY
set -euo pipefail
areq="$1"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$areq" rollout --scenario small --set fov=7 --episodes 2 --seed 0 --out "$out/r.jsonl" >/dev/null
[ "$(grep -o '"fov":7' "$out/r.jsonl" | wc -l)" = 2 ] || fail "records lack \"fov\":7"
"$areq" replay "$out/r.jsonl" --fov-agent 0 -o "$out/own.gif" >/dev/null
"$areq" replay "$out/r.jsonl" --fov-agent 0 --fov 7 -o "$out/seven.gif" >/dev/null
"$areq" replay "$out/r.jsonl" --fov-agent 0 --fov 11 -o "$out/eleven.gif" >/dev/null
cmp -s "$out/own.gif" "$out/seven.gif" || fail "the record's fov 7 is not what the GIF draws"
! cmp -s "$out/own.gif" "$out/eleven.gif" || fail "--fov 11 draws the same GIF as fov 7"
"$areq" replay "$out/r.jsonl" --fov 9 -o "$out/v.html" >/dev/null
[ "$(grep -o '"fov":9' "$out/v.html" | wc -l)" = 2 ] || fail "--fov 9 does not override the records"
! grep -q '"fov":7' "$out/v.html" || fail "the viewer still holds fov 7"
# An even --fov is an error naming it, for the viewer as for the GIF.
for ext in html gif; do
  if "$areq" replay "$out/r.jsonl" --fov 4 -o "$out/even.$ext" 2>"$out/err.txt"; then
    fail "--fov 4 accepted for .$ext"
  fi
  grep -q -- "--fov 4: expected an odd field-of-view side" "$out/err.txt" ||
    fail "--fov 4 ($ext): $(cat "$out/err.txt")"
done
echo "replay fov: ok"
