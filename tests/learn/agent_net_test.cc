// Agent networks (nn/agent_net.h, nn/embedders.h, nn/ensemble_head.h; paper §5.1 eq. 4, fig. 2;
// DESIGN §3): output shapes per kind, the attention embedder against a naive per-row multi-head
// attention over the row's own tokens, the goal-token mask, the no-local-goal case, the GRU
// recurrence over time and the batched ensemble against torch::nn::GRUCell per member.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "nn/agent_net.h"

namespace areq {
namespace {

constexpr int64_t kFov = 11, kR = kFov / 2, kGoals = 4;

// A random observation batch of `rows` rows: binary local maps, goal_count in [0, K] with
// distinct FOV offsets (valid rows first, zeros after), goal distribution in [0, 1).
ObsBatch random_obs(int64_t rows, int64_t extra_dim = 0) {
  ObsBatch obs;
  obs.local_map = torch::randint(2, {rows, 2, kFov, kFov}).to(torch::kFloat32);
  obs.goal_count = torch::randint(kGoals + 1, {rows}, torch::kInt64);
  obs.local_goals = torch::zeros({rows, kGoals, 2});
  for (int64_t r = 0; r < rows; ++r) {
    const torch::Tensor cells = torch::randperm(kFov * kFov, torch::kInt64);
    for (int64_t g = 0; g < obs.goal_count[r].item<int64_t>(); ++g) {
      const int64_t c = cells[g].item<int64_t>();
      obs.local_goals[r][g][0] = static_cast<float>(c / kFov - kR) / kR;
      obs.local_goals[r][g][1] = static_cast<float>(c % kFov - kR) / kR;
    }
  }
  obs.goal_dist = torch::rand({rows, 8});
  if (extra_dim > 0) obs.extra = torch::rand({rows, extra_dim});
  return obs;
}

AgentNetOptions net_options(const std::string& kind, int64_t members) {
  AgentNetOptions o;
  o.kind = kind;
  o.fov = kFov;
  o.max_local_goals = kGoals;
  o.extra_dim = 3;
  o.embed_dim = 8;
  o.members = members;
  o.hidden_dim = 6;
  o.n_actions = 5;
  return o;
}

EmbedderOptions embedder_options(int64_t members) {
  EmbedderOptions o;
  o.fov = kFov;
  o.max_local_goals = kGoals;
  o.extra_dim = 0;
  o.embed_dim = 8;
  o.members = members;
  return o;
}

TEST(AgentNet, RegistryListsTheKindsAndRejectsUnknownOnes) {
  EXPECT_EQ(agent_kinds(), (std::vector<std::string>{"attention", "fc", "rnn"}));
  try {
    make_embedder("transformer", embedder_options(1));
    FAIL() << "no error for agent 'transformer'";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'transformer'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("attention"), std::string::npos) << msg;
  }
}

TEST(AgentNet, OutputShapesForEveryKind) {
  torch::manual_seed(1);
  const int64_t N = 3, steps = 2, R = 4;
  for (const std::string& kind : agent_kinds()) {
    AgentNet net(net_options(kind, N));
    torch::Tensor h = net->initial_hidden(R);
    EXPECT_EQ(h.sizes(), (std::vector<int64_t>{N, R, 6})) << kind;
    EXPECT_EQ(h.abs().sum().item<double>(), 0.0) << kind;
    const torch::Tensor q = net->forward(random_obs(steps * R, 3), steps, h);
    EXPECT_EQ(q.sizes(), (std::vector<int64_t>{N, steps * R, 5})) << kind;
    EXPECT_EQ(h.sizes(), (std::vector<int64_t>{N, R, 6})) << kind;
    EXPECT_TRUE(torch::isfinite(q).all().item<bool>()) << kind;
  }
}

TEST(AgentNet, GoalTokenMaskMarksExactlyTheShownGoalCells) {
  AttentionEmbedderImpl embedder(embedder_options(2));
  ObsBatch obs = random_obs(3);
  obs.goal_count = torch::tensor({2, 0, 4}, torch::kInt64);
  obs.local_goals.zero_();
  // Row 0: goals at offsets (-1, +2) and (+5, -5): FOV cells (4, 7) = 51 and (10, 0) = 110.
  // Rows 2-3 of row 0 lie beyond goal_count and hold junk offsets that must not be marked.
  obs.local_goals[0][0][0] = -1.0f / kR, obs.local_goals[0][0][1] = 2.0f / kR;
  obs.local_goals[0][1][0] = 5.0f / kR, obs.local_goals[0][1][1] = -5.0f / kR;
  obs.local_goals[0][2][0] = 1.0f / kR, obs.local_goals[0][2][1] = 1.0f / kR;
  obs.local_goals[0][3][0] = -3.0f / kR, obs.local_goals[0][3][1] = 0.0f;
  // Row 1: no goal shown, junk in every row.
  obs.local_goals[1].fill_(0.4f);
  // Row 2: four goals at the corners: cells 0, 10, 110, 120.
  const float c[4][2] = {{-5, -5}, {-5, 5}, {5, -5}, {5, 5}};
  for (int g = 0; g < 4; ++g)
    for (int d = 0; d < 2; ++d) obs.local_goals[2][g][d] = c[g][d] / kR;

  const torch::Tensor mask = embedder.goal_token_mask(obs);
  ASSERT_EQ(mask.sizes(), (std::vector<int64_t>{3, kFov * kFov}));
  torch::Tensor want = torch::zeros({3, kFov * kFov}, torch::kBool);
  want[0][51] = true;
  want[0][110] = true;
  for (int64_t cell : {0, 10, 110, 120}) want[2][cell] = true;
  EXPECT_TRUE(torch::equal(mask, want)) << torch::nonzero(mask);
}

// With map_goals the local-map CNN reads a third channel, 1 at each shown goal's FOV cell: its
// output equals the layers applied by hand (functional conv2d on the module's weights) to the map
// with that plane appended, built here cell by cell; goals past goal_count are not drawn. Without
// it, moving a goal leaves the local-map embedding unchanged.
TEST(AgentNet, MapGoalsDrawsTheShownGoalsIntoTheLocalMapCnn) {
  torch::manual_seed(4);
  EmbedderOptions o = embedder_options(1);
  o.map_goals = true;
  LocalMapEncoder encoder(o);
  auto p = encoder->named_parameters();
  EXPECT_EQ(p["conv.weight"].sizes(), (std::vector<int64_t>{16, 3, 3, 3}));
  ObsBatch obs = random_obs(2);
  obs.goal_count = torch::tensor({2, 0}, torch::kInt64);
  obs.local_goals.zero_();
  // Row 0: goals at offsets (-5, -5) and (+1, +2): cells (0, 0) and (6, 7); a junk third row.
  obs.local_goals[0][0][0] = -5.0f / kR, obs.local_goals[0][0][1] = -5.0f / kR;
  obs.local_goals[0][1][0] = 1.0f / kR, obs.local_goals[0][1][1] = 2.0f / kR;
  obs.local_goals[0][2][0] = 3.0f / kR, obs.local_goals[0][2][1] = 3.0f / kR;
  obs.local_goals[1].fill_(0.4f);  // row 1 shows no goal
  torch::Tensor plane = torch::zeros({2, 1, kFov, kFov});
  plane[0][0][0][0] = 1.0f;
  plane[0][0][6][7] = 1.0f;
  const torch::Tensor got = encoder->forward(obs);
  torch::NoGradGuard no_grad;
  namespace F = torch::nn::functional;
  const torch::Tensor x =
      torch::relu(F::conv2d(torch::cat({obs.local_map, plane}, 1), p["conv.weight"],
                            F::Conv2dFuncOptions().bias(p["conv.bias"]).stride(2)));
  const torch::Tensor want =
      torch::relu(torch::matmul(x.flatten(1), p["fc.weight"].t()) + p["fc.bias"]);
  EXPECT_TRUE(torch::allclose(got, want, 1e-5, 1e-6));

  LocalMapEncoder plain(embedder_options(1));
  EXPECT_EQ(plain->named_parameters()["conv.weight"].sizes(), (std::vector<int64_t>{16, 2, 3, 3}));
  ObsBatch moved = obs;
  moved.local_goals = obs.local_goals.clone();
  moved.local_goals[0][1][1] = -2.0f / kR;
  EXPECT_TRUE(torch::equal(plain->forward(obs), plain->forward(moved)));
  EXPECT_FALSE(torch::allclose(encoder->forward(obs), encoder->forward(moved)));
}

// The attention embedder against a naive reference: for each row and head h,
// q = W_q^h e_lm, tokens = [relu(goal_token(g_1)), ..., relu(goal_token(g_l)), e_gd],
// e_goal^h = sum_j softmax_j(q . (W_k^h tok_j) / sqrt(d)) W_v^h tok_j (paper eq. 4).
TEST(AgentNet, AttentionEmbedderMatchesNaivePerRowAttention) {
  torch::manual_seed(2);
  const int64_t N = 3, d = 8, rows = 12;
  AttentionEmbedderImpl embedder(embedder_options(N));
  const ObsBatch obs = random_obs(rows);
  const Embedding e = embedder.forward(obs);
  ASSERT_EQ(e.shared.sizes(), (std::vector<int64_t>{rows, d}));
  ASSERT_EQ(e.member.sizes(), (std::vector<int64_t>{N, rows, d}));

  torch::NoGradGuard no_grad;
  auto p = embedder.named_parameters();
  const torch::Tensor Wq = p["query.weight"], Wk = p["key.weight"], Wv = p["value.weight"];
  for (int64_t r = 0; r < rows; ++r) {
    const int64_t l = obs.goal_count[r].item<int64_t>();
    std::vector<torch::Tensor> tokens;
    for (int64_t g = 0; g < l; ++g)
      tokens.push_back(torch::relu(torch::matmul(p["goal_token.weight"], obs.local_goals[r][g]) +
                                   p["goal_token.bias"]));
    tokens.push_back(
        torch::relu(torch::matmul(p["goal_dist.weight"], obs.goal_dist[r]) + p["goal_dist.bias"]));
    const torch::Tensor tok = torch::stack(tokens);  // [l+1, d]
    for (int64_t h = 0; h < N; ++h) {
      const torch::Tensor q = torch::matmul(Wq.narrow(0, h * d, d), e.shared[r]);  // [d]
      const torch::Tensor k = torch::matmul(tok, Wk.narrow(0, h * d, d).t());      // [l+1, d]
      const torch::Tensor v = torch::matmul(tok, Wv.narrow(0, h * d, d).t());
      const torch::Tensor w = torch::softmax(torch::matmul(k, q) / std::sqrt(double(d)), 0);
      const torch::Tensor want = torch::matmul(w, v);
      EXPECT_TRUE(torch::allclose(e.member[h][r], want, 1e-4, 1e-5))
          << "row " << r << " (" << l << " goals) head " << h << "\n"
          << e.member[h][r] << "\nvs\n"
          << want;
    }
  }
}

// With no local goal the goal-distribution token is the only token (attention weight 1), so
// e_goal^h = W_v^h relu(goal_dist(o_gd)), and the local_goals rows beyond goal_count are never
// read (changing them changes nothing, with and without shown goals).
TEST(AgentNet, NoLocalGoalGivesTheGoalDistributionValue) {
  torch::manual_seed(3);
  const int64_t N = 2, d = 8, rows = 6;
  AttentionEmbedderImpl embedder(embedder_options(N));
  ObsBatch obs = random_obs(rows);
  obs.goal_count = torch::tensor({0, 0, 0, 2, 2, 1}, torch::kInt64);
  const Embedding before = embedder.forward(obs);

  torch::NoGradGuard no_grad;
  auto p = embedder.named_parameters();
  for (int64_t r = 0; r < 3; ++r) {
    const torch::Tensor e_gd =
        torch::relu(torch::matmul(p["goal_dist.weight"], obs.goal_dist[r]) + p["goal_dist.bias"]);
    for (int64_t h = 0; h < N; ++h) {
      const torch::Tensor want = torch::matmul(p["value.weight"].narrow(0, h * d, d), e_gd);
      EXPECT_TRUE(torch::allclose(before.member[h][r], want, 1e-5, 1e-6)) << "row " << r;
    }
  }
  // Junk beyond goal_count: other offsets in rows 0-2 (all K rows), rows 3-4 (K-2 rows), 5 (K-1).
  ObsBatch junk = obs;
  junk.local_goals = obs.local_goals.clone();
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t g = obs.goal_count[r].item<int64_t>(); g < kGoals; ++g) {
      junk.local_goals[r][g][0] = static_cast<float>((r + g) % 11 - kR) / kR;
      junk.local_goals[r][g][1] = static_cast<float>((3 * g + 1) % 11 - kR) / kR;
    }
  ASSERT_FALSE(torch::equal(junk.local_goals, obs.local_goals));
  const Embedding after = embedder.forward(junk);
  // Not bitwise: LibTorch 2.11's CPU kernels gave 1.5e-8 between two calls on the same rows; a
  // junk goal that leaked in would move a value by ~0.1.
  EXPECT_TRUE(torch::allclose(before.member, after.member, 1e-6, 1e-7))
      << (before.member - after.member).abs().max();
  EXPECT_TRUE(torch::allclose(before.shared, after.shared, 1e-6, 1e-7));
}

