// Training loop, evaluation, checkpoints and resume (paper §6; DESIGN §4-5).
#include "run/trainer.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/errors.h"
#include "common/file_io.h"
#include "common/stop_signal.h"
#include "config/yaml_values.h"
#include "env/gap_env.h"
#include "plan/test_episodes.h"  // the test seed stream, shared with `areq plan`
#include "run/cpu_contention.h"
#include "run/metrics_log.h"
#include "run/provenance.h"
#include "run/threads.h"
#include "viz/gnuplot_curves.h"

namespace areq {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {
constexpr uint64_t kTrainStream = 0x747261696eULL;        // "train"
constexpr uint64_t kEvalEpsilonStream = 0x6576616c65ULL;  // "evale": eval --epsilon's draws
constexpr uint64_t kLearnerStream = 0x6c6561726eULL;
constexpr uint64_t kActStream = 0x616374ULL;

// Seeds LibTorch's generator (network initialisation) before the learner is built.
const RunConfig& with_torch_seed(const RunConfig& config) {
  torch::manual_seed(derive_seed(config.seed, kLearnerStream, 1));
  return config;
}

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string format_duration(double seconds) {
  if (!(seconds >= 0) || seconds > 1e7) return "?";
  const long s = static_cast<long>(seconds);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

// Claims a new run folder whose lock (run/run_lock.h) the caller holds: a folder that holds a
// config.yaml is refused; else config.yaml is written atomically. Under the lock no other run can
// claim the folder at the same moment, and a kill leaves either no config.yaml (the same command
// starts the run again) or a complete one (--resume starts it from t_env 0), never a partial one.
void claim_run_folder(const fs::path& run_dir, const std::string& config_yaml) {
  const fs::path path = run_dir / "config.yaml";
  if (fs::exists(path))
    throw ConfigError("run folder " + run_dir.string() +
                      " already holds a run (config.yaml); use --resume " + run_dir.string() +
                      " to continue it, or another folder");
  write_file_atomically(path.string(), config_yaml);
}

// A stale temporary checkpoint folder (checkpoints/N.tmp) of a run killed while writing it.
void remove_temporary_checkpoints(const fs::path& run_dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(run_dir / "checkpoints", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".tmp") == 0)
      fs::remove_all(entry.path(), ec);
  }
}

// What DONE says: the t_env the run ended at (-1: no readable marker) and whether it ended
// there for stop_success rather than t_max.
struct DoneMarker {
  int64_t t_env = -1;
  bool stop_success = false;
};
DoneMarker read_done_marker(const std::string& run_dir) {
  DoneMarker done;
  std::ifstream in(done_marker(run_dir));
  if (!in) return done;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return done;
  if (j.contains("t_env") && j["t_env"].is_number_integer()) done.t_env = j["t_env"].get<int64_t>();
  done.stop_success = j.contains("stopped_by") && j["stopped_by"] == "stop_success";
  return done;
}
}  // namespace

std::string done_marker(const std::string& run_dir) {
  return (fs::path(run_dir) / "DONE").string();
}

torch::Device run_device(const RunConfig& config) {
  if (config.device != "cuda") return torch::Device(torch::kCPU);
  if (!torch::cuda::is_available())
    throw ConfigError(
        "device = cuda, but this LibTorch build has no CUDA or sees no GPU "
        "(torch::cuda::is_available() is false); use device cpu");
  return torch::Device(torch::kCUDA);
}

uint64_t test_seed(const RunConfig& c) { return test_pool_seed(c.seed); }
uint64_t train_seed(const RunConfig& c) { return derive_seed(c.seed, kTrainStream, 0); }

RoundSummary evaluate(QLearner& learner, const RunConfig& config, int episodes,
                      std::vector<EpisodeRecord>* records, double epsilon) {
  if (episodes <= 0) return RoundSummary{};
  if (!(epsilon >= 0.0 && epsilon <= 1.0))
    throw ConfigError("epsilon = " + shortest_double_text(epsilon) +
                      " is invalid: expected a probability in [0, 1]");
  EpisodeRunner runner(config.env, episodes, config.env_threads, test_seed(config));
  Rng rng(derive_seed(config.seed, kEvalEpsilonStream, 0));  // drawn from only when epsilon > 0
  return RoundSummary::of(runner.run_round(learner, epsilon, rng, nullptr, records));
}

