/// @file gru.hpp
/// @brief One-layer GRU over a time-major sequence batch, with BPTT, validity masks and a single-step form.
#pragma once

#include <algorithm>
#include <cmath>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/nn/detail/gemm.hpp"
#include "lans/nn/detail/gru_gates.hpp"
#include "lans/nn/detail/sequence_checks.hpp"
#include "lans/nn/layer_concepts.hpp"

namespace lans::nn {

/// @brief Gated recurrent unit with PyTorch's gate convention (order r, z, n):
///
///     r = sigma(W_ir x + b_ir + W_hr h + b_hr)
///     z = sigma(W_iz x + b_iz + W_hz h + b_hz)
///     n = tanh(W_in x + b_in + r * (W_hn h + b_hn))
///     h' = (1 - z) * n + z * h
///
/// Flat parameter layout: W_ih (3H x in, rows r|z|n), W_hh (3H x H), b_ih (3H), b_hh (3H); all
/// column-major, so PyTorch's `weight_ih_l0` etc. copy over unchanged. On a padded step (mask 0) the
/// state is carried, h_t = h_{t-1}, and no gate sees a gradient, so padding after the end of an episode
/// does not change the valid steps' gradients.
template <NnScalar T>
class gru {
 public:
  using scalar = T;

  /// @brief What the forward pass keeps for the backward pass (owned by the caller, reused across calls).
  struct tape {
    matrix<T> gx;     ///< W_ih x + b_ih, 3H x N
    matrix<T> gates;  ///< r, z, n after their nonlinearities, 3H x N
    matrix<T> ghn;    ///< W_hn h + b_hn, H x N (needed for dL/dr); empty with keep_recurrent, whose gh has it
    matrix<T> h0;     ///< initial state, H x B
    matrix<T> gh;     ///< W_hh h_{t-1} + b_hh: per-step scratch 3H x B, or 3H x N with keep_recurrent
    matrix<T> dgx;    ///< dL/d(W_ih x + b_ih), 3H x N
    matrix<T> dgh;    ///< dL/d(W_hh h + b_hh), 3H x N
    matrix<T> dh;     ///< running dL/dh, H x B; after backward it holds dL/dh0
    matrix<T> dh_next;  ///< scratch, H x B
    matrix<T> whh_t;    ///< W_hh^T, H x 3H, for the per-step products of BPTT
    row_mask<T> mask;   ///< copy of the mask (empty: all valid)
    index batch = 0;
    /// @brief Set before forward_begin() to keep W_hh h_{t-1} + b_hh of every step in gh (for branch_cell()).
    bool keep_recurrent = false;
  };

  /// @brief What a branch (one step from every stored state h_{t-1}) keeps for its backward pass.
  struct branch_tape {
    matrix<T> gx;       ///< W_ih x + b_ih of the branch inputs, 3H x N
    matrix<T> gates;    ///< r, z, n after their nonlinearities, 3H x N
    matrix<T> dgx;      ///< dL/d(W_ih x + b_ih), 3H x N
    matrix<T> dgh;      ///< dL/d(W_hh h_{t-1} + b_hh), 3H x N (only with parameter gradients)
    matrix<T> dh_prev;  ///< dL/dh_{t-1} of every column, H x N (only with parameter gradients)
  };

  /// @brief Buffers of the single-step form; a preallocated instance makes step() allocation-free.
  struct step_buffers {
    matrix<T> gx, gh, gates, h_new;
    /// @brief Sizes the buffers for a batch of `batch` columns.
    void resize(index hidden, index batch) {
      gx.resize(3 * hidden, batch);
      gh.resize(3 * hidden, batch);
      gates.resize(3 * hidden, batch);
      h_new.resize(hidden, batch);
    }
  };

  /// @brief A placeholder with no units.
  gru() = default;
  /// @brief A GRU from `in` input features to `hidden` units; both positive.
  gru(index in, index hidden) : in_(in), h_(hidden) {
    if (in <= 0) throw_invalid("lans::nn::gru", "in", in, "must be positive");
    if (hidden <= 0) throw_invalid("lans::nn::gru", "hidden", hidden, "must be positive");
  }

