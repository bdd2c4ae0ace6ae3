// AREQ / QMIX / VDN / QPLEX updates (paper eq. 5-7; DESIGN §4).
#include "learn/q_learner.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "common/errors.h"
#include "common/file_io.h"
#include "learn/td_targets.h"

namespace areq {

AgentNetOptions agent_net_options(const RunConfig& c, const EnvSpec& s) {
  AgentNetOptions o;
  o.kind = c.agent;
  o.fov = s.fov;
  o.max_local_goals = s.max_local_goals;
  o.goal_dist_dim = s.goal_dist_size();
  o.extra_dim = obs_features(c, s).extra_dim();
  o.embed_dim = c.embed_dim;
  o.map_goals = c.agent_map_goals;
  o.members = c.ensemble_size;
  o.hidden_dim = c.rnn_hidden_dim;
  o.n_actions = s.n_actions;
  return o;
}

MixerOptions mixer_options(const RunConfig& c, const EnvSpec& s) {
  MixerOptions o;
  o.kind = c.mixer;
  o.n_agents = s.n_agents;
  o.n_actions = s.n_actions;
  o.state_dim = selected_state_dim(s, c.state_parts);
  o.embed_dim = c.mixing_embed_dim;
  o.hypernet_embed = c.hypernet_embed;
  o.num_kernel = c.qplex_num_kernel;
  return o;
}

ObsFeatures obs_features(const RunConfig& c, const EnvSpec& s) {
  ObsFeatures f;
  f.agent_id = c.obs_agent_id;
  f.last_action = c.obs_last_action;
  f.n_agents = s.n_agents;
  f.n_actions = s.n_actions;
  return f;
}

QLearner::QLearner(const RunConfig& config, const EnvSpec& spec, const torch::Device& device,
                   uint64_t seed)
    : config_(config),
      spec_(spec),
      device_(device),
      features_(obs_features(config, spec)),
      mixer_options_(mixer_options(config, spec)),
      rng_(seed) {
  agent_ = AgentNet(agent_net_options(config, spec));
  agent_->to(device_);
  target_agent_ = clone_agent_net(agent_);
  mixer_ = make_mixer(mixer_options_);
  mixer_->to(device_);
  target_mixer_ = clone_mixer(mixer_, mixer_options_);
  for (auto& p : agent_->parameters()) params_.push_back(p);
  for (auto& p : mixer_->parameters()) params_.push_back(p);
  for (auto& p : target_agent_->parameters()) p.set_requires_grad(false);
  for (auto& p : target_mixer_->parameters()) p.set_requires_grad(false);
  if (config.optimizer == "adam") {
    optimizer_ = std::make_unique<torch::optim::Adam>(
        params_, torch::optim::AdamOptions(config.lr).eps(config.optim_eps));
  } else {
    optimizer_ = std::make_unique<torch::optim::RMSprop>(
        params_,
        torch::optim::RMSpropOptions(config.lr).alpha(config.optim_alpha).eps(config.optim_eps));
  }
}

torch::Tensor QLearner::draw_subsets() {
  const int64_t N = config_.ensemble_size, M = config_.ensemble_subset, n = spec_.n_agents;
  torch::Tensor mask = torch::zeros({N, n}, torch::kBool);
  std::vector<int64_t> members(static_cast<size_t>(N));
  for (int64_t i = 0; i < n; ++i) {
    for (int64_t k = 0; k < N; ++k) members[k] = k;
    for (int64_t k = 0; k < M; ++k) {
      const int64_t j = k + static_cast<int64_t>(rng_.below(static_cast<uint64_t>(N - k)));
      std::swap(members[k], members[j]);
      mask[members[k]][i] = true;
    }
  }
  return mask;
}

torch::Tensor QLearner::ensemble_target_max(const torch::Tensor& target_q,
                                            const torch::Tensor& subsets) {
  const torch::Tensor keep =
      subsets.to(target_q.device()).view({subsets.size(0), 1, 1, subsets.size(1), 1});
  const torch::Tensor masked =
      target_q.masked_fill(keep.logical_not(), std::numeric_limits<float>::infinity());
  return std::get<0>(std::get<0>(masked.min(0)).max(-1));  // [T, B, n]
}

torch::Tensor QLearner::ensemble_target_double(const torch::Tensor& target_q,
                                               const torch::Tensor& online_q,
                                               const torch::Tensor& subsets) {
  const torch::Tensor best = online_q.mean(0).argmax(-1, /*keepdim=*/true);  // [T, B, n, 1]
  const torch::Tensor chosen =
      target_q.gather(-1, best.unsqueeze(0).expand({target_q.size(0), -1, -1, -1, -1}));
  const torch::Tensor keep =
      subsets.to(target_q.device()).view({subsets.size(0), 1, 1, subsets.size(1), 1});
  return std::get<0>(
             chosen.masked_fill(keep.logical_not(), std::numeric_limits<float>::infinity()).min(0))
      .squeeze(-1);
}

torch::Tensor QLearner::agent_q(AgentNet& net, const ObsBatch& obs, int64_t steps, int64_t R) {
  torch::Tensor h = net->initial_hidden(R);
  if (!per_step_forward_) return net->forward(obs, steps, h);
  std::vector<torch::Tensor> out;
  for (int64_t t = 0; t < steps; ++t) {
    out.push_back(net->forward(obs.narrow_rows(t * R, R), 1, h));
  }
  return torch::cat(out, 1);
}

torch::Tensor QLearner::target_q(const ObsBatch& obs, int64_t steps, int64_t B,
                                 const torch::Tensor& subsets) {
  const int64_t N = subsets.size(0), n = subsets.size(1);
  if (per_step_forward_ || config_.ensemble_subset >= N)
    return agent_q(target_agent_, obs, steps, B * n);
  // Member k is read only for the agents whose subset holds it: run it on their rows only
  // (rows of a step are b * n + i), half the target heads' work for M = N / 2.
  const auto keep = subsets.accessor<bool, 2>();
  std::vector<torch::Tensor> rows(static_cast<size_t>(N));
  for (int64_t k = 0; k < N; ++k) {
    std::vector<int64_t> mine;
    for (int64_t b = 0; b < B; ++b)
      for (int64_t i = 0; i < n; ++i)
        if (keep[k][i]) mine.push_back(b * n + i);
    rows[static_cast<size_t>(k)] = torch::tensor(mine, torch::kLong);
  }
  return target_agent_->forward_rows(obs, steps, B * n, rows);
}

LearnerStats QLearner::train(const EpisodeBatch& cpu_batch) {
  const EpisodeBatch b = cpu_batch.to(device_);
  const int64_t B = b.batch_size(), T = b.steps(), n = spec_.n_agents, A = spec_.n_actions;
  const int64_t N = config_.ensemble_size;
  const ObsBatch obs = obs_from_batch(b, features_);
  const torch::Tensor state = b.state.transpose(0, 1);  // [T+1, B, S]
  const torch::Tensor selected = select_state(state, spec_, config_.state_parts);
  const int64_t S = selected.defined() ? selected.size(-1) : 0;
  // One copy into [(T+1) * B, S] rows (step-major); the online mixer reads rows [0, T*B), the
  // target mixer rows [B, (T+1)*B), both as views.
  const torch::Tensor state_rows = S > 0 ? selected.reshape({(T + 1) * B, S}) : torch::Tensor();
  const torch::Tensor actions = b.actions.transpose(0, 1);  // [T, B, n]
  const torch::Tensor reward = b.reward.t();                // [T, B]
  const torch::Tensor terminated = b.terminated.t();
  const torch::Tensor mask = b.filled.t();

  // The online Q of the last (next-state) step is needed only to pick double-Q actions.
  const int64_t online_steps = config_.double_q ? T + 1 : T;
  const torch::Tensor q =
      agent_q(agent_, obs.narrow_rows(0, online_steps * B * n), online_steps, B * n)
          .view({N, online_steps, B, n, A});
  const torch::Tensor q_now = q.narrow(1, 0, T);
  const torch::Tensor q_taken =
      q_now.gather(-1, actions.unsqueeze(0).unsqueeze(-1).expand({N, T, B, n, 1})).squeeze(-1);

  torch::Tensor targets;
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor subsets = draw_subsets();
    const torch::Tensor qt =
        target_q(obs, T + 1, B, subsets).view({N, T + 1, B, n, A}).narrow(1, 1, T);
    const torch::Tensor q_next =
        config_.double_q ? ensemble_target_double(qt, q.detach().narrow(1, 1, T), subsets)
                         : ensemble_target_max(qt, subsets);  // [T, B, n]
    MixerInput next;
    next.q = q_next.reshape({1, T * B, n});
    if (S > 0) next.state = state_rows.narrow(0, B, T * B);
    const torch::Tensor next_tot = target_mixer_->forward(next).view({T, B});
    targets =
        td_lambda_targets(reward, terminated, mask, next_tot, config_.gamma, config_.td_lambda);
  }

