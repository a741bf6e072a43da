/// @file backbone.hpp
/// @brief The paper's recurrent network (App. B): two embeddings, a GRU, and an MLP on [GRU; embedding].
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/nn/dense.hpp"
#include "lans/nn/detail/batch_halves.hpp"
#include "lans/nn/detail/sequence_checks.hpp"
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
/// The networks of docs/paper-readings.md §10 (actor and each critic, no weights shared).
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
    check_sequence("lans::nn::backbone::forward", x, batch, mask, h0);
    halves_.plan(batch);
    gru_out_valid_ = false;
    y_.resize(out_dim(), x.cols());
    halves_.run([&](int s) {
      shard& sh = sh_[s];
      halves_.split(s, x, sh.x);
      forward_shard(sh, halves_.shard_batch(), halves_.part(s, mask, sh.mask), halves_.part(s, h0, sh.h0));
      halves_.merge(s, sh.ws.act[mlp_type::size - 1], y_);
    });
    return y_;
  }

  /// @brief Backward of the last forward() given dy = dL/dy (out x L*B).
  ///
  /// With grad_mode::params (or both) parameter gradients are added to grads(); with input (or both)
  /// input_grad() holds dL/dx afterwards.
  void backward(const Eigen::Ref<const matrix<T>>& dy, grad_mode mode = grad_mode::params) {
    require_shape("lans::nn::backbone::backward", "dy", dy, out_dim(), y_.cols(),
                  "the last forward's output");
    if (wants_input(mode)) dx_.resize(in_dim(), y_.cols());
    dh0_.resize(hidden, halves_.batch());
    halves_.run_accumulating(grads_, grads_half_, wants_params(mode), [&](int s, T* g) {
      shard& sh = sh_[s];
      backward_shard(sh, halves_.part(s, dy, sh.dy), mode, g);
      if (wants_input(mode)) halves_.merge(s, sh.dx, dx_);
      halves_.merge(s, sh.gru_tape.dh, dh0_);
    });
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
      gru_out_.resize(hidden, y_.cols());
      halves_.gather(gru_out_, [&](int s) { return sh_[s].c.topRows(hidden); });
      gru_out_valid_ = true;
    }
    return gru_out_;
  }

  /// @brief The memory pass: embedding 1 and the GRU over the inputs actually lived, states kept for
  /// branches.
  ///
  /// The paper's critic is phi(o_t, a_t, h_t) = (Q(o_t, a_t, h_t), h_{t+1}) (Sec. 3.2): the state summarises
  /// the replayed history (docs/paper-readings.md §17). This pass builds those states (no embedding 2, no
  /// MLP) and keeps W_hh h_{t-1} + b_hh of every step, so that forward_branch() can evaluate other inputs at
  /// each step from them. Independent of the tape of forward(); the same batch halves and shapes checks as
  /// forward().
  /// @param x replayed inputs, in x L*B, time-major
  /// @param batch B
  /// @param mask null (all steps valid) or 1 x L*B mask; padded steps carry the GRU state
  /// @param h0 null (zero state) or hidden x B initial state
  void forward_memory(const Eigen::Ref<const matrix<T>>& x, index batch, const row_mask<T>* mask = nullptr,
                      const matrix<T>* h0 = nullptr) {
    check_sequence("lans::nn::backbone::forward_memory", x, batch, mask, h0);
    mem_halves_.plan(batch);
    mem_cols_ = x.cols();
    mem_states_valid_ = false;
    branch_ready_ = false;
    mem_halves_.run([&](int s) {
      mem_shard& ms = mem_[s];
      mem_halves_.split(s, x, ms.x);
      memory_shard(ms, mem_halves_.shard_batch(), mem_halves_.part(s, mask, ms.mask),
                   mem_halves_.part(s, h0, ms.h0));
    });
  }

  /// @brief GRU states h_t of the last forward_memory(), hidden x L*B (assembled on demand, hence not const).
  [[nodiscard]] const matrix<T>& memory_states() {
    if (mem_halves_.batch() == 0) {
      throw_invalid("lans::nn::backbone::memory_states", "forward_memory calls", 0, "must be at least one");
    }
    if (!mem_states_valid_) {
      mem_states_.resize(hidden, mem_cols_);
      mem_halves_.gather(mem_states_, [&](int s) -> const matrix<T>& { return mem_[s].h; });
      mem_states_valid_ = true;
    }
    return mem_states_;
  }

  /// @brief The branch: y'_c for every column c = t*B + b from input x'_c and the memory state h_{t-1}.
  ///
  /// One GRU cell step from the stored state before step t (h0 at t = 0), reusing the memory pass's
  /// W_hh h_{t-1} + b_hh, then embedding 2 and the MLP, for all L*B columns at once (no recurrence). The
  /// memory states are not changed, so x'_c affects y'_c only. With x' equal to the replayed inputs the
  /// outputs are those of forward() (the same kernels on the same column ranges).
  /// @param x branch inputs, in x L*B (the columns of the last forward_memory())
  /// @return the outputs, out x L*B (valid until the next forward_branch())
  const matrix<T>& forward_branch(const Eigen::Ref<const matrix<T>>& x) {
    constexpr const char* where = "lans::nn::backbone::forward_branch";
    if (mem_halves_.batch() == 0) throw_invalid(where, "forward_memory calls", 0, "must be at least one");
    if (x.rows() != in_dim()) {
      throw_invalid(where, "x.rows()", x.rows(), "must equal in_dim " + std::to_string(in_dim()));
    }
    if (x.cols() != mem_cols_) {
      throw_invalid(where, "x.cols()", x.cols(),
                    "must equal the memory pass's columns " + std::to_string(mem_cols_));
    }
    yb_.resize(out_dim(), x.cols());
    mem_halves_.run([&](int s) {
      mem_shard& ms = mem_[s];
      mem_halves_.split(s, x, ms.xb);
      branch_shard(ms);
      mem_halves_.merge(s, ms.ws.act[mlp_type::size - 1], yb_);
    });
    branch_ready_ = true;
    return yb_;
  }

  /// @brief Backward of the last forward_branch() given dy = dL/dy' (out x L*B).
  ///
  /// With grad_mode::input (or both) branch_input_grad() holds dL/dx' afterwards: the gradient of each
  /// column's own output only, since x' enters nothing else. With params (or both) the full parameter
  /// gradient of the branch outputs is added to grads(): the branch step, and BPTT through the memory
  /// pass for the dependence of h_{t-1} on the parameters.
  void backward_branch(const Eigen::Ref<const matrix<T>>& dy, grad_mode mode = grad_mode::input) {
    if (!branch_ready_) {
      throw_invalid("lans::nn::backbone::backward_branch",
                    "forward_branch calls since the last forward_memory", 0, "must be at least one");
    }
    require_shape("lans::nn::backbone::backward_branch", "dy", dy, out_dim(), yb_.cols(),
                  "the output of the last forward_branch()");
    if (wants_input(mode)) dxb_.resize(in_dim(), dy.cols());
    mem_halves_.run_accumulating(grads_, grads_half_, wants_params(mode), [&](int s, T* g) {
      mem_shard& ms = mem_[s];
      branch_backward_shard(ms, mem_halves_.part(s, dy, ms.dy), mode, g);
      if (wants_input(mode)) mem_halves_.merge(s, ms.dx, dxb_);
    });
  }

  /// @brief dL/dx' of the last backward_branch() that included grad_mode::input (in x L*B).
  [[nodiscard]] const matrix<T>& branch_input_grad() const noexcept { return dxb_; }
  /// @brief The outputs of the last forward_branch().
  [[nodiscard]] const matrix<T>& branch_output() const noexcept { return yb_; }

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
    emb1_.forward_relu(p, x, s.e1);
    gru_.step(p + off_gru_, s.e1, s.h, s.gbuf);
    s.c.topRows(hidden) = s.h;
    emb2_.forward_relu(p + off_emb2_, x, s.c.bottomRows(embed));
    return mlp_.forward(p + off_mlp_, s.c, s.mlp_ws);
  }

 private:
  // Below is what one shard computes; detail::batch_halves decides the shards (by B alone, so the
  // numbers do not depend on the thread count), runs them and merges their results.
  // The tape of one forward over a batch of sequences (the whole batch or one half of it).
  struct shard {
    matrix<T> x, e1, c;
    typename gru<T>::tape gru_tape;
    typename mlp_type::workspace ws;
    row_mask<T> mask;
    matrix<T> h0;
    matrix<T> dy, dc, de1, de2, dx;
  };

  // One shard's forward over its inputs sh.x: `batch` sequences.
  void forward_shard(shard& sh, index batch, const row_mask<T>* mask, const matrix<T>* h0) {
    const index n = sh.x.cols();
    const T* p = params_.data();
    sh.e1.resize(embed, n);
    sh.c.resize(concat_dim, n);
    gru_.forward_begin(sh.e1, batch, mask, h0, sh.gru_tape, hidden, n);
    mlp_.reserve(sh.ws, n);
    // Everything except the GRU recurrence is column-wise; outside a parallel region (one shard) the
    // two halves of the columns run on the two cores.
    parallel_cols(n, [&](index c0, index nc) {
      auto e1 = sh.e1.middleCols(c0, nc);
      emb1_.forward_relu(p, sh.x.middleCols(c0, nc), e1);
      gru_.project_input(p + off_gru_, sh.e1, sh.gru_tape, c0, nc);
      auto e2 = sh.c.bottomRows(embed).middleCols(c0, nc);
      emb2_.forward_relu(p + off_emb2_, sh.x.middleCols(c0, nc), e2);
    });
    gru_.forward_recurrent(p + off_gru_, sh.gru_tape, sh.c.topRows(hidden));
    parallel_cols(n, [&](index c0, index nc) { mlp_.forward_cols(p + off_mlp_, sh.c, sh.ws, c0, nc); });
  }

  void backward_shard(shard& sh, const Eigen::Ref<const matrix<T>>& dy, grad_mode mode, T* g) {
    // The parameters stay as they are until the pass ends, so each weight is transposed once on this
    // thread, not once for each column half that reads it.
    const detail::transpose_reuse<T> reuse;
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
      gru_.backward_input_relu(pg, sh.gru_tape, sh.e1, sh.de1);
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

  // The memory pass and the branch of one half of the batch (or the whole batch).
  struct mem_shard {
    matrix<T> x, e1, h;  // replayed inputs, their embedding 1, the GRU states h_t
    typename gru<T>::tape tape;
    row_mask<T> mask;
    matrix<T> h0;
    matrix<T> xb, e1b, c;  // branch inputs, their embedding 1, [h'; e2']
    typename gru<T>::branch_tape bt;
    typename mlp_type::workspace ws;
    matrix<T> dy, dc, de1, de2, dx, dh, de1m;
  };

  void check_sequence(const char* where, const Eigen::Ref<const matrix<T>>& x, index batch,
                      const row_mask<T>* mask, const matrix<T>* h0) const {
    detail::check_sequence_batch<T>(where, x, in_dim(), hidden, batch, mask, h0);
  }

  // One shard's memory pass over its replayed inputs ms.x: `batch` sequences.
  void memory_shard(mem_shard& ms, index batch, const row_mask<T>* mask, const matrix<T>* h0) {
    const index n = ms.x.cols();
    const T* p = params_.data();
    ms.e1.resize(embed, n);
    ms.h.resize(hidden, n);
    ms.tape.keep_recurrent = true;
    gru_.forward_begin(ms.e1, batch, mask, h0, ms.tape, hidden, n);
    parallel_cols(n, [&](index c0, index nc) {
      auto e1 = ms.e1.middleCols(c0, nc);
      emb1_.forward_relu(p, ms.x.middleCols(c0, nc), e1);
      gru_.project_input(p + off_gru_, ms.e1, ms.tape, c0, nc);
    });
    gru_.forward_recurrent(p + off_gru_, ms.tape, ms.h);
  }

  void branch_shard(mem_shard& ms) {
    const index n = ms.xb.cols();
    const T* p = params_.data();
    const T* pg = p + off_gru_;
    ms.e1b.resize(embed, n);
    ms.c.resize(concat_dim, n);
    gru_.branch_begin(ms.tape, ms.bt);
    mlp_.reserve(ms.ws, n);
    // Every column is independent here: the cell step reads stored states and never writes them.
    parallel_cols(n, [&](index c0, index nc) {
      auto e1 = ms.e1b.middleCols(c0, nc);
      emb1_.forward_relu(p, ms.xb.middleCols(c0, nc), e1);
      gru_.branch_project(pg, ms.e1b, ms.bt, c0, nc);
      auto e2 = ms.c.bottomRows(embed).middleCols(c0, nc);
      emb2_.forward_relu(p + off_emb2_, ms.xb.middleCols(c0, nc), e2);
      gru_.branch_cell(ms.tape, ms.h, ms.bt, ms.c.topRows(hidden), c0, nc);
      mlp_.forward_cols(p + off_mlp_, ms.c, ms.ws, c0, nc);
    });
  }

  void branch_backward_shard(mem_shard& ms, const Eigen::Ref<const matrix<T>>& dy, grad_mode mode, T* g) {
    // As in backward_shard; W_ih is read again by the memory pass's input gradient below.
    const detail::transpose_reuse<T> reuse;
    const index n = ms.xb.cols(), b = ms.tape.batch;
    const T* p = params_.data();
    const T* pg = p + off_gru_;
    const bool params = g != nullptr, input = wants_input(mode);
    ms.dc.resize(concat_dim, n);
    ms.de1.resize(embed, n);
    ms.de2.resize(embed, n);
    if (input) ms.dx.resize(in_dim(), n);
    gru_.branch_backward_begin(ms.bt, params);
    parallel_cols(n, [&](index c0, index nc) {
      mlp_.backward_input_cols(p + off_mlp_, ms.c, dy, ms.ws, ms.dc, c0, nc);
      auto de2 = ms.de2.middleCols(c0, nc);
      de2 = (ms.c.bottomRows(embed).middleCols(c0, nc).array() > T(0))
                .select(ms.dc.bottomRows(embed).middleCols(c0, nc), T(0));
      gru_.branch_backward_gates(ms.tape, ms.h, ms.dc.topRows(hidden), ms.bt, params, c0, nc);
      gru_.branch_backward_input_relu(pg, ms.bt, ms.e1b, ms.de1, c0, nc);
      auto de1 = ms.de1.middleCols(c0, nc);
      if (input) {
        emb1_.backward_input(p, de1, ms.dx.middleCols(c0, nc));
        emb2_.backward_input_add(p + off_emb2_, de2, ms.dx.middleCols(c0, nc));
      }
    });
    if (!params) return;
    mlp_.backward_params(g + off_mlp_, ms.c, dy, ms.ws);
    emb1_.backward_params(g, ms.xb, ms.de1);
    emb2_.backward_params(g + off_emb2_, ms.xb, ms.de2);
    gru_.branch_backward_params(g + off_gru_, ms.e1b, ms.tape, ms.h, ms.bt);
    // h_{t-1} of column c is the memory pass's output B columns to the left (h0 at t = 0, a constant
    // here): its gradient enters BPTT through the memory pass there.
    gru_.branch_dh_prev(pg, ms.bt);
    ms.dh.resize(hidden, n);
    if (n > b) ms.dh.leftCols(n - b) = ms.bt.dh_prev.rightCols(n - b);
    ms.dh.rightCols(b).setZero();
    gru_.backward_recurrent(pg, ms.h, ms.dh, ms.tape);
    gru_.backward_params_ih(g + off_gru_, ms.e1, ms.tape);
    gru_.backward_params_hh(g + off_gru_, ms.h, ms.tape);
    ms.de1m.resize(embed, n);
    gru_.backward_input_relu(pg, ms.tape, ms.e1, ms.de1m);
    emb1_.backward_params(g, ms.x, ms.de1m);
  }

  dense<T> emb1_;
  gru<T> gru_;
  dense<T> emb2_;
  mlp_type mlp_;
  index off_gru_ = 0, off_emb2_ = 0, off_mlp_ = 0;
  // grads_half_: where the second shard of a backward pass adds its parameter gradients (the shards may
  // run concurrently); backward() and backward_branch() run in turn, so they share it.
  vector<T> params_, grads_, grads_half_;
  // Tape of the last forward(): one shard per half of the batch (only the first with an odd batch).
  detail::batch_halves<T> halves_;
  std::array<shard, detail::batch_halves<T>::max_count> sh_;
  matrix<T> y_, dx_, dh0_;
  matrix<T> gru_out_;
  bool gru_out_valid_ = false;
  // The last forward_memory() and forward_branch(), split by their own batch.
  detail::batch_halves<T> mem_halves_;
  std::array<mem_shard, detail::batch_halves<T>::max_count> mem_;
  index mem_cols_ = 0;
  bool mem_states_valid_ = false, branch_ready_ = false;
  matrix<T> mem_states_, yb_, dxb_;
};

}  // namespace lans::nn
