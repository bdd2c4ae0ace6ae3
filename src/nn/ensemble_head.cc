// Batched ensemble of FC+GRU+FC Q heads (paper fig. 2c; DESIGN §3).
#include "nn/ensemble_head.h"

#include <cmath>
#include <limits>

#include "nn/small_gemm.h"

namespace areq {

namespace {
// PyTorch's default Linear/GRU initialisation: U(-1/sqrt(fan_in), 1/sqrt(fan_in)).
torch::Tensor uniform(std::vector<int64_t> shape, int64_t fan_in) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(fan_in));
  return torch::empty(shape).uniform_(-bound, bound);
}
}  // namespace

namespace {

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

// Saved for backward, per step: h_{t-1}, r, z, n and the hidden part of the n gate.
struct GruStepStore {
  torch::Tensor h_prev, r, z, n, ghn;  // each [N, rows, H], rows laid out as the steps' rows
};

// Where each step's rows lie in the [N, rows, width] tensors: step t is rows
// [offset[t], offset[t] + rows[t]), and its rows are the first rows[t] of the hidden state.
struct StepRows {
  std::vector<int64_t> rows, offset;
  int64_t total = 0;
  explicit StepRows(const std::vector<int64_t>& rows_per_step) : rows(rows_per_step) {
    for (size_t t = 0; t < rows.size(); ++t) {
      TORCH_CHECK(rows[t] >= 0 && (t == 0 || rows[t] <= rows[t - 1]),
                  "gru_sequence: rows per step must be non-negative and non-increasing, step ", t,
                  " has ", rows[t]);
      offset.push_back(total);
      total += rows[t];
    }
  }
  int64_t steps() const { return static_cast<int64_t>(rows.size()); }
};

// Raw float pointer to row `row` of member m of a [N, rows, width] tensor.
float* block(const torch::Tensor& x, int64_t m, int64_t row) {
  return x.data_ptr<float>() + (m * x.size(1) + row) * x.size(2);
}

// The CPU path fuses the element-wise work of a step into plain loops over raw memory (the
// compiler vectorises them); only the GEMMs and the transcendental functions go through ATen.
// Other devices and dtypes use the same equations as ATen ops.
bool fused_cpu(const torch::Tensor& x) {
  return x.device().is_cpu() && x.scalar_type() == torch::kFloat32;
}

// The element-wise parts of one forward step for one member's R rows; x and g are the input
// and hidden projections [R, 3H] (gates r, z, n) without their biases bx and bh [3H].
// `__restrict` lets the compiler vectorise. Pre-activations of r and z.
void gru_gates_rz(int64_t R, int64_t H, const float* __restrict x, const float* __restrict bx,
                  const float* __restrict g, const float* __restrict bh, float* __restrict r,
                  float* __restrict z) {
  for (int64_t row = 0; row < R; ++row)
    for (int64_t j = 0; j < H; ++j) {
      r[row * H + j] = x[row * 3 * H + j] + bx[j] + g[row * 3 * H + j] + bh[j];
      z[row * H + j] = x[row * 3 * H + H + j] + bx[H + j] + g[row * 3 * H + H + j] + bh[H + j];
    }
}

// Twice the pre-activation of n, 2 (x_n + b_n + r * (g_n + bh_n)), for tanh(a) = 2 sigmoid(2a) - 1:
// LibTorch 1.13's CPU tanh_ took 4x the time of sigmoid_ on the same [N, R, H] block (measured,
// docs/benchmarks.md). g_n + bh_n is kept for the backward.
void gru_gate_n2(int64_t R, int64_t H, const float* __restrict x, const float* __restrict bx,
                 const float* __restrict g, const float* __restrict bh, const float* __restrict r,
                 float* __restrict n2, float* __restrict ghn) {
  for (int64_t row = 0; row < R; ++row)
    for (int64_t j = 0; j < H; ++j) {
      const float gn = g[row * 3 * H + 2 * H + j] + bh[2 * H + j];
      ghn[row * H + j] = gn;
      n2[row * H + j] = 2.0f * (x[row * 3 * H + 2 * H + j] + bx[2 * H + j] + r[row * H + j] * gn);
    }
}

// n = 2 s - 1 from s = sigmoid(2a) (written over s, kept for the backward), then
// h = n + z (h_prev - n), written to the sequence and over the state h; h_prev is kept for the
// backward.
void gru_update(int64_t size, float* __restrict h, const float* __restrict z, float* __restrict n,
                float* __restrict h_prev, float* __restrict out) {
  for (int64_t i = 0; i < size; ++i) {
    const float hp = h[i];
    h_prev[i] = hp;
    const float tanh_a = 2.0f * n[i] - 1.0f;
    n[i] = tanh_a;
    const float value = tanh_a + z[i] * (hp - tanh_a);
    out[i] = value;
    h[i] = value;
  }
}

// Forward recurrence without autograd; fills `store` when given. Returns [N, rows, H]. Step t
// advances the first layout.rows[t] rows of h (the others keep their last state).
torch::Tensor gru_forward_loop(const torch::Tensor& gates_x, const torch::Tensor& b_ih,
                               torch::Tensor& h, const torch::Tensor& w_hh,
                               const torch::Tensor& b_hh, const StepRows& layout,
                               GruStepStore* store) {
  torch::NoGradGuard no_grad;
  const int64_t N = h.size(0), R0 = h.size(1), H = h.size(2);
  TORCH_CHECK(gates_x.size(1) == layout.total, "gru_sequence: ", gates_x.size(1),
              " rows of gates for steps of ", layout.total, " rows");
  TORCH_CHECK(layout.steps() == 0 || layout.rows[0] <= R0, "gru_sequence: ", layout.rows[0],
              " rows in the first step for a hidden state of ", R0);
  const torch::Tensor gx = gates_x.contiguous();  // [N, rows, 3H]
  const torch::Tensor bx = b_ih.contiguous();     // [N, 1, 3H]
  const torch::Tensor bh = b_hh.contiguous();
  torch::Tensor all_h = torch::empty({N, layout.total, H}, h.options());
  GruStepStore local;
  GruStepStore& st = store ? *store : local;
  const int64_t kept = store ? layout.total : R0;  // without a store, one step of scratch space
  for (torch::Tensor* t : {&st.h_prev, &st.r, &st.z, &st.n, &st.ghn})
    *t = torch::empty({N, kept, H}, h.options());
  h = h.contiguous().clone();  // updated in place below: must not be the caller's tensor
  // The raw-pointer loops read every input: all must be CPU float32.
  const bool fused =
      fused_cpu(h) && fused_cpu(gx) && fused_cpu(bx) && fused_cpu(bh) && fused_cpu(w_hh);
  for (int64_t t = 0; t < layout.steps(); ++t) {
    const int64_t R = layout.rows[t], off = layout.offset[t];
    const int64_t k = store ? off : 0;  // the step's first row in the store
    if (R == 0) continue;
    const torch::Tensor h_t = h.narrow(1, 0, R);
    if (!fused) {
      const torch::Tensor gh = torch::baddbmm(b_hh, h_t, w_hh);  // [N, R, 3H]
      const torch::Tensor xt = gx.narrow(1, off, R) + bx;
      const torch::Tensor r = torch::sigmoid(xt.narrow(2, 0, H) + gh.narrow(2, 0, H));
      const torch::Tensor z = torch::sigmoid(xt.narrow(2, H, H) + gh.narrow(2, H, H));
      const torch::Tensor ghn = gh.narrow(2, 2 * H, H);
      const torch::Tensor n = torch::tanh(xt.narrow(2, 2 * H, H) + r * ghn);
      st.h_prev.narrow(1, k, R).copy_(h_t);
      st.r.narrow(1, k, R).copy_(r);
      st.z.narrow(1, k, R).copy_(z);
      st.n.narrow(1, k, R).copy_(n);
      st.ghn.narrow(1, k, R).copy_(ghn);
      const torch::Tensor next = n + z * (h_t - n);
      all_h.narrow(1, off, R).copy_(next);
      h_t.copy_(next);
      continue;
    }
    // The biases are added in the loops: baddbmm would first copy b_hh into every row.
    const torch::Tensor gh = small_bmm(h_t, w_hh);  // [N, R, 3H], contiguous
    const float* ghp = gh.data_ptr<float>();
    const float *bxp = bx.data_ptr<float>(), *bhp = bh.data_ptr<float>();
    for (int64_t m = 0; m < N; ++m)
      gru_gates_rz(R, H, block(gx, m, off), bxp + m * 3 * H, ghp + m * R * 3 * H, bhp + m * 3 * H,
                   block(st.r, m, k), block(st.z, m, k));
    st.r.narrow(1, k, R).sigmoid_();
    st.z.narrow(1, k, R).sigmoid_();
    for (int64_t m = 0; m < N; ++m)
      gru_gate_n2(R, H, block(gx, m, off), bxp + m * 3 * H, ghp + m * R * 3 * H, bhp + m * 3 * H,
                  block(st.r, m, k), block(st.n, m, k), block(st.ghn, m, k));
    st.n.narrow(1, k, R).sigmoid_();  // gru_update turns it into tanh
    for (int64_t m = 0; m < N; ++m)
      gru_update(R * H, block(h, m, 0), block(st.z, m, k), block(st.n, m, k),
                 block(st.h_prev, m, k), block(all_h, m, off));
  }
  return all_h;
}

// One step of the GRU backward for one member's R rows (h = n + z (h_prev - n)): from the
// gradient d = dh + direct + upstream of the step's output (dh: the later step's gradient
// through W_hh, direct: its part that bypasses W_hh), the gradients of the gate pre-activations
// with respect to the input projections (gx) and the hidden projections (gh, whose n part is
// scaled by r), and this step's direct part d z, written over `direct` (read first).
// The bias gradients are summed on the way (both [3H]): sum_x += the rows of gx, sum_h += the n
// part of the rows of gh (its r and z parts are gx's; the caller copies them).
// `__restrict` lets the compiler vectorise the loop; kUpstream drops the branch.
template <bool kUpstream>
void gru_step_backward(int64_t R, int64_t H, const float* __restrict dh, const float* __restrict up,
                       const float* __restrict r, const float* __restrict z,
                       const float* __restrict n, const float* __restrict ghn,
                       const float* __restrict hp, float* __restrict direct, float* __restrict gx,
                       float* __restrict gh, float* __restrict sum_x, float* __restrict sum_h) {
  for (int64_t row = 0; row < R; ++row) {
    float* __restrict gxr = gx + row * 3 * H;
    float* __restrict ghr = gh + row * 3 * H;
    for (int64_t j = 0; j < H; ++j) {
      const int64_t i = row * H + j;
      const float d = kUpstream ? dh[i] + direct[i] + up[i] : dh[i] + direct[i];
      const float dn = d * (1.0f - z[i]) * (1.0f - n[i] * n[i]);
      const float dz = d * (hp[i] - n[i]) * z[i] * (1.0f - z[i]);
      const float dr = dn * ghn[i] * r[i] * (1.0f - r[i]);
      gxr[j] = dr;
      gxr[H + j] = dz;
      gxr[2 * H + j] = dn;
      ghr[j] = dr;
      ghr[H + j] = dz;
      ghr[2 * H + j] = dn * r[i];
      direct[i] = d * z[i];
      sum_x[j] += dr;
      sum_x[H + j] += dz;
      sum_x[2 * H + j] += dn;
      sum_h[2 * H + j] += dn * r[i];  // its r and z parts equal sum_x's: copied after the loop
    }
  }
}

class GruSequenceFunction : public torch::autograd::Function<GruSequenceFunction> {
 public:
  // Returns {all hidden states [N, rows, H], last hidden state [N, R, H]}.
  static variable_list forward(AutogradContext* ctx, torch::Tensor gates_x, torch::Tensor b_ih,
                               torch::Tensor h0, torch::Tensor w_hh, torch::Tensor b_hh,
                               std::vector<int64_t> rows_per_step) {
    GruStepStore store;
    torch::Tensor h = h0;  // the loop works on its own copy
    const StepRows layout(rows_per_step);
    const torch::Tensor all_h = gru_forward_loop(gates_x, b_ih, h, w_hh, b_hh, layout, &store);
    ctx->save_for_backward({w_hh, store.h_prev, store.r, store.z, store.n, store.ghn});
    ctx->saved_data["rows"] = rows_per_step;
    ctx->saved_data["hidden_rows"] = h0.size(1);
    return {all_h, h};
  }