  /// @brief Input features.
  [[nodiscard]] index in_dim() const noexcept { return in_; }
  /// @brief Hidden units (also the output features).
  [[nodiscard]] index hidden_dim() const noexcept { return h_; }
  /// @brief Output features (= hidden units).
  [[nodiscard]] index out_dim() const noexcept { return h_; }
  /// @brief 3H*in + 3H*H + 6H.
  [[nodiscard]] index param_count() const noexcept { return 3 * h_ * in_ + 3 * h_ * h_ + 6 * h_; }

  /// @brief W_ih inside the flat parameters.
  [[nodiscard]] Eigen::Map<const matrix<T>> w_ih(const T* p) const { return {p, 3 * h_, in_}; }
  /// @brief W_hh inside the flat parameters.
  [[nodiscard]] Eigen::Map<const matrix<T>> w_hh(const T* p) const { return {p + 3 * h_ * in_, 3 * h_, h_}; }
  /// @brief b_ih inside the flat parameters.
  [[nodiscard]] Eigen::Map<const vector<T>> b_ih(const T* p) const {
    return {p + 3 * h_ * (in_ + h_), 3 * h_};
  }
  /// @brief b_hh inside the flat parameters.
  [[nodiscard]] Eigen::Map<const vector<T>> b_hh(const T* p) const {
    return {p + 3 * h_ * (in_ + h_) + 3 * h_, 3 * h_};
  }

  /// @brief PyTorch's scheme: every parameter uniform in [-1/sqrt(H), 1/sqrt(H)), drawn in layout order.
  void init(T* p, lans::rng& g) const {
    const double k = 1.0 / std::sqrt(static_cast<double>(h_));
    for (index i = 0; i < param_count(); ++i) p[i] = lans::random::uniform<T>(g, T(-k), T(k));
  }

  /// @brief Runs the GRU over x (in x L*B, time-major) and writes every h_t into out (H x L*B).
  /// @param p flat parameters
  /// @param x inputs, column t*B + b
  /// @param batch B, the number of sequences; x.cols() must be a multiple of it
  /// @param mask null (all valid) or 1 x L*B validity mask
  /// @param h0 null (zero state) or H x B initial state
  /// @param tp tape for backward()
  /// @param out H x L*B outputs; may be a block of a larger buffer (the backbone's concat)
  void forward(const T* p, const Eigen::Ref<const matrix<T>>& x, index batch, const row_mask<T>* mask,
               const matrix<T>* h0, tape& tp, Eigen::Ref<matrix<T>> out) const {
    forward_begin(x, batch, mask, h0, tp, out.rows(), out.cols());
    project_input(p, x, tp, 0, x.cols());
    forward_recurrent(p, tp, out);
  }

  /// @brief First phase of forward(): checks the shapes and sizes the tape (forward() = begin, project,
  /// recurrent).
  /// @param x inputs, in x L*B
  /// @param batch B
  /// @param mask null or validity mask
  /// @param h0 null or initial state
  /// @param tp tape to prepare
  /// @param out_rows rows of the output buffer (must be H)
  /// @param out_cols columns of the output buffer (must be L*B)
  void forward_begin(const Eigen::Ref<const matrix<T>>& x, index batch, const row_mask<T>* mask,
                     const matrix<T>* h0, tape& tp, index out_rows, index out_cols) const {
    const index n = x.cols();
    check_shapes(x, batch, mask, h0, out_rows, out_cols);
    tp.batch = batch;
    tp.gx.resize(3 * h_, n);
    tp.gates.resize(3 * h_, n);
    tp.ghn.resize(h_, tp.keep_recurrent ? 0 : n);
    tp.gh.resize(3 * h_, tp.keep_recurrent ? n : batch);
    tp.h0.resize(h_, batch);
    if (h0 != nullptr) {
      tp.h0 = *h0;
    } else {
      tp.h0.setZero();
    }
    if (mask != nullptr) {
      tp.mask = *mask;
    } else {
      tp.mask.resize(0);
    }
  }

  /// @brief Second phase: the input projection W_ih x + b_ih of columns [c0, c0 + nc); column ranges are
  /// independent.
  /// @param p flat parameters
  /// @param x inputs, in x L*B
  /// @param tp tape prepared by forward_begin()
  /// @param c0 first column
  /// @param nc number of columns
  void project_input(const T* p, const Eigen::Ref<const matrix<T>>& x, tape& tp, index c0, index nc) const {
    // The input projection of all L*B columns is one large GEMM; only W_hh h stays inside the loop.
    detail::gemm_bias<T>(tp.gx.middleCols(c0, nc), w_ih(p), x.middleCols(c0, nc), b_ih(p), false);
  }

