// Training loop, evaluation, checkpoints and resume (paper §6; DESIGN §4-5).
#include "run/trainer.h"

#include <fcntl.h>
#include <unistd.h>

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

#include "config/yaml_values.h"
#include "plan/test_episodes.h"  // the test seed stream, shared with `areq plan`
#include "run/metrics_log.h"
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

void write_text_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << text;
    if (!out) throw std::runtime_error("cannot write '" + tmp.string() + "'");
  }
  fs::rename(tmp, path);
}

// Claims a new run folder: creates `config.yaml` with O_EXCL, which fails when the file exists
// (on every filesystem, unlike link(2)), so of two runs started into the same folder at once
// exactly one gets it and the other stops before writing anything. The claimer then writes the
// text over its empty file, atomically.
void claim_run_folder(const fs::path& run_dir, const std::string& config_yaml) {
  const fs::path path = run_dir / "config.yaml";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    const int err = errno;
    if (err == EEXIST)
      throw ConfigError("run folder " + run_dir.string() +
                        " already holds a run (config.yaml); use --resume " + run_dir.string() +
                        " to continue it, or another folder");
    throw std::runtime_error("cannot create '" + path.string() + "': " + std::strerror(err));
  }
  ::close(fd);
  write_text_atomically(path, config_yaml);
}
}  // namespace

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
  at::set_num_threads(config.torch_threads);
  if (config.blas_threads > 0 && !set_blas_threads(config.blas_threads))
    std::cerr << "warning: blas_threads = " << config.blas_threads
              << " has no effect: the loaded BLAS is not OpenBLAS (e.g. a LibTorch with MKL; "
                 "set MKL_NUM_THREADS instead)\n";
  std::ostringstream out;
  out << "torch_threads=" << at::get_num_threads() << " blas_threads=" << blas_threads()
      << " env_threads=" << config.env_threads;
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

std::vector<std::string> complete_checkpoints(const std::string& run_dir) {
  const fs::path dir = fs::path(run_dir) / "checkpoints";
  std::error_code ec;
  std::vector<std::pair<long, std::string>> found;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || name.empty() ||
        name.find_first_not_of("0123456789") != std::string::npos)
      continue;
    if (!fs::exists(entry.path() / "trainer_state.json")) continue;
    found.emplace_back(std::stol(name), entry.path().string());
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
  fs::create_directories(run_dir_);  // run_device (device_ above) has checked CUDA by now
  if (resume) {
    const std::string ckpt = latest_checkpoint(run_dir_);
    if (ckpt.empty())
      throw std::runtime_error("--resume " + run_dir_ + ": no checkpoint found in " + run_dir_ +
                               "/checkpoints");
    load_checkpoint(ckpt);
    if (config_.t_max < t_env_)
      throw ConfigError("--resume " + run_dir_ + ": t_max = " + std::to_string(config_.t_max) +
                        " is below the checkpoint's t_env " + std::to_string(t_env_));
  }
  if (resume) {
    // The resumed run's config, whose budget --set t_max=N may have changed.
    write_text_atomically(fs::path(run_dir_) / "config.yaml", run_config_to_yaml(config_));
  } else {
    claim_run_folder(run_dir_, run_config_to_yaml(config_));
  }
}

void Trainer::save_checkpoint() {
  const fs::path final_dir = fs::path(run_dir_) / "checkpoints" / std::to_string(t_env_);
  const fs::path tmp = final_dir.string() + ".tmp";
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  learner_.save(tmp.string());
  if (config_.save_buffer) buffer_.save((tmp / "buffer.pt").string());
  nlohmann::json state = {{"t_env", t_env_},
                          {"episodes", episodes_},
                          {"rounds", rounds_},
                          {"last_test_t", last_test_t_},
                          {"last_log_t", last_log_t_},
                          {"last_save_t", t_env_},
                          {"time_collect_s", time_collect_},
                          {"time_env_s", time_env_},
                          {"time_update_s", time_update_},
                          {"time_eval_s", time_eval_},
                          {"buffer_saved", config_.save_buffer}};
  std::vector<std::string> words;
  for (int i = 0; i < 4; ++i) words.push_back(std::to_string(rng_.state()[i]));
  state["act_rng"] = words;
  write_text_atomically(tmp / "trainer_state.json", state.dump(2) + "\n");
  fs::remove_all(final_dir);
  fs::rename(tmp, final_dir);
  last_save_t_ = t_env_;
}