  static variable_list backward(AutogradContext* ctx, variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const torch::Tensor &w_hh = saved[0], &h_prev = saved[1], &r_all = saved[2], &z_all = saved[3],
                        &n_all = saved[4], &ghn_all = saved[5];
    const StepRows layout(ctx->saved_data["rows"].toIntVector());
    const int64_t R0 = ctx->saved_data["hidden_rows"].toInt();
    const int64_t N = h_prev.size(0), H = h_prev.size(2);
    const torch::Tensor d_all = grads[0].defined() ? grads[0].contiguous() : torch::Tensor();
    // The gradient reaching each row's hidden state from later steps. A row that a step no
    // longer advances keeps the final state's gradient (grads[1]) until its own last step.
    torch::Tensor dh = grads[1].defined() ? grads[1].contiguous().clone()
                                          : torch::zeros({N, R0, H}, h_prev.options());
    torch::Tensor d_gx = torch::empty({N, layout.total, 3 * H}, h_prev.options());
    torch::Tensor d_gh = torch::empty({N, layout.total, 3 * H}, h_prev.options());
    // Fused path: dh_{t-1} = d_gh_t W_hh^T + direct_t, the sum left to the next step's loop.
    torch::Tensor dh_direct = torch::zeros({N, R0, H}, h_prev.options());
    torch::Tensor d_b_ih = torch::zeros({N, 1, 3 * H}, h_prev.options());
    torch::Tensor d_b_hh = torch::zeros({N, 1, 3 * H}, h_prev.options());
    // Contiguous for the fused path's small GEMMs (a [N, 3H, H] copy, once per backward).
    const torch::Tensor w_hh_t = w_hh.transpose(1, 2).contiguous();
    const bool fused = fused_cpu(dh) && fused_cpu(h_prev) && fused_cpu(r_all) && fused_cpu(w_hh) &&
                       (!d_all.defined() || fused_cpu(d_all));
    for (int64_t t = layout.steps() - 1; t >= 0; --t) {
      const int64_t R = layout.rows[t], off = layout.offset[t];
      if (R == 0) continue;
      torch::Tensor gx_t = d_gx.narrow(1, off, R), gh_t = d_gh.narrow(1, off, R);
      if (!fused) {
        torch::Tensor d = dh.narrow(1, 0, R);
        if (d_all.defined()) d = d + d_all.narrow(1, off, R);
        const torch::Tensor r = r_all.narrow(1, off, R), z = z_all.narrow(1, off, R),
                            n = n_all.narrow(1, off, R);
        const torch::Tensor dn = d * (1 - z) * (1 - n * n);
        const torch::Tensor dz = d * (h_prev.narrow(1, off, R) - n) * z * (1 - z);
        const torch::Tensor dr = dn * ghn_all.narrow(1, off, R) * r * (1 - r);
        gx_t.narrow(2, 0, H).copy_(dr);
        gx_t.narrow(2, H, H).copy_(dz);
        gx_t.narrow(2, 2 * H, H).copy_(dn);
        gh_t.narrow(2, 0, H).copy_(dr);
        gh_t.narrow(2, H, H).copy_(dz);
        gh_t.narrow(2, 2 * H, H).copy_(dn * r);
        dh.narrow(1, 0, R).copy_(torch::baddbmm(d * z, gh_t, w_hh_t));
        continue;
      }
      for (int64_t m = 0; m < N; ++m) {
        const float* up = d_all.defined() ? block(d_all, m, off) : nullptr;
        const float* dhm = block(dh, m, 0);
        float* direct = block(dh_direct, m, 0);
        const float *r = block(r_all, m, off), *z = block(z_all, m, off), *n = block(n_all, m, off);
        const float *ghn = block(ghn_all, m, off), *hp = block(h_prev, m, off);
        float *gx = block(d_gx, m, off), *gh = block(d_gh, m, off);
        float* sum_x = d_b_ih.data_ptr<float>() + m * 3 * H;
        float* sum_h = d_b_hh.data_ptr<float>() + m * 3 * H;
        if (up)
          gru_step_backward<true>(R, H, dhm, up, r, z, n, ghn, hp, direct, gx, gh, sum_x, sum_h);
        else
          gru_step_backward<false>(R, H, dhm, up, r, z, n, ghn, hp, direct, gx, gh, sum_x, sum_h);
      }
      // The next (earlier) step reads rows [0, R) from here; plus dh_direct.
      if (R == R0)
        dh = small_bmm(gh_t, w_hh_t);  // contiguous, fresh
      else
        dh.narrow(1, 0, R).copy_(small_bmm(gh_t, w_hh_t));
    }
    if (fused) {
      dh = dh + dh_direct;
      d_b_hh.narrow(2, 0, 2 * H).copy_(d_b_ih.narrow(2, 0, 2 * H));  // gh's r, z parts are gx's
    }
    const torch::Tensor d_w_hh = torch::bmm(h_prev.transpose(1, 2), d_gh);
    if (!fused) {  // the fused loop summed them on the way
      d_b_ih = d_gx.sum(1, /*keepdim=*/true);
      d_b_hh = d_gh.sum(1, /*keepdim=*/true);
    }
    return {d_gx, d_b_ih, dh, d_w_hh, d_b_hh, torch::Tensor()};
  }
};

}  // namespace