  /// @brief Third phase: the recurrence over all steps, writing h_t into out (H x L*B).
  void forward_recurrent(const T* p, tape& tp, Eigen::Ref<matrix<T>> out) const {
    const index batch = tp.batch;
    const index steps = tp.gx.cols() / batch;
    for (index t = 0; t < steps; ++t) {
      const index c0 = t * batch;
      auto hprev = t == 0 ? Eigen::Ref<const matrix<T>>(tp.h0)
                          : Eigen::Ref<const matrix<T>>(out.middleCols(c0 - batch, batch));
      auto gh = tp.keep_recurrent ? tp.gh.middleCols(c0, batch) : tp.gh.leftCols(batch);
      detail::gemm_bias<T>(gh, w_hh(p), hprev, b_hh(p), false);
      if (!tp.keep_recurrent) tp.ghn.middleCols(c0, batch) = gh.bottomRows(h_);
      cell(tp.gx.middleCols(c0, batch), gh, hprev, tp.gates.middleCols(c0, batch), out.middleCols(c0, batch));
      if (tp.mask.size() != 0) carry_masked(tp.mask.segment(c0, batch), hprev, out.middleCols(c0, batch));
    }
  }

  /// @brief BPTT through the last forward() with the same p, x and out.
  /// @param p flat parameters
  /// @param g null (input gradient only, e.g. a frozen critic) or the flat gradient to accumulate into
  /// @param x the inputs given to forward()
  /// @param out the outputs written by forward()
  /// @param dout dL/d out (H x L*B), the gradient from the layers above
  /// @param tp the tape of the forward pass; afterwards tp.dh holds dL/dh0
  /// @param dx receives dL/dx (in x L*B)
  void backward(const T* p, T* g, const Eigen::Ref<const matrix<T>>& x,
                const Eigen::Ref<const matrix<T>>& out, const Eigen::Ref<const matrix<T>>& dout, tape& tp,
                Eigen::Ref<matrix<T>> dx) const {
    backward_recurrent(p, out, dout, tp);
    if (g != nullptr) {
      backward_params_ih(g, x, tp);
      backward_params_hh(g, out, tp);
    }
    backward_input(p, tp, dx);
  }

  /// @brief The serial part of backward(): BPTT into the gate gradients of the tape (tp.dgx, tp.dgh, tp.dh).
  void backward_recurrent(const T* p, const Eigen::Ref<const matrix<T>>& out,
                          const Eigen::Ref<const matrix<T>>& dout, tape& tp) const {
    const index n = tp.gx.cols();
    const index b = tp.batch;
    const index steps = n / b;
    tp.dgx.resize(3 * h_, n);
    tp.dgh.resize(3 * h_, n);
    tp.dh.setZero(h_, b);
    tp.dh_next.resize(h_, b);
    // W_hh^T once for all steps: the per-step products then read it in place.
    const auto whh = w_hh(p);
    tp.whh_t.resize(h_, 3 * h_);
    detail::transpose_into<T>(whh.data(), 3 * h_, h_, whh.outerStride(), tp.whh_t.data());
    const bool masked = tp.mask.size() != 0;
    // A forward that kept every step's W_hh h + b_hh (keep_recurrent) has W_hn h + b_hn in it.
    const bool ghn_in_gh = tp.ghn.cols() != n;
    for (index t = steps - 1; t >= 0; --t) {
      const index c0 = t * b;
      auto hprev = t == 0 ? Eigen::Ref<const matrix<T>>(tp.h0)
                          : Eigen::Ref<const matrix<T>>(out.middleCols(c0 - b, b));
      auto dgx = tp.dgx.middleCols(c0, b);
      auto dgh = tp.dgh.middleCols(c0, b);
      // Column by column: a column's gate gradients are one pass over it, while its dL/dh is in L1.
      for (index j = 0; j < b; ++j) {
        auto dh = tp.dh.col(j);
        auto gx = dgx.col(j);
        auto gh = dgh.col(j);
        if (masked && tp.mask(c0 + j) == T(0)) {
          gx.setZero();
          gh.setZero();
          tp.dh_next.col(j) = dh + dout.col(c0 + j);
          continue;
        }
        // dL/dh_t, the running dL/dh + dout, is summed in the kernel and never stored.
        const T* ghn = ghn_in_gh ? tp.gh.col(c0 + j).data() + 2 * h_ : tp.ghn.col(c0 + j).data();
        detail::gru_gate_grads_column<T>(h_, dh.data(), dout.col(c0 + j).data(), tp.gates.col(c0 + j).data(),
                                         hprev.col(j).data(), ghn, gx.data(), gh.data(),
                                         tp.dh_next.col(j).data());
      }
      // Padded columns have dgh = 0, so their dh_next stays dh.
      detail::gemm<T>(tp.dh_next, tp.whh_t, dgh, true);
      tp.dh.swap(tp.dh_next);
    }
  }

