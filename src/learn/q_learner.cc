// AREQ / QMIX / VDN / QPLEX updates (paper eq. 5-7; DESIGN §4).
#include "learn/q_learner.h"

#include <torch/version.h>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include "common/errors.h"
#include "common/file_io.h"
#include "learn/td_targets.h"

namespace areq {

namespace {
// The optimizer's options from the config, at construction and again after a checkpoint's load.
torch::optim::AdamOptions adam_options(const RunConfig& c) {
  return torch::optim::AdamOptions(c.lr).eps(c.optim_eps);
}
torch::optim::RMSpropOptions rmsprop_options(const RunConfig& c) {
  return torch::optim::RMSpropOptions(c.lr).alpha(c.optim_alpha).eps(c.optim_eps);
}
}  // namespace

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
  if (config.optimizer == "adam")
    optimizer_ = std::make_unique<torch::optim::Adam>(params_, adam_options(config));
  else
    optimizer_ = std::make_unique<torch::optim::RMSprop>(params_, rmsprop_options(config));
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

namespace {
// subsets [N, n] shaped to broadcast against Q [N, ..., n, A].
torch::Tensor subset_mask(const torch::Tensor& subsets, const torch::Tensor& q) {
  std::vector<int64_t> shape(static_cast<size_t>(q.dim()), 1);
  shape.front() = subsets.size(0);
  shape[shape.size() - 2] = subsets.size(1);
  return subsets.to(q.device()).view(shape);
}
}  // namespace

torch::Tensor QLearner::ensemble_target_max(const torch::Tensor& target_q,
                                            const torch::Tensor& subsets) {
  const torch::Tensor keep = subset_mask(subsets, target_q);
  const torch::Tensor masked =
      target_q.masked_fill(keep.logical_not(), std::numeric_limits<float>::infinity());
  return std::get<0>(std::get<0>(masked.min(0)).max(-1));  // [..., n]
}

torch::Tensor QLearner::ensemble_target_double(const torch::Tensor& target_q,
                                               const torch::Tensor& online_q,
                                               const torch::Tensor& subsets) {
  const torch::Tensor best = online_q.mean(0).argmax(-1, /*keepdim=*/true);  // [..., n, 1]
  std::vector<int64_t> shape(target_q.sizes().begin(), target_q.sizes().end());
  shape.back() = 1;
  const torch::Tensor chosen = target_q.gather(-1, best.unsqueeze(0).expand(shape));
  const torch::Tensor keep = subset_mask(subsets, target_q);
  return std::get<0>(
             chosen.masked_fill(keep.logical_not(), std::numeric_limits<float>::infinity()).min(0))
      .squeeze(-1);
}

torch::Tensor QLearner::agent_q(AgentNet& net, const ObsBatch& obs, const StepCells& cells) {
  const int64_t n = spec_.n_agents;
  torch::Tensor h = net->initial_hidden(cells.batch_size * n);
  if (!per_step_forward_) return net->forward(obs, cells.rows_per_step(n), h);
  // pymarl's loop (rectangle cells only): one time step at a time over the whole network.
  const int64_t R = cells.batch_size * n;
  std::vector<torch::Tensor> out;
  for (int64_t t = 0; t < cells.steps; ++t) {
    out.push_back(net->forward(obs.narrow_rows(t * R, R), 1, h));
  }
  return torch::cat(out, 1);
}

torch::Tensor QLearner::target_q(const ObsBatch& obs, const StepCells& cells,
                                 const torch::Tensor& subsets) {
  const int64_t N = subsets.size(0), n = subsets.size(1), B = cells.batch_size;
  if (per_step_forward_ || config_.ensemble_subset >= N) return agent_q(target_agent_, obs, cells);
  // Member k is read only for the agents whose subset holds it: run it on their rows only
  // (rows of a step are j * n + i for its j-th episode), half the target heads' work for
  // M = N / 2.
  const auto keep = subsets.accessor<bool, 2>();
  std::vector<torch::Tensor> rows(static_cast<size_t>(N));
  for (int64_t k = 0; k < N; ++k) {
    std::vector<int64_t> mine;
    for (int64_t j = 0; j < B; ++j)
      for (int64_t i = 0; i < n; ++i)
        if (keep[k][i]) mine.push_back(j * n + i);
    rows[static_cast<size_t>(k)] = torch::tensor(mine, torch::kLong);
  }
  return target_agent_->forward_rows(obs, cells.rows_per_step(n), rows);
}

bool QLearner::packs(const std::vector<int64_t>& lengths, int64_t steps) const {
  if (!config_.pack_episodes || config_.double_q || per_step_forward_) return false;
  int64_t filled = 0;
  for (int64_t l : lengths) filled += l;
  return filled < steps * static_cast<int64_t>(lengths.size());
}

LearnerStats QLearner::train(const EpisodeBatch& cpu_batch) {
  const EpisodeBatch b = cpu_batch.to(device_);
  const int64_t B = b.batch_size(), T = b.steps(), n = spec_.n_agents, A = spec_.n_actions;
  const int64_t N = config_.ensemble_size;
  const auto on_device = [&](const torch::Tensor& x) { return x.to(device_); };

  // The cells the update computes (DESIGN §6): every (step, episode) of the [T, B] rectangle,
  // or, packed, only those of episodes still running. The online network needs steps [0, T)
  // (or [0, T] to pick double-Q actions), the target network [0, T]: one observation further.
  const std::vector<int64_t> lengths = episode_lengths(cpu_batch.filled);
  const bool pack = packs(lengths, T);
  const int64_t online_steps = config_.double_q ? T + 1 : T;
  const StepCells now = pack ? packed_cells(lengths, T, 0) : rectangle_cells(B, online_steps);
  const StepCells next = pack ? packed_cells(lengths, T + 1, 1) : rectangle_cells(B, T + 1);
  // Cells [0, P) of `now` are the TD cells (t < T); the target's cells of steps [1, T] are the
  // same cells one step later, in the same order (an episode of length L has cells t < L in
  // `now` and t <= L in `next`).
  const int64_t P = pack ? now.count() : T * B;

  ObsBatch obs_next, obs_now;
  torch::Tensor state_now, state_next, actions_now, mask_now;
  const torch::Tensor selected = select_state(b.state, spec_, config_.state_parts);  // [B, T+1, S]
  const int64_t S = selected.defined() ? selected.size(-1) : 0;
  if (pack) {
    obs_next = obs_from_cells(b, features_, next);
    obs_now = obs_from_cells(b, features_, now);
    const torch::Tensor episode = on_device(now.episode_index());
    const torch::Tensor step = on_device(now.step_index());
    if (S > 0) {
      state_now = selected.index({episode, step});
      state_next = selected.index({episode, on_device(now.step_index(1))});
    }
    actions_now = b.actions.index({episode, step});  // [P, n]
  } else {
    obs_next = obs_from_batch(b, features_);
    obs_now = obs_next.narrow_rows(0, online_steps * B * n);
    // One copy into [(T+1) * B, S] rows (step-major); the online mixer reads rows [0, T*B), the
    // target mixer rows [B, (T+1)*B), both as views.
    if (S > 0) {
      const torch::Tensor state_rows = selected.transpose(0, 1).reshape({(T + 1) * B, S});
      state_now = state_rows.narrow(0, 0, T * B);
      state_next = state_rows.narrow(0, B, T * B);
    }
    actions_now = b.actions.transpose(0, 1).reshape({T * B, n});
    mask_now = b.filled.t().reshape({T * B});
  }

  const torch::Tensor q = agent_q(agent_, obs_now, now).view({N, -1, n, A});
  const torch::Tensor q_now = q.narrow(1, 0, P);  // [N, P, n, A]
  const torch::Tensor q_taken =
      q_now.gather(-1, actions_now.unsqueeze(0).unsqueeze(-1).expand({N, P, n, 1})).squeeze(-1);

  torch::Tensor targets;  // [P]
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor subsets = draw_subsets();
    // Step 0 has all B episodes; the rest are the TD cells' next steps.
    const torch::Tensor qt = target_q(obs_next, next, subsets).view({N, -1, n, A}).narrow(1, B, P);
    const torch::Tensor q_next =
        config_.double_q ? ensemble_target_double(qt, q.detach().narrow(1, B, P), subsets)
                         : ensemble_target_max(qt, subsets);  // [P, n]
    MixerInput in;
    in.q = q_next.reshape({1, P, n});
    in.state = state_next;
    torch::Tensor next_tot = target_mixer_->forward(in).view({P});
    // TD(lambda) runs backwards along each episode over the [T, B] arrays.
    const torch::Tensor time_index = pack ? on_device(now.time_major_index()) : torch::Tensor();
    if (pack)
      next_tot = torch::zeros({T * B}, next_tot.options()).index_copy_(0, time_index, next_tot);
    const torch::Tensor all =
        td_lambda_targets(b.reward.t(), b.terminated.t(), b.filled.t(), next_tot.view({T, B}),
                          config_.gamma, config_.td_lambda)
            .reshape({T * B});
    targets = pack ? all.index_select(0, time_index) : all;
  }

