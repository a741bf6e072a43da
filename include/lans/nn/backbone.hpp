/// @file backbone.hpp
/// @brief The paper's recurrent network (App. B): two embeddings, a GRU, and an MLP on [GRU; embedding].
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/nn/dense.hpp"
#include "lans/nn/grad_mode.hpp"
#include "lans/nn/gru.hpp"
#include "lans/nn/network_concepts.hpp"
#include "lans/nn/parallel.hpp"
#include "lans/nn/relu.hpp"
#include "lans/nn/sequential.hpp"

namespace lans::nn {

/// @brief Default sizes from App. B: embedding 32, GRU 128 (one layer), MLP 256, 256 with ReLU.
///
/// Override by inheritance: `struct small : lans::nn::backbone_spec { static constexpr int gru_hidden = 64;
/// };`
struct backbone_spec {
  static constexpr int embed = 32;        ///< width of both input embeddings
  static constexpr int gru_hidden = 128;  ///< GRU units
  static constexpr int mlp_hidden = 256;  ///< width of each hidden MLP layer
  static constexpr int mlp_layers = 2;    ///< hidden MLP layers (each Linear + ReLU)
};

/// @brief x -> ReLU(Linear(x)) -> GRU -> g;  x -> ReLU(Linear'(x)) -> e;  [g; e] -> MLP -> y (Sec. 3.2, App.
/// B).
///
/// Flat parameter layout: [embedding 1 | GRU | embedding 2 | MLP layers]. Inputs are sequence
/// batches in the time-major layout of types.hpp. forward() records a tape inside the object, so
/// backward() must follow the forward() whose gradient it computes; acting uses a separate
/// step_state and never touches the tape.
template <NnScalar T, BackboneSpec Spec = backbone_spec>
class backbone {
  static_assert(Spec::embed > 0, "lans::nn::backbone: Spec::embed must be positive");
  static_assert(Spec::gru_hidden > 0, "lans::nn::backbone: Spec::gru_hidden must be positive");
  static_assert(Spec::mlp_hidden > 0, "lans::nn::backbone: Spec::mlp_hidden must be positive");
  static_assert(Spec::mlp_layers >= 0, "lans::nn::backbone: Spec::mlp_layers must be non-negative");

 public:
  using scalar = T;
  using spec = Spec;
  using mlp_type = mlp_t<T, Spec::mlp_layers>;
  static constexpr index embed = Spec::embed;          ///< embedding width
  static constexpr index hidden = Spec::gru_hidden;    ///< GRU units
  static constexpr index concat_dim = hidden + embed;  ///< rows of [g; e]

  /// @brief Buffers and hidden state of the single-step (acting) form for a fixed batch.
  struct step_state {
    matrix<T> h;  ///< GRU state, hidden x batch; zero after construction and reset()
    matrix<T> e1, c;
    typename gru<T>::step_buffers gbuf;
    typename mlp_type::workspace mlp_ws;
    /// @brief Zeroes the hidden state (start of an episode).
    void reset() { h.setZero(); }
  };

  /// @brief A network from `in` input to `out` output features, initialised from `seed` (see init()).
  backbone(index in, index out, std::uint64_t seed = 0)
      : emb1_(in, embed),
        gru_(embed, hidden),
        emb2_(in, embed),
        mlp_(make_mlp<T, Spec::mlp_layers>(concat_dim, Spec::mlp_hidden, out)) {
    off_gru_ = emb1_.param_count();
    off_emb2_ = off_gru_ + gru_.param_count();
    off_mlp_ = off_emb2_ + emb2_.param_count();
    params_.resize(off_mlp_ + mlp_.param_count());
    grads_.setZero(params_.size());
    init(seed);
  }

