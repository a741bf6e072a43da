/// @file saved_policy.hpp
/// @brief A trained policy as an artifact of its own: the actor, the input layout it reads, the action
/// box it acts in and the configuration of the run that trained it; what a robot loads, without the
/// trainer (policy/policy_file.hpp saves and loads it).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lans/acting/encoded_policy.hpp"
#include "lans/core/archive.hpp"
#include "lans/core/error.hpp"
#include "lans/data/input_encoding.hpp"
#include "lans/data/input_layout.hpp"
#include "lans/nn/actor.hpp"
#include "lans/nn/serialize.hpp"
#include "lans/policy/policy_concepts.hpp"

namespace lans {

/// @brief Version of the PLCY record of a policy file (1: layout, action box, source, actor). Another
/// version is refused naming it.
inline constexpr std::uint32_t policy_record_version = 1;

namespace detail {

// The most input features a saved layout may declare: far above any real policy's, so that a forged
// record cannot make a load allocate without bound.
inline constexpr int max_saved_features = 1 << 20;

// "" when `l` can be a trained policy's input, else what is wrong with it.
[[nodiscard]] inline std::string layout_problem(const input_layout& l) {
  if (l.channel_dims.empty()) return "no channels";
  long long features = 0;
  for (std::size_t i = 0; i < l.channel_dims.size(); ++i) {
    if (l.channel_dims[i] < 1)
      return "channel " + std::to_string(i) + " has dimension " + std::to_string(l.channel_dims[i]);
    features += l.channel_dims[i] + 1;
  }
  if (l.action_dim < 1) return "action_dim = " + std::to_string(l.action_dim);
  if (l.history < 0) return "history = " + std::to_string(l.history);
  features += static_cast<long long>(l.history) * l.action_dim;
  if (features > max_saved_features || l.action_dim > max_saved_features)
    return std::to_string(features) + " input features (more than " + std::to_string(max_saved_features) +
           ")";
  if (!(l.delta_scale > 0.0) || !std::isfinite(l.delta_scale)) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", l.delta_scale);
    return "delta_scale = " + std::string(b) + " (must be positive and finite)";
  }
  return {};
}

// An actor of the sizes `l` declares, its parameters (from seed 0) to be overwritten by a load.
template <SavableActor Actor>
[[nodiscard]] Actor actor_for_layout(const input_layout& l) {
  return Actor(static_cast<nn::index>(l.dim()), static_cast<nn::index>(l.action_dim));
}

// The actor a read fills after the layout `l` it just read (a PLCY record's, a checkpoint's AGNT head):
// sized from `l`, or the read fails naming what is wrong when no policy reads `l`, so that a forged
// layout never sizes an allocation.
template <SavableActor Actor, Archive Ar>
[[nodiscard]] Actor actor_to_read(Ar& ar, const input_layout& l) {
  if (const std::string why = layout_problem(l); !why.empty()) ar.fail("layout: " + why);
  return actor_for_layout<Actor>(l);
}

}  // namespace detail

/// @brief A trained policy, whole: the actor, the `input_layout` it reads (channels, their sizes, k, the
/// δ scale), the box [low, high] its actions are mapped to, and `source`, the `key = value` configuration
/// of the run that trained it (its config.txt).
///
/// The box and the source are known when the policy was exported from a run (`lans-train export-policy`)
/// or made by a program that knows them; a policy read from a training checkpoint has neither
/// (`has_action_box()` false, `source()` empty): the AMDP it acts on supplies the box.
template <SavableActor Actor = nn::actor<float>>
class saved_policy {
 public:
  using actor_type = Actor;               ///< the networks
  using scalar = typename Actor::scalar;  ///< the actor's scalar
  /// @brief Version of the PLCY record (`lans::policy_record_version`).
  static constexpr std::uint32_t record_version = policy_record_version;

  /// @brief An untrained policy reading `layout` (parameters from seed 0), e.g. to load one into.
  /// Throws `std::invalid_argument` naming what is wrong with a layout no policy can read.
  explicit saved_policy(input_layout layout)
      : layout_(checked(std::move(layout))), actor_(detail::actor_for_layout<Actor>(layout_)) {}

  /// @brief `actor`, reading inputs laid out as `layout`; throws `std::invalid_argument` when the
  /// actor's sizes are not the layout's.
  saved_policy(Actor actor, input_layout layout)
      : layout_(checked(std::move(layout))), actor_(std::move(actor)) {
    if (actor_.obs_dim() != layout_.dim() || actor_.act_dim() != layout_.action_dim)
      throw std::invalid_argument("lans::saved_policy: the actor reads " + std::to_string(actor_.obs_dim()) +
                                  " inputs and acts in " + std::to_string(actor_.act_dim()) +
                                  " dimensions, its layout has " + std::to_string(layout_.dim()) + " and " +
                                  std::to_string(layout_.action_dim));
  }