  /// @brief After backward_recurrent(): accumulates dW_ih and db_ih into g.
  void backward_params_ih(T* g, const Eigen::Ref<const matrix<T>>& x, const tape& tp) const {
    Eigen::Map<matrix<T>> gwih(g, 3 * h_, in_);
    Eigen::Map<vector<T>> gbih(g + 3 * h_ * (in_ + h_), 3 * h_);
    detail::gemm_bt<T>(gwih, tp.dgx, x, true);
    gbih.noalias() += tp.dgx.rowwise().sum();
  }

  /// @brief After backward_recurrent(): accumulates dW_hh and db_hh into g.
  void backward_params_hh(T* g, const Eigen::Ref<const matrix<T>>& out, const tape& tp) const {
    const index n = tp.dgh.cols();
    const index b = tp.batch;
    Eigen::Map<matrix<T>> gwhh(g + 3 * h_ * in_, 3 * h_, h_);
    Eigen::Map<vector<T>> gbhh(g + 3 * h_ * (in_ + h_) + 3 * h_, 3 * h_);
    // h_{t-1} of step t is out's step t-1 (and h0 for t = 0): one GEMM over all later steps.
    if (n > b) detail::gemm_bt<T>(gwhh, tp.dgh.rightCols(n - b), out.leftCols(n - b), true);
    detail::gemm_bt<T>(gwhh, tp.dgh.leftCols(b), tp.h0, true);
    gbhh.noalias() += tp.dgh.rowwise().sum();
  }

  /// @brief After backward_recurrent(): dx = W_ih^T dgx.
  void backward_input(const T* p, const tape& tp, Eigen::Ref<matrix<T>> dx) const {
    detail::gemm_at<T>(dx, w_ih(p), tp.dgx, false);
  }

  /// @brief backward_input() through a ReLU below: dx = W_ih^T dgx where `relu_out` > 0, else 0.
  /// @param p flat parameters
  /// @param tp the tape after backward_recurrent()
  /// @param relu_out the ReLU's output, the GRU's input x (in x L*B)
  /// @param dx receives dL/d(the ReLU's input)
  void backward_input_relu(const T* p, const tape& tp, const Eigen::Ref<const matrix<T>>& relu_out,
                           Eigen::Ref<matrix<T>> dx) const {
    detail::gemm_at_masked<T>(dx, w_ih(p), tp.dgx, relu_out);
  }

  /// @brief Sizes a branch tape for the columns of a forward() whose tape kept the recurrent products.
  ///
  /// A branch evaluates, for every column c = t*B + b of that forward, one GRU step from the stored
  /// state before step t (h0 for t = 0) with a new input x'_c; the stored W_hh h_{t-1} + b_hh is reused,
  /// so the branch costs an input projection and the gate arithmetic, with no recurrence.
  void branch_begin(const tape& tp, branch_tape& bt) const {
    if (!tp.keep_recurrent || tp.gh.cols() != tp.gx.cols() || tp.gx.cols() == 0) {
      throw_invalid("lans::nn::gru::branch_begin", "tp.keep_recurrent", tp.keep_recurrent,
                    "must have been set for the forward() the branch starts from");
    }
    bt.gx.resize(3 * h_, tp.gx.cols());
    bt.gates.resize(3 * h_, tp.gx.cols());
  }