  /// @brief Input features.
  [[nodiscard]] index in_dim() const noexcept { return emb1_.in_dim(); }
  /// @brief Output features.
  [[nodiscard]] index out_dim() const noexcept { return mlp_.out_dim(); }
  /// @brief Total parameters.
  [[nodiscard]] index param_count() const noexcept { return params_.size(); }
  /// @brief Flat parameters.
  [[nodiscard]] vector<T>& params() noexcept { return params_; }
  /// @brief Flat parameters.
  [[nodiscard]] const vector<T>& params() const noexcept { return params_; }
  /// @brief Flat gradients (same layout); backward() accumulates into them.
  [[nodiscard]] vector<T>& grads() noexcept { return grads_; }
  /// @brief Flat gradients (same layout).
  [[nodiscard]] const vector<T>& grads() const noexcept { return grads_; }
  /// @brief Sets the gradients to zero.
  void zero_grad() { grads_.setZero(); }
  /// @brief {in, out, embed, gru_hidden, mlp_hidden, mlp_layers, param_count}: what save/load compare.
  [[nodiscard]] std::vector<std::int64_t> shape() const {
    return {in_dim(), out_dim(), embed, hidden, Spec::mlp_hidden, Spec::mlp_layers, param_count()};
  }

  /// @brief Offsets of the parts in the flat layout: 0 embedding 1, 1 GRU, 2 embedding 2, 3 MLP.
  [[nodiscard]] index offset(int part) const noexcept {
    const index o[4] = {0, off_gru_, off_emb2_, off_mlp_};
    return o[part];
  }
  /// @brief The first embedding.
  [[nodiscard]] const dense<T>& embedding1() const noexcept { return emb1_; }
  /// @brief The GRU.
  [[nodiscard]] const gru<T>& recurrent() const noexcept { return gru_; }
  /// @brief The second embedding.
  [[nodiscard]] const dense<T>& embedding2() const noexcept { return emb2_; }
  /// @brief The MLP head.
  [[nodiscard]] const mlp_type& head() const noexcept { return mlp_; }

  /// @brief Re-initialises all parameters from `seed`: each layer by PyTorch's default scheme
  /// (uniform in +-1/sqrt(fan_in), GRU +-1/sqrt(H)), drawn from lans::rng(seed) in layout order.
  void init(std::uint64_t seed) {
    lans::rng g(seed);
    T* p = params_.data();
    emb1_.init(p, g);
    gru_.init(p + off_gru_, g);
    emb2_.init(p + off_emb2_, g);
    mlp_.init(p + off_mlp_, g);
  }

  /// @brief Forward over a sequence batch; keeps the tape for backward().
  ///
  /// An even batch is processed as two independent halves of B/2 sequences (on the two cores under
  /// OpenMP, else one after the other), so the GRU's serial recurrence uses both cores too. The split
  /// depends only on B, never on the thread count, so results do not depend on the number of threads.
  /// @param x inputs, in x L*B, time-major (column t*B + b)
  /// @param batch B
  /// @param mask null (all steps valid) or 1 x L*B mask; padded steps carry the GRU state
  /// @param h0 null (zero state) or hidden x B initial state
  /// @return the outputs, out x L*B (valid until the next forward())
  const matrix<T>& forward(const Eigen::Ref<const matrix<T>>& x, index batch,
                           const row_mask<T>* mask = nullptr, const matrix<T>* h0 = nullptr) {
    if (x.rows() != in_dim()) {
      throw_invalid("lans::nn::backbone::forward", "x.rows()", x.rows(),
                    "must equal in_dim " + std::to_string(in_dim()));
    }
    if (batch <= 0) throw_invalid("lans::nn::backbone::forward", "batch", batch, "must be positive");
    if (x.cols() % batch != 0 || x.cols() == 0) {
      throw_invalid("lans::nn::backbone::forward", "x.cols()", x.cols(),
                    "must be a positive multiple of batch " + std::to_string(batch));
    }
    if (mask != nullptr && mask->size() != x.cols()) {
      throw_invalid("lans::nn::backbone::forward", "mask.size()", mask->size(),
                    "must equal x.cols() " + std::to_string(x.cols()));
    }
    if (h0 != nullptr && (h0->rows() != hidden || h0->cols() != batch)) {
      throw_invalid("lans::nn::backbone::forward", "h0.rows()", h0->rows(),
                    "and h0.cols() must be hidden x batch");
    }
    batch_ = batch;
    shards_ = batch % 2 == 0 ? 2 : 1;
    gru_out_valid_ = false;
    y_.resize(out_dim(), x.cols());
    if (shards_ == 1) {
      forward_shard(sh_[0], x, batch, mask, h0);
      y_ = sh_[0].ws.act[mlp_type::size - 1];
      return y_;
    }
    parallel_invoke([&] { forward_half(0, x, mask, h0); }, [&] { forward_half(1, x, mask, h0); });
    return y_;
  }

