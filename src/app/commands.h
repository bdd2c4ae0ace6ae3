// The `areq` subcommands (DESIGN §1 app/): each registers its options on a CLI11 subcommand and
// returns the callback that runs it.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace areq {

using Command = std::function<int()>;

// `areq rollout`: random-policy episodes as episode records (DESIGN §2), optional ASCII render.
Command add_rollout_command(CLI::App& app);
// `areq bench env`: env-step throughput of the fast path and of the naive reference.
Command add_bench_command(CLI::App& app);
// `areq plot`: learning curves of run folders (viz/gnuplot_curves.h).
Command add_plot_command(CLI::App& app);
// `areq replay`: episode records as an animated GIF or an offline HTML viewer (viz/).
Command add_replay_command(CLI::App& app);
// `areq summary`: per-preset final results of run folders (viz/run_summary.h).
Command add_summary_command(CLI::App& app);
// `areq plan`: the reference solvers (centralized planner, greedy heuristic) on the test episodes.
Command add_plan_command(CLI::App& app);
// `areq sweep`: sweeps of training runs, locally or as a Slurm job array (sweep/, docs/cluster.md).
Command add_sweep_command(CLI::App& app);
// `areq train`: train a preset; `areq eval`: evaluate a run's checkpoint (LibTorch builds only).
Command add_train_command(CLI::App& app);
Command add_eval_command(CLI::App& app);
// `areq export`: a run's policy as a small folder that `eval --run` loads (models/).
Command add_export_command(CLI::App& app);

}  // namespace areq
