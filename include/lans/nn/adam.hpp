/// @file adam.hpp
/// @brief Adam with bias correction on flat parameter vectors, optional gradient clipping.
#pragma once

#include <cmath>
#include <cstdint>

#include "lans/core/error.hpp"
#include "lans/nn/grad_clip.hpp"
#include "lans/nn/network_concepts.hpp"
#include "lans/nn/parallel.hpp"

namespace lans::nn {

/// @brief Adam hyperparameters; the defaults are the paper's (lr 3e-4, App. B) and PyTorch's betas and eps.
struct adam_config {
  double lr = 3e-4;            ///< learning rate
  double beta1 = 0.9;          ///< first-moment decay
  double beta2 = 0.999;        ///< second-moment decay
  double eps = 1e-8;           ///< added to sqrt(v-hat)
  double max_grad_norm = 0.0;  ///< clip the gradient to this global L2 norm before the step; 0 = off
};

/// @brief Adam (Kingma & Ba) with bias correction, the update of torch.optim.Adam:
/// p -= lr * m_hat / (sqrt(v_hat) + eps), m_hat = m / (1 - beta1^t), v_hat = v / (1 - beta2^t).
template <NnScalar T>
class adam {
 public:
  using scalar = T;

  /// @brief An optimiser for n parameters, moments zero.
  explicit adam(index n, adam_config cfg = {}) : cfg_(cfg) {
    if (n <= 0) throw_invalid("lans::nn::adam", "n", n, "must be positive");
    require_positive("lans::nn::adam", "lr", cfg.lr);
    require_in_closed("lans::nn::adam", "beta1", cfg.beta1, 0.0, 0.999999);
    require_in_closed("lans::nn::adam", "beta2", cfg.beta2, 0.0, 0.999999999);
    require_positive("lans::nn::adam", "eps", cfg.eps);
    if (cfg.max_grad_norm < 0)
      throw_invalid("lans::nn::adam", "max_grad_norm", cfg.max_grad_norm, "must be >= 0");
    m_.setZero(n);
    v_.setZero(n);
  }

  /// @brief An optimiser sized for a network's parameters.
  template <Network N>
  requires std::same_as<typename N::scalar, T>
  explicit adam(const N& net, adam_config cfg = {}) : adam(net.param_count(), cfg) {}

  /// @brief One update of params from grads (clipped first when max_grad_norm > 0; grads is then modified).
  void step(Eigen::Ref<vector<T>> params, Eigen::Ref<vector<T>> grads) {
    if (params.size() != m_.size()) {
      throw_invalid("lans::nn::adam::step", "params.size()", params.size(),
                    "must equal the optimiser size " + std::to_string(m_.size()));
    }
    if (grads.size() != m_.size()) {
      throw_invalid("lans::nn::adam::step", "grads.size()", grads.size(),
                    "must equal the optimiser size " + std::to_string(m_.size()));
    }
    if (cfg_.max_grad_norm > 0) clip_grad_norm<T>(grads, static_cast<T>(cfg_.max_grad_norm));
    ++t_;
    const T b1 = static_cast<T>(cfg_.beta1), b2 = static_cast<T>(cfg_.beta2);
    const double bc1 = 1.0 - std::pow(cfg_.beta1, static_cast<double>(t_));
    const double bc2 = 1.0 - std::pow(cfg_.beta2, static_cast<double>(t_));
    // PyTorch's arrangement: step = lr / bc1, denominator sqrt(v) / sqrt(bc2) + eps.
    const T step_size = static_cast<T>(cfg_.lr / bc1);
    const T inv_sqrt_bc2 = static_cast<T>(1.0 / std::sqrt(bc2));
    const T eps = static_cast<T>(cfg_.eps);
    // Entry by entry, so two halves on two cores give the same bits as one pass (the split keeps packets
    // whole); inside a parallel region (the twin critics' steps) the halves run in turn.
    parallel_cols(m_.size(), [&](index i, index n) {
      auto m = m_.segment(i, n).array();
      auto v = v_.segment(i, n).array();
      const auto g = grads.segment(i, n).array();
      m = b1 * m + (T(1) - b1) * g;
      v = b2 * v + (T(1) - b2) * g.square();
      params.segment(i, n).array() -= step_size * m / (v.sqrt() * inv_sqrt_bc2 + eps);
    });
  }

  /// @brief One update of a network from its own gradients.
  template <Network N>
  requires std::same_as<typename N::scalar, T>
  void step(N& net) { step(net.params(), net.grads()); }

  /// @brief First moments.
  [[nodiscard]] vector<T>& m() noexcept { return m_; }
  /// @brief First moments.
  [[nodiscard]] const vector<T>& m() const noexcept { return m_; }
  /// @brief Second moments.
  [[nodiscard]] vector<T>& v() noexcept { return v_; }
  /// @brief Second moments.
  [[nodiscard]] const vector<T>& v() const noexcept { return v_; }
  /// @brief Number of steps taken (bias-correction exponent).
  [[nodiscard]] std::uint64_t steps() const noexcept { return t_; }
  /// @brief Sets the step counter (used by load()).
  void set_steps(std::uint64_t t) noexcept { t_ = t; }
  /// @brief Number of parameters.
  [[nodiscard]] index size() const noexcept { return m_.size(); }
  /// @brief The hyperparameters.
  [[nodiscard]] const adam_config& config() const noexcept { return cfg_; }
  /// @brief Changes the learning rate (schedules).
  void set_lr(double lr) {
    require_positive("lans::nn::adam::set_lr", "lr", lr);
    cfg_.lr = lr;
  }

 private:
  adam_config cfg_;
  vector<T> m_, v_;
  std::uint64_t t_ = 0;
};

}  // namespace lans::nn
