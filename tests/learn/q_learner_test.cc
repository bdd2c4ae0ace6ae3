// The Q-learning core (learn/q_learner.h; paper eq. 5-7; DESIGN §4; STYLE 8): the AREQ target
// (max_a min over a member subset) on hand-computed examples, the per-agent subset draws, the
// TD loss against a reference assembled by hand, padding masks, bootstrapping at truncated but
// not at terminated steps, target networks (no shared storage, hard updates on schedule) and the
// checkpoint round trip.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "common/errors.h"
#include "config/run_config.h"
#include "learn/q_learner.h"

namespace areq {
namespace {

namespace fs = std::filesystem;

// A preset on the `small` scenario (2 agents, 4 goals, fov 11) with narrow networks.
RunConfig small_config(const std::string& preset, std::vector<std::string> overrides = {}) {
  ConfigRequest request;
  request.preset = preset;
  request.scenario = "small";
  request.overrides = {"embed_dim=16", "rnn_hidden_dim=16", "mixing_embed_dim=8",
                       "hypernet_embed=16"};
  request.overrides.insert(request.overrides.end(), overrides.begin(), overrides.end());
  return load_run_config(request);
}

std::unique_ptr<QLearner> make_learner(const RunConfig& config, uint64_t seed) {
  torch::manual_seed(seed);
  return std::make_unique<QLearner>(config, make_spec(config.env), torch::kCPU, seed);
}

// Sets the padding of episode e (observations after `length`, steps from `length`) to zeros
// (what the buffer stores) or to wild but in-domain values.
void set_padding(EpisodeBatch& b, const EnvSpec& s, int64_t e, int64_t length, bool wild) {
  const int64_t T = b.steps(), K = s.max_local_goals, R = s.view_radius;
  if (length < T) {
    const int64_t from = length + 1, count = T + 1 - from;
    auto obs = [&](torch::Tensor x) { return x[e].narrow(0, from, count); };
    if (wild) {
      obs(b.local_map).fill_(7.0f);
      obs(b.local_goals)
          .copy_((torch::randint(2 * R + 1, obs(b.local_goals).sizes()) - R).to(torch::kFloat32) /
                 static_cast<double>(R));
      obs(b.goal_count).fill_(K);
      obs(b.goal_dist).fill_(300.0f);
      obs(b.state).copy_(torch::randn(obs(b.state).sizes()) * 100.0);
    } else {
      for (torch::Tensor x : {b.local_map, b.local_goals, b.goal_count, b.goal_dist, b.state})
        obs(x).zero_();
    }
  }
  auto step = [&](torch::Tensor x) { return x[e].narrow(0, length, T - length); };
  if (wild) {
    step(b.actions).copy_(torch::randint(s.n_actions, step(b.actions).sizes(), torch::kInt64));
    step(b.reward).fill_(1000.0f);
    step(b.terminated).fill_(1.0f);
  } else {
    for (torch::Tensor x : {b.actions, b.reward, b.terminated}) step(x).zero_();
  }
  step(b.filled).zero_();
}

// A random batch of episodes with the given lengths, cut to T = max length, padding zeroed.
EpisodeBatch random_batch(const EnvSpec& s, const std::vector<int64_t>& lengths) {
  const int64_t B = static_cast<int64_t>(lengths.size()), n = s.n_agents, F = s.fov;
  const int64_t K = s.max_local_goals, R = s.view_radius;
  const int64_t T = *std::max_element(lengths.begin(), lengths.end());
  EpisodeBatch b;
  b.local_map = torch::randint(2, {B, T + 1, n, 2, F, F}).to(torch::kFloat32);
  b.goal_count = torch::randint(4, {B, T + 1, n}, torch::kInt64);
  const torch::Tensor valid =
      torch::arange(K, torch::kInt64).view({1, 1, 1, K}) < b.goal_count.unsqueeze(-1);
  b.local_goals = (torch::randint(2 * R + 1, {B, T + 1, n, K, 2}) - R).to(torch::kFloat32) /
                  static_cast<double>(R) * valid.unsqueeze(-1).to(torch::kFloat32);
  b.goal_dist = torch::rand({B, T + 1, n, 8});
  b.state = torch::rand({B, T + 1, s.state_size()});
  b.actions = torch::randint(s.n_actions, {B, T, n}, torch::kInt64);
  b.reward = torch::randn({B, T});
  b.terminated = torch::zeros({B, T});
  b.filled = torch::ones({B, T});
  for (int64_t e = 0; e < B; ++e) set_padding(b, s, e, lengths[e], false);
  return b;
}

EpisodeBatch clone_batch(const EpisodeBatch& b) {
  EpisodeBatch c;
  c.local_map = b.local_map.clone();
  c.local_goals = b.local_goals.clone();
  c.goal_count = b.goal_count.clone();
  c.goal_dist = b.goal_dist.clone();
  c.state = b.state.clone();
  c.actions = b.actions.clone();
  c.reward = b.reward.clone();
  c.terminated = b.terminated.clone();
  c.filled = b.filled.clone();
  return c;
}

std::vector<std::pair<std::string, torch::Tensor>> all_params(QLearner& l) {
  std::vector<std::pair<std::string, torch::Tensor>> out;
  auto add = [&](const std::string& prefix, const torch::nn::Module& m) {
    for (const auto& item : m.named_parameters())
      out.emplace_back(prefix + item.key(), item.value());
  };
  add("agent.", *l.agent());
  add("mixer.", *l.mixer());
  add("target_agent.", *l.target_agent());
  add("target_mixer.", *l.target_mixer());
  return out;
}

void expect_same_parameters(QLearner& a, QLearner& b, const std::string& what) {
  const auto pa = all_params(a), pb = all_params(b);
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    ASSERT_EQ(pa[i].first, pb[i].first);
    EXPECT_TRUE(torch::equal(pa[i].second, pb[i].second)) << what << ": " << pa[i].first;
  }
}

// Two learners that made the same update up to float rounding: the statistics of their last
// update (sa, sb) and every parameter after it.
void expect_same_update(QLearner& a, QLearner& b, const LearnerStats& sa, const LearnerStats& sb,
                        const std::string& what) {
  EXPECT_NEAR(sa.loss, sb.loss, 1e-5 * std::max(1.0, sb.loss)) << what;
  EXPECT_NEAR(sa.td_error_abs, sb.td_error_abs, 1e-5 * std::max(1.0, sb.td_error_abs)) << what;
  EXPECT_NEAR(sa.q_taken_mean, sb.q_taken_mean, 1e-5) << what;
  EXPECT_NEAR(sa.target_mean, sb.target_mean, 1e-5) << what;
  EXPECT_NEAR(sa.grad_norm, sb.grad_norm, 1e-4 * std::max(1.0, sb.grad_norm)) << what;
  const auto pa = all_params(a), pb = all_params(b);
  for (size_t i = 0; i < pa.size(); ++i)
    EXPECT_TRUE(torch::allclose(pa[i].second, pb[i].second, 1e-5, 1e-6))
        << what << " " << pa[i].first;
}

// Zeroes a module's parameters, then sets the named ones.
void set_params(torch::nn::Module& m, const std::map<std::string, torch::Tensor>& values) {
  torch::NoGradGuard no_grad;
  auto params = m.named_parameters();
  for (auto& item : params) item.value().zero_();
  for (const auto& [name, v] : values) {
    ASSERT_TRUE(params.contains(name)) << name;
    params[name].copy_(v.view(params[name].sizes()));
  }
}

// ---- eq. 6: the ensemble target ----

// N = 3 members, n = 2 agents, A = 3 actions, T = B = 1. M_0 = {0, 1}, M_1 = {1, 2}.
//   agent 0: m0 (1 5 2), m1 (3 4 0), m2 (0 0 0)  -> min over {0,1} = (1 4 0) -> max 4
//            (min over all members would give max 0)
//   agent 1: m0 (0 1 9), m1 (4 2 1), m2 (5 5 5)  -> min over {1,2} = (4 2 1) -> max 4
//            (min over all members would give (0 1 1) -> 1)
torch::Tensor hand_target_q() {
  return torch::tensor({1.0f, 5.0f, 2.0f, 0.0f, 1.0f, 9.0f,   // member 0: agent 0, agent 1
                        3.0f, 4.0f, 0.0f, 4.0f, 2.0f, 1.0f,   // member 1
                        0.0f, 0.0f, 0.0f, 5.0f, 5.0f, 5.0f})  // member 2
      .view({3, 1, 1, 2, 3});
}
torch::Tensor hand_subsets() {
  // [N, n]: column i is agent i's subset.
  return torch::tensor({1, 0, 1, 1, 0, 1}, torch::kInt64).to(torch::kBool).view({3, 2});
}

TEST(EnsembleTarget, MaxOfSubsetMinOnHandExample) {
  const torch::Tensor got = QLearner::ensemble_target_max(hand_target_q(), hand_subsets());
  ASSERT_EQ(got.sizes(), (std::vector<int64_t>{1, 1, 2}));
  EXPECT_EQ(got[0][0][0].item<float>(), 4.0f);
  EXPECT_EQ(got[0][0][1].item<float>(), 4.0f);
  // Every member selected: agent 0 -> 0, agent 1 -> 1 (see above).
  const torch::Tensor all =
      QLearner::ensemble_target_max(hand_target_q(), torch::ones({3, 2}, torch::kBool));
  EXPECT_EQ(all[0][0][0].item<float>(), 0.0f);
  EXPECT_EQ(all[0][0][1].item<float>(), 1.0f);
}

// Double Q: the action maximising the online ensemble mean (all members), then the subset min
// of the target values at that action.
//   online agent 0: m0 (0 0 3), m1 (0 1 0), m2 (0 0 0) -> mean (0 1/3 1) -> a = 2;
//                   target at a = 2 over {0,1}: min(2, 0) = 0
//   online agent 1: m0 (0 3 0), m1 (1 0 0), m2 (0 0 1) -> mean (1/3 1 1/3) -> a = 1;
//                   target at a = 1 over {1,2}: min(2, 5) = 2
TEST(EnsembleTarget, DoubleQOnHandExample) {
  const torch::Tensor online = torch::tensor({0.0f, 0.0f, 3.0f, 0.0f, 3.0f, 0.0f,  //
                                              0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 0.0f,  //
                                              0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f})
                                   .view({3, 1, 1, 2, 3});
  const torch::Tensor got =
      QLearner::ensemble_target_double(hand_target_q(), online, hand_subsets());
  ASSERT_EQ(got.sizes(), (std::vector<int64_t>{1, 1, 2}));
  EXPECT_EQ(got[0][0][0].item<float>(), 0.0f);
  EXPECT_EQ(got[0][0][1].item<float>(), 2.0f);
}

// Larger shapes against a plain loop over (t, b, i): max_a min_{m in M_i} Q[m, t, b, i, a].
TEST(EnsembleTarget, MatchesLoopReferenceOnRandomValues) {
  torch::manual_seed(1);
  const int64_t N = 4, T = 3, B = 2, n = 3, A = 5;
  const torch::Tensor q = torch::randn({N, T, B, n, A});
  const torch::Tensor online = torch::randn({N, T, B, n, A});
  torch::Tensor subsets = torch::zeros({N, n}, torch::kBool);
  subsets[0][0] = subsets[2][0] = true;                  // agent 0: {0, 2}
  subsets[1][1] = subsets[2][1] = subsets[3][1] = true;  // agent 1: {1, 2, 3}
  subsets[3][2] = true;                                  // agent 2: {3}
  const torch::Tensor got_max = QLearner::ensemble_target_max(q, subsets);
  const torch::Tensor got_double = QLearner::ensemble_target_double(q, online, subsets);
  for (int64_t t = 0; t < T; ++t)
    for (int64_t b = 0; b < B; ++b)
      for (int64_t i = 0; i < n; ++i) {
        float best = -1e30f, mean_best = -1e30f;
        int64_t greedy = -1;
        for (int64_t a = 0; a < A; ++a) {
          float lo = 1e30f, mean = 0;
          for (int64_t m = 0; m < N; ++m) {
            if (subsets[m][i].item<bool>()) lo = std::min(lo, q[m][t][b][i][a].item<float>());
            mean += online[m][t][b][i][a].item<float>() / N;
          }
          best = std::max(best, lo);
          if (mean > mean_best) mean_best = mean, greedy = a;
        }
        float lo_greedy = 1e30f;
        for (int64_t m = 0; m < N; ++m)
          if (subsets[m][i].item<bool>())
            lo_greedy = std::min(lo_greedy, q[m][t][b][i][greedy].item<float>());
        EXPECT_EQ(got_max[t][b][i].item<float>(), best) << t << " " << b << " " << i;
        EXPECT_EQ(got_double[t][b][i].item<float>(), lo_greedy) << t << " " << b << " " << i;
      }
}

// ---- subset draws ----

TEST(SubsetDraws, ExactlyMPerAgentUniformAndIndependentAcrossAgents) {
  const RunConfig config = small_config("areq", {"ensemble_size=5", "ensemble_subset=2"});
  auto learner = make_learner(config, 3);
  const int draws = 4000;
  std::vector<std::vector<int>> hits(5, std::vector<int>(2, 0));
  int equal = 0, both_have_0 = 0;
  std::set<std::vector<int64_t>> pairs_seen;
  for (int d = 0; d < draws; ++d) {
    const torch::Tensor s = learner->draw_subsets();
    ASSERT_EQ(s.sizes(), (std::vector<int64_t>{5, 2}));
    ASSERT_EQ(s.scalar_type(), torch::kBool);
    const torch::Tensor per_agent = s.sum(0);
    ASSERT_EQ(per_agent[0].item<int64_t>(), 2);  // M members, none drawn twice
    ASSERT_EQ(per_agent[1].item<int64_t>(), 2);
    for (int m = 0; m < 5; ++m)
      for (int i = 0; i < 2; ++i) hits[m][i] += s[m][i].item<bool>() ? 1 : 0;
    if (torch::equal(s.select(1, 0), s.select(1, 1))) ++equal;
    if (s[0][0].item<bool>() && s[0][1].item<bool>()) ++both_have_0;
    const torch::Tensor members = torch::nonzero(s.select(1, 0)).view(-1);
    pairs_seen.insert({members[0].item<int64_t>(), members[1].item<int64_t>()});
  }
  // Each member is in a subset with probability M/N = 0.4 (sd of the frequency 0.008).
  for (int m = 0; m < 5; ++m)
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(hits[m][i] / double(draws), 0.4, 0.04) << "member " << m << " agent " << i;
  // Independent agents: equal subsets with probability 1 / C(5, 2) = 0.1, member 0 in both
  // with probability 0.4^2 = 0.16 (sd 0.005 and 0.006).
  EXPECT_NEAR(equal / double(draws), 0.1, 0.03);
  EXPECT_NEAR(both_have_0 / double(draws), 0.16, 0.03);
  EXPECT_EQ(pairs_seen.size(), 10u);  // every 2-subset of 5 occurs
}

TEST(SubsetDraws, FullSubsetSelectsEveryMember) {
  auto learner = make_learner(small_config("areq", {"ensemble_size=3", "ensemble_subset=3"}), 4);
  for (int d = 0; d < 20; ++d) EXPECT_TRUE(learner->draw_subsets().all().item<bool>());
}

// ---- the loss and its masks ----

// The loss of train() against a reference assembled from the online networks by hand:
// y = r + gamma (1 - terminated) * c with the target mixer set to the constant c = 2 (every
// qmix weight zero, V's output bias 2), and loss = sum_k sum_{t,b} filled (Q^k_tot - y)^2 /
// sum filled, with Q^k_tot = mixer(Q^k_1(a_1), Q^k_2(a_2); s_t) (eq. 7).
TEST(QLearnerLoss, MatchesHandAssembledEq7) {
  const RunConfig config = small_config("areq");
  const EnvSpec spec = make_spec(config.env);
  auto learner = make_learner(config, 5);
  torch::manual_seed(50);
  EpisodeBatch batch = random_batch(spec, {3, 2});
  batch.terminated[0][2] = 1.0f;
  set_params(*learner->target_mixer(), {{"v_out.bias", torch::tensor({2.0f})}});

  const int64_t N = 4, T = 3, B = 2, n = 2;
  double want_loss = 0, want_td = 0, want_q = 0, want_y = 0, cells = 0;
  {
    torch::NoGradGuard no_grad;
    const ObsBatch obs = obs_from_batch(batch, learner->features());
    torch::Tensor h = learner->agent()->initial_hidden(B * n);
    const torch::Tensor q = learner->agent()->forward(obs, T + 1, h).view({N, T + 1, B, n, 5});
    for (int64_t t = 0; t < T; ++t)
      for (int64_t b = 0; b < B; ++b) {
        if (batch.filled[b][t].item<float>() == 0) continue;
        const double y = batch.reward[b][t].item<double>() +
                         0.99 * (1.0 - batch.terminated[b][t].item<double>()) * 2.0;
        want_y += y;
        cells += 1;
        MixerInput in;
        in.q = torch::zeros({N, 1, n});
        for (int64_t k = 0; k < N; ++k)
          for (int64_t i = 0; i < n; ++i)
            in.q[k][0][i] = q[k][t][b][i][batch.actions[b][t][i].item<int64_t>()];
        in.state = batch.state[b][t].unsqueeze(0);
        const torch::Tensor q_tot = learner->mixer()->forward(in);  // [N, 1]
        for (int64_t k = 0; k < N; ++k) {
          const double d = q_tot[k][0].item<double>() - y;
          want_loss += d * d;
          want_td += std::abs(d);
          want_q += q_tot[k][0].item<double>();
        }
      }
  }
  ASSERT_EQ(cells, 5);
  const LearnerStats stats = learner->train(batch);
  EXPECT_NEAR(stats.loss, want_loss / cells, 1e-4 * std::max(1.0, want_loss / cells));
  EXPECT_NEAR(stats.td_error_abs, want_td / (cells * N), 1e-4);
  EXPECT_NEAR(stats.q_taken_mean, want_q / (cells * N), 1e-4);
  EXPECT_NEAR(stats.target_mean, want_y / cells, 1e-5);
  EXPECT_GT(stats.grad_norm, 0.0);
  EXPECT_EQ(learner->updates(), 1);
}

// The target of step t is read from the target mixer on the next state s_{t+1} (eq. 5), by hand:
// with M = N the in-target minimum is over every member, so y_t = r_t + gamma (1 - term_t)
// mixer-(max_a min_m Q^m-(t+1, a); s_{t+1}), the target networks being the online ones at the
// start. The states differ from step to step, so reading s_t instead would change the targets.
TEST(QLearnerLoss, TargetMixerReadsTheNextState) {
  const RunConfig config = small_config("areq", {"ensemble_subset=4"});
  const EnvSpec spec = make_spec(config.env);
  auto learner = make_learner(config, 8);
  torch::manual_seed(80);
  EpisodeBatch batch = random_batch(spec, {3, 2});
  batch.terminated[0][2] = 1.0f;
  const int64_t N = 4, T = 3, B = 2, n = 2;
  double want_y = 0, cells = 0;
  {
    torch::NoGradGuard no_grad;
    const ObsBatch obs = obs_from_batch(batch, learner->features());
    torch::Tensor h = learner->target_agent()->initial_hidden(B * n);
    const torch::Tensor q =
        learner->target_agent()->forward(obs, T + 1, h).view({N, T + 1, B, n, 5});
    const torch::Tensor q_max = std::get<0>(std::get<0>(q.min(0)).max(-1));  // [T+1, B, n]
    for (int64_t t = 0; t < T; ++t)
      for (int64_t b = 0; b < B; ++b) {
        if (batch.filled[b][t].item<float>() == 0) continue;
        MixerInput in;
        in.q = q_max[t + 1][b].view({1, 1, n});
        in.state = batch.state[b][t + 1].unsqueeze(0);
        const double next = learner->target_mixer()->forward(in)[0][0].item<double>();
        want_y += batch.reward[b][t].item<double>() +
                  0.99 * (1.0 - batch.terminated[b][t].item<double>()) * next;
        cells += 1;
      }
  }
  ASSERT_EQ(cells, 5);
  const LearnerStats stats = learner->train(batch);
  EXPECT_NEAR(stats.target_mean, want_y / cells, 1e-5 * std::max(1.0, std::abs(want_y / cells)));
}

// td_lambda > 0: the targets are lambda-returns over each episode (learn/td_targets.h). With the
// target mixer a constant V = 2, by hand for an episode terminated at its 3rd step and one
// truncated after 2: y_last = r (terminated) or r + gamma V (truncated), and before it
// y_t = r_t + gamma (V + lambda (y_{t+1} - V)). Padding stays out even with wild values.
TEST(QLearnerLoss, TdLambdaTargetsByHand) {
  const RunConfig config = small_config("areq", {"td_lambda=0.5"});
  const EnvSpec spec = make_spec(config.env);
  auto learner = make_learner(config, 5);
  torch::manual_seed(51);
  EpisodeBatch batch = random_batch(spec, {3, 2});
  batch.terminated[0][2] = 1.0f;
  set_padding(batch, spec, 1, 2, true);
  set_params(*learner->target_mixer(), {{"v_out.bias", torch::tensor({2.0f})}});
  const double g = 0.99, lam = 0.5, V = 2.0;
  auto r = [&](int b, int t) { return static_cast<double>(batch.reward[b][t].item<float>()); };
  const double y02 = r(0, 2);
  const double y01 = r(0, 1) + g * (V + lam * (y02 - V));
  const double y00 = r(0, 0) + g * (V + lam * (y01 - V));
  const double y11 = r(1, 1) + g * V;
  const double y10 = r(1, 0) + g * (V + lam * (y11 - V));
  const LearnerStats stats = learner->train(batch);
  EXPECT_NEAR(stats.target_mean, (y00 + y01 + y02 + y10 + y11) / 5.0, 1e-5);
}

// Padding (filled = 0) never enters the loss: wild rewards, observations, actions and
// terminated flags on padded steps give the same statistics and the same update as zeros.
TEST(QLearnerLoss, PaddingIsIgnored) {
  for (const std::string preset : {"areq", "qplex", "qmix_rnn"}) {
    const RunConfig config = small_config(preset);
    const EnvSpec spec = make_spec(config.env);
    torch::manual_seed(60);
    const EpisodeBatch zeros = random_batch(spec, {4, 1, 2});
    EpisodeBatch wild = clone_batch(zeros);
    set_padding(wild, spec, 1, 1, true);
    set_padding(wild, spec, 2, 2, true);
    ASSERT_FALSE(torch::equal(wild.reward, zeros.reward));
    ASSERT_FALSE(torch::equal(wild.state, zeros.state));

    auto a = make_learner(config, 6);
    auto b = make_learner(config, 6);
    expect_same_parameters(*a, *b, preset + " before");
    const LearnerStats sa = a->train(zeros);
    const LearnerStats sb = b->train(wild);
    auto near = [](double x, double y) {
      return std::abs(x - y) <= 1e-6 * std::max(1.0, std::abs(x));
    };
    EXPECT_PRED2(near, sa.loss, sb.loss) << preset;
    EXPECT_PRED2(near, sa.td_error_abs, sb.td_error_abs) << preset;
    EXPECT_PRED2(near, sa.q_taken_mean, sb.q_taken_mean) << preset;
    EXPECT_PRED2(near, sa.target_mean, sb.target_mean) << preset;
    EXPECT_PRED2(near, sa.grad_norm, sb.grad_norm) << preset;
    const auto pa = all_params(*a), pb = all_params(*b);
    for (size_t i = 0; i < pa.size(); ++i)
      EXPECT_TRUE(torch::allclose(pa[i].second, pb[i].second, 1e-6, 1e-7))
          << preset << " " << pa[i].first;
    // The wild values would matter if they were not masked: marking them filled changes the loss.
    EpisodeBatch unmasked = clone_batch(wild);
    unmasked.filled.fill_(1.0f);
    auto c = make_learner(config, 6);
    const LearnerStats sc = c->train(unmasked);
    EXPECT_GT(std::abs(sc.loss - sa.loss), 1.0) << preset;
    EXPECT_GT(std::abs(sc.target_mean - sa.target_mean), 1.0) << preset;
  }
}

// Truncated episodes bootstrap, terminated ones do not. The target network is set by hand so
// that every member's target Q is the constant b_out[m] (w_out = 0): m0 (1 2 3 4 5),
// m1 (5 4 3 2 1), m2 (3 3 3 3 3) -> min over the members (1 2 3 2 1) -> max 3 per agent, and
// the VDN target mixer sums 2 agents: bootstrap value 6, gamma = .99.
//   ep 0 (length 3): r = (1, -1, .5), terminated at t = 2:  y = (6.94, 4.94, .5)
//   ep 1 (length 2): r = (2, 3), truncated (terminated 0):  y = (7.94, 8.94)
//   target_mean = (6.94 + 4.94 + .5 + 7.94 + 8.94) / 5 = 29.26 / 5 = 5.852
// With ep 1's last step terminated instead: 8.94 -> 3, mean = 23.32 / 5 = 4.664.
TEST(QLearnerLoss, TruncatedStepsBootstrapTerminatedStepsDoNot) {
  const RunConfig config = small_config("areq_vdn", {"ensemble_size=3", "ensemble_subset=3"});
  ASSERT_DOUBLE_EQ(config.gamma, 0.99);
  const EnvSpec spec = make_spec(config.env);
  torch::manual_seed(70);
  EpisodeBatch batch = random_batch(spec, {3, 2});
  batch.reward[0] = torch::tensor({1.0f, -1.0f, 0.5f});
  batch.reward[1] = torch::tensor({2.0f, 3.0f, 0.0f});
  batch.terminated[0][2] = 1.0f;
  EpisodeBatch terminated = clone_batch(batch);
  terminated.terminated[1][1] = 1.0f;

  for (int variant = 0; variant < 2; ++variant) {
    auto learner = make_learner(config, 7);
    {
      torch::NoGradGuard no_grad;
      auto p = learner->target_agent()->named_parameters();
      p["head.w_out"].zero_();
      p["head.b_out"].copy_(torch::tensor({1.0f, 2.0f, 3.0f, 4.0f, 5.0f,  //
                                           5.0f, 4.0f, 3.0f, 2.0f, 1.0f,  //
                                           3.0f, 3.0f, 3.0f, 3.0f, 3.0f})
                                .view({3, 1, 5}));
    }
    const LearnerStats stats = learner->train(variant == 0 ? batch : terminated);
    EXPECT_NEAR(stats.target_mean, variant == 0 ? 5.852 : 4.664, 1e-5) << "variant " << variant;
  }
}

// The per-step forward (bench learner's naive path) is the same computation as the batched one.
TEST(QLearnerLoss, PerStepForwardGivesTheSameUpdate) {
  for (const std::string preset : {"areq", "qmix_rnn"}) {
    const RunConfig config = small_config(preset);
    torch::manual_seed(65);
    const EpisodeBatch batch = random_batch(make_spec(config.env), {3, 2});
    auto a = make_learner(config, 6);
    auto b = make_learner(config, 6);
    b->set_per_step_forward(true);
    const LearnerStats sa = a->train(batch);
    const LearnerStats sb = b->train(batch);
    expect_same_update(*a, *b, sa, sb, preset);
  }
}

// Packed cells (pack_episodes, learn/step_cells.h) compute only the steps of episodes still
// running: the same update as the padded rectangle, for every agent and mixer kind, with TD(lambda)
// and with every member in the target subsets, on episodes of unequal lengths given out of order.
TEST(QLearnerLoss, PackedEpisodesGiveTheSameUpdateAsThePaddedRectangle) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"areq", {}},
      {"areq_tdl", {}},
      {"qplex", {}},
      {"qmix_rnn", {}},
      {"areq_vdn", {}},
      {"areq_wo_atten", {}},
      {"areq", {"ensemble_subset=4"}}};
  for (const auto& [preset, extra] : cases) {
    std::vector<std::string> packed_set = extra, padded_set = extra;
    packed_set.push_back("pack_episodes=true");
    padded_set.push_back("pack_episodes=false");
    const RunConfig packed_config = small_config(preset, packed_set);
    const RunConfig padded_config = small_config(preset, padded_set);
    const EnvSpec spec = make_spec(packed_config.env);
    torch::manual_seed(90);
    const std::vector<int64_t> lengths = {2, 5, 1, 5, 3};
    EpisodeBatch batch = random_batch(spec, lengths);
    batch.terminated[1][4] = 1.0f;
    batch.terminated[4][2] = 1.0f;
    set_padding(batch, spec, 2, 1, true);  // wild padding: read by neither
    auto a = make_learner(packed_config, 9);
    auto b = make_learner(padded_config, 9);
    for (int update = 0; update < 2; ++update) {
      const LearnerStats sa = a->train(batch);
      const LearnerStats sb = b->train(batch);
      const std::string what =
          preset + (extra.empty() ? "" : " " + extra[0]) + ", update " + std::to_string(update);
      EXPECT_EQ(sa.cells, 2 + 5 + 1 + 5 + 3) << what;
      EXPECT_EQ(sb.cells, 5 * 5) << what;
      expect_same_update(*a, *b, sa, sb, what);
    }
  }
}

