#!/usr/bin/env bash
# The README's main job, from a clean clone: installs what the `areq` binary needs, builds only
# that binary, and trains a team that learns within minutes: AREQ with shortest-path move hints
# and TD(lambda) targets (the areq_hints preset, docs/results.md) on the small scenario (2 agents,
# 4 goals, 13x13 mazes), until a test evaluation passes 0.9 success (at most 200,000 env steps).
# Then it writes the learning curves, a GIF and the HTML viewer of the final policy's test
# episodes into results/quickstart/ and prints where they are. The paper-scale run (AREQ on the
# default scenario, 1.5M env steps) is  build/areq train --config areq  (docs/training.md).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
scripts/setup.sh --main
AREQ_TARGETS=areq scripts/build.sh build -DAREQ_BUILD_TESTS=OFF -DAREQ_PYTHON=OFF
echo "== setup and build: $(( $(date +%s) - start )) s =="

run=results/quickstart
rm -rf "$run"
echo "== main job: areq_hints on the small scenario until test success >= 0.9 =="
build/areq train --config areq_hints --scenario small --set stop_success=0.9 \
  --set t_max=200000 --set test_interval=5000 --set log_interval=5000 --out "$run"
episodes=$(ls "$run"/replays/test_*.jsonl)
build/areq replay "$episodes" --episode 0 --fov-agent 0 -o "$run/test_episode.gif"
build/areq replay "$episodes" -o "$run/viewer.html"
echo "== done in $(( $(date +%s) - start )) s =="
echo "run folder:        $run (config.yaml, metrics.csv, checkpoints/, final_eval.json)"
echo "learning curves:   $run/curves.png"
echo "a test episode:    $run/test_episode.gif"
echo "every test episode in the viewer (open in a browser): $run/viewer.html"
echo "the final policy on 512 test episodes: $(cat "$run/final_eval.json" | tr -d '\n ' | cut -c1-200)"