void Trainer::load_checkpoint(const std::string& dir) {
  std::ifstream in(fs::path(dir) / "trainer_state.json");
  const nlohmann::json state = nlohmann::json::parse(in);
  learner_.load(dir);
  t_env_ = state.at("t_env").get<int64_t>();
  episodes_ = state.at("episodes").get<int64_t>();
  rounds_ = state.at("rounds").get<int64_t>();
  last_test_t_ = state.at("last_test_t").get<int64_t>();
  last_log_t_ = state.at("last_log_t").get<int64_t>();
  last_save_t_ = state.at("last_save_t").get<int64_t>();
  time_collect_ = state.at("time_collect_s").get<double>();
  time_env_ = state.value("time_env_s", 0.0);  // absent in checkpoints of older versions
  time_update_ = state.at("time_update_s").get<double>();
  time_eval_ = state.at("time_eval_s").get<double>();
  wall_before_ = time_collect_ + time_update_ + time_eval_;
  uint64_t words[4];
  for (int i = 0; i < 4; ++i) words[i] = std::stoull(state.at("act_rng")[i].get<std::string>());
  rng_.set_state(words);
  runner_.pool().set_next_episode(rounds_);
  if (state.at("buffer_saved").get<bool>() && fs::exists(fs::path(dir) / "buffer.pt"))
    buffer_.load((fs::path(dir) / "buffer.pt").string());
}