  MixerInput now;
  now.q = q_taken.reshape({N, T * B, n});
  if (S > 0) now.state = state_rows.narrow(0, 0, T * B);
  if (config_.mixer == "qplex") {
    now.q_max = std::get<0>(q_now.detach().max(-1)).reshape({N, T * B, n});
    now.actions = torch::one_hot(actions, A).to(torch::kFloat32).reshape({T * B, n * A});
  }
  const torch::Tensor q_tot = mixer_->forward(now).view({N, T, B});
  const torch::Tensor td = (q_tot - targets.unsqueeze(0)) * mask.unsqueeze(0);
  const torch::Tensor mask_sum = mask.sum().clamp_min(1.0);
  const torch::Tensor loss = td.pow(2).sum() / mask_sum;  // sum over members of masked means

  optimizer_->zero_grad();
  loss.backward();
  const double grad_norm = torch::nn::utils::clip_grad_norm_(params_, config_.grad_norm_clip);
  const double loss_value = loss.item<double>();
  // The NaN guard (DESIGN §8): a non-finite loss or gradient norm never reaches the parameters.
  if (!std::isfinite(loss_value) || !std::isfinite(grad_norm)) {
    optimizer_->zero_grad();
    const std::string what =
        std::string("non-finite ") + (std::isfinite(loss_value) ? "gradient norm" : "loss") +
        " (loss " + std::to_string(loss_value) + ", gradient norm " + std::to_string(grad_norm) +
        ") in update " + std::to_string(updates_ + 1);
    if (config_.nan_policy != "skip_update") throw DivergedError(what);
    LearnerStats skipped;
    skipped.skipped = true;
    return skipped;
  }
  optimizer_->step();
  ++updates_;
  if (updates_ % config_.target_update_interval == 0) update_targets();

