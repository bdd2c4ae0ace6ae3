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
  const int64_t T = reward.size(0), B = reward.size(1);
  if (reward.device().is_cpu() && reward.scalar_type() == torch::kFloat32) {
    // The same recursion as plain loops (the ATen version below is ~10 small ops per step).
    const torch::Tensor r = reward.contiguous(), d = discount.contiguous();
    const torch::Tensor f = filled.to(torch::kFloat32).contiguous();
    const torch::Tensor v = next_value.to(torch::kFloat32).contiguous();
    torch::Tensor y = torch::empty({T, B}, r.options());
    const float *rp = r.data_ptr<float>(), *dp = d.data_ptr<float>(), *fp = f.data_ptr<float>(),
                *vp = v.data_ptr<float>();
    float* yp = y.data_ptr<float>();
    const float lambda = static_cast<float>(td_lambda);
    for (int64_t t = T - 1; t >= 0; --t)
      for (int64_t b = 0; b < B; ++b) {
        const int64_t i = t * B + b;
        const float later = t + 1 < T && fp[i + B] > 0 ? yp[i + B] - vp[i] : 0.0f;
        yp[i] = rp[i] + dp[i] * (vp[i] + lambda * later);
      }
    return y;
  }
  torch::Tensor y = torch::empty_like(reward);
  // After the last step there is no y_{t+1}: c = 0 bootstraps from V alone. A padded y_{t+1}
  // is selected away, not multiplied by 0, so not even a non-finite one can leak in.
  torch::Tensor later = torch::zeros_like(reward[0]);
  for (int64_t t = T - 1; t >= 0; --t) {
    const torch::Tensor v = next_value[t];
    const torch::Tensor step =
        t + 1 < T ? torch::where(filled[t + 1] > 0, later - v, torch::zeros_like(v))
                  : torch::zeros_like(v);
    y[t] = reward[t] + discount[t] * (v + td_lambda * step);
    later = y[t];
  }
  return y;
}

}  // namespace areq