nlohmann::json test_metrics_json(const RoundSummary& s) {
  return {{"episodes", s.episodes},
          {"test_goals_found_mean", s.goals_found_mean},
          {"test_success_rate", s.success_rate},
          {"test_return_mean", s.return_mean},
          {"test_ep_length_mean", s.ep_length_mean},
          {"test_collisions_mean", s.collisions_mean}};
}

std::string apply_thread_settings(const RunConfig& config) {
  // The BLAS's own count, read before LibTorch's first setting: with MKL, at::set_num_threads
  // sets MKL's count too, and blas_threads 0 means the BLAS's default on either back end.
  const int blas_default = blas_default_threads();
  at::set_num_threads(config.torch_threads);
  // LibTorch applies its count once more on a thread's first at::get_num_threads() or parallel
  // operation, and with MKL that sets MKL's count too: that happens here, so that the BLAS
  // count set next stays.
  const int torch_threads = at::get_num_threads();
  const int blas = config.blas_threads > 0 ? config.blas_threads : blas_default;
  if (blas > 0 && !set_blas_threads(blas) && config.blas_threads > 0)
    std::cerr << "warning: blas_threads = " << config.blas_threads << " has no effect: the loaded "
              << "BLAS is " << blas_name() << ", not OpenBLAS or MKL\n";
  std::ostringstream out;
  out << "torch_threads=" << torch_threads << " blas_threads=" << blas_threads() << " ("
      << blas_name() << ") env_threads=" << config.env_threads;
  return out.str();
}

std::string default_run_dir(const RunConfig& config) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof(stamp), "%Y%m%d-%H%M%S", std::localtime(&now));
  return (fs::path(config.results_dir) /
          (config.name + "__seed" + std::to_string(config.seed) + "__" + stamp))
      .string();
}

std::string checkpoint_folder(const std::string& run_dir, long long t) {
  if (t < 0) {
    const std::vector<std::string> all = complete_checkpoints(run_dir);
    if (all.empty()) throw ConfigError("--run " + run_dir + ": no checkpoint in it");
    return all.back();
  }
  const std::string ckpt = (fs::path(run_dir) / "checkpoints" / std::to_string(t)).string();
  if (!fs::exists(fs::path(ckpt) / "trainer_state.json"))
    throw ConfigError("--checkpoint " + std::to_string(t) + ": no checkpoint at " + ckpt);
  return ckpt;
}

std::vector<std::string> complete_checkpoints(const std::string& run_dir) {
  const fs::path dir = fs::path(run_dir) / "checkpoints";
  std::error_code ec;
  std::vector<std::pair<long long, std::string>> found;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || name.empty() || name.size() > 18 ||  // named by t_env: int64
        name.find_first_not_of("0123456789") != std::string::npos)
      continue;
    if (!fs::exists(entry.path() / "trainer_state.json")) continue;
    found.emplace_back(std::stoll(name), entry.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> paths;
  for (auto& [t, path] : found) paths.push_back(std::move(path));
  return paths;
}

std::string latest_checkpoint(const std::string& run_dir) {
  const std::vector<std::string> all = complete_checkpoints(run_dir);
  return all.empty() ? std::string() : all.back();
}