// Running T steps at once equals T single-step calls carrying the hidden state, for every kind.
TEST(AgentNet, SequenceEqualsStepByStepWithCarriedHiddenState) {
  torch::manual_seed(4);
  const int64_t N = 2, T = 4, R = 3;
  for (const std::string& kind : agent_kinds()) {
    AgentNet net(net_options(kind, N));
    const ObsBatch obs = random_obs(T * R, 3);
    torch::Tensor h_all = net->initial_hidden(R);
    const torch::Tensor q_all = net->forward(obs, T, h_all);
    torch::Tensor h = net->initial_hidden(R);
    for (int64_t t = 0; t < T; ++t) {
      const torch::Tensor q_t = net->forward(obs.narrow_rows(t * R, R), 1, h);
      EXPECT_TRUE(torch::allclose(q_t, q_all.narrow(1, t * R, R), 1e-5, 1e-6))
          << kind << " step " << t;
    }
    EXPECT_TRUE(torch::allclose(h, h_all, 1e-5, 1e-6)) << kind;
    // The hidden state matters: from a zero state the last step gives other values.
    torch::Tensor h0 = net->initial_hidden(R);
    const torch::Tensor fresh = net->forward(obs.narrow_rows((T - 1) * R, R), 1, h0);
    EXPECT_FALSE(torch::allclose(fresh, q_all.narrow(1, (T - 1) * R, R), 1e-5, 1e-6)) << kind;
  }
}