// Episodes of one length leave nothing to pack: the rectangle runs, as it does with double Q.
TEST(QLearnerLoss, FullLengthBatchesAndDoubleQRunOnTheRectangle) {
  const RunConfig config = small_config("areq");
  const EnvSpec spec = make_spec(config.env);
  torch::manual_seed(91);
  auto learner = make_learner(config, 9);
  EXPECT_EQ(learner->train(random_batch(spec, {4, 4, 4})).cells, 12);
  EXPECT_EQ(learner->train(random_batch(spec, {4, 2, 4})).cells, 10);
  auto double_q = make_learner(small_config("areq", {"double_q=true"}), 9);
  EXPECT_EQ(double_q->train(random_batch(spec, {4, 2, 4})).cells, 5 * 3);  // T + 1 steps
}

// ---- target networks ----

TEST(TargetNetworks, ShareNoStorageWithTheOnlineNetworks) {
  for (const std::string preset : {"areq", "qplex", "qmix_rnn"}) {
    auto learner = make_learner(small_config(preset), 8);
    const auto online_agent = learner->agent()->named_parameters();
    const auto target_agent = learner->target_agent()->named_parameters();
    ASSERT_EQ(online_agent.size(), target_agent.size());
    for (const auto& item : online_agent) {
      EXPECT_NE(item.value().data_ptr(), target_agent[item.key()].data_ptr()) << item.key();
      EXPECT_TRUE(torch::equal(item.value(), target_agent[item.key()])) << item.key();
    }
    const auto online_mixer = learner->mixer()->named_parameters();
    const auto target_mixer = learner->target_mixer()->named_parameters();
    ASSERT_EQ(online_mixer.size(), target_mixer.size());
    ASSERT_GT(online_mixer.size(), 0u) << preset;
    for (const auto& item : online_mixer) {
      EXPECT_NE(item.value().data_ptr(), target_mixer[item.key()].data_ptr()) << item.key();
      EXPECT_TRUE(torch::equal(item.value(), target_mixer[item.key()])) << item.key();
    }
  }
}