  /// @brief Backward of the last forward() given dy = dL/dy (out x L*B).
  ///
  /// With grad_mode::params (or both) parameter gradients are added to grads(); with input (or both)
  /// input_grad() holds dL/dx afterwards.
  void backward(const Eigen::Ref<const matrix<T>>& dy, grad_mode mode = grad_mode::params) {
    if (dy.rows() != out_dim() || dy.cols() != y_.cols()) {
      throw_invalid("lans::nn::backbone::backward", "dy.cols()", dy.cols(),
                    "must match the last forward's output");
    }
    const index n = y_.cols();
    if (wants_input(mode)) dx_.resize(in_dim(), n);
    dh0_.resize(hidden, batch_);
    if (shards_ == 1) {
      backward_shard(sh_[0], dy, mode, wants_params(mode) ? grads_.data() : nullptr);
      if (wants_input(mode)) dx_ = sh_[0].dx;
      dh0_ = sh_[0].gru_tape.dh;
      return;
    }
    // The second half accumulates into its own buffer (the halves may run concurrently), added after.
    if (wants_params(mode)) grads_half_.setZero(grads_.size());
    parallel_invoke([&] { backward_half(0, dy, mode, grads_.data()); },
                    [&] { backward_half(1, dy, mode, grads_half_.data()); });
    if (wants_params(mode)) grads_ += grads_half_;
  }

  /// @brief dL/dx of the last backward() that included grad_mode::input (in x L*B).
  [[nodiscard]] const matrix<T>& input_grad() const noexcept { return dx_; }
  /// @brief dL/dh0 of the last backward() (hidden x B).
  [[nodiscard]] const matrix<T>& h0_grad() const noexcept { return dh0_; }
  /// @brief The outputs of the last forward().
  [[nodiscard]] const matrix<T>& output() const noexcept { return y_; }
  /// @brief GRU outputs h_t of the last forward(), hidden x L*B; the last B columns are the final state.
  ///
  /// Assembled from the halves' tapes on the first call after a forward() (a diagnostic, not needed by
  /// backward()), hence not const.
  [[nodiscard]] const matrix<T>& gru_output() {
    if (!gru_out_valid_) {
      const index n = y_.cols();
      gru_out_.resize(hidden, n);
      if (shards_ == 1) {
        gru_out_ = sh_[0].c.topRows(hidden);
      } else {
        const index hb = batch_ / 2;
        for (index t = 0; t < n / batch_; ++t) {
          for (int s = 0; s < 2; ++s) {
            gru_out_.middleCols(t * batch_ + s * hb, hb) = sh_[s].c.topRows(hidden).middleCols(t * hb, hb);
          }
        }
      }
      gru_out_valid_ = true;
    }
    return gru_out_;
  }

  /// @brief A step_state for `batch` parallel streams, hidden state zero; allocate it once, before acting.
  [[nodiscard]] step_state make_step_state(index batch = 1) const {
    if (batch <= 0) throw_invalid("lans::nn::backbone::make_step_state", "batch", batch, "must be positive");
    step_state s;
    s.h.setZero(hidden, batch);
    s.e1.resize(embed, batch);
    s.c.resize(concat_dim, batch);
    s.gbuf.resize(hidden, batch);
    mlp_.reserve(s.mlp_ws, batch);
    return s;
  }