  /// @brief The branch's input projection W_ih x' + b_ih of columns [c0, c0 + nc) (x' is in x N).
  void branch_project(const T* p, const Eigen::Ref<const matrix<T>>& x, branch_tape& bt, index c0,
                      index nc) const {
    detail::gemm_bias<T>(bt.gx.middleCols(c0, nc), w_ih(p), x.middleCols(c0, nc), b_ih(p), false);
  }

  /// @brief The branch's gates and new states of columns [c0, c0 + nc), after branch_project().
  /// @param tp tape of the forward() with keep_recurrent
  /// @param states that forward's outputs h_t (H x N)
  /// @param bt branch tape
  /// @param out H x N branch states h'_c (padded columns carry h_{t-1}, as in forward())
  /// @param c0 first column
  /// @param nc number of columns
  void branch_cell(const tape& tp, const Eigen::Ref<const matrix<T>>& states, branch_tape& bt,
                   Eigen::Ref<matrix<T>> out, index c0, index nc) const {
    for_prev_ranges(tp, states, c0, nc, [&](index a, index m, const auto& hprev) {
      cell(bt.gx.middleCols(a, m), tp.gh.middleCols(a, m), hprev, bt.gates.middleCols(a, m),
           out.middleCols(a, m));
      if (tp.mask.size() != 0) carry_masked(tp.mask.segment(a, m), hprev, out.middleCols(a, m));
    });
  }

  /// @brief Gate gradients of the branch for columns [c0, c0 + nc) from dL/dh' (dout, H x N).
  ///
  /// Fills bt.dgx; with `with_params` also bt.dgh and bt.dh_prev = z * dL/dh' (the direct path to h_{t-1};
  /// branch_dh_prev() adds the path through W_hh), which the parameter gradients and the memory pass
  /// need and an input gradient alone does not. bt.dgx (and bt.dgh, bt.dh_prev) must be sized 3H x N
  /// (3H x N, H x N) beforehand, e.g. by branch_backward_begin().
  void branch_backward_gates(const tape& tp, const Eigen::Ref<const matrix<T>>& states,
                             const Eigen::Ref<const matrix<T>>& dout, branch_tape& bt, bool with_params,
                             index c0, index nc) const {
    const bool masked = tp.mask.size() != 0;
    for_prev_ranges(tp, states, c0, nc, [&](index a, index m, const auto& hprev) {
      for (index j = 0; j < m; ++j) {
        const index c = a + j;
        auto gx = bt.dgx.col(c);
        if (masked && tp.mask(c) == T(0)) {
          gx.setZero();
          if (with_params) {
            bt.dgh.col(c).setZero();
            bt.dh_prev.col(c) = dout.col(c);
          }
          continue;
        }
        // The same terms as one step of backward_recurrent(), with no running dL/dh.
        detail::gru_gate_grads_column<T>(h_, dout.col(c).data(), nullptr, bt.gates.col(c).data(),
                                         hprev.col(j).data(), tp.gh.col(c).data() + 2 * h_, gx.data(),
                                         with_params ? bt.dgh.col(c).data() : nullptr,
                                         with_params ? bt.dh_prev.col(c).data() : nullptr);
      }
    });
  }

  /// @brief Sizes the gradient buffers of a branch tape (dgh and dh_prev only with `with_params`).
  void branch_backward_begin(branch_tape& bt, bool with_params) const {
    bt.dgx.resize(3 * h_, bt.gx.cols());
    if (!with_params) return;
    bt.dgh.resize(3 * h_, bt.gx.cols());
    bt.dh_prev.resize(h_, bt.gx.cols());
  }

  /// @brief The branch's input gradient of columns [c0, c0 + nc): dx = W_ih^T dgx.
  void branch_backward_input(const T* p, const branch_tape& bt, Eigen::Ref<matrix<T>> dx, index c0,
                             index nc) const {
    detail::gemm_at<T>(dx.middleCols(c0, nc), w_ih(p), bt.dgx.middleCols(c0, nc), false);
  }

  /// @brief branch_backward_input() through a ReLU below: dx = W_ih^T dgx where `relu_out` (the branch's
  /// GRU input, in x N) is positive, else 0.
  void branch_backward_input_relu(const T* p, const branch_tape& bt,
                                  const Eigen::Ref<const matrix<T>>& relu_out, Eigen::Ref<matrix<T>> dx,
                                  index c0, index nc) const {
    detail::gemm_at_masked<T>(dx.middleCols(c0, nc), w_ih(p), bt.dgx.middleCols(c0, nc),
                              relu_out.middleCols(c0, nc));
  }

