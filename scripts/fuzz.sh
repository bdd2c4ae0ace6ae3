#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/) with clang under AddressSanitizer + UBSan and runs
# each: first over its seed corpus and regression inputs (tests/fuzz/corpus/NAME/), then for
# SECONDS of new inputs (a scratch copy of the corpus grows; the repo's is left as it is). Fails
# on a crash, a leak, an uncaught exception or a hang (> 10 s on one input); the input that did it
# is saved as build-fuzz/crash-NAME-*.
# The mutations follow a fixed seed (AREQ_FUZZ_SEED, default 1), so a run explores the same
# sequence of inputs on every machine, a faster machine further along it.
# Usage: scripts/fuzz.sh [SECONDS per target, default 45] [target ...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-45}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scenario map_file episode_record checkpoint_meta sweep_file)
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be an integer, not '$seconds'" >&2; exit 2; }

CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DAREQ_ENV_ONLY=ON -DAREQ_FUZZ=ON -DAREQ_SANITIZE=ON -DAREQ_PYTHON=OFF >/dev/null
cmake --build build-fuzz -j "$(nproc)" --target $(printf 'fuzz_%s ' "${targets[@]}")

export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
for name in "${targets[@]}"; do
  corpus="tests/fuzz/corpus/$name"
  scratch="build-fuzz/corpus-$name"
  log="build-fuzz/fuzz-$name.log"
  rm -rf "$scratch" build-fuzz/crash-"$name"-* && mkdir -p "$scratch" && cp "$corpus"/* "$scratch"/
  echo "== fuzz_$name: $(ls "$corpus" | wc -l) committed inputs, then ${seconds} s of new ones =="
  rc=0
  build-fuzz/fuzz_"$name" -runs=0 -timeout=10 -artifact_prefix="build-fuzz/crash-$name-" \
    "$corpus" >"$log" 2>&1 || rc=$?
  [ "$rc" -eq 0 ] && { build-fuzz/fuzz_"$name" -seed="${AREQ_FUZZ_SEED:-1}" \
    -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1 \
    -artifact_prefix="build-fuzz/crash-$name-" "$scratch" >>"$log" 2>&1 || rc=$?; }
  grep -E "stat::number_of_executed_units|stat::new_units_added" "$log" | tr '\n' ' ' || true
  echo
  if [ "$rc" -ne 0 ]; then
    grep -E "^==|SUMMARY|ERROR|terminate|what\(\)" "$log" | head -n 20 >&2 || true
    echo "fuzz.sh: fuzz_$name failed (exit $rc; log $log; input: $(ls build-fuzz/crash-"$name"-* 2>/dev/null))" >&2
    exit 1
  fi
done
echo "fuzz: all ${#targets[@]} targets ran clean"