RoundSummary Trainer::run() {
  const std::string threads = apply_thread_settings(config_);
  const bool resumed = t_env_ > 0 || rounds_ > 0;
  MetricsLog log(run_dir_, MetricsLog::default_columns(), resumed ? last_test_t_ : -1);
  if (options_.progress) {
    std::cerr << "areq train: " << config_.name << " on " << config_.env.name << ", seed "
              << config_.seed << ", " << threads << (resumed ? ", resumed at t_env " : "")
              << (resumed ? std::to_string(t_env_) : std::string())
              << "\n  run folder: " << run_dir_ << "\n";
  }
  const auto start = Clock::now();
  std::vector<EpisodeStats> train_episodes;
  LearnerStats stats_sum;
  int64_t stats_count = 0, updates_at_log = learner_.updates(), t_at_log = t_env_;
  auto log_start = Clock::now();
  RoundSummary last_test;
  double last_test_success = -1;
  bool plot_curves = config_.plot_curves;

  auto evaluate_and_log = [&]() {
    const auto t0 = Clock::now();
    last_test = evaluate(learner_, config_, config_.test_nepisode, nullptr);
    time_eval_ += seconds_since(t0);
    last_test_success = last_test.success_rate;
    const RoundSummary train = RoundSummary::of(train_episodes);
    const double dt = std::max(1e-9, seconds_since(log_start));
    std::map<std::string, double> row = {
        {"t_env", double(t_env_)},
        {"episodes", double(episodes_)},
        {"updates", double(learner_.updates())},
        {"epsilon", epsilon_at(t_env_, config_.epsilon_start, config_.epsilon_finish,
                               config_.epsilon_anneal_time)},
        {"test_goals_found_mean", last_test.goals_found_mean},
        {"test_success_rate", last_test.success_rate},
        {"test_return_mean", last_test.return_mean},
        {"test_ep_length_mean", last_test.ep_length_mean},
        {"test_collisions_mean", last_test.collisions_mean},
        {"steps_per_s", double(t_env_ - t_at_log) / dt},
        {"updates_per_s", double(learner_.updates() - updates_at_log) / dt},
        {"wall_time_s", wall_before_ + seconds_since(start)},
        {"time_collect_s", time_collect_},
        {"time_env_s", time_env_},
        {"time_update_s", time_update_},
        {"time_eval_s", time_eval_}};
    if (train.episodes > 0) {
      row["goals_found_mean"] = train.goals_found_mean;
      row["success_rate"] = train.success_rate;
      row["return_mean"] = train.return_mean;
      row["ep_length_mean"] = train.ep_length_mean;
      row["collisions_mean"] = train.collisions_mean;
    }
    if (stats_count > 0) {
      row["loss"] = stats_sum.loss / stats_count;
      row["td_error_abs"] = stats_sum.td_error_abs / stats_count;
      row["q_taken_mean"] = stats_sum.q_taken_mean / stats_count;
      row["target_mean"] = stats_sum.target_mean / stats_count;
      row["grad_norm"] = stats_sum.grad_norm / stats_count;
    }
    log.write(row);
    last_test_t_ = t_env_;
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
    const double sps = double(t_env_ - t_at_log) / dt;
    const double ups = double(learner_.updates() - updates_at_log) / dt;
    const double eta = sps > 0 ? double(config_.t_max - t_env_) / sps : -1;
    char line[256];
    std::snprintf(
        line, sizeof(line),
        "t_env %lld/%lld | %.0f env steps/s | %.2f updates/s | ETA %s | eps %.3f | "
        "test success %s",
        static_cast<long long>(t_env_), static_cast<long long>(config_.t_max), sps, ups,
        format_duration(eta).c_str(),
        epsilon_at(t_env_, config_.epsilon_start, config_.epsilon_finish,
                   config_.epsilon_anneal_time),
        last_test_success < 0 ? "-" : std::to_string(last_test_success).substr(0, 5).c_str());
    std::cerr << line << std::endl;
  };

  if (last_test_t_ < 0) {  // the curve starts at t_env = 0
    evaluate_and_log();
    progress();
  }
  while (t_env_ < config_.t_max) {
    const double eps = epsilon_at(t_env_, config_.epsilon_start, config_.epsilon_finish,
                                  config_.epsilon_anneal_time);
    auto t0 = Clock::now();
    const double env_before = runner_.env_seconds();
    const std::vector<EpisodeStats> round =
        runner_.run_round(learner_, eps, rng_, &buffer_, nullptr);
    time_collect_ += seconds_since(t0);
    time_env_ += runner_.env_seconds() - env_before;
    ++rounds_;
    for (const auto& e : round) {
      t_env_ += e.length;
      ++episodes_;
      train_episodes.push_back(e);
    }
    if (buffer_.size() >= config_.batch_size) {
      t0 = Clock::now();
      for (int u = 0; u < config_.utd; ++u) {
        const LearnerStats s = learner_.train(buffer_.sample(config_.batch_size, rng_));
        stats_sum.loss += s.loss;
        stats_sum.td_error_abs += s.td_error_abs;
        stats_sum.q_taken_mean += s.q_taken_mean;
        stats_sum.target_mean += s.target_mean;
        stats_sum.grad_norm += s.grad_norm;
        ++stats_count;
      }
      time_update_ += seconds_since(t0);
    }
    const bool finished = t_env_ >= config_.t_max;
    if (t_env_ - last_test_t_ >= config_.test_interval || finished) {
      evaluate_and_log();
      train_episodes.clear();
      stats_sum = LearnerStats{};
      stats_count = 0;
    }
    if (t_env_ - last_log_t_ >= config_.log_interval || finished) {
      progress();
      last_log_t_ = t_env_;
      t_at_log = t_env_;
      updates_at_log = learner_.updates();
      log_start = Clock::now();
    }
    if ((config_.save_interval > 0 && t_env_ - last_save_t_ >= config_.save_interval) || finished)
      save_checkpoint();
  }
  // The final policy's test episodes, for the viewer.
  std::vector<EpisodeRecord> records;
  evaluate(learner_, config_, config_.test_nepisode, &records);
  fs::create_directories(fs::path(run_dir_) / "replays");
  JsonlWriter writer(
      (fs::path(run_dir_) / "replays" / ("test_" + std::to_string(t_env_) + ".jsonl")).string());
  for (const auto& r : records) writer.write_line(to_json_line(r));
  writer.close();
  // The final policy on many test episodes: 32 give a success rate to about +-0.08 (one standard
  // error at 0.75), and the fixed 32 can be easier or harder than the test stream as a whole
  // (docs/training.md). The first test_nepisode of them are the 32 of metrics.csv.
  if (config_.final_test_nepisode > 0) {
    const auto t0 = Clock::now();
    const RoundSummary final_test =
        evaluate(learner_, config_, config_.final_test_nepisode, nullptr);
    nlohmann::json j = test_metrics_json(final_test);
    j["checkpoint"] = std::to_string(t_env_);
    j["t_env"] = t_env_;
    write_text_atomically(fs::path(run_dir_) / "final_eval.json", j.dump(2) + "\n");
    if (options_.progress) {
      std::fprintf(stderr,
                   "final evaluation: test success %.3f, goals found %.2f on %d test episodes "
                   "(%.1f s; final_eval.json)\n",
                   final_test.success_rate, final_test.goals_found_mean, final_test.episodes,
                   seconds_since(t0));
    }
  }
  return last_test;
}

}  // namespace areq
