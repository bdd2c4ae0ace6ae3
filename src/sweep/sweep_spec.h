// The description of a sweep (DESIGN §9, docs/cluster.md): presets × seeds × a grid of `--set`
// overrides, from command-line options or from a sweep YAML file (configs/sweeps/NAME.yaml, with
// named scales such as figure 3's smoke / quick / paper), expanded into one SweepRun per run
// folder. Every backend (local process pool, Slurm job array) starts the same list.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace areq {

// The most seeds a sweep may name by count (`seeds: N`, `--seeds N`): a typo such as 1e10 is an
// error, not a loop until memory runs out.
inline constexpr int64_t kMaxSweepSeeds = 10000;

// One run of a sweep: what `areq train` is started with.
struct SweepRun {
  std::string name;    // run folder name under the sweep folder
  std::string preset;  // preset name, or the absolute path of a preset YAML file
  int64_t seed = 0;
  std::string scenario;                // "" = the preset's own scenario
  std::vector<std::string> overrides;  // "key=value" for `--set`, in order (later wins)
  int64_t t_max = 0;                   // the resolved budget (env steps), for plan and status
};

// A figure the report step draws from the finished runs of some presets (`areq plot`).
struct SweepFigure {
  std::string file;                                         // image file in the sweep folder
  std::string title;                                        // "{scale}" is replaced by the scale
  std::vector<std::string> presets;                         // the presets it shows, in order
  std::vector<std::pair<std::string, std::string>> labels;  // preset -> legend text
};

// A claim the report step checks on the finished runs (sweep/claims.h, docs/cluster.md
// "Claims"): `preset` scores higher than, or varies less across seeds than, each of `than`, in
// test success at each run's final evaluation, or with `same_steps` at each run's first
// evaluation at or after the env steps `preset`'s runs end at (its t_max).
struct SweepClaim {
  std::string claim;              // the words being checked, e.g. a quote of the paper
  std::string kind;               // "higher" or "steadier"
  std::string preset;             // a run group: a preset, or PRESET__KEY-VALUE in a grid sweep
  std::vector<std::string> than;  // the groups it is compared with
  bool same_steps = false;
};

// What the runs are made of, before expansion.
struct SweepSpec {
  std::string name = "sweep";  // for job names and the default output folder
  std::string scale;           // the scale of a sweep file ("" when none)
  std::vector<std::string> presets;
  std::vector<int64_t> seeds;
  std::string scenario;
  std::vector<std::string> overrides;  // every run
  // Per-preset overrides (a sweep file's `scales.S.presets`), applied after `overrides`.
  std::vector<std::pair<std::string, std::vector<std::string>>> preset_overrides;
  // key -> values: one run per combination (a cartesian product, keys in order).
  std::vector<std::pair<std::string, std::vector<std::string>>> grid;
  std::vector<SweepFigure> figures;
  std::vector<SweepClaim> claims;
  // > 0: each finished run's every checkpoint is also evaluated on this many test episodes
  // (`eval --all-checkpoints --csv RUN/eval_N.csv`), and the report draws from those files.
  int64_t eval_episodes = 0;
};

// The file a sweep's 512-episode (or N-episode) evaluation writes into each run folder.
std::string eval_file_name(int64_t episodes);

// Reads a sweep YAML file (docs/cluster.md "Sweep files") at `scale` ("" = the file's
// default_scale). Errors (ConfigError) name the file, the key and the bad value; an unknown
// scale lists the file's scales.
SweepSpec load_sweep_file(const std::string& path, const std::string& scale);

// A sweep file by path, or by name in the config folders' sweeps/ (configs/sweeps/NAME.yaml).
std::string find_sweep_file(const std::string& name_or_path);

// Expands a spec into runs: for each seed, each preset, each grid combination (in that order, so
// that a throttled sweep finishes every preset's first seed first). Run folder names are
// PRESET__seedK, with "__KEY-VALUE" parts before "__seed" for grid keys. Each run's config is
// resolved (`load_run_config`) to check it and to read its t_max: a bad preset, scenario or
// override is a ConfigError naming it. `thread_overrides` come before the spec's overrides, so
// an explicit --set of a thread key wins.
std::vector<SweepRun> expand_sweep(const SweepSpec& spec,
                                   const std::vector<std::string>& thread_overrides);

// The override keys `areq train --resume` accepts besides t_max (thread settings, device,
// plot_curves): those of a run's overrides are passed again on resume.
bool is_resume_override(const std::string& assignment);

}  // namespace areq