  /// @brief Adds the path through W_hh h_{t-1} to bt.dh_prev: dh_prev += W_hh^T dgh.
  void branch_dh_prev(const T* p, branch_tape& bt) const {
    detail::gemm_at<T>(bt.dh_prev, w_hh(p), bt.dgh, true);
  }

  /// @brief Accumulates the branch's own parameter gradients into g (x: the branch inputs, in x N).
  void branch_backward_params(T* g, const Eigen::Ref<const matrix<T>>& x, const tape& tp,
                              const Eigen::Ref<const matrix<T>>& states, const branch_tape& bt) const {
    const index n = bt.dgx.cols(), b = tp.batch;
    Eigen::Map<matrix<T>> gwih(g, 3 * h_, in_);
    Eigen::Map<matrix<T>> gwhh(g + 3 * h_ * in_, 3 * h_, h_);
    Eigen::Map<vector<T>> gbih(g + 3 * h_ * (in_ + h_), 3 * h_);
    Eigen::Map<vector<T>> gbhh(g + 3 * h_ * (in_ + h_) + 3 * h_, 3 * h_);
    detail::gemm_bt<T>(gwih, bt.dgx, x, true);
    gbih.noalias() += bt.dgx.rowwise().sum();
    if (n > b) detail::gemm_bt<T>(gwhh, bt.dgh.rightCols(n - b), states.leftCols(n - b), true);
    detail::gemm_bt<T>(gwhh, bt.dgh.leftCols(b), tp.h0, true);
    gbhh.noalias() += bt.dgh.rowwise().sum();
  }

  /// @brief One time step for acting: h (H x B) is replaced by the next state; x is in x B.
  void step(const T* p, const Eigen::Ref<const matrix<T>>& x, Eigen::Ref<matrix<T>> h,
            step_buffers& buf) const {
    // The forward's products (bias first, then accumulated onto it), so that a step sums as it does.
    buf.gx.colwise() = b_ih(p);
    detail::gemm<T>(buf.gx, w_ih(p), x, true);
    buf.gh.colwise() = b_hh(p);
    detail::gemm<T>(buf.gh, w_hh(p), h, true);
    cell(buf.gx, buf.gh, h, buf.gates, buf.h_new);
    h = buf.h_new;
  }

 private:
  // One kernel for step(), forward() and branch_cell(), so that they round identically.
  template <class Gx, class Gh, class Hp, class Gates, class Out>
  void cell(const Gx& gx, const Gh& gh, const Hp& hprev, Gates&& gates, Out&& out) const {
    for (index j = 0; j < out.cols(); ++j) {
      detail::gru_cell_column<T>(h_, gx.col(j).data(), gh.col(j).data(), hprev.col(j).data(),
                                 gates.col(j).data(), out.col(j).data());
    }
  }

  // Splits columns [c0, c0 + nc) at the end of the first step: there h_{t-1} is h0, later the
  // forward's output B columns to the left.
  template <class F>
  static void for_prev_ranges(const tape& tp, const Eigen::Ref<const matrix<T>>& states, index c0, index nc,
                              F&& f) {
    const index b = tp.batch;
    if (c0 < b) {
      const index m = std::min(nc, b - c0);
      f(c0, m, tp.h0.middleCols(c0, m));
      c0 += m;
      nc -= m;
    }
    if (nc > 0) f(c0, nc, states.middleCols(c0 - b, nc));
  }

  template <class M, class Hp, class Out>
  static void carry_masked(const M& m, const Hp& hprev, Out&& out) {
    for (index j = 0; j < m.size(); ++j) {
      if (m(j) == T(0)) out.col(j) = hprev.col(j);
    }
  }

  void check_shapes(const Eigen::Ref<const matrix<T>>& x, index batch, const row_mask<T>* mask,
                    const matrix<T>* h0, index out_rows, index out_cols) const {
    constexpr const char* where = "lans::nn::gru::forward";
    detail::check_sequence_batch<T>(where, x, in_, h_, batch, mask, h0);
    require_dims(where, "out", out_rows, out_cols, h_, x.cols(), "hidden x x.cols()");
  }

  index in_ = 0;
  index h_ = 0;
};

}  // namespace lans::nn