std::vector<int64_t> uniform_steps(int64_t steps, int64_t rows) {
  return std::vector<int64_t>(static_cast<size_t>(steps), rows);
}

torch::Tensor gru_sequence(const torch::Tensor& gates_x, const torch::Tensor& b_ih,
                           torch::Tensor& h, const torch::Tensor& w_hh, const torch::Tensor& b_hh,
                           int64_t steps) {
  return gru_sequence(gates_x, b_ih, h, w_hh, b_hh, uniform_steps(steps, h.size(1)));
}

torch::Tensor gru_sequence(const torch::Tensor& gates_x, const torch::Tensor& b_ih,
                           torch::Tensor& h, const torch::Tensor& w_hh, const torch::Tensor& b_hh,
                           const std::vector<int64_t>& rows_per_step) {
  const bool needs_grad = torch::GradMode::is_enabled() &&
                          (gates_x.requires_grad() || b_ih.requires_grad() || h.requires_grad() ||
                           w_hh.requires_grad() || b_hh.requires_grad());
  if (!needs_grad)
    return gru_forward_loop(gates_x, b_ih, h, w_hh, b_hh, StepRows(rows_per_step), nullptr);
  const variable_list out = GruSequenceFunction::apply(gates_x, b_ih, h, w_hh, b_hh, rows_per_step);
  h = out[1];
  return out[0];
}

