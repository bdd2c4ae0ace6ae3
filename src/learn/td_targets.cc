// Bootstrapped learning targets: one-step and TD(lambda) (paper eq. 5; DESIGN §4).
#include "learn/td_targets.h"

namespace areq {

namespace {

// y_t = r_t + d_t (v_t + lambda c_t (y_{t+1} - v_t)) backwards over [T, B] row-major arrays,
// with d = gamma (1 - terminated) and c_t = filled_{t+1} > 0 (0 after the last step). A padded
// y_{t+1} is skipped, not multiplied by 0, so not even a non-finite one can leak in.
template <typename Scalar>
void lambda_recursion(int64_t T, int64_t B, Scalar lambda, const Scalar* r, const Scalar* d,
                      const Scalar* filled, const Scalar* v, Scalar* y) {
  for (int64_t t = T - 1; t >= 0; --t)
    for (int64_t b = 0; b < B; ++b) {
      const int64_t i = t * B + b;
      const Scalar later = t + 1 < T && filled[i + B] > 0 ? y[i + B] - v[i] : Scalar(0);
      y[i] = r[i] + d[i] * (v[i] + lambda * later);
    }
}

}  // namespace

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
  const auto dtype = reward.scalar_type();
  TORCH_CHECK(dtype == torch::kFloat32 || dtype == torch::kFloat64, "td_lambda_targets: reward is ",
              dtype, ", expected float32 or float64");
  // The recursion runs over only T * B numbers: as a plain loop on the CPU, whatever the device.
  const auto on_cpu = [&](const torch::Tensor& x) { return x.to(torch::kCPU, dtype).contiguous(); };
  const torch::Tensor r = on_cpu(reward), d = on_cpu(discount), f = on_cpu(filled),
                      v = on_cpu(next_value);
  torch::Tensor y = torch::empty_like(r);
  const int64_t T = r.size(0), B = r.size(1);
  if (dtype == torch::kFloat64) {
    lambda_recursion<double>(T, B, td_lambda, r.data_ptr<double>(), d.data_ptr<double>(),
                             f.data_ptr<double>(), v.data_ptr<double>(), y.data_ptr<double>());
  } else {
    lambda_recursion<float>(T, B, static_cast<float>(td_lambda), r.data_ptr<float>(),
                            d.data_ptr<float>(), f.data_ptr<float>(), v.data_ptr<float>(),
                            y.data_ptr<float>());
  }
  return y.to(reward.device());
}

}  // namespace areq