std::vector<torch::Tensor> snapshot(const torch::nn::Module& m) {
  std::vector<torch::Tensor> out;
  for (const auto& p : m.parameters()) out.push_back(p.detach().clone());
  return out;
}
bool same(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (!torch::equal(a[i], b[i])) return false;
  return true;
}

TEST(TargetNetworks, HardUpdateOnlyEveryTargetUpdateInterval) {
  const RunConfig config = small_config("areq", {"target_update_interval=3"});
  auto learner = make_learner(config, 9);
  torch::manual_seed(90);
  const EpisodeBatch batch = random_batch(make_spec(config.env), {3, 2});
  const auto agent0 = snapshot(*learner->target_agent());
  const auto mixer0 = snapshot(*learner->target_mixer());
  for (int u = 1; u <= 2; ++u) {
    learner->train(batch);
    EXPECT_TRUE(same(snapshot(*learner->target_agent()), agent0)) << "after update " << u;
    EXPECT_TRUE(same(snapshot(*learner->target_mixer()), mixer0)) << "after update " << u;
    EXPECT_FALSE(same(snapshot(*learner->agent()), agent0)) << "after update " << u;
  }
  learner->train(batch);
  EXPECT_FALSE(same(snapshot(*learner->target_agent()), agent0));
  EXPECT_TRUE(same(snapshot(*learner->target_agent()), snapshot(*learner->agent())));
  EXPECT_TRUE(same(snapshot(*learner->target_mixer()), snapshot(*learner->mixer())));
  const auto agent3 = snapshot(*learner->target_agent());
  learner->train(batch);
  EXPECT_TRUE(same(snapshot(*learner->target_agent()), agent3)) << "after update 4";
  EXPECT_FALSE(same(snapshot(*learner->agent()), agent3)) << "after update 4";
}

