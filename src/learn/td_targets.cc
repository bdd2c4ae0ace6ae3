// Bootstrapped learning targets: one-step and TD(lambda) (paper eq. 5; DESIGN §4).
#include "learn/td_targets.h"

namespace areq {

torch::Tensor td_lambda_targets(const torch::Tensor& reward, const torch::Tensor& terminated,
                                const torch::Tensor& filled, const torch::Tensor& next_value,
                                double gamma, double td_lambda) {
  TORCH_CHECK(reward.dim() == 2 && terminated.sizes() == reward.sizes() &&
                  filled.sizes() == reward.sizes() && next_value.sizes() == reward.sizes(),
              "td_lambda_targets: reward ", reward.sizes(), ", terminated ", terminated.sizes(),
              ", filled ", filled.sizes(), " and next_value ", next_value.sizes(),
              " must all be [T, B]");
  TORCH_CHECK(td_lambda >= 0 && td_lambda <= 1, "td_lambda_targets: td_lambda ", td_lambda,
              " is not in [0, 1]");
  const torch::Tensor discount = gamma * (1.0 - terminated);
  if (td_lambda == 0) return reward + discount * next_value;
  const int64_t T = reward.size(0);
  torch::Tensor y = torch::empty_like(reward);
  // After the last step there is no y_{t+1}: c = 0 bootstraps from V alone.
  torch::Tensor later = torch::zeros_like(reward[0]);
  for (int64_t t = T - 1; t >= 0; --t) {
    const torch::Tensor cont = t + 1 < T ? filled[t + 1] : torch::zeros_like(filled[t]);
    const torch::Tensor v = next_value[t];
    y[t] = reward[t] + discount[t] * (v + td_lambda * cont * (later - v));
    later = y[t];
  }
  return y;
}

}  // namespace areq