  /// @brief The actor.
  [[nodiscard]] const Actor& actor() const noexcept { return actor_; }
  /// @brief What the actor reads.
  [[nodiscard]] const input_layout& layout() const noexcept { return layout_; }
  /// @brief True when the policy knows its action box.
  [[nodiscard]] bool has_action_box() const noexcept { return !low_.empty(); }
  /// @brief Lower bounds of the action box (empty when unknown).
  [[nodiscard]] const std::vector<double>& action_low() const noexcept { return low_; }
  /// @brief Upper bounds of the action box (empty when unknown).
  [[nodiscard]] const std::vector<double>& action_high() const noexcept { return high_; }
  /// @brief The configuration of the run that trained it, `key = value` lines (empty when unknown).
  [[nodiscard]] const std::string& source() const noexcept { return source_; }

  /// @brief Sets the box [low, high] the actions are mapped to (any vector type with `size()` and
  /// `operator[]`, e.g. an AMDP's `action_low()`); throws `std::invalid_argument` naming the first bad
  /// bound: sizes other than |A|, a bound not finite, or low ≥ high.
  template <class Vec>
  void set_action_box(const Vec& low, const Vec& high) {
    std::vector<double> lo, hi;
    for (std::size_t j = 0; j < static_cast<std::size_t>(low.size()); ++j)
      lo.push_back(static_cast<double>(low[j]));
    for (std::size_t j = 0; j < static_cast<std::size_t>(high.size()); ++j)
      hi.push_back(static_cast<double>(high[j]));
    if (const std::string why = box_problem(lo, hi); !why.empty())
      throw std::invalid_argument("lans::saved_policy::set_action_box: " + why);
    low_ = std::move(lo);
    high_ = std::move(hi);
  }

  /// @brief Sets the configuration of the run that trained it (its config.txt's text).
  void set_source(std::string text) { source_ = std::move(text); }

  /// @brief Throws `std::invalid_argument` (prefixed by `who`) naming the first action whose bounds
  /// differ between this policy's box and [low, high] (`other`'s, by default an AMDP's), when this policy
  /// knows its box: a policy acts only in the box it was trained in.
  template <class Vec>
  void require_action_box(const Vec& low, const Vec& high, std::string_view who,
                          std::string_view other = "the AMDP") const {
    if (!has_action_box()) return;
    if (static_cast<std::size_t>(low.size()) != low_.size())
      throw std::invalid_argument(std::string(who) + ": the policy acts in " + std::to_string(low_.size()) +
                                  " dimensions, " + std::string(other) + " in " + std::to_string(low.size()));
    for (std::size_t j = 0; j < low_.size(); ++j) {
      const double lo = static_cast<double>(low[j]), hi = static_cast<double>(high[j]);
      if (lo != low_[j] || hi != high_[j])
        throw std::invalid_argument(std::string(who) + ": action " + std::to_string(j) + " is in [" +
                                    number(low_[j]) + ", " + number(high_[j]) + "] for the policy, in [" +
                                    number(lo) + ", " + number(hi) + "] for " + std::string(other));
    }
  }

  /// @brief The fields of the PLCY record (core/archive.hpp): the layout, the box, the source, the actor
  /// (its shape and parameters). A read refuses a layout no policy can read, a box of the wrong size or
  /// order and an actor of another shape than `Actor` builds for the layout, naming the field.
  template <Archive Ar>
  void serialize(Ar& ar) {
    ar(field("layout", layout_));
    if constexpr (Ar::is_reading) actor_ = detail::actor_to_read<Actor>(ar, layout_);
    ar(field("action low", low_), field("action high", high_), field("source", source_),
       field("actor", actor_));
    if constexpr (Ar::is_reading) {
      if (const std::string why = box_problem(low_, high_); !why.empty() && !(low_.empty() && high_.empty()))
        ar.fail("action box: " + why);
    }
  }

 private:
  static input_layout checked(input_layout l) {
    if (const std::string why = detail::layout_problem(l); !why.empty())
      throw std::invalid_argument("lans::saved_policy: no policy reads this layout: " + why);
    return l;
  }
  static std::string number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
  }
  [[nodiscard]] std::string box_problem(const std::vector<double>& lo, const std::vector<double>& hi) const {
    const auto n = static_cast<std::size_t>(layout_.action_dim);
    if (lo.size() != n || hi.size() != n)
      return std::to_string(lo.size()) + " lower and " + std::to_string(hi.size()) + " upper bounds for " +
             std::to_string(n) + " action dimensions";
    for (std::size_t j = 0; j < n; ++j)
      if (!std::isfinite(lo[j]) || !std::isfinite(hi[j]) || !(lo[j] < hi[j]))
        return "action " + std::to_string(j) + " has bounds [" + number(lo[j]) + ", " + number(hi[j]) +
               "] (finite, low < high)";
    return {};
  }

  input_layout layout_;
  Actor actor_;
  std::vector<double> low_, high_;
  std::string source_;
};

/// @brief `p`'s actor with the encoding of AMDP `A` rebuilt from its layout; throws
/// `std::invalid_argument` naming the first difference when the policy reads another shape of input
/// than `A` produces, or (when `p` knows its box) acts in another box than `amdp`'s. `p` must outlive
/// the view.
template <AsyncMdp A, SavableActor Actor>
[[nodiscard]] encoded_policy<Actor, encoding_for<A>> policy_for(const saved_policy<Actor>& p, const A& amdp) {
  p.require_action_box(amdp.action_low(), amdp.action_high(), "lans::policy_for");
  return policy_for<A>(p.actor(), p.layout());
}

}  // namespace lans