  /// @brief One time step for acting: advances s.h and returns the outputs (out x B, a reference into s).
  ///
  /// Performs no heap allocation when x is a plain matrix (or a contiguous block) of in x B.
  const matrix<T>& step(const Eigen::Ref<const matrix<T>>& x, step_state& s) const {
    const T* p = params_.data();
    emb1_.forward(p, x, s.e1);
    s.e1 = s.e1.cwiseMax(T(0));
    gru_.step(p + off_gru_, s.e1, s.h, s.gbuf);
    s.c.topRows(hidden) = s.h;
    emb2_.forward(p + off_emb2_, x, s.c.bottomRows(embed));
    s.c.bottomRows(embed) = s.c.bottomRows(embed).cwiseMax(T(0));
    return mlp_.forward(p + off_mlp_, s.c, s.mlp_ws);
  }

 private:
  // The tape of one forward over a batch of sequences (the whole batch or one half of it).
  struct shard {
    matrix<T> x, e1, c;
    typename gru<T>::tape gru_tape;
    typename mlp_type::workspace ws;
    row_mask<T> mask;
    matrix<T> h0;
    matrix<T> dy, dc, de1, de2, dx;
  };

  // Half s holds sequences [s*B/2, (s+1)*B/2): at every step t a block of B/2 adjacent columns.
  void forward_half(int s, const Eigen::Ref<const matrix<T>>& x, const row_mask<T>* mask,
                    const matrix<T>* h0) {
    shard& sh = sh_[s];
    const index hb = batch_ / 2, steps = x.cols() / batch_, c0 = s * hb;
    sh.x.resize(in_dim(), steps * hb);
    for (index t = 0; t < steps; ++t) sh.x.middleCols(t * hb, hb) = x.middleCols(t * batch_ + c0, hb);
    if (mask != nullptr) {
      sh.mask.resize(steps * hb);
      for (index t = 0; t < steps; ++t) sh.mask.segment(t * hb, hb) = mask->segment(t * batch_ + c0, hb);
    }
    if (h0 != nullptr) sh.h0 = h0->middleCols(c0, hb);
    forward_shard(sh, sh.x, hb, mask != nullptr ? &sh.mask : nullptr, h0 != nullptr ? &sh.h0 : nullptr);
    const matrix<T>& y = sh.ws.act[mlp_type::size - 1];
    for (index t = 0; t < steps; ++t) y_.middleCols(t * batch_ + c0, hb) = y.middleCols(t * hb, hb);
  }

  void backward_half(int s, const Eigen::Ref<const matrix<T>>& dy, grad_mode mode, T* g) {
    shard& sh = sh_[s];
    const index hb = batch_ / 2, steps = dy.cols() / batch_, c0 = s * hb;
    sh.dy.resize(out_dim(), steps * hb);
    for (index t = 0; t < steps; ++t) sh.dy.middleCols(t * hb, hb) = dy.middleCols(t * batch_ + c0, hb);
    backward_shard(sh, sh.dy, mode, wants_params(mode) ? g : nullptr);
    if (wants_input(mode)) {
      for (index t = 0; t < steps; ++t) dx_.middleCols(t * batch_ + c0, hb) = sh.dx.middleCols(t * hb, hb);
    }
    dh0_.middleCols(c0, hb) = sh.gru_tape.dh;
  }

