// A sweep folder's description, SWEEP/sweep.json (DESIGN §9): the runs (SweepRun) and figures of
// every sweep started into the folder, so that a task, `sweep status` and `sweep report` need
// nothing but the folder. The run folders themselves hold the runs' state (run_folder.h).
//
//   SWEEP/sweep.json          this file
//   SWEEP/<run>/              run folders (areq train --out)
//   SWEEP/logs/<run>.log      each run's train output, appended over its attempts
//   SWEEP/slurm/              the Slurm backend's scripts' output (%A_%a.out)
//   SWEEP/*.png, summary.md, claims.md   what `sweep report` writes
#pragma once

#include <string>
#include <vector>

#include "sweep/sweep_spec.h"

namespace areq {

struct SweepFile {
  std::string name;
  std::string scale;
  std::vector<SweepRun> runs;
  std::vector<SweepFigure> figures;
  std::vector<SweepClaim> claims;
  int64_t eval_episodes = 0;  // SweepSpec::eval_episodes
};

std::string sweep_json_path(const std::string& sweep_dir);
std::string run_dir_of(const std::string& sweep_dir, const std::string& run_name);
std::string log_path_of(const std::string& sweep_dir, const std::string& run_name);

std::string sweep_json_text(const SweepFile& sweep);
SweepFile parse_sweep_json(const std::string& text, const std::string& source);

// Reads SWEEP/sweep.json; throws ConfigError naming the file when it is missing or malformed.
SweepFile read_sweep_json(const std::string& sweep_dir);
// Writes SWEEP/sweep.json (temporary file, then rename).
void write_sweep_json(const std::string& sweep_dir, const SweepFile& sweep);

// The folder's runs after adding `added`: the old runs, then the new ones; figures, claims, name
// and scale from `added`. A run already in the folder with other settings (preset, seed, scenario,
// overrides, t_max) is a ConfigError naming the run and both values: a run folder is one run.
SweepFile merge_sweep(const SweepFile& existing, const SweepFile& added);

// The run named `name`; ConfigError listing the names when there is none.
const SweepRun& find_run(const SweepFile& sweep, const std::string& name);

}  // namespace areq