// Member k of the batched ensemble equals a hand-assembled single-member network with member k's
// weights: x = relu(shared W_s[:, kH:(k+1)H] + member_k W_m[k] + b_in[k]), a torch::nn::GRUCell
// with weight_ih = w_ih[k]^T (PyTorch gate order r, z, n), then Q = h W_out[k] + b_out[k].
TEST(AgentNet, EnsembleHeadMembersMatchTorchGruCellWithCopiedWeights) {
  torch::manual_seed(5);
  EnsembleHeadOptions o;
  o.members = 3;
  o.shared_dim = 4;
  o.member_dim = 5;
  o.hidden_dim = 6;
  o.n_actions = 5;
  EnsembleHead head(o);
  const int64_t N = 3, H = 6, T = 3, R = 4;
  const torch::Tensor shared = torch::randn({T * R, 4});
  const torch::Tensor member = torch::randn({N, T * R, 5});
  torch::Tensor h = head->initial_hidden(R);
  const torch::Tensor q = head->forward(shared, member, T, h);
  ASSERT_EQ(q.sizes(), (std::vector<int64_t>{N, T * R, 5}));

  torch::NoGradGuard no_grad;
  auto p = head->named_parameters();
  for (int64_t k = 0; k < N; ++k) {
    torch::nn::GRUCell cell(torch::nn::GRUCellOptions(H, H));
    cell->weight_ih.copy_(p["w_ih"][k].t());
    cell->weight_hh.copy_(p["w_hh"][k].t());
    cell->bias_ih.copy_(p["b_ih"][k][0]);
    cell->bias_hh.copy_(p["b_hh"][k][0]);
    torch::Tensor hk = torch::zeros({R, H});
    for (int64_t t = 0; t < T; ++t) {
      const torch::Tensor x = torch::relu(
          torch::matmul(shared.narrow(0, t * R, R), p["w_in_shared"].narrow(1, k * H, H)) +
          torch::matmul(member[k].narrow(0, t * R, R), p["w_in_member"][k]) + p["b_in"][k]);
      hk = cell->forward(x, hk);
      const torch::Tensor want = torch::matmul(hk, p["w_out"][k]) + p["b_out"][k];
      EXPECT_TRUE(torch::allclose(q[k].narrow(0, t * R, R), want, 1e-5, 1e-6))
          << "member " << k << " step " << t << "\n"
          << q[k].narrow(0, t * R, R) << "\nvs\n"
          << want;
    }
    EXPECT_TRUE(torch::allclose(h[k], hk, 1e-5, 1e-6)) << "member " << k;
  }
}

