// FLOPs of one gradient update, counted from the layer shapes (docs/benchmarks.md gives the
// formula). A layer's forward is 2*rows*in*out for a matrix product (conv: per output element);
// a trained layer costs 3x its forward (forward, input gradient, weight gradient) when its input
// needs a gradient and 2x when the input is data (observations, states); target networks run
// forward only (1x). Element-wise ops, softmax and the optimizer are not counted.
#pragma once

#include <cstdint>

#include "config/run_config.h"

namespace areq {

// The QLearner update for `config` on a batch of B episodes of T steps.
double update_gflop(const RunConfig& config, const EnvSpec& spec, int64_t B, int64_t T);
// The pymarl-style QMIX update (bench/pymarl_qmix.h) with the same shapes.
double pymarl_update_gflop(const RunConfig& config, const EnvSpec& spec, int64_t B, int64_t T);

}  // namespace areq
