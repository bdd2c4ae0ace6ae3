// TD targets (learn/td_targets.h): the one-step target of eq. 5 and the TD(lambda) return,
// checked against the forward-view definition computed here from n-step returns.
#include "learn/td_targets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace areq {
namespace {

// One episode of L filled steps as plain numbers: rewards r[0..L-1], V[t] = the bootstrap
// value of s_{t+1}, and whether step L-1 terminated it (else it was truncated).
struct Episode {
  std::vector<double> r, v;
  bool terminated = false;
};

// G^(k)_t = sum_{j<k} gamma^j r_{t+j} + gamma^k V(s_{t+k}), with no bootstrap when t+k is the
// end of a terminated episode.
double n_step_return(const Episode& e, int t, int k, double gamma) {
  const int L = static_cast<int>(e.r.size());
  double g = 0, discount = 1;
  for (int j = 0; j < k; ++j, discount *= gamma) g += discount * e.r[t + j];
  const bool ends_terminal = e.terminated && t + k == L;
  return ends_terminal ? g : g + discount * e.v[t + k - 1];
}

// Forward view: (1 - lambda) sum_{k=1}^{L-t-1} lambda^{k-1} G^(k)_t + lambda^{L-t-1} G^(L-t)_t.
double lambda_return(const Episode& e, int t, double gamma, double lambda) {
  const int L = static_cast<int>(e.r.size());
  double g = 0;
  for (int k = 1; k < L - t; ++k)
    g += (1 - lambda) * std::pow(lambda, k - 1) * n_step_return(e, t, k, gamma);
  return g + std::pow(lambda, L - t - 1) * n_step_return(e, t, L - t, gamma);
}

struct Batch {
  torch::Tensor reward, terminated, filled, value;
};

// Episodes side by side as [T, B] tensors, padded to T with junk that must not leak in.
Batch make_batch(const std::vector<Episode>& episodes, int T) {
  const int B = static_cast<int>(episodes.size());
  Batch b{torch::full({T, B}, 100.0), torch::zeros({T, B}), torch::zeros({T, B}),
          torch::full({T, B}, -100.0)};
  for (int i = 0; i < B; ++i) {
    const Episode& e = episodes[i];
    for (size_t t = 0; t < e.r.size(); ++t) {
      b.reward[t][i] = e.r[t];
      b.value[t][i] = e.v[t];
      b.filled[t][i] = 1.0;
    }
    if (e.terminated) b.terminated[e.r.size() - 1][i] = 1.0;
  }
  return b;
}

const std::vector<Episode> kEpisodes = {
    {{-1, 4, -1, 5}, {2.5, -0.5, 3.0, 7.0}, true},             // terminated at its 4th step
    {{-1, -2, 4, -1, -1}, {1.0, 2.0, -3.0, 0.5, 4.0}, false},  // truncated: bootstraps V(s_5)
    {{3}, {9.0}, false},                                       // one step, truncated
    {{-1, 5}, {1.5, 8.0}, true},
};

TEST(TdTargets, LambdaZeroIsTheOneStepTarget) {
  const Batch b = make_batch(kEpisodes, 5);
  const torch::Tensor y =
      td_lambda_targets(b.reward.to(torch::kFloat64), b.terminated.to(torch::kFloat64),
                        b.filled.to(torch::kFloat64), b.value.to(torch::kFloat64), 0.9, 0.0);
  for (size_t i = 0; i < kEpisodes.size(); ++i)
    for (size_t t = 0; t < kEpisodes[i].r.size(); ++t) {
      const bool term = kEpisodes[i].terminated && t + 1 == kEpisodes[i].r.size();
      const double want = kEpisodes[i].r[t] + (term ? 0.0 : 0.9 * kEpisodes[i].v[t]);
      EXPECT_DOUBLE_EQ(y[t][i].item<double>(), want) << "episode " << i << " step " << t;
    }
}

// The recursion runs in the targets' own precision: float64 and float32 both match.
TEST(TdTargets, MatchesTheForwardViewLambdaReturn) {
  const Batch b = make_batch(kEpisodes, 5);
  for (const auto dtype : {torch::kFloat64, torch::kFloat32})
    for (const double lambda : {0.0, 0.3, 0.6, 1.0}) {
      SCOPED_TRACE(lambda);
      SCOPED_TRACE(dtype == torch::kFloat32 ? "float32" : "float64");
      const double tol = dtype == torch::kFloat32 ? 1e-5 : 1e-12;
      const torch::Tensor y = td_lambda_targets(b.reward.to(dtype), b.terminated.to(dtype),
                                                b.filled.to(dtype), b.value.to(dtype), 0.95, lambda)
                                  .to(torch::kFloat64);
      for (size_t i = 0; i < kEpisodes.size(); ++i)
        for (size_t t = 0; t < kEpisodes[i].r.size(); ++t)
          EXPECT_NEAR(y[t][i].item<double>(),
                      lambda_return(kEpisodes[i], static_cast<int>(t), 0.95, lambda), tol)
              << "episode " << i << " step " << t;
    }
}

// Padding after an episode's last step never reaches its targets, even when it is not finite.
TEST(TdTargets, NonFinitePaddingDoesNotLeak) {
  for (const auto dtype : {torch::kFloat64, torch::kFloat32}) {
    Batch b = make_batch(kEpisodes, 6);
    const torch::Tensor clean = td_lambda_targets(b.reward.to(dtype), b.terminated.to(dtype),
                                                  b.filled.to(dtype), b.value.to(dtype), 0.9, 0.7);
    const torch::Tensor pad = b.filled.eq(0);
    b.reward.masked_fill_(pad, std::numeric_limits<double>::quiet_NaN());
    b.value.masked_fill_(pad, std::numeric_limits<double>::infinity());
    const torch::Tensor y = td_lambda_targets(b.reward.to(dtype), b.terminated.to(dtype),
                                              b.filled.to(dtype), b.value.to(dtype), 0.9, 0.7);
    EXPECT_TRUE(
        torch::equal(y.masked_select(pad.logical_not()), clean.masked_select(pad.logical_not())));
  }
}

// A hand-computed case: lambda = 1 on the terminated episode is the Monte Carlo return, and on
// the truncated one it is the discounted rewards plus gamma^L V at the cut.
TEST(TdTargets, LambdaOneIsTheMonteCarloReturnByHand) {
  const Batch b = make_batch(kEpisodes, 5);
  const torch::Tensor y = td_lambda_targets(b.reward, b.terminated, b.filled, b.value, 0.5, 1.0);
  // Episode 0: -1 + .5*4 + .25*(-1) + .125*5 = 1.375.
  EXPECT_FLOAT_EQ(y[0][0].item<float>(), 1.375f);
  // Episode 1 from step 2: 4 + .5*(-1) + .25*(-1) + .125*4 (V at the cut) = 3.75.
  EXPECT_FLOAT_EQ(y[2][1].item<float>(), 3.75f);
  // Episode 3: -1 + .5*5 = 1.5 (terminated: no bootstrap).
  EXPECT_FLOAT_EQ(y[0][3].item<float>(), 1.5f);
}

TEST(TdTargets, BadShapesAndLambdaAreErrors) {
  const torch::Tensor x = torch::zeros({3, 2});
  EXPECT_THROW(td_lambda_targets(x, x, x, torch::zeros({3, 3}), 0.9, 0.5), c10::Error);
  try {
    td_lambda_targets(x, x, x, x, 0.9, 1.5);
    FAIL() << "td_lambda 1.5 accepted";
  } catch (const c10::Error& e) {
    EXPECT_NE(std::string(e.what()).find("1.5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace areq