// Gradients through the ensemble head (its GRU recurrence has a hand-written backward) equal
// autograd through a per-member reference built from ATen's gru_cell on slices of the same
// parameters, for the loss sum(Q * u) + sum(h_T^2).
TEST(AgentNet, EnsembleHeadGradientsMatchGruCellReference) {
  torch::manual_seed(8);
  EnsembleHeadOptions o;
  o.members = 2;
  o.shared_dim = 3;
  o.member_dim = 4;
  o.hidden_dim = 5;
  o.n_actions = 5;
  EnsembleHead head(o);
  const int64_t N = 2, H = 5, T = 4, R = 3;
  const torch::Tensor shared = torch::randn({T * R, 3}).requires_grad_(true);
  const torch::Tensor member = torch::randn({N, T * R, 4}).requires_grad_(true);
  const torch::Tensor upstream = torch::randn({N, T * R, 5});
  auto grads = [&]() {
    std::vector<torch::Tensor> g;
    for (const auto& p : head->parameters()) g.push_back(p.grad().clone());
    g.push_back(shared.grad().clone());
    g.push_back(member.grad().clone());
    for (auto& p : head->parameters()) p.mutable_grad().zero_();
    shared.mutable_grad().zero_();
    member.mutable_grad().zero_();
    return g;
  };
  torch::Tensor h = head->initial_hidden(R);
  const torch::Tensor q = head->forward(shared, member, T, h);
  ((q * upstream).sum() + h.pow(2).sum()).backward();
  const std::vector<torch::Tensor> got = grads();

  auto p = head->named_parameters();
  torch::Tensor loss = torch::zeros({});
  for (int64_t k = 0; k < N; ++k) {
    torch::Tensor hk = torch::zeros({R, H});
    for (int64_t t = 0; t < T; ++t) {
      const torch::Tensor x = torch::relu(
          torch::matmul(shared.narrow(0, t * R, R), p["w_in_shared"].narrow(1, k * H, H)) +
          torch::matmul(member[k].narrow(0, t * R, R), p["w_in_member"][k]) + p["b_in"][k]);
      hk = torch::gru_cell(x, hk, p["w_ih"][k].t(), p["w_hh"][k].t(), p["b_ih"][k][0],
                           p["b_hh"][k][0]);
      const torch::Tensor qk = torch::matmul(hk, p["w_out"][k]) + p["b_out"][k];
      loss = loss + (qk * upstream[k].narrow(0, t * R, R)).sum();
    }
    loss = loss + hk.pow(2).sum();
  }
  loss.backward();
  const std::vector<torch::Tensor> want = grads();
  ASSERT_EQ(got.size(), want.size());
  const auto names = head->named_parameters().keys();
  for (size_t i = 0; i < got.size(); ++i) {
    const std::string name =
        i < names.size() ? names[i] : (i == names.size() ? "shared" : "member");
    EXPECT_GT(want[i].abs().max().item<double>(), 0.0) << name;
    EXPECT_TRUE(torch::allclose(got[i], want[i], 1e-4, 1e-5))
        << name << ": max difference " << (got[i] - want[i]).abs().max().item<double>();
  }
}

