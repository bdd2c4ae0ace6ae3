// The configuration of a training/evaluation run (DESIGN §3-5), pymarl-style: YAML layers
// configs/default.yaml <- scenario <- preset <- --set key=value. Every key is declared once in
// run_config.cc with its type; default.yaml holds every default (none are hidden in code: a key
// missing after layering is an error), an unknown key is an error naming the key and the file,
// and the fully resolved config is what a run folder's config.yaml holds.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "env/scenario.h"

namespace areq {

struct RunConfig {
  std::string name;      // preset name
  std::string scenario;  // scenario name or path it was resolved from
  ScenarioConfig env;    // the resolved scenario
  uint64_t seed = 0;
  std::string device;

  // Agent network.
  std::string agent;
  int embed_dim = 0;
  int ensemble_size = 0;
  int ensemble_subset = 0;
  int rnn_hidden_dim = 0;
  bool obs_agent_id = false;
  bool obs_last_action = false;
  // The local goals drawn into the local-map CNN's input (not in the paper).
  bool agent_map_goals = false;

  // Mixer.
  std::string mixer;
  std::vector<std::string> state_parts;
  int mixing_embed_dim = 0;
  int hypernet_embed = 0;
  int qplex_num_kernel = 0;

  // Learning.
  double gamma = 0;
  std::string optimizer;
  double lr = 0;
  double optim_alpha = 0;
  double optim_eps = 0;
  double grad_norm_clip = 0;
  int target_update_interval = 0;
  bool double_q = false;
  double td_lambda = 0;
  // Updates compute only the steps of episodes still running (learn/step_cells.h): the same
  // update as on the padded rectangle up to float rounding, faster when episodes end early.
  bool pack_episodes = true;
  // A non-finite loss or gradient norm (DESIGN §8): "stop" ends the run (exit code diverged)
  // before the optimizer step; "skip_update" drops that update and counts it.
  std::string nan_policy;

  // Replay and schedule.
  int buffer_size = 0;
  int batch_size = 0;
  int batch_size_run = 0;
  int utd = 0;
  int64_t t_max = 0;
  double epsilon_start = 0;
  double epsilon_finish = 0;
  int64_t epsilon_anneal_time = 0;

  // Evaluation, logging, checkpoints.
  int64_t test_interval = 0;
  int test_nepisode = 0;
  // Greedy episodes of the evaluation after training (final_eval.json; 0: none).
  int final_test_nepisode = 0;
  // End training at the first evaluation whose test success reaches this (0: train to t_max).
  double stop_success = 0;
  int64_t log_interval = 0;
  int64_t save_interval = 0;
  bool save_buffer = false;
  // How many complete checkpoints a run keeps (0: all, which `eval --all-checkpoints` needs).
  // Only the newest checkpoint keeps its replay buffer, whatever this is.
  int keep_checkpoints = 0;
  bool plot_curves = true;  // refresh RUN_DIR/curves.png after each evaluation (gnuplot)
  std::string results_dir;

  // Threads.
  int torch_threads = 0;
  int blas_threads = 0;  // 0: the BLAS library's default
  int env_threads = 0;
};

// Where a config comes from.
struct ConfigRequest {
  std::string preset;                  // preset name (configs/NAME.yaml) or YAML path; "" = none
  std::string scenario;                // overrides the preset's `scenario` when not empty
  std::vector<std::string> overrides;  // "key=value"; "env.key=value" for scenario keys
};

// Layers default.yaml <- scenario <- preset <- overrides and validates the result.
RunConfig load_run_config(const ConfigRequest& request);

// Reads a resolved config.yaml (as written by run_config_to_yaml) — for eval and resume. A key
// the file lacks (a run folder written before that key existed) takes default.yaml's value; its
// name is appended to *keys_from_defaults when that is given.
RunConfig load_resolved_config(const std::string& path,
                               std::vector<std::string>* keys_from_defaults = nullptr);

// load_resolved_config of RUN_DIR/config.yaml for the CLI (eval, --resume, plan --run): prints a
// note on stderr naming each key taken from default.yaml.
RunConfig load_run_folder_config(const std::string& run_dir);

// The --set overrides a resumed run accepts: `t_max` (a new budget for the run it continues,
// e.g. to train a finished run for longer) and the settings that change its speed, not what it
// learns beyond float rounding (device, torch_threads, blas_threads, env_threads, plot_curves).
// Any other key, or a bad value, is a ConfigError naming it.
void apply_resume_overrides(const std::vector<std::string>& overrides, RunConfig& config);

// Every key, env section included, as YAML.
std::string run_config_to_yaml(const RunConfig& config);

// Throws ConfigError naming the first impossible value.
void validate_run_config(const RunConfig& config, const std::string& source);

// The names of the presets found in the config folders (configs/*.yaml except default.yaml).
std::vector<std::string> known_presets();

}  // namespace areq