  LearnerStats stats;
  torch::NoGradGuard no_grad;
  const double cells = mask_sum.item<double>() * N;
  stats.loss = loss_value;
  stats.td_error_abs = td.abs().sum().item<double>() / cells;
  stats.q_taken_mean = (q_tot * mask.unsqueeze(0)).sum().item<double>() / cells;
  stats.target_mean = (targets * mask).sum().item<double>() / mask_sum.item<double>();
  stats.grad_norm = grad_norm;
  return stats;
}

void QLearner::update_targets() {
  copy_module_state(*agent_, *target_agent_);
  copy_module_state(*mixer_, *target_mixer_);
}

namespace {

// Serialises to memory, then writes the file with write_file_synced: a full disk is an IoError
// naming the file (LibTorch's own file writer throws from its destructor there, which aborts).
void save_archive(torch::serialize::OutputArchive& archive, const std::string& path) {
  std::ostringstream bytes;
  archive.save_to(bytes);
  write_file_synced(path, bytes.str());
}

// Loads one checkpoint file; a missing, damaged or mismatched file is a ConfigError naming it.
template <typename Use>
void load_archive(const std::string& path, const torch::Device& device, Use&& use) {
  if (!std::filesystem::exists(path))
    throw ConfigError("checkpoint file '" + path + "' is missing");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path, device);
    use(archive);
  } catch (const c10::Error& e) {
    throw ConfigError("checkpoint file '" + path + "' is damaged or of another network (" +
                      first_line(e.what_without_backtrace()) + ")");
  }
}

}  // namespace

void QLearner::save(const std::string& dir) const {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  auto save_module = [&](const torch::nn::Module& m, const std::string& name) {
    torch::serialize::OutputArchive archive;
    m.save(archive);
    save_archive(archive, (fs::path(dir) / name).string());
  };
  save_module(*agent_, "agent.pt");
  save_module(*target_agent_, "target_agent.pt");
  save_module(*mixer_, "mixer.pt");
  save_module(*target_mixer_, "target_mixer.pt");
  torch::serialize::OutputArchive opt;
  optimizer_->save(opt);
  save_archive(opt, (fs::path(dir) / "optimizer.pt").string());
  torch::serialize::OutputArchive counters;
  std::vector<int64_t> words = {updates_};
  for (int i = 0; i < 4; ++i) words.push_back(static_cast<int64_t>(rng_.state()[i]));
  counters.write("learner", torch::tensor(words, torch::kInt64));
  save_archive(counters, (fs::path(dir) / "learner_state.pt").string());
}

void QLearner::load(const std::string& dir) {
  namespace fs = std::filesystem;
  auto file = [&](const char* name) { return (fs::path(dir) / name).string(); };
  auto load_module = [&](torch::nn::Module& m, const char* name) {
    load_archive(file(name), device_, [&](torch::serialize::InputArchive& a) { m.load(a); });
  };
  load_module(*agent_, "agent.pt");
  load_module(*target_agent_, "target_agent.pt");
  load_module(*mixer_, "mixer.pt");
  load_module(*target_mixer_, "target_mixer.pt");
  load_archive(file("optimizer.pt"), device_,
               [&](torch::serialize::InputArchive& a) { optimizer_->load(a); });
  torch::Tensor words;
  load_archive(file("learner_state.pt"), torch::Device(torch::kCPU),
               [&](torch::serialize::InputArchive& a) { a.read("learner", words); });
  if (words.dim() != 1 || words.numel() != 5 || words.scalar_type() != torch::kInt64)
    throw ConfigError("checkpoint file '" + file("learner_state.pt") +
                      "' is damaged (expected 5 int64 counters)");
  updates_ = words[0].item<int64_t>();
  uint64_t state[4];
  for (int i = 0; i < 4; ++i) state[i] = static_cast<uint64_t>(words[1 + i].item<int64_t>());
  if ((state[0] | state[1] | state[2] | state[3]) == 0 || updates_ < 0)
    throw ConfigError("checkpoint file '" + file("learner_state.pt") +
                      "' is damaged (a negative update count or an all-zero generator state)");
  rng_.set_state(state);
}

bool QLearner::parameters_finite() const {
  torch::NoGradGuard no_grad;
  for (const torch::Tensor& p : params_)
    if (!torch::isfinite(p).all().item<bool>()) return false;
  return true;
}

}  // namespace areq