// ---- checkpoints ----

TEST(QLearnerCheckpoint, SaveThenLoadRestoresNetworksOptimizerAndCounters) {
  const RunConfig config = small_config("areq", {"target_update_interval=2"});
  const EnvSpec spec = make_spec(config.env);
  torch::manual_seed(100);
  const EpisodeBatch batch = random_batch(spec, {3, 2});
  const EpisodeBatch batch2 = random_batch(spec, {2, 2});
  auto a = make_learner(config, 10);
  a->train(batch);
  a->train(batch2);
  a->train(batch);  // updates 3: target copied at 2, online has moved since
  const fs::path dir = fs::path(::testing::TempDir()) / "areq_qlearner_checkpoint";
  fs::remove_all(dir);
  a->save(dir.string());

  auto b = make_learner(config, 11);  // other initial weights
  b->load(dir.string());
  expect_same_parameters(*a, *b, "after load");
  EXPECT_EQ(b->updates(), 3);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(a->rng().state()[i], b->rng().state()[i]);
  {
    torch::NoGradGuard no_grad;
    const ObsBatch obs = obs_from_batch(batch, a->features());
    torch::Tensor ha = a->agent()->initial_hidden(4), hb = b->agent()->initial_hidden(4);
    EXPECT_TRUE(torch::equal(a->agent()->forward(obs, 4, ha), b->agent()->forward(obs, 4, hb)));
  }
  // Adam's moments and step counts came back too: one more identical update.
  const LearnerStats sa = a->train(batch2);
  const LearnerStats sb = b->train(batch2);
  EXPECT_EQ(sa.loss, sb.loss);
  expect_same_parameters(*a, *b, "after one more update");
  EXPECT_EQ(b->updates(), 4);
  fs::remove_all(dir);
}