Trainer::Trainer(const RunConfig& config, std::string run_dir, bool resume, TrainerOptions options)
    : config_(config),
      run_dir_(std::move(run_dir)),
      options_(options),
      device_(run_device(config)),
      learner_(with_torch_seed(config), make_spec(config.env), device_,
               derive_seed(config.seed, kLearnerStream, 0)),
      buffer_(make_spec(config.env), config.buffer_size),
      runner_(config.env, config.batch_size_run, config.env_threads, train_seed(config)),
      rng_(derive_seed(config.seed, kActStream, 0)) {
  if (!resume) {
    // A scenario whose episodes cannot start (a map without room for the agents and goals) fails
    // here, before the run folder exists, not at the first reset inside run().
    GapEnv probe(config_.env);
    probe.reset(train_seed(config_));
  }
  fs::create_directories(run_dir_);  // run_device (device_ above) has checked CUDA by now
  lock_ = std::make_unique<RunLock>(run_dir_);
  if (!resume) {
    claim_run_folder(run_dir_, run_config_to_yaml(config_));
    return;
  }
  remove_temporary_checkpoints(run_dir_);
  const std::string ckpt = latest_checkpoint(run_dir_);
  if (ckpt.empty()) {
    if (!fs::exists(fs::path(run_dir_) / "config.yaml"))
      throw ConfigError("--resume " + run_dir_ + ": not a run folder (no config.yaml)");
    // Stopped before its first checkpoint: nothing of it is kept, so it starts again.
    std::cerr << "areq train: " << run_dir_
              << " has no complete checkpoint yet: starting the run from t_env 0\n";
    for (const char* name : {"metrics.csv", "metrics.jsonl", "final_eval.json", "DONE"})
      fs::remove(fs::path(run_dir_) / name);
  } else {
    load_checkpoint(ckpt);
  }
  // A run's last round overshoots its t_max, so a finished run's checkpoint lies past it: that is
  // the run having reached its budget (complete, or its final phase to do). Only a t_max lowered
  // below both the checkpoint and the folder's own t_max is an error.
  const int64_t folder_t_max =
      load_resolved_config((fs::path(run_dir_) / "config.yaml").string()).t_max;
  if (config_.t_max < state_.t_env && config_.t_max < folder_t_max)
    throw ConfigError("--resume " + run_dir_ + ": t_max = " + std::to_string(config_.t_max) +
                      " is below the checkpoint's t_env " + std::to_string(state_.t_env) +
                      " (--set t_max=N with N >= " + std::to_string(state_.t_env) +
                      " to train it on)");
  // Complete: DONE at the checkpoint's t_env, reached for t_max or for a stop_success still set.
  const DoneMarker done = read_done_marker(run_dir_);
  complete_ = done.t_env == state_.t_env &&
              (state_.t_env >= config_.t_max || (done.stop_success && config_.stop_success > 0));
  if (!complete_) fs::remove(done_marker(run_dir_));  // a new budget: DONE again at its end
  // The resumed run's config, whose budget --set t_max=N may have changed.
  write_file_atomically((fs::path(run_dir_) / "config.yaml").string(), run_config_to_yaml(config_));
}

std::string Trainer::resume_hint() const {
  const std::string last = latest_checkpoint(run_dir_);
  return (last.empty() ? std::string("no checkpoint was written yet")
                       : "the last good checkpoint is " + last) +
         "; continue with: areq train --resume " + run_dir_;
}

void Trainer::save_checkpoint(bool scheduled) {
  if (!learner_.parameters_finite())
    throw DivergedError("a parameter became non-finite by t_env " + std::to_string(state_.t_env) +
                        " (no checkpoint of it written); lower lr or grad_norm_clip");
  const fs::path final_dir = fs::path(run_dir_) / "checkpoints" / std::to_string(state_.t_env);
  const fs::path tmp = final_dir.string() + ".tmp";
  try {
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    learner_.save(tmp.string());
    if (config_.save_buffer) buffer_.save((tmp / "buffer.bin").string());
    TrainerState state = state_;
    // A stop's checkpoint leaves the schedule (every save_interval from the last scheduled one)
    // where it was, so that a stopped run checkpoints where the uninterrupted one does.
    if (scheduled) state.last_save_t = state_.t_env;
    state.buffer_saved = config_.save_buffer;
    for (int i = 0; i < 4; ++i) state.act_rng[i] = rng_.state()[i];
    // trainer_state.json last: a checkpoint folder is complete when it holds it.
    write_file_synced((tmp / "trainer_state.json").string(), state.to_json().dump(2) + "\n");
    fsync_path(tmp.string());
    fs::remove_all(final_dir);
    rename_durably(tmp.string(), final_dir.string());
  } catch (const IoError& e) {
    std::error_code ec;
    fs::remove_all(tmp, ec);  // frees the space the partial checkpoint took
    throw IoError("checkpoint at t_env " + std::to_string(state_.t_env) + " not written (" +
                  e.what() + "); " + resume_hint() + " once the disk has room");
  } catch (const fs::filesystem_error& e) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw IoError("checkpoint at t_env " + std::to_string(state_.t_env) + " not written (" +
                  e.what() + "); " + resume_hint());
  }
  if (scheduled) state_.last_save_t = state_.t_env;
  prune_checkpoints(final_dir.string());
}

