/// @file controller.hpp
/// @brief A trained policy acting on live observations: the actor, its input encoding, the GRU state
/// and the action bounds, loaded from a policy file, a checkpoint or a run directory, or given in memory
/// (docs/deploy.md). Needs nothing of the trainer (`sac/`).
#pragma once

#include <concepts>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "lans/acting/encoded_policy.hpp"
#include "lans/acting/policy_concepts.hpp"
#include "lans/amdp/amdp_concepts.hpp"
#include "lans/data/input_encoding.hpp"
#include "lans/deploy/stream_observer.hpp"
#include "lans/nn/actor.hpp"
#include "lans/policy/policy_file.hpp"
#include "lans/policy/saved_policy.hpp"

namespace lans::deploy {

/// @brief Acts deterministically (tanh μ, docs/paper-readings.md §18) on the observations of AMDP `A`
/// with a recurrent `Actor`, and maps the action to `A`'s box (`to_env_action`), exactly as
/// `lans::evaluate` does; the same observations give the same actions.
///
/// Owns a copy of the actor, the policy's `encoding_for<A>`, the carried GRU state, the input column
/// and the action bounds. The action history is the observation's (the observer's `record_action`),
/// so `act` reads it from its argument. Every buffer is allocated by the constructor: `reset` and
/// `act` do not allocate. `Actor` defaults to the paper's networks (App. B) as `lans-train` trains them
/// for the MuJoCo tasks; a policy of other sizes names its own (e.g. `sac::agent<Spec>::actor_type`).
template <AsyncMdp A, DeterministicPolicy Actor = nn::actor<float>>
class controller;

/// @brief The `stream_observer` that builds `A`'s observations: its space, action width, action history
/// and scalar, so that a robot program names the AMDP once.
template <AsyncMdp A>
using stream_observer_for =
    stream_observer<typename A::space_type, A::action_dim, A::history, typename A::scalar_type>;

template <AsyncMdp A, DeterministicPolicy Actor>
class controller {
 public:
  using amdp_type = A;                                    ///< the AMDP the policy was trained for
  using actor_type = Actor;                               ///< the networks
  using encoding_type = encoding_for<A>;                  ///< observation → network input
  using observation_type = typename A::observation_type;  ///< what `act` reads
  using action_type = typename A::action_type;            ///< what `act` returns (in A's bounds)

  /// @brief `actor` reading inputs laid out by `encoding`, acting in the box [low, high].
  controller(Actor actor, encoding_type encoding, const action_type& low, const action_type& high)
      : actor_(std::move(actor)),
        encoding_(std::move(encoding)),
        state_(actor_.make_step_state()),
        x_(encoding_type::dim, 1),
        low_(low),
        high_(high) {
    x_.setZero();
  }

  /// @brief The policy `p` (its actor copied, its encoding) acting in `amdp`'s action box.
  controller(const encoded_policy<Actor, encoding_type>& p, const A& amdp)
      : controller(p.actor(), p.encoding(), amdp.action_low(), amdp.action_high()) {}

  /// @brief The saved policy `p` (its actor copied, its encoding rebuilt from its layout) acting in
  /// `amdp`'s action box. Throws `std::invalid_argument` naming the difference when the policy reads
  /// another shape of input than `amdp` gives or, knowing its box, acts in another one.
  template <SavableActor Saved>
  requires std::same_as<Saved, Actor> controller(const saved_policy<Saved>& p, const A& amdp)
      : controller(p.actor(), encoding_type::from_layout(p.layout(), "lans::deploy::controller"),
                   checked_low(p, amdp), amdp.action_high()) {}

  /// @brief The policy at `path` (`lans::load_policy`: a policy file, a checkpoint's state file, a
  /// checkpoint directory or a `lans-train` run directory, whose `checkpoint/` is read; never the
  /// replay), for `amdp`. Throws `std::invalid_argument` for a path that holds no policy or a policy
  /// trained for an AMDP of another shape or box, `lans::record_error` naming the file for one that
  /// cannot be read (corrupt, of another version, of other network sizes than `Actor`'s).
  [[nodiscard]] static controller load(const std::filesystem::path& path,
                                       const A& amdp) requires SavableActor<Actor> {
    return controller(load_policy<Actor>(path), amdp);
  }

