// Mixers (nn/mixers.h; paper eq. 1, 5, 7; STYLE 8): VDN sums, QMIX is monotone in every Q_i,
// QMIX and QPLEX forward passes against values computed by hand from hand-set parameters, and
// every mixer evaluates K ensemble members at once exactly as K separate calls would.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>
#include <string>
#include <vector>

#include "nn/mixers.h"

namespace areq {
namespace {

// Sets every parameter of `m` to zero, then the named ones to the given values.
void set_params(torch::nn::Module& m,
                const std::vector<std::pair<std::string, std::vector<float>>>& values) {
  torch::NoGradGuard no_grad;
  auto params = m.named_parameters();
  for (auto& item : params) item.value().zero_();
  for (const auto& [name, v] : values) {
    ASSERT_TRUE(params.contains(name)) << "no parameter " << name;
    torch::Tensor p = params[name];
    ASSERT_EQ(p.numel(), static_cast<int64_t>(v.size())) << name << " has shape " << p.sizes();
    p.copy_(torch::tensor(v).view(p.sizes()));
  }
}

MixerOptions options(const std::string& kind, int64_t n, int64_t state_dim) {
  MixerOptions o;
  o.kind = kind;
  o.n_agents = n;
  o.n_actions = 5;
  o.state_dim = state_dim;
  o.embed_dim = 8;
  o.hypernet_embed = 16;
  o.num_kernel = 3;
  return o;
}

TEST(Mixers, RegistryKnowsTheThreeMixersAndRejectsOthersByName) {
  EXPECT_EQ(mixer_kinds(), (std::vector<std::string>{"qmix", "qplex", "vdn"}));
  try {
    make_mixer(options("foo", 2, 3));
    FAIL() << "no error for mixer 'foo'";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'foo'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("qmix"), std::string::npos) << msg;
  }
}

TEST(Mixers, VdnSumsTheAgentValues) {
  auto vdn = make_mixer(options("vdn", 3, 0));
  MixerInput in;
  // K = 2 members, 2 rows, 3 agents.
  in.q = torch::tensor({1.0f, 2.0f, 3.0f, -1.0f, 0.5f, 0.25f,   // member 0: rows 0, 1
                        10.0f, -4.0f, 0.0f, 2.0f, 2.0f, 2.0f})  // member 1
             .view({2, 2, 3});
  // Hand sums: 1+2+3 = 6, -1+0.5+0.25 = -0.25, 10-4+0 = 6, 2+2+2 = 6.
  const torch::Tensor want = torch::tensor({6.0f, -0.25f, 6.0f, 6.0f}).view({2, 2});
  EXPECT_TRUE(torch::allclose(vdn->forward(in), want)) << vdn->forward(in);
}

// QMIX with n = 2 agents, embed_dim = 1, hypernet_embed = 1, state_dim = 1. state_in maps s to
// [hyper_w1 hidden | hyper_w_final hidden | b1 | V hidden] (weights [1, .5, 0, 1], biases
// [0, 0, .25, -1]).
//  s = 2:  parts = [2, 1, .25, 1];  W1 = |w1(relu 2)| = |[1*2 + 0, -2*2 + .5]| = [2, 3.5];
//          w_final = |.5 * relu(1)| = .5;  V = 2 * relu(1) + .1 = 2.1.
//    q = (1, -1): hidden = elu(.25 + 2 - 3.5) = elu(-1.25) = e^-1.25 - 1;  Q = .5 hidden + 2.1
//    q = (2, 1):  hidden = elu(.25 + 4 + 3.5) = 7.75;                    Q = 3.875 + 2.1 = 5.975
//  s = -1: parts = [-1, -.5, .25, -2] -> every ReLU is 0: W1 = |[0, .5]|, w_final = 0, V = .1,
//          so Q = .1 whatever q is.
TEST(Mixers, QmixForwardMatchesHandComputation) {
  MixerOptions o = options("qmix", 2, 1);
  o.embed_dim = 1;
  o.hypernet_embed = 1;
  auto qmix = make_mixer(o);
  set_params(*qmix, {{"state_in.weight", {1.0f, 0.5f, 0.0f, 1.0f}},
                     {"state_in.bias", {0.0f, 0.0f, 0.25f, -1.0f}},
                     {"w1.weight", {1.0f, -2.0f}},
                     {"w1.bias", {0.0f, 0.5f}},
                     {"w_final.weight", {0.5f}},
                     {"w_final.bias", {0.0f}},
                     {"v_out.weight", {2.0f}},
                     {"v_out.bias", {0.1f}}});
  MixerInput in;
  in.state = torch::tensor({2.0f, -1.0f}).view({2, 1});
  // K = 2 members: member 0 has q = (1, -1) on both rows, member 1 has q = (2, 1).
  in.q = torch::tensor({1.0f, -1.0f, 1.0f, -1.0f, 2.0f, 1.0f, 2.0f, 1.0f}).view({2, 2, 2});
  const torch::Tensor got = qmix->forward(in);
  ASSERT_EQ(got.sizes(), (std::vector<int64_t>{2, 2}));
  const double elu = std::exp(-1.25) - 1.0;
  EXPECT_NEAR(got[0][0].item<double>(), 0.5 * elu + 2.1, 1e-6);
  EXPECT_NEAR(got[1][0].item<double>(), 5.975, 1e-5);
  EXPECT_NEAR(got[0][1].item<double>(), 0.1, 1e-6);
  EXPECT_NEAR(got[1][1].item<double>(), 0.1, 1e-6);
}

// dQ_tot / dQ_i >= 0 for every agent, row and member, over random states, values and
// initialisations (QMIX's monotonicity; also QPLEX, whose Q_i' = w_i Q_i + v_i has w_i >= 0 and
// whose advantage term is stop-gradient).
TEST(Mixers, QmixAndQplexAreMonotoneInEveryAgentValue) {
  torch::manual_seed(7);
  for (const std::string kind : {"qmix", "qplex"}) {
    for (int trial = 0; trial < 5; ++trial) {
      auto mixer = make_mixer(options(kind, 3, 6));
      const int64_t K = 2, rows = 200, n = 3;
      MixerInput in;
      in.state = torch::randn({rows, 6}) * 3.0;
      torch::Tensor q = (torch::randn({K, rows, n}) * 5.0).requires_grad_(true);
      in.q = q;
      if (kind == "qplex") {
        in.q_max = q.detach() + torch::rand({K, rows, n}) * 2.0;
        in.actions =
            torch::one_hot(torch::randint(5, {rows, n}), 5).to(torch::kFloat32).view({rows, -1});
      }
      // Q_tot[k, r] depends only on q[k, r, :], so the gradient of the sum is dQ_tot/dQ_i.
      mixer->forward(in).sum().backward();
      const torch::Tensor grad = q.grad();
      ASSERT_TRUE(grad.defined());
      EXPECT_GE(grad.min().item<double>(), 0.0) << kind << " trial " << trial;
      EXPECT_GT(grad.max().item<double>(), 0.0) << kind << " trial " << trial;
    }
  }
}

// QPLEX with n = 2 agents, 2 actions, state_dim = 1, hypernet_embed = 1, s = 1.
// state_in = identity on [w hidden | V hidden] -> both 1; w = |[2, -1]| = [2, 1]; v = [.5, -1].
// q = (3, 4): Q_i' = w_i q_i + v_i = (6.5, 3), so without q_max Q_tot = 9.5.
MixerOptions qplex_hand_options(int64_t kernels) {
  MixerOptions o = options("qplex", 2, 1);
  o.n_actions = 2;
  o.hypernet_embed = 1;
  o.num_kernel = kernels;
  return o;
}
std::vector<std::pair<std::string, std::vector<float>>> qplex_hand_values() {
  return {{"state_in.weight", {1.0f, 1.0f}},
          {"w_out.weight", {2.0f, -1.0f}},
          {"v_out.weight", {0.5f, 0.0f}},
          {"v_out.bias", {0.0f, -1.0f}}};
}

TEST(Mixers, QplexWithoutQmaxIsTheWeightedSum) {
  auto qplex = make_mixer(qplex_hand_options(1));
  set_params(*qplex, qplex_hand_values());
  MixerInput in;
  in.state = torch::ones({1, 1});
  in.q = torch::tensor({3.0f, 4.0f}).view({1, 1, 2});
  EXPECT_NEAR(qplex->forward(in).item<double>(), 9.5, 1e-5);
}

TEST(Mixers, QplexAdvantageVanishesWhenQEqualsQmax) {
  torch::manual_seed(3);
  auto qplex = make_mixer(qplex_hand_options(2));
  set_params(*qplex, qplex_hand_values());
  {  // random lambda parameters: the advantage is zero whatever lambda is
    torch::NoGradGuard no_grad;
    auto params = qplex->named_parameters();
    for (const char* name :
         {"key.weight", "key.bias", "agents.weight", "agents.bias", "action.weight", "action.bias"})
      params[name].normal_(0.0, 2.0);
  }
  MixerInput in;
  in.state = torch::ones({1, 1});
  in.q = torch::tensor({3.0f, 4.0f}).view({1, 1, 2});
  in.q_max = in.q.clone();
  in.actions = torch::tensor({1.0f, 0.0f, 0.0f, 1.0f}).view({1, 4});
  EXPECT_NEAR(qplex->forward(in).item<double>(), 9.5, 1e-5);
}

// lambda_i = sum_k |key_k(s)| sigmoid(agents_{k,i}(s)) sigmoid(action_{k,i}(s, a)). With every
// agents/action weight zero both sigmoids are .5; key biases (-3, 2) give lambda = 3/4 + 2/4
// = 1.25. q = (3, 4), q_max = (5, 4): Q' = (6.5, 3), Q'_max = (10.5, 3), advantage (-4, 0), so
// Q_tot = 9.5 + (-4)(1.25 - 1) + 0 = 8.5.
TEST(Mixers, QplexForwardWithHandLambda) {
  auto qplex = make_mixer(qplex_hand_options(2));
  auto values = qplex_hand_values();
  values.push_back({"key.bias", {-3.0f, 2.0f}});
  set_params(*qplex, values);
  MixerInput in;
  in.state = torch::ones({1, 1});
  in.q = torch::tensor({3.0f, 4.0f}).view({1, 1, 2});
  in.q_max = torch::tensor({5.0f, 4.0f}).view({1, 1, 2});
  in.actions = torch::tensor({1.0f, 0.0f, 0.0f, 1.0f}).view({1, 4});
  auto* impl = dynamic_cast<QplexMixerImpl*>(qplex.get());
  ASSERT_NE(impl, nullptr);
  const torch::Tensor lambda = impl->advantage_weights(in.state, in.actions);
  EXPECT_TRUE(torch::allclose(lambda, torch::tensor({1.25f, 1.25f}).view({1, 2}))) << lambda;
  EXPECT_NEAR(qplex->forward(in).item<double>(), 8.5, 1e-5);
}

// The joint action enters lambda: one kernel, key bias -3 (|key| = 3), and the action weight of
// (agent 0, input column 1 = agent 0 takes action 0) set to ln 3, so that agent 0's action
// sigmoid is sigmoid(ln 3) = 3/4 when it takes action 0 and 1/2 otherwise.
//   a_0 = 0: lambda_0 = 3 * .5 * .75 = 1.125 -> Q_tot = 9.5 + (-4)(.125) = 9.0
//   a_0 = 1: lambda_0 = 3 * .5 * .5  = 0.75  -> Q_tot = 9.5 + (-4)(-.25) = 10.5
TEST(Mixers, QplexLambdaDependsOnTheJointAction) {
  auto qplex = make_mixer(qplex_hand_options(1));
  auto values = qplex_hand_values();
  values.push_back({"key.bias", {-3.0f}});
  // action: Linear(state 1 + 2 agents * 2 actions = 5 -> kernels 1 * agents 2), row = agent.
  values.push_back({"action.weight",
                    {0.0f, std::log(3.0f), 0.0f, 0.0f, 0.0f,  //
                     0.0f, 0.0f, 0.0f, 0.0f, 0.0f}});
  set_params(*qplex, values);
  MixerInput in;
  in.state = torch::ones({2, 1});
  in.q = torch::tensor({3.0f, 4.0f, 3.0f, 4.0f}).view({1, 2, 2});
  in.q_max = torch::tensor({5.0f, 4.0f, 5.0f, 4.0f}).view({1, 2, 2});
  // Row 0: a = (0, 1); row 1: a = (1, 1).
  in.actions = torch::tensor({1.0f, 0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 1.0f}).view({2, 4});
  const torch::Tensor got = qplex->forward(in);
  EXPECT_NEAR(got[0][0].item<double>(), 9.0, 1e-5);
  EXPECT_NEAR(got[0][1].item<double>(), 10.5, 1e-5);
}

// K members at once == K separate calls with K = 1 (the hypernetwork part is shared).
TEST(Mixers, EveryMixerEvaluatesEnsembleMembersLikeSeparateCalls) {
  torch::manual_seed(11);
  const int64_t K = 3, rows = 7, n = 3, S = 5;
  for (const std::string& kind : mixer_kinds()) {
    auto mixer = make_mixer(options(kind, n, S));
    MixerInput all;
    all.q = torch::randn({K, rows, n});
    all.state = torch::randn({rows, S});
    if (kind == "qplex") {
      all.q_max = all.q + torch::rand({K, rows, n});
      all.actions =
          torch::one_hot(torch::randint(5, {rows, n}), 5).to(torch::kFloat32).view({rows, -1});
    }
    const torch::Tensor together = mixer->forward(all);
    ASSERT_EQ(together.sizes(), (std::vector<int64_t>{K, rows})) << kind;
    for (int64_t k = 0; k < K; ++k) {
      MixerInput one = all;
      one.q = all.q.narrow(0, k, 1).contiguous();
      if (all.q_max.defined()) one.q_max = all.q_max.narrow(0, k, 1).contiguous();
      const torch::Tensor alone = mixer->forward(one);
      EXPECT_TRUE(torch::allclose(together[k], alone[0], 1e-5, 1e-6))
          << kind << " member " << k << ":\n"
          << together[k] << "\nvs\n"
          << alone[0];
    }
  }
}

TEST(Mixers, CloneMixerCopiesValuesIntoIndependentStorage) {
  torch::manual_seed(5);
  for (const std::string kind : {"qmix", "qplex"}) {
    const MixerOptions o = options(kind, 2, 4);
    auto mixer = make_mixer(o);
    auto copy = clone_mixer(mixer, o);
    const auto a = mixer->named_parameters();
    const auto b = copy->named_parameters();
    ASSERT_EQ(a.size(), b.size());
    for (const auto& item : a) {
      const torch::Tensor& other = b[item.key()];
      EXPECT_TRUE(torch::equal(item.value(), other)) << kind << " " << item.key();
      EXPECT_NE(item.value().data_ptr(), other.data_ptr()) << kind << " " << item.key();
    }
    MixerInput in;
    in.q = torch::randn({1, 4, 2});
    in.state = torch::randn({4, 4});
    EXPECT_TRUE(torch::equal(mixer->forward(in), copy->forward(in))) << kind;
    {
      torch::NoGradGuard no_grad;
      for (auto& p : copy->parameters()) p.add_(1.0);
    }
    for (const auto& item : a)
      EXPECT_FALSE(torch::equal(item.value(), b[item.key()])) << kind << " " << item.key();
  }
}

}  // namespace
}  // namespace areq
