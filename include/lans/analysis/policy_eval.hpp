/// @file policy_eval.hpp
/// @brief The recorded (network input, hidden state) pairs the diagnostics need, and the actor seen as a
/// function of its current input with the recurrent state held fixed.
///
/// A recurrent policy's output at step t depends on the whole history through the GRU state h_{t−1}.
/// The diagnostics of Sec. 3.3 and 5.3 differentiate with respect to the current observation o_t only,
/// so each evaluation restarts from the recorded h_{t−1}: π_h(o) = policy output of one step from h.
///
/// Recording while acting (the state must be captured *before* the step that consumes the input):
///
///     auto s = pi.make_step_state();
///     std::vector<lans::analysis::policy_sample<float>> rec;
///     ...
///     rec.push_back(lans::analysis::capture(x, s));     // x: the network input column o_t
///     const auto& a = pi.act_deterministic(x, s);       // advances s to h_t
#pragma once

#include <algorithm>
#include <concepts>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/nn/types.hpp"

namespace lans::analysis {

using nn::index;

/// @brief One recorded acting step: the network input o_t and the GRU state h_{t−1} held when consuming it.
template <class T>
struct policy_sample {
  nn::vector<T> input;   ///< o_t (the layout of lans::input_encoding: values, δ·scale, actions)
  nn::vector<T> hidden;  ///< h_{t−1}, one column of the actor's step_state::hidden()
};

/// @brief Builds a policy_sample from input column `x` and column `b` of the acting state `s`, before the
/// step.
/// @param x the network input o_t of stream b (obs_dim entries)
/// @param s the acting state, not yet advanced by x
/// @param b the stream (column of s.hidden()) that x belongs to
template <class Derived, class State>
[[nodiscard]] policy_sample<typename Derived::Scalar> capture(const Eigen::MatrixBase<Derived>& x,
                                                              const State& s, index b = 0) {
  using T = typename Derived::Scalar;
  if (x.cols() != 1) throw_invalid("lans::analysis::capture", "x.cols()", x.cols(), "must be 1");
  if (b < 0 || b >= s.hidden().cols()) {
    throw_invalid(
        "lans::analysis::capture", "b", b,
        "must index a column of the state's hidden() (" + std::to_string(s.hidden().cols()) + " columns)");
  }
  return policy_sample<T>{nn::vector<T>(x), nn::vector<T>(s.hidden().col(b).template cast<T>())};
}

/// @brief Which output of the actor the diagnostics differentiate (the paper says "policy output").
enum class policy_output {
  action,      ///< tanh(μ), the deterministic action used at evaluation (default)
  mean,        ///< μ, the Gaussian mean before the tanh squash
  parameters,  ///< [μ; clamped log σ], the distribution parameters ρ = θ(o) of Sec. 3.3
};

/// @brief An actor with the acting interface of lans::nn::actor (step_state with a GRU state net.h).
template <class A>
concept RecurrentActor = requires(const A& a, typename A::step_state& s,
                                  const nn::matrix<typename A::scalar>& x) {
  { a.obs_dim() } -> std::convertible_to<index>;
  { a.act_dim() } -> std::convertible_to<index>;
  { a.make_step_state(index{1}) } -> std::same_as<typename A::step_state>;
  { a.act_deterministic(x, s) } -> std::convertible_to<const nn::matrix<typename A::scalar>&>;
  { a.net().step(x, s.net) } -> std::convertible_to<const nn::matrix<typename A::scalar>&>;
  { s.net.h } -> std::convertible_to<nn::matrix<typename A::scalar>>;
  { a.log_std_min() } -> std::convertible_to<typename A::scalar>;
  { a.log_std_max() } -> std::convertible_to<typename A::scalar>;
};

/// @brief π_h: the actor as a batched function of its current input, every column restarted from hidden h.
///
/// Calling it with an in_dim x n matrix returns the out_dim x n policy outputs, each computed by one step
/// from a fresh copy of h, so the recorded state is never advanced. Evaluation is in the actor's scalar.
template <RecurrentActor Actor>
class actor_function {
 public:
  using scalar = typename Actor::scalar;  ///< the actor's scalar

  /// @brief Wraps `pi` (kept by reference) with a zero hidden state.
  /// @param pi the actor; must outlive this object
  /// @param output which output to return (see policy_output)
  explicit actor_function(const Actor& pi, policy_output output = policy_output::action)
      : pi_(&pi), out_(output), s_(pi.make_step_state(1)) {
    h_.setZero(s_.net.h.rows());
  }