// Changing one member's own weights changes only that member's Q-values.
TEST(AgentNet, EnsembleMembersAreIndependent) {
  torch::manual_seed(6);
  for (const std::string kind : {"attention", "fc"}) {
    AgentNet net(net_options(kind, 3));
    const ObsBatch obs = random_obs(8, 3);
    torch::Tensor h = net->initial_hidden(4);
    const torch::Tensor before = net->forward(obs, 2, h);
    {
      torch::NoGradGuard no_grad;
      net->named_parameters()["head.w_out"][1].add_(0.5);
      net->named_parameters()["head.w_hh"][1].mul_(-1.0);
    }
    h = net->initial_hidden(4);
    const torch::Tensor after = net->forward(obs, 2, h);
    EXPECT_TRUE(torch::equal(before[0], after[0])) << kind;
    EXPECT_TRUE(torch::equal(before[2], after[2])) << kind;
    EXPECT_FALSE(torch::allclose(before[1], after[1])) << kind;
  }
}

// The attention embedder folds the heads' member input layer into its values (nn/embedders.h):
// the folded and the plain computation give the same Q-values and the same parameter gradients,
// with a hidden width (6) other than the embedding width (8).
TEST(AgentNet, FoldedMemberInputLayerMatchesThePlainOne) {
  torch::manual_seed(11);
  const int64_t N = 3, steps = 3, R = 4;
  AttentionEmbedderImpl embedder(embedder_options(N));
  EnsembleHeadOptions ho;
  ho.members = N;
  ho.shared_dim = embedder.shared_dim();
  ho.member_dim = embedder.member_dim();
  ho.hidden_dim = 6;
  ho.n_actions = 5;
  EnsembleHead head(ho);
  const ObsBatch obs = random_obs(steps * R);
  ASSERT_GT(obs.goal_count.sum().item<int64_t>(), 0);
  const torch::Tensor upstream = torch::randn({N, steps * R, 5});
  std::vector<torch::Tensor> params = embedder.parameters();
  for (const auto& p : head->parameters()) params.push_back(p);
  auto run = [&](bool fold, std::vector<torch::Tensor>& grads) {
    for (auto& p : params) p.mutable_grad() = torch::Tensor();
    const Embedding e =
        fold ? embedder.forward_projected(obs, head->member_weight()) : embedder.forward(obs);
    EXPECT_EQ(e.member_projected, fold);
    EXPECT_EQ(e.member.size(2), fold ? 6 : 8);
    torch::Tensor h = head->initial_hidden(R);
    const torch::Tensor q = head->forward(e.shared, e.member, steps, h, e.member_projected);
    (q * upstream).sum().backward();
    grads.clear();
    for (auto& p : params) grads.push_back(p.grad().clone());
    return q.detach();
  };
  std::vector<torch::Tensor> g_plain, g_fold;
  const torch::Tensor q_plain = run(false, g_plain);
  const torch::Tensor q_fold = run(true, g_fold);
  EXPECT_TRUE(torch::allclose(q_plain, q_fold, 1e-5, 1e-6)) << (q_plain - q_fold).abs().max();
  ASSERT_EQ(g_plain.size(), g_fold.size());
  for (size_t i = 0; i < g_plain.size(); ++i)
    EXPECT_TRUE(torch::allclose(g_plain[i], g_fold[i], 1e-4, 1e-6))
        << "parameter " << i << ": " << (g_plain[i] - g_fold[i]).abs().max();
}

