/// @file any_process.hpp
/// @brief A type-erased renewal process, for choosing channel processes at run time.
#pragma once

#include <memory>
#include <string>
#include <type_traits>
#include <utility>

#include "lans/core/random.hpp"
#include "lans/renewal/renewal_concepts.hpp"

namespace lans::renewal {

/// @brief Holds any `RenewalProcess` behind one type; copies share the (immutable) process.
///
/// Sampling goes through `lans::rng` only, since a virtual call cannot be a template over generators.
class any_process {
 public:
  /// @brief Wraps a copy of `process`.
  // The exclusion comes first so that copying any_process never asks whether any_process satisfies
  // the concept while that very question is being answered.
  template <class R>
  requires(!std::is_same_v<std::remove_cvref_t<R>, any_process>) &&
      RenewalProcess<R> any_process(R process,
                                    std::string description = "custom")  // NOLINT: implicit by design
      : impl_(std::make_shared<model<R>>(std::move(process))),
  description_(std::move(description)) {}

  /// @brief p(k).
  [[nodiscard]] double hazard(int k) const { return impl_->hazard(k); }
  /// @brief P(Δ = k).
  [[nodiscard]] double pmf(int k) const { return impl_->pmf(k); }
  /// @brief P(Δ > k).
  [[nodiscard]] double survival(int k) const { return impl_->survival(k); }
  /// @brief μ.
  [[nodiscard]] double mean_interval() const { return impl_->mean_interval(); }
  /// @brief λ.
  [[nodiscard]] double rate() const { return impl_->rate(); }
  /// @brief Largest interval, 0 when unbounded.
  [[nodiscard]] int max_interval() const { return impl_->max_interval(); }
  /// @brief Draws Δ.
  [[nodiscard]] int sample_interval(rng& g) const { return impl_->sample_interval(g); }
  /// @brief The text it was built from (see `from_string`), or "custom".
  [[nodiscard]] const std::string& description() const noexcept { return description_; }

 private:
  struct concept_t {
    virtual ~concept_t() = default;
    virtual double hazard(int) const = 0;
    virtual double pmf(int) const = 0;
    virtual double survival(int) const = 0;
    virtual double mean_interval() const = 0;
    virtual double rate() const = 0;
    virtual int max_interval() const = 0;
    virtual int sample_interval(rng&) const = 0;
  };
  template <class R>
  struct model final : concept_t {
    explicit model(R r) : r_(std::move(r)) {}
    double hazard(int k) const override { return r_.hazard(k); }
    double pmf(int k) const override { return r_.pmf(k); }
    double survival(int k) const override { return r_.survival(k); }
    double mean_interval() const override { return r_.mean_interval(); }
    double rate() const override { return r_.rate(); }
    int max_interval() const override { return r_.max_interval(); }
    int sample_interval(rng& g) const override { return r_.sample_interval(g); }
    R r_;
  };
  std::shared_ptr<const concept_t> impl_;
  std::string description_;
};

static_assert(RenewalProcess<any_process>);

}  // namespace lans::renewal
