// Bootstrapped learning targets over a batch of padded episodes (paper eq. 5; DESIGN §4).
//
// one-step (td_lambda = 0, the paper's target):
//   y_t = r_t + gamma (1 - terminated_t) V_t,        V_t = mixer-(Q-max(t+1); s_{t+1})
// TD(lambda) (pymarl2's `td_lambda`, an option the paper does not use): the lambda-return
//   y_t = r_t + gamma (1 - terminated_t) [V_t + lambda c_t (y_{t+1} - V_t)],
// computed backwards in t, where c_t = filled_{t+1} says whether the episode goes on after
// step t. At an episode's last filled step c_t = 0, so a truncated episode bootstraps from V
// there and a terminated one from nothing, exactly as the one-step target does.
#pragma once

#include <torch/torch.h>

namespace areq {

// reward, terminated, filled, next_value: [T, B] (time-major). Returns y: [T, B]; rows where
// filled is 0 hold values that the loss must mask out.
torch::Tensor td_lambda_targets(const torch::Tensor& reward, const torch::Tensor& terminated,
                                const torch::Tensor& filled, const torch::Tensor& next_value,
                                double gamma, double td_lambda);

}  // namespace areq