// forward_rows computes member k only on its rows of each step: those entries equal the full
// forward's (from the same zero hidden state), every other entry is +inf, for every kind; an
// empty row set leaves its member all +inf. The same in the packed layout (fewer rows at later
// steps), where member k's rows at step t are those below that step's row count.
TEST(AgentNet, ForwardRowsMatchesTheFullForwardOnTheChosenRows) {
  torch::manual_seed(12);
  const int64_t N = 3, R = 6;
  const std::vector<std::vector<int64_t>> chosen = {{0, 2, 3}, {}, {1, 2, 4, 5}};
  for (const std::vector<int64_t>& layout :
       {uniform_steps(4, R), std::vector<int64_t>{6, 5, 3, 2}}) {
    std::vector<int64_t> offset;
    int64_t total = 0;
    for (int64_t r : layout) {
      offset.push_back(total);
      total += r;
    }
    for (const std::string& kind : agent_kinds()) {
      AgentNet net(net_options(kind, N));
      const ObsBatch obs = random_obs(total, 3);
      torch::Tensor h = net->initial_hidden(R);
      const torch::Tensor full = net->forward(obs, layout, h).detach();
      std::vector<torch::Tensor> rows;
      for (const auto& c : chosen) rows.push_back(torch::tensor(c, torch::kLong));
      const torch::Tensor part = net->forward_rows(obs, layout, rows);
      ASSERT_EQ(part.sizes(), full.sizes()) << kind;
      EXPECT_FALSE(part.requires_grad()) << kind;
      for (int64_t k = 0; k < N; ++k)
        for (size_t t = 0; t < layout.size(); ++t)
          for (int64_t r = 0; r < layout[t]; ++r) {
            const auto& c = chosen[static_cast<size_t>(k)];
            const torch::Tensor got = part[k][offset[t] + r];
            const std::string where = kind + " member " + std::to_string(k) + " step " +
                                      std::to_string(t) + " row " + std::to_string(r);
            if (std::find(c.begin(), c.end(), r) != c.end()) {
              EXPECT_TRUE(torch::allclose(got, full[k][offset[t] + r], 1e-5, 1e-6)) << where;
            } else {
              EXPECT_TRUE(torch::isinf(got).all().item<bool>()) << where;
            }
          }
    }
  }
}