torch::Tensor gru_sequence_autograd(const torch::Tensor& gates_x, const torch::Tensor& b_ih,
                                    torch::Tensor& h, const torch::Tensor& w_hh,
                                    const torch::Tensor& b_hh, int64_t steps) {
  const int64_t N = h.size(0), R = h.size(1), H = h.size(2);
  std::vector<torch::Tensor> xs = (gates_x + b_ih).view({N, steps, R, 3 * H}).unbind(1);
  std::vector<torch::Tensor> hs;
  for (int64_t t = 0; t < steps; ++t) {
    const torch::Tensor gh = torch::baddbmm(b_hh, h, w_hh);
    const auto xg = xs[t].chunk(3, -1);
    const auto hg = gh.chunk(3, -1);
    const torch::Tensor r = torch::sigmoid(xg[0] + hg[0]);
    const torch::Tensor z = torch::sigmoid(xg[1] + hg[1]);
    const torch::Tensor n = torch::tanh(xg[2] + r * hg[2]);
    h = n + z * (h - n);
    hs.push_back(h);
  }
  return torch::stack(hs, 1).view({N, steps * R, H});
}

EnsembleHeadImpl::EnsembleHeadImpl(const EnsembleHeadOptions& o) : options_(o) {
  TORCH_CHECK(o.members >= 1 && o.hidden_dim >= 1 && o.n_actions >= 1, "EnsembleHead: bad options");
  TORCH_CHECK(o.shared_dim + o.member_dim > 0, "EnsembleHead: no input");
  const int64_t N = o.members, H = o.hidden_dim, fan_in = o.shared_dim + o.member_dim;
  if (o.shared_dim > 0)
    w_in_shared_ = register_parameter("w_in_shared", uniform({o.shared_dim, N * H}, fan_in));
  if (o.member_dim > 0)
    w_in_member_ = register_parameter("w_in_member", uniform({N, o.member_dim, H}, fan_in));
  b_in_ = register_parameter("b_in", uniform({N, 1, H}, fan_in));
  w_ih_ = register_parameter("w_ih", uniform({N, H, 3 * H}, H));
  b_ih_ = register_parameter("b_ih", uniform({N, 1, 3 * H}, H));
  w_hh_ = register_parameter("w_hh", uniform({N, H, 3 * H}, H));
  b_hh_ = register_parameter("b_hh", uniform({N, 1, 3 * H}, H));
  w_out_ = register_parameter("w_out", uniform({N, H, o.n_actions}, H));
  b_out_ = register_parameter("b_out", uniform({N, 1, o.n_actions}, H));
}