void Trainer::prune_checkpoints(const std::string& newest) {
  const std::vector<std::string> all = complete_checkpoints(run_dir_);
  std::error_code ec;
  for (size_t i = 0; i < all.size(); ++i) {
    if (all[i] == newest) continue;
    // Only the newest checkpoint needs the replay buffer (to resume exactly); the older ones
    // keep their networks for `eval --all-checkpoints` unless keep_checkpoints drops them.
    const bool beyond_keep = config_.keep_checkpoints > 0 &&
                             all.size() - i > static_cast<size_t>(config_.keep_checkpoints);
    if (beyond_keep) {
      fs::remove_all(all[i], ec);
    } else {
      fs::remove(fs::path(all[i]) / "buffer.bin", ec);
      fs::remove(fs::path(all[i]) / "buffer.pt", ec);
    }
  }
}

void Trainer::load_checkpoint(const std::string& dir) {
  const std::string state_path = (fs::path(dir) / "trainer_state.json").string();
  state_ = TrainerState::parse(read_file(state_path), state_path);
  learner_.load(dir);
  wall_before_ = state_.time_collect_s + state_.time_update_s + state_.time_eval_s;
  rng_.set_state(state_.act_rng.data());
  runner_.pool().set_next_episode(state_.rounds);
  if (!state_.buffer_saved) return;
  if (fs::exists(fs::path(dir) / "buffer.bin"))
    buffer_.load((fs::path(dir) / "buffer.bin").string());
  else if (fs::exists(fs::path(dir) / "buffer.pt"))
    buffer_.load_torch_archive((fs::path(dir) / "buffer.pt").string());
  else  // an older checkpoint (only the newest keeps its buffer) or a deleted file
    std::cerr << "areq train: warning: checkpoint " << dir
              << " has no replay buffer (only a run's newest checkpoint keeps it): the run goes "
                 "on with an empty buffer, so it is no longer the exact continuation\n";
}