  void forward_shard(shard& sh, const Eigen::Ref<const matrix<T>>& x, index batch, const row_mask<T>* mask,
                     const matrix<T>* h0) {
    const index n = x.cols();
    const T* p = params_.data();
    if (x.data() != sh.x.data()) sh.x = x;
    sh.e1.resize(embed, n);
    sh.c.resize(concat_dim, n);
    gru_.forward_begin(sh.e1, batch, mask, h0, sh.gru_tape, hidden, n);
    mlp_.reserve(sh.ws, n);
    // Everything except the GRU recurrence is column-wise; outside a parallel region (one shard) the
    // two halves of the columns run on the two cores.
    parallel_cols(n, [&](index c0, index nc) {
      auto e1 = sh.e1.middleCols(c0, nc);
      emb1_.forward(p, sh.x.middleCols(c0, nc), e1);
      e1 = e1.cwiseMax(T(0));
      gru_.project_input(p + off_gru_, sh.e1, sh.gru_tape, c0, nc);
      auto e2 = sh.c.bottomRows(embed).middleCols(c0, nc);
      emb2_.forward(p + off_emb2_, sh.x.middleCols(c0, nc), e2);
      e2 = e2.cwiseMax(T(0));
    });
    gru_.forward_recurrent(p + off_gru_, sh.gru_tape, sh.c.topRows(hidden));
    parallel_cols(n, [&](index c0, index nc) { mlp_.forward_cols(p + off_mlp_, sh.c, sh.ws, c0, nc); });
  }

  void backward_shard(shard& sh, const Eigen::Ref<const matrix<T>>& dy, grad_mode mode, T* g) {
    const T* p = params_.data();
    const index n = sh.x.cols();
    sh.dc.resize(concat_dim, n);
    sh.de1.resize(embed, n);
    sh.de2.resize(embed, n);
    parallel_cols(n, [&](index c0, index nc) {
      mlp_.backward_input_cols(p + off_mlp_, sh.c, dy, sh.ws, sh.dc, c0, nc);
    });
    sh.de2 = (sh.c.bottomRows(embed).array() > T(0)).select(sh.dc.bottomRows(embed), T(0));
    const T* pg = p + off_gru_;
    const auto gru_out = sh.c.topRows(hidden);
    // The MLP's dW products do not feed the layers below, so they overlap the GRU's serial BPTT;
    // then the GRU's recurrent dW overlaps the rest (with OpenMP on two cores, else in turn).
    if (g != nullptr) {
      parallel_invoke([&] { mlp_.backward_params(g + off_mlp_, sh.c, dy, sh.ws); },
                      [&] { gru_.backward_recurrent(pg, gru_out, sh.dc.topRows(hidden), sh.gru_tape); });
    } else {
      gru_.backward_recurrent(pg, gru_out, sh.dc.topRows(hidden), sh.gru_tape);
    }
    auto rest = [&] {
      gru_.backward_input(pg, sh.gru_tape, sh.de1);
      sh.de1 = (sh.e1.array() > T(0)).select(sh.de1, T(0));
      if (g != nullptr) {
        gru_.backward_params_ih(g + off_gru_, sh.e1, sh.gru_tape);
        emb1_.backward_params(g, sh.x, sh.de1);
        emb2_.backward_params(g + off_emb2_, sh.x, sh.de2);
      }
      if (wants_input(mode)) {
        sh.dx.resize(in_dim(), n);
        emb1_.backward_input(p, sh.de1, sh.dx);
        emb2_.backward_input_add(p + off_emb2_, sh.de2, sh.dx);
      }
    };
    if (g != nullptr) {
      parallel_invoke([&] { gru_.backward_params_hh(g + off_gru_, gru_out, sh.gru_tape); }, rest);
    } else {
      rest();
    }
  }

  dense<T> emb1_;
  gru<T> gru_;
  dense<T> emb2_;
  mlp_type mlp_;
  index off_gru_ = 0, off_emb2_ = 0, off_mlp_ = 0;
  vector<T> params_, grads_, grads_half_;
  // Tape of the last forward(): one shard per half of the batch (only the first with an odd batch).
  std::array<shard, 2> sh_;
  index batch_ = 0;
  int shards_ = 1;
  matrix<T> y_, dx_, dh0_;
  matrix<T> gru_out_;
  bool gru_out_valid_ = false;
};

}  // namespace lans::nn