torch::Tensor EnsembleHeadImpl::initial_hidden(int64_t rows_per_step) const {
  return torch::zeros({options_.members, rows_per_step, options_.hidden_dim},
                      b_in_.options().requires_grad(false));
}

torch::Tensor EnsembleHeadImpl::forward(const torch::Tensor& shared, const torch::Tensor& member,
                                        int64_t steps, torch::Tensor& h, bool member_projected) {
  const int64_t rows = shared.defined() ? shared.size(0) : member.size(1);
  TORCH_CHECK(steps > 0 && rows % steps == 0, "EnsembleHead: ", rows, " rows do not split into ",
              steps, " steps");
  TORCH_CHECK(h.size(1) == rows / steps, "EnsembleHead: hidden ", h.sizes(), " for ", rows / steps,
              " rows per step");
  return forward(shared, member, uniform_steps(steps, rows / steps), h, member_projected);
}

torch::Tensor EnsembleHeadImpl::forward(const torch::Tensor& shared, const torch::Tensor& member,
                                        const std::vector<int64_t>& rows_per_step, torch::Tensor& h,
                                        bool member_projected) {
  const int64_t N = options_.members, H = options_.hidden_dim;
  const int64_t rows = shared.defined() ? shared.size(0) : member.size(1);
  int64_t total = 0;
  for (int64_t r : rows_per_step) total += r;
  TORCH_CHECK(total == rows, "EnsembleHead: ", rows, " rows for steps of ", total, " rows");
  TORCH_CHECK(
      h.size(0) == N && h.size(2) == H && (rows_per_step.empty() || h.size(1) >= rows_per_step[0]),
      "EnsembleHead: hidden ", h.sizes(), " does not match [", N,
      ", >= ", rows_per_step.empty() ? 0 : rows_per_step[0], ", ", H, "]");

  // Input layer for every member and step: one GEMM for the shared part, one batched GEMM for
  // the members' own parts (none when the embedder folded it in).
  torch::Tensor x = b_in_;
  if (shared.defined())
    x = x + torch::mm(shared, w_in_shared_).view({rows, N, H}).permute({1, 0, 2});
  if (member.defined()) x = x + (member_projected ? member : torch::bmm(member, w_in_member_));
  x = torch::relu(x);                                  // [N, rows, H]
  const torch::Tensor gates_x = torch::bmm(x, w_ih_);  // [N, rows, 3H], b_ih added in the loop

  const torch::Tensor all_h = gru_sequence(gates_x, b_ih_, h, w_hh_, b_hh_, rows_per_step);
  return torch::baddbmm(b_out_, all_h, w_out_);  // [N, rows, A]
}