RoundSummary Trainer::run() {
  if (complete_) return RoundSummary{};
  const std::string threads = apply_thread_settings(config_);
  // blas_threads 0: the BLAS's default count (OpenBLAS or MKL) while the other processes leave the
  // cores free, one thread while they do not (run/cpu_contention.h).
  std::unique_ptr<BlasThreadGovernor> governor;
  if (config_.blas_threads == 0 && blas_threads() > 1)
    governor = std::make_unique<BlasThreadGovernor>(blas_threads());
  TrainerState& st = state_;
  const bool resumed = st.t_env > 0 || st.rounds > 0;
  append_provenance(run_dir_, provenance_entry(config_, st.t_env));
  MetricsLog log(run_dir_, MetricsLog::default_columns(), resumed ? st.last_test_t : -1);
  if (options_.progress) {
    std::cerr << "areq train: " << config_.name << " on " << config_.env.name << ", seed "
              << config_.seed << ", " << threads << (resumed ? ", resumed at t_env " : "")
              << (resumed ? std::to_string(st.t_env) : std::string())
              << "\n  run folder: " << run_dir_ << "\n";
  }
  const auto start = Clock::now();
  int64_t updates_at_log = learner_.updates(), t_at_log = st.t_env;
  auto log_start = Clock::now();
  RoundSummary last_test;
  double last_test_success = -1;
  bool plot_curves = config_.plot_curves;
  bool reached_stop_success = false;

  auto evaluate_and_log = [&]() {
    const auto t0 = Clock::now();
    last_test = evaluate(learner_, config_, config_.test_nepisode, nullptr);
    st.time_eval_s += seconds_since(t0);
    last_test_success = last_test.success_rate;
    const RoundSummary train = RoundSummary::of(st.pending_episodes);
    const double dt = std::max(1e-9, seconds_since(log_start));
    std::map<std::string, double> row = {
        {"t_env", double(st.t_env)},
        {"episodes", double(st.episodes)},
        {"updates", double(learner_.updates())},
        {"skipped_updates", double(st.skipped_updates)},
        {"epsilon", epsilon_at(st.t_env, config_.epsilon_start, config_.epsilon_finish,
                               config_.epsilon_anneal_time)},
        {"test_goals_found_mean", last_test.goals_found_mean},
        {"test_success_rate", last_test.success_rate},
        {"test_return_mean", last_test.return_mean},
        {"test_ep_length_mean", last_test.ep_length_mean},
        {"test_collisions_mean", last_test.collisions_mean},
        {"steps_per_s", double(st.t_env - t_at_log) / dt},
        {"updates_per_s", double(learner_.updates() - updates_at_log) / dt},
        {"wall_time_s", wall_before_ + seconds_since(start)},
        {"time_collect_s", st.time_collect_s},
        {"time_env_s", st.time_env_s},
        {"time_update_s", st.time_update_s},
        {"time_eval_s", st.time_eval_s}};
    if (train.episodes > 0) {
      row["goals_found_mean"] = train.goals_found_mean;
      row["success_rate"] = train.success_rate;
      row["return_mean"] = train.return_mean;
      row["ep_length_mean"] = train.ep_length_mean;
      row["collisions_mean"] = train.collisions_mean;
    }
    const LearnerTally& l = st.pending_learner;
    if (l.count > 0) {
      row["loss"] = l.loss / l.count;
      row["td_error_abs"] = l.td_error_abs / l.count;
      row["q_taken_mean"] = l.q_taken_mean / l.count;
      row["target_mean"] = l.target_mean / l.count;
      row["grad_norm"] = l.grad_norm / l.count;
    }
    log.write(row);
    st.last_test_t = st.t_env;
    st.pending_episodes.clear();
    st.pending_learner = LearnerTally{};
    if (plot_curves) {
      try {
        refresh_run_curves(run_dir_);
      } catch (const std::exception& e) {  // a figure is not worth stopping a run for
        std::cerr << "areq train: warning: curves.png not drawn (" << e.what()
                  << "); set plot_curves: false to skip it\n";
        plot_curves = false;
      }
    }
  };

  auto progress = [&]() {
    if (!options_.progress) return;
    const double dt = std::max(1e-9, seconds_since(log_start));
    const double sps = double(st.t_env - t_at_log) / dt;
    const double ups = double(learner_.updates() - updates_at_log) / dt;
    const double eta = sps > 0 ? double(config_.t_max - st.t_env) / sps : -1;
    char line[256];
    std::snprintf(
        line, sizeof(line),
        "t_env %lld/%lld | %.0f env steps/s | %.2f updates/s | ETA %s | eps %.3f | "
        "test success %s",
        static_cast<long long>(st.t_env), static_cast<long long>(config_.t_max), sps, ups,
        format_duration(eta).c_str(),
        epsilon_at(st.t_env, config_.epsilon_start, config_.epsilon_finish,
                   config_.epsilon_anneal_time),
        last_test_success < 0 ? "-" : std::to_string(last_test_success).substr(0, 5).c_str());
    std::cerr << line << std::endl;
  };

  auto stop_with_checkpoint = [&]() {
    if (!stop_requested()) return;
    if (latest_checkpoint(run_dir_) !=
        (fs::path(run_dir_) / "checkpoints" / std::to_string(st.t_env)).string())
      save_checkpoint(/*scheduled=*/false);
    throw StoppedBySignal("stopped by " + signal_name(stop_signal()) + " at t_env " +
                          std::to_string(st.t_env) + ": " + resume_hint());
  };

  if (st.last_test_t < 0) {  // the curve starts at t_env = 0
    evaluate_and_log();
    progress();
  }
  while (st.t_env < config_.t_max) {
    const double eps = epsilon_at(st.t_env, config_.epsilon_start, config_.epsilon_finish,
                                  config_.epsilon_anneal_time);
    auto t0 = Clock::now();
    const double env_before = runner_.env_seconds();
    const std::vector<EpisodeStats> round =
        runner_.run_round(learner_, eps, rng_, &buffer_, nullptr);
    st.time_collect_s += seconds_since(t0);
    st.time_env_s += runner_.env_seconds() - env_before;
    ++st.rounds;
    for (const auto& e : round) {
      st.t_env += e.length;
      ++st.episodes;
      st.pending_episodes.push_back(e);
    }
    if (governor) {
      const int want = governor->poll();
      if (want != blas_threads()) {
        set_blas_threads(want);
        if (options_.progress)
          std::cerr << "areq train: other processes keep " << std::fixed << std::setprecision(2)
                    << governor->last_others() << std::defaultfloat
                    << " cores busy: " << blas_name() << " on " << want << " thread"
                    << (want > 1 ? "s" : "") << " (blas_threads 0 = automatic)\n";
      }
    }
    if (buffer_.size() >= config_.batch_size) {
      t0 = Clock::now();
      for (int u = 0; u < config_.utd; ++u) {
        LearnerStats s;
        try {
          s = learner_.train(buffer_.sample(config_.batch_size, rng_));
        } catch (const DivergedError& e) {
          throw DivergedError(std::string(e.what()) + " at t_env " + std::to_string(st.t_env) +
                              "; " + resume_hint() +
                              " after lowering lr or grad_norm_clip, or set nan_policy: "
                              "skip_update");
        }
        if (s.skipped) {
          ++st.skipped_updates;
          continue;
        }
        LearnerTally& l = st.pending_learner;
        l.loss += s.loss;
        l.td_error_abs += s.td_error_abs;
        l.q_taken_mean += s.q_taken_mean;
        l.target_mean += s.target_mean;
        l.grad_norm += s.grad_norm;
        ++l.count;
      }
      st.time_update_s += seconds_since(t0);
    }
    bool finished = st.t_env >= config_.t_max;
    if (st.t_env - st.last_test_t >= config_.test_interval || finished) {
      evaluate_and_log();
      if (config_.stop_success > 0 && last_test_success >= config_.stop_success && !finished) {
        finished = reached_stop_success = true;
        if (options_.progress)
          std::fprintf(stderr,
                       "areq train: test success %.3f reached stop_success %.3f at t_env %lld\n",
                       last_test_success, config_.stop_success, static_cast<long long>(st.t_env));
      }
    }
    if (st.t_env - st.last_log_t >= config_.log_interval || finished) {
      progress();
      st.last_log_t = st.t_env;
      t_at_log = st.t_env;
      updates_at_log = learner_.updates();
      log_start = Clock::now();
    }
    if ((config_.save_interval > 0 && st.t_env - st.last_save_t >= config_.save_interval) ||
        finished)
      save_checkpoint(/*scheduled=*/true);
    stop_with_checkpoint();
    if (finished) break;  // t_max, or stop_success
  }
  if (last_test.episodes == 0)  // resumed after the last checkpoint: its row, measured again
    last_test = evaluate(learner_, config_, config_.test_nepisode, nullptr);
  // The final policy's test episodes, for the viewer.
  std::vector<EpisodeRecord> records;
  evaluate(learner_, config_, config_.test_nepisode, &records);
  stop_with_checkpoint();
  fs::create_directories(fs::path(run_dir_) / "replays");
  JsonlWriter writer(
      (fs::path(run_dir_) / "replays" / ("test_" + std::to_string(st.t_env) + ".jsonl")).string());
  for (const auto& r : records) writer.write_line(to_json_line(r));
  writer.close();
  // The final policy on many test episodes: 32 give a success rate to about +-0.08 (one standard
  // error at 0.75), and the fixed 32 can be easier or harder than the test stream as a whole
  // (docs/training.md). The first test_nepisode of them are the 32 of metrics.csv.
  if (config_.final_test_nepisode > 0) {
    const auto t0 = Clock::now();
    const RoundSummary final_test =
        evaluate(learner_, config_, config_.final_test_nepisode, nullptr);
    stop_with_checkpoint();
    nlohmann::json j = test_metrics_json(final_test);
    j["checkpoint"] = std::to_string(st.t_env);
    j["t_env"] = st.t_env;
    write_file_atomically((fs::path(run_dir_) / "final_eval.json").string(), j.dump(2) + "\n");
    if (options_.progress) {
      std::fprintf(stderr,
                   "final evaluation: test success %.3f, goals found %.2f on %d test episodes "
                   "(%.1f s; final_eval.json)\n",
                   final_test.success_rate, final_test.goals_found_mean, final_test.episodes,
                   seconds_since(t0));
    }
  }
  write_file_atomically(
      done_marker(run_dir_),
      nlohmann::json({{"t_env", st.t_env},
                      {"wall_time_s", wall_before_ + seconds_since(start)},
                      {"stopped_by", reached_stop_success ? "stop_success" : "t_max"}})
              .dump() +
          "\n");
  return last_test;
}

}  // namespace areq
