// Goal-token attention over a token table (paper §5.1 eq. 4, fig. 2a; DESIGN §3).
//
// A local-goal token is one of the T = fov*fov cells of the field of view, so the keys and values
// of every possible token form small tables [N, T, d] (one per head) computed once per forward.
// Row m then attends, in every head h, over its own count[m] goal tokens index[m, 0..count[m])
// and one extra token (the goal-distribution token, whose score and value differ per row):
//   s_l = scale * query[m] . key_table[h, index[m, l]],   s_extra = extra_score[m, h],
//   a = softmax([s_0, ..., s_{count-1}, s_extra]),
//   out[h, m] = sum_l a_l value_table[h, index[m, l]] + a_extra extra_value[m, h].
// (The per-head query projection is folded into key_table by the caller, so `query` is shared by
// all heads.)
//
// table_attention runs this as one autograd node; on CPU float32 both directions are plain loops
// over each row's own tokens (O(count * d) per row and head), instead of dense scores against all
// T cells. Other devices and dtypes use table_attention_dense.
#pragma once

#include <torch/torch.h>

namespace areq {

// query [M, d], key_table [N, T, d], value_table [N, T, dv], extra_score [M, N] (already
// scaled), extra_value [M, N, dv], index [M, L] int64 (cells in [0, T); entries at l >= count[m]
// are ignored), count [M] int64 in [0, L]. Returns [N, M, dv]. (dv may differ from d: the
// attention embedder folds the heads' input layer into the values.)
torch::Tensor table_attention(const torch::Tensor& query, const torch::Tensor& key_table,
                              const torch::Tensor& value_table, const torch::Tensor& extra_score,
                              const torch::Tensor& extra_value, const torch::Tensor& index,
                              const torch::Tensor& count, double scale);

// The same attention with ATen ops: dense scores of every row against every table cell, then the
// row's own tokens gathered and the padding masked. Any device and dtype; the reference in tests.
torch::Tensor table_attention_dense(const torch::Tensor& query, const torch::Tensor& key_table,
                                    const torch::Tensor& value_table,
                                    const torch::Tensor& extra_score,
                                    const torch::Tensor& extra_value, const torch::Tensor& index,
                                    const torch::Tensor& count, double scale);

}  // namespace areq