  MixerInput in;
  in.q = q_taken;  // [N, P, n]
  in.state = state_now;
  if (config_.mixer == "qplex") {
    in.q_max = std::get<0>(q_now.detach().max(-1));
    in.actions = torch::one_hot(actions_now, A).to(torch::kFloat32).reshape({P, n * A});
  }
  const torch::Tensor q_tot = mixer_->forward(in).view({N, P});
  // Packed cells are all real steps; the rectangle's padding is masked out.
  torch::Tensor td = q_tot - targets.unsqueeze(0);
  if (mask_now.defined()) td = td * mask_now.unsqueeze(0);
  const torch::Tensor mask_sum = mask_now.defined()
                                     ? mask_now.sum().clamp_min(1.0)
                                     : torch::full({}, static_cast<double>(P), q_tot.options());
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
  const torch::Tensor real = mask_now.defined() ? mask_now : torch::ones_like(targets);
  stats.loss = loss_value;
  stats.td_error_abs = td.abs().sum().item<double>() / cells;
  stats.q_taken_mean = (q_tot * real.unsqueeze(0)).sum().item<double>() / cells;
  stats.target_mean = (targets * real).sum().item<double>() / mask_sum.item<double>();
  stats.grad_norm = grad_norm;
  stats.cells = now.count();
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

// LibTorch 1.x writes an optimizer's state keys as hexadecimal tensor addresses ("0x55d1..."),
// which LibTorch 2.x reads back as decimal numbers (std::stoull): every key becomes 0, the
// Adam moments are lost and the next save crashes. So a 2.x build cannot use such a file.
bool is_unreadable_libtorch1_optimizer(torch::serialize::InputArchive& archive) {
  if (TORCH_VERSION_MAJOR < 2) return false;
  torch::serialize::InputArchive groups, group;  // param_groups / param_groups/0 / params/0
  c10::IValue key;
  return archive.try_read("param_groups", groups) && groups.try_read("param_groups/0", group) &&
         group.try_read("params/0", key) && key.isString() && key.toStringRef().rfind("0x", 0) == 0;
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

void QLearner::load(const std::string& dir, bool for_training) {
  namespace fs = std::filesystem;
  auto file = [&](const char* name) { return (fs::path(dir) / name).string(); };
  auto load_module = [&](torch::nn::Module& m, const char* name) {
    load_archive(file(name), device_, [&](torch::serialize::InputArchive& a) { m.load(a); });
  };
  load_module(*agent_, "agent.pt");
  load_module(*target_agent_, "target_agent.pt");
  load_module(*mixer_, "mixer.pt");
  load_module(*target_mixer_, "target_mixer.pt");
  load_archive(file("optimizer.pt"), device_, [&](torch::serialize::InputArchive& a) {
    if (is_unreadable_libtorch1_optimizer(a)) {
      if (!for_training) return;  // evaluation uses no optimizer state
      throw ConfigError("checkpoint file '" + file("optimizer.pt") +
                        "' holds an optimizer state written by LibTorch 1.x, which LibTorch " +
                        TORCH_VERSION +
                        " cannot read (its keys are hexadecimal tensor addresses): resume the "
                        "run with an areq built against LibTorch 1.x (the Debian route); eval "
                        "and export read the checkpoint with either build");
    }
    optimizer_->load(a);
  });
  // LibTorch 2.x's archive also restores each group's options (lr, eps), 1.13's keeps the
  // constructed ones: the run's config sets them, so that both read the same run.
  for (auto& group : optimizer_->param_groups()) {
    if (config_.optimizer == "adam")
      static_cast<torch::optim::AdamOptions&>(group.options()) = adam_options(config_);
    else
      static_cast<torch::optim::RMSpropOptions&>(group.options()) = rmsprop_options(config_);
  }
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

void QLearner::load_policy(const std::string& dir) {
  load_archive((std::filesystem::path(dir) / "agent.pt").string(), device_,
               [&](torch::serialize::InputArchive& a) { agent_->load(a); });
  copy_module_state(*agent_, *target_agent_);
}

bool QLearner::is_policy_only(const std::string& dir) {
  namespace fs = std::filesystem;
  return fs::exists(fs::path(dir) / "agent.pt") && !fs::exists(fs::path(dir) / "optimizer.pt");
}

bool QLearner::parameters_finite() const {
  torch::NoGradGuard no_grad;
  for (const torch::Tensor& p : params_)
    if (!torch::isfinite(p).all().item<bool>()) return false;
  return true;
}

}  // namespace areq