  /// @brief The policy at `path` acting in the box saved with it, with no AMDP object: a policy file
  /// (`lans-train export-policy`) or a finished `lans-train` run directory (its `policy.lans`). The input
  /// shape is checked against `A`'s type. Throws `std::invalid_argument` for a policy that does not know
  /// its box (a training checkpoint, or a run that has not finished: pass the box to
  /// `load(path, low, high)`) or reads another shape of input, and as `load(path, amdp)` does otherwise.
  [[nodiscard]] static controller load(const std::filesystem::path& path) requires SavableActor<Actor> {
    const auto p = load_policy<Actor>(path);
    if (!p.has_action_box())
      throw std::invalid_argument(
          "lans::deploy::controller::load: " + policy_file_of(path).string() +
          " is a training checkpoint, which holds no action box; pass the box (load(path, low, high)), or "
          "load a policy file (lans-train export-policy --run DIR --out FILE) or a finished run's directory");
    // In this order, not as unsequenced arguments: the input shape is the first thing a mismatched
    // policy is told about.
    auto encoding = encoding_type::from_layout(p.layout(), "lans::deploy::controller::load");
    const action_type low = box(p.action_low(), "low"), high = box(p.action_high(), "high");
    return controller(p.actor(), std::move(encoding), low, high);
  }

  /// @brief The policy at `path` (as `load(path)` reads it) acting in [low, high], with no AMDP object.
  /// Throws `std::invalid_argument` naming the first bad bound (not finite, low ≥ high) or, for a policy
  /// that knows its box, the first action whose bounds differ from it.
  [[nodiscard]] static controller load(const std::filesystem::path& path, const action_type& low,
                                       const action_type& high) requires SavableActor<Actor> {
    auto p = load_policy<Actor>(path);
    p.require_action_box(low, high, "lans::deploy::controller::load", "the given box");
    p.set_action_box(low, high);  // checks the bounds themselves
    return controller(p.actor(), encoding_type::from_layout(p.layout(), "lans::deploy::controller::load"),
                      low, high);
  }

  /// @brief Zeroes the GRU state (start of an episode).
  void reset() { state_.reset(); }

  /// @brief The action for observation `o` (the policy's deterministic action in A's bounds); carries
  /// the GRU state to the next call. No allocation.
  action_type act(const observation_type& o) {
    encoding_.encode(o, x_.col(0));
    const auto& a = actor_.act_deterministic(x_, state_);
    // to_env_action's affine map, written here because the bounds are the controller's, not an AMDP's.
    using S = typename A::scalar_type;
    action_type u;
    for (int j = 0; j < A::action_dim; ++j)
      u[j] = low_[j] + (S(a(j, 0)) + S(1)) * S(0.5) * (high_[j] - low_[j]);
    return u;
  }

  /// @brief One control step on `obs`: closes the step ending at `t_ns` (`obs.tick`), acts on its
  /// observation and records the action in `obs`'s history for the next observations. The three calls
  /// a loop must not split or forget; a policy whose action history is not recorded sees another input
  /// than it was trained on. No allocation.
  action_type step(stream_observer_for<A>& obs, std::int64_t t_ns) {
    const action_type u = act(obs.tick(t_ns));
    obs.record_action(u);
    return u;
  }

  /// @brief The actor.
  [[nodiscard]] const Actor& actor() const noexcept { return actor_; }
  /// @brief The encoding.
  [[nodiscard]] const encoding_type& encoding() const noexcept { return encoding_; }
  /// @brief The carried GRU state.
  [[nodiscard]] const typename Actor::step_state& state() const noexcept { return state_; }
  /// @brief The network input of the last `act`.
  [[nodiscard]] const Eigen::Matrix<typename Actor::scalar, Eigen::Dynamic, Eigen::Dynamic>& input()
      const noexcept {
    return x_;
  }

 private:
  // The box check runs before the members are built: a policy of another box never acts.
  template <class Saved>
  static action_type checked_low(const saved_policy<Saved>& p, const A& amdp) {
    p.require_action_box(amdp.action_low(), amdp.action_high(), "lans::deploy::controller");
    return amdp.action_low();
  }

  // A saved box as A's action type (its size is the layout's |A|, checked when the policy was read).
  static action_type box(const std::vector<double>& v, const char* which) {
    if (static_cast<int>(v.size()) != A::action_dim)
      throw std::invalid_argument("lans::deploy::controller::load: the policy's action " +
                                  std::string(which) + " bounds have " + std::to_string(v.size()) +
                                  " entries, the AMDP acts in " + std::to_string(A::action_dim) +
                                  " dimensions");
    action_type u;
    for (int j = 0; j < A::action_dim; ++j)
      u[j] = static_cast<typename A::scalar_type>(v[static_cast<std::size_t>(j)]);
    return u;
  }

  Actor actor_;
  encoding_type encoding_;
  typename Actor::step_state state_;
  Eigen::Matrix<typename Actor::scalar, Eigen::Dynamic, Eigen::Dynamic> x_;
  action_type low_, high_;
};

}  // namespace lans::deploy
