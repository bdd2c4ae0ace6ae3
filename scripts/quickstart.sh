#!/usr/bin/env bash
# The main job, from a clean clone: installs the Debian packages, builds, and plays random-policy
# episodes on the default scenario with an ASCII rendering (until the learner lands, this is the
# main job), writing the episode records to results/quickstart/rollout.jsonl.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
mkdir -p results/quickstart
build/areq rollout --scenario default --episodes 3 --seed 0 --render \
  --out results/quickstart/rollout.jsonl
echo "episode records: results/quickstart/rollout.jsonl"