  /// @brief Sets the recurrent state every evaluation starts from (size hidden_dim()).
  /// @param h the state h_{t−1}
  void set_hidden(const Eigen::Ref<const nn::vector<scalar>>& h) {
    if (h.size() != h_.size()) {
      throw_invalid("lans::analysis::actor_function::set_hidden", "h.size()", h.size(),
                    "must equal the actor's hidden size " + std::to_string(h_.size()));
    }
    h_ = h;
  }

  /// @brief Input features (the actor's obs_dim).
  [[nodiscard]] index in_dim() const { return pi_->obs_dim(); }
  /// @brief Output rows: act_dim, or 2 act_dim for policy_output::parameters.
  [[nodiscard]] index out_dim() const {
    return out_ == policy_output::parameters ? 2 * pi_->act_dim() : pi_->act_dim();
  }
  /// @brief GRU state size.
  [[nodiscard]] index hidden_dim() const { return h_.size(); }

  /// @brief Policy outputs (out_dim x n) for the inputs `x` (in_dim x n), each from the fixed state.
  /// @param x inputs, one per column
  const nn::matrix<scalar>& operator()(const Eigen::Ref<const nn::matrix<scalar>>& x) {
    if (x.rows() != in_dim()) {
      throw_invalid("lans::analysis::actor_function", "x.rows()", x.rows(),
                    "must equal the actor's obs_dim " + std::to_string(in_dim()));
    }
    const index n = x.cols();
    if (s_.net.h.cols() != n) s_ = pi_->make_step_state(n);
    // The step overwrites the state; restoring it for every call keeps each evaluation one step from h.
    s_.net.h.colwise() = h_;
    if (out_ == policy_output::action) return pi_->act_deterministic(x, s_);
    const nn::matrix<scalar>& y = pi_->net().step(x, s_.net);
    const index m = pi_->act_dim();
    if (out_ == policy_output::mean) {
      y_ = y.topRows(m);
    } else {
      y_.resize(2 * m, n);
      y_.topRows(m) = y.topRows(m);
      y_.bottomRows(m) = y.bottomRows(m).cwiseMax(pi_->log_std_min()).cwiseMin(pi_->log_std_max());
    }
    return y_;
  }

 private:
  const Actor* pi_;
  policy_output out_;
  typename Actor::step_state s_;
  nn::vector<scalar> h_;
  nn::matrix<scalar> y_;
};

/// @brief Turns a per-point function `f(const nn::vector<T>&) -> nn::vector<T>` into a batched one.
/// @param f the function of one input column
template <class T, class F>
[[nodiscard]] auto columnwise(F f) {
  return [f = std::move(f)](const Eigen::Ref<const nn::matrix<T>>& x) {
    nn::matrix<T> y;
    for (index j = 0; j < x.cols(); ++j) {
      const nn::vector<T> yj = f(nn::vector<T>(x.col(j)));
      if (j == 0) y.resize(yj.size(), x.cols());
      y.col(j) = yj;
    }
    return y;
  };
}

namespace detail {

// Evaluates a batched function on the columns of x in chunks of at most max_batch columns, so the
// network's activations for a large stencil stay bounded in memory.
template <class T, class F>
nn::matrix<T> evaluate_columns(F& f, const nn::matrix<T>& x, index max_batch, const char* where) {
  nn::matrix<T> y;
  for (index c = 0; c < x.cols(); c += max_batch) {
    const index n = std::min(max_batch, x.cols() - c);
    const Eigen::Ref<const nn::matrix<T>> xc = x.middleCols(c, n);
    const nn::matrix<T>& yc = f(xc);
    if (yc.cols() != n) throw_invalid(where, "f(x).cols()", yc.cols(), "must equal x.cols()");
    if (c == 0) {
      y.resize(yc.rows(), x.cols());
    } else if (yc.rows() != y.rows()) {
      throw_invalid(where, "f(x).rows()", yc.rows(), "must be the same for every call");
    }
    y.middleCols(c, n) = yc;
  }
  return y;
}

inline void check_max_batch(const char* where, index max_batch) {
  if (max_batch <= 0) throw_invalid(where, "max_batch", max_batch, "must be positive");
}

// Validates a recorded sample against the actor it is evaluated with.
template <class T>
void check_sample(const char* where, const policy_sample<T>& s, std::size_t k, index in_dim,
                  index hidden_dim) {
  if (s.input.size() != in_dim) {
    throw_invalid(where, "samples[" + std::to_string(k) + "].input.size()", s.input.size(),
                  "must equal the actor's obs_dim " + std::to_string(in_dim));
  }
  if (s.hidden.size() != hidden_dim) {
    throw_invalid(where, "samples[" + std::to_string(k) + "].hidden.size()", s.hidden.size(),
                  "must equal the actor's hidden size " + std::to_string(hidden_dim));
  }
}

}  // namespace detail
}  // namespace lans::analysis