// The run's config sets the optimizer's options on load, not the checkpoint (LibTorch 2.x's
// optimizer archive also restores lr and eps, 1.13's does not): after loading the same
// checkpoint, an Adam step at lr 0.5 moves every parameter 500x as far as one at lr 0.001 (the
// moments, the step count and the gradients are the same).
TEST(QLearnerCheckpoint, TheConfigsLearningRateWinsOverTheCheckpoints) {
  const RunConfig slow = small_config("areq", {"lr=0.001"});
  const RunConfig fast = small_config("areq", {"lr=0.5"});
  torch::manual_seed(101);
  const EpisodeBatch batch = random_batch(make_spec(slow.env), {3, 2});
  auto a = make_learner(slow, 12);
  a->train(batch);
  const fs::path dir = fs::path(::testing::TempDir()) / "areq_qlearner_lr";
  fs::remove_all(dir);
  a->save(dir.string());
  auto b = make_learner(fast, 13);
  b->load(dir.string());
  std::vector<std::pair<std::string, torch::Tensor>> before;
  for (const auto& [name, p] : all_params(*a))
    if (name.rfind("target_", 0) != 0) before.emplace_back(name, p.detach().clone());
  a->train(batch);
  b->train(batch);
  const auto after_slow = all_params(*a), after_fast = all_params(*b);
  int64_t moved = 0;
  for (size_t i = 0; i < before.size(); ++i) {  // all_params lists the online networks first
    ASSERT_EQ(after_slow[i].first, before[i].first);
    const torch::Tensor d_slow = after_slow[i].second - before[i].second;
    const torch::Tensor d_fast = after_fast[i].second - before[i].second;
    const torch::Tensor big = d_slow.abs() > 1e-6;  // above float rounding of the parameter
    moved += big.sum().item<int64_t>();
    EXPECT_TRUE(torch::allclose(d_fast.masked_select(big), 500 * d_slow.masked_select(big), 1e-2))
        << before[i].first;
  }
  EXPECT_GT(moved, 100);
  fs::remove_all(dir);
}

