#!/usr/bin/env bash
# The whole test suite, from a clean clone: installs the Debian packages, builds, runs every test
# with ctest (the Python package's pytest suites, label `python`, and the headless-Chromium test
# of the replay viewer included), then rebuilds the common, environment, config, viz, planner and
# sweep tests under AddressSanitizer + UndefinedBehaviorSanitizer and runs them again, then runs
# each libFuzzer target of the parsers of user files for AREQ_FUZZ_SECONDS (default 30) under
# ASan + UBSan (scripts/fuzz.sh). Between the two, the pip route of the Python package
# (scripts/test_pip.sh): `pip install .` into fresh venvs of pyenv's CPython AREQ_PIP_PYTHONS
# (default "3.12 3.13") and of Debian's python3, and the whole Python suite in each; then the
# repaired binary wheel without build tools (scripts/test_wheel.sh); then the package-index
# route of the areq command (scripts/test_torch2.sh): the index's torch 2.x in a fresh venv,
# scripts/install_trainer.sh, the learn and sweep tests built against that torch, and
# checkpoints between the two LibTorch builds.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh

echo "== build (Release) =="
# ON: a missing Python toolchain fails here, not silently; tests ON after a main-job build (OFF)
numpy2=()
[ -x .venv-numpy2/bin/python ] && numpy2=(-DAREQ_NUMPY2_PYTHON="$PWD/.venv-numpy2/bin/python")
scripts/build.sh build -DAREQ_PYTHON=ON -DAREQ_BUILD_TESTS=ON "${numpy2[@]}"
echo "== tests (Release) =="
(cd build && ctest --output-on-failure -j "$(nproc)")

echo "== the pip route: pip install . and the Python suite (scripts/test_pip.sh) =="
# shellcheck disable=SC2086  # a list of versions
scripts/test_pip.sh ${AREQ_PIP_PYTHONS:-3.12 3.13} debian
echo "== the binary wheel: pip wheel, auditwheel repair, the suite without build tools =="
scripts/test_wheel.sh 3.12
echo "== the areq command against the index's torch 2.x (scripts/test_torch2.sh) =="
scripts/test_torch2.sh 3.12

echo "== tests under ASan + UBSan (common, env, config, viz, plan, sweep) =="
CMAKE_BUILD_TYPE=RelWithDebInfo scripts/build.sh build-asan -DAREQ_SANITIZE=ON -DAREQ_ENV_ONLY=ON
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --output-on-failure -j "$(nproc)" -L 'common|env|config|viz|plan|sweep')

echo "== fuzzing (libFuzzer, ASan + UBSan): ${AREQ_FUZZ_SECONDS:-30} s per target =="
scripts/fuzz.sh "${AREQ_FUZZ_SECONDS:-30}"
