#!/usr/bin/env bash
# The whole test suite, from a clean clone: installs the Debian packages, builds, runs every test
# with ctest (the Python package's pytest suites, label `python`, and the headless-Chromium test
# of the replay viewer included), then rebuilds the common, environment, config, viz, planner and
# sweep tests under AddressSanitizer + UndefinedBehaviorSanitizer and runs them again, then runs
# each libFuzzer target of the parsers of user files for AREQ_FUZZ_SECONDS (default 30) under
# ASan + UBSan (scripts/fuzz.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh

echo "== build (Release) =="
# ON: a missing Python toolchain fails here, not silently; tests ON after a main-job build (OFF)
scripts/build.sh build -DAREQ_PYTHON=ON -DAREQ_BUILD_TESTS=ON
echo "== tests (Release) =="
(cd build && ctest --output-on-failure -j "$(nproc)")

echo "== tests under ASan + UBSan (common, env, config, viz, plan, sweep) =="
CMAKE_BUILD_TYPE=RelWithDebInfo scripts/build.sh build-asan -DAREQ_SANITIZE=ON -DAREQ_ENV_ONLY=ON
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --output-on-failure -j "$(nproc)" -L 'common|env|config|viz|plan|sweep')

echo "== fuzzing (libFuzzer, ASan + UBSan): ${AREQ_FUZZ_SECONDS:-30} s per target =="
scripts/fuzz.sh "${AREQ_FUZZ_SECONDS:-30}"