torch::Tensor EnsembleHeadImpl::forward_rows(const torch::Tensor& shared,
                                             const torch::Tensor& member,
                                             const std::vector<int64_t>& rows_per_step,
                                             const std::vector<torch::Tensor>& rows_per_member,
                                             bool member_projected) {
  torch::NoGradGuard no_grad;
  const int64_t N = options_.members, H = options_.hidden_dim;
  const int64_t steps = static_cast<int64_t>(rows_per_step.size());
  TORCH_CHECK(static_cast<int64_t>(rows_per_member.size()) == N,
              "EnsembleHead: ", rows_per_member.size(), " row sets for ", N, " members");
  const auto options = b_in_.options();
  std::vector<int64_t> offset;
  int64_t total = 0;
  for (int64_t r : rows_per_step) {
    offset.push_back(total);
    total += r;
  }
  torch::Tensor q =
      torch::full({N, total, options_.n_actions}, std::numeric_limits<float>::infinity(), options);
  for (int64_t k = 0; k < N; ++k) {
    const torch::Tensor mine = rows_per_member[static_cast<size_t>(k)].to(torch::kCPU).contiguous();
    const int64_t* own = mine.data_ptr<int64_t>();
    const int64_t first_rows = steps > 0 ? rows_per_step[0] : 0;
    for (int64_t j = 0; j < mine.numel(); ++j)
      TORCH_CHECK(own[j] >= 0 && own[j] < first_rows && (j == 0 || own[j] > own[j - 1]),
                  "EnsembleHead: member ", k, " rows are not ascending indices in [0, ", first_rows,
                  ")");
    // Member k's rows of step t: its rows below rows_per_step[t], a prefix of `mine`; as the
    // steps' row counts do not grow, neither do these.
    std::vector<int64_t> index, own_rows;
    for (int64_t t = 0; t < steps; ++t) {
      int64_t count = 0;
      while (count < mine.numel() && own[count] < rows_per_step[t]) ++count;
      own_rows.push_back(count);
      for (int64_t j = 0; j < count; ++j) index.push_back(offset[t] + own[j]);
    }
    if (index.empty()) continue;
    const torch::Tensor rows = torch::tensor(index, torch::kLong).to(options.device());
    torch::Tensor x = b_in_[k];  // [1, H]
    if (shared.defined())
      x = x + torch::mm(shared.index_select(0, rows), w_in_shared_.narrow(1, k * H, H));
    if (member.defined()) {
      const torch::Tensor part = member[k].index_select(0, rows);
      x = x + (member_projected ? part : torch::mm(part, w_in_member_[k]));
    }
    x = torch::relu(x);                                                 // [rows, H]
    const torch::Tensor gates_x = torch::mm(x, w_ih_[k]).unsqueeze(0);  // [1, ., 3H], no bias
    torch::Tensor h = torch::zeros({1, own_rows[0], H}, options);
    const torch::Tensor all_h = gru_sequence(
        gates_x, b_ih_.narrow(0, k, 1), h, w_hh_.narrow(0, k, 1), b_hh_.narrow(0, k, 1), own_rows);
    q[k].index_copy_(0, rows, torch::addmm(b_out_[k], all_h[0], w_out_[k]));
  }
  return q;
}

}  // namespace areq
