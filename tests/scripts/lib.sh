#!/usr/bin/env bash
# Shared by the shell tests that train a tiny run (source it after `set -euo pipefail`):
#  - fail MESSAGE: prints "FAIL: MESSAGE" and exits 1;
#  - tiny_run: `areq train` arguments for a 300-env-step areq_vdn run on the small scenario
#    with a checkpoint every 100 env steps (about 5 s), one thread each; add --out and the rest.
fail() { echo "FAIL: $*" >&2; exit 1; }
tiny_run=(--config areq_vdn --scenario small --quiet
          --set t_max=300 --set batch_size=4 --set buffer_size=16 --set batch_size_run=2
          --set test_nepisode=2 --set save_interval=100 --set test_interval=100
          --set log_interval=100 --set embed_dim=16 --set rnn_hidden_dim=16
          --set plot_curves=false --set torch_threads=1 --set blas_threads=1)