// The NaN guard (DESIGN §8): a batch whose reward is NaN makes the loss NaN; with nan_policy
// stop the update throws DivergedError naming the update, with skip_update it is dropped; either
// way no parameter, no Adam moment and no counter moves (the next finite update is the same as
// on a learner that never saw the bad batch but drew the same member subsets).
TEST(QLearnerNanGuard, ANonFiniteLossNeverReachesTheParameters) {
  for (const std::string policy : {"stop", "skip_update"}) {
    SCOPED_TRACE(policy);
    const RunConfig config = small_config("areq", {"nan_policy=" + policy});
    const EnvSpec spec = make_spec(config.env);
    torch::manual_seed(7);
    const EpisodeBatch good = random_batch(spec, {3, 2});
    EpisodeBatch bad = clone_batch(good);
    bad.reward[0][1] = std::nanf("");
    auto a = make_learner(config, 5), b = make_learner(config, 5);
    a->train(good);
    b->train(good);
    if (policy == "stop") {
      try {
        a->train(bad);
        FAIL() << "no DivergedError";
      } catch (const DivergedError& e) {
        EXPECT_NE(std::string(e.what()).find("non-finite loss"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("in update 2"), std::string::npos) << e.what();
      }
    } else {
      const LearnerStats skipped = a->train(bad);
      EXPECT_TRUE(skipped.skipped);
    }
    EXPECT_EQ(a->updates(), 1);
    EXPECT_TRUE(a->parameters_finite());
    expect_same_parameters(*a, *b, "after the bad batch");
    b->draw_subsets();  // the bad update drew its member subsets: the same draw on b
    const LearnerStats sa = a->train(good), sb = b->train(good);
    EXPECT_EQ(sa.loss, sb.loss);
    expect_same_parameters(*a, *b, "after one more good update");
  }
}

// A checkpoint file that is missing, truncated or zeroed is a one-line ConfigError naming it.
TEST(QLearnerCheckpoint, ADamagedFileIsNamed) {
  const RunConfig config = small_config("areq");
  auto a = make_learner(config, 1);
  const fs::path dir = fs::path(::testing::TempDir()) / "areq_qlearner_damaged";
  fs::remove_all(dir);
  a->save(dir.string());
  const std::string agent = (dir / "agent.pt").string();
  const auto size = fs::file_size(agent);
  auto expect_named = [&](const std::string& what) {
    auto b = make_learner(config, 2);
    try {
      b->load(dir.string());
      FAIL() << what << ": loaded";
    } catch (const ConfigError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("'" + agent + "'"), std::string::npos) << what << ": " << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << what << ": " << msg;
    }
  };
  fs::resize_file(agent, size / 2);
  expect_named("truncated");
  {
    std::ofstream out(agent, std::ios::binary | std::ios::trunc);
    out << std::string(size, '\0');
  }
  expect_named("zeroed");
  fs::remove(agent);
  expect_named("missing");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace areq
