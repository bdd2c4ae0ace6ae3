#!/usr/bin/env bash
# The main job, from a clean clone: installs the Debian packages, builds, and trains AREQ on the
# default scenario with a SHORT, clearly labelled budget (20,000 env steps, a few minutes on two
# cores) so that a new user sees the whole pipeline: progress lines, evaluations, metrics.csv,
# checkpoints and replays in results/quickstart/. The paper-scale command (1.5M env steps) is
#   build/areq train --config areq
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
rm -rf results/quickstart
echo "== quick start: AREQ on the default scenario, 20k env steps (paper scale is 1.5M) =="
build/areq train --config areq --scenario default --set t_max=20000 --set test_interval=5000 \
  --set log_interval=2000 --out results/quickstart
echo "run folder: results/quickstart (config.yaml, metrics.csv, curves.png, checkpoints/, replays/)"