TEST(AgentNet, CloneGivesIdenticalOutputsAndIndependentStorage) {
  torch::manual_seed(7);
  for (const std::string& kind : agent_kinds()) {
    AgentNet net(net_options(kind, 2));
    AgentNet copy = clone_agent_net(net);
    const auto a = net->named_parameters();
    const auto b = copy->named_parameters();
    ASSERT_EQ(a.size(), b.size()) << kind;
    for (const auto& item : a) {
      EXPECT_TRUE(torch::equal(item.value(), b[item.key()])) << kind << " " << item.key();
      EXPECT_NE(item.value().data_ptr(), b[item.key()].data_ptr()) << kind << " " << item.key();
    }
    for (const auto& item : net->named_buffers())
      EXPECT_NE(item.value().data_ptr(), copy->named_buffers()[item.key()].data_ptr()) << kind;
    const ObsBatch obs = random_obs(6, 3);
    torch::Tensor h1 = net->initial_hidden(3), h2 = copy->initial_hidden(3);
    EXPECT_TRUE(torch::equal(net->forward(obs, 2, h1), copy->forward(obs, 2, h2))) << kind;
    {
      torch::NoGradGuard no_grad;
      for (auto& p : copy->parameters()) p.mul_(2.0);
    }
    for (const auto& item : a) {
      if (item.value().abs().sum().item<double>() > 0) {
        EXPECT_FALSE(torch::equal(item.value(), b[item.key()])) << kind << " " << item.key();
      }
    }
  }
}

}  // namespace
}  // namespace areq
