#!/usr/bin/env bash
# A full disk (DESIGN §8): `train` into a small tmpfs (mounted here when the user may; else the
# fallback below) runs until a checkpoint no longer fits, then exits 74 with one line naming the
# file and the system's reason, leaves no temporary checkpoint folder, and keeps its last good
# checkpoint loadable; with room again, --resume finishes the run.
# Fallback where mount is not permitted: RLIMIT_FSIZE (ulimit -f), under which a write past the
# limit fails with EFBIG ("File too large") — the same code path, another errno. The test says
# which ran.
# Usage: disk_full_test.sh AREQ_BINARY
set -euo pipefail
areq="$1"
out="$(mktemp -d)"
mounted=0
cleanup() { [ "$mounted" = 1 ] && umount "$out/disk" 2>/dev/null; rm -rf "$out"; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
run=(--config areq --scenario small --quiet --set t_max=1200 --set batch_size=4
     --set buffer_size=64 --set test_nepisode=2 --set final_test_nepisode=2
     --set test_interval=200 --set log_interval=200 --set save_interval=200
     --set plot_curves=false --set torch_threads=1 --set blas_threads=1)

mkdir "$out/disk"
# One checkpoint of this run takes about 5.8 MB: room for the first and not the second.
if mount -t tmpfs -o size=9m tmpfs "$out/disk" 2>/dev/null; then
  mounted=1 mode="tmpfs of 9 MB" reason="No space left on device"
  rc=0; "$areq" train "${run[@]}" --out "$out/disk/run" 2>"$out/err" || rc=$?
else
  mode="ulimit -f (no permission to mount a tmpfs)" reason="File too large"
  rc=0; (trap '' XFSZ; ulimit -f 2048; exec "$areq" train "${run[@]}" --out "$out/disk/run") \
    2>"$out/err" || rc=$?
fi
echo "disk full: $mode"
[ "$rc" = 74 ] || fail "exit $rc, expected 74: $(cat "$out/err")"
[ "$(wc -l <"$out/err")" = 1 ] || fail "more than one line: $(cat "$out/err")"
grep -q "^areq: error: checkpoint at t_env [0-9]* not written (.*$reason); the last good checkpoint is .*; continue with: areq train --resume $out/disk/run" "$out/err" ||
  { [ "$mounted" = 0 ] && grep -q "not written (.*$reason); no checkpoint was written yet" "$out/err"; } ||
  fail "message: $(cat "$out/err")"
ls "$out/disk/run/checkpoints" | grep -q '\.tmp$' && fail "a temporary checkpoint folder is left"
if [ "$mounted" = 0 ]; then  # the file-size limit stops the first checkpoint: nothing to resume
  echo "disk full (fallback): exit 74, one line, no temporary folder left"
  exit 0
fi
last="$(ls "$out/disk/run/checkpoints" | sort -n | tail -n 1)"
[ -n "$last" ] || fail "no checkpoint survived"
"$areq" eval --run "$out/disk/run" --episodes 2 >/dev/null || fail "the last good checkpoint does not load"

# Room again: the run resumes from its last good checkpoint and completes.
mount -o remount,size=64m "$out/disk"
"$areq" train --resume "$out/disk/run" --quiet >/dev/null
[ -e "$out/disk/run/DONE" ] || fail "the resumed run did not complete"
echo "disk full: exit 74, one line, last good checkpoint $last kept, resumed to the end"
