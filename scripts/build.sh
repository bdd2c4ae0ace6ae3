#!/usr/bin/env bash
# Configures and builds areq with CMake + Ninja.
# Usage: scripts/build.sh [BUILD_DIR] [extra cmake -D options...]   (default BUILD_DIR: build)
# AREQ_TARGETS="areq ..." builds only those targets (the main job builds only the binary).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build}"
shift || true
launcher=()
if command -v ccache >/dev/null; then  # scripts/setup.sh installs it; the pip builds share it
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  # Paths relative to the source tree, so that clones in other folders (CI's) share the cache.
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
fi
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" "${launcher[@]}" \
  "$@" >/dev/null
if [ -n "${AREQ_TARGETS:-}" ]; then
  # shellcheck disable=SC2086  # a list of target names
  cmake --build "$dir" -j "$(nproc)" --target ${AREQ_TARGETS}
else
  cmake --build "$dir" -j "$(nproc)"
fi
