// A user's AMDP written by hand on top of an async_env: every member the AsyncMdp concept asks,
// forwarded to the wrapped one, and nothing more (the tests of the concepts add or remove members).
#pragma once

#include "lans/amdp/async_env.hpp"

namespace lans_test {

template <class Inner>
struct delegating_amdp {
  using inner = Inner;
  using scalar_type = typename inner::scalar_type;
  using space_type = typename inner::space_type;
  using action_type = typename inner::action_type;
  using observation_type = typename inner::observation_type;
  using step_type = typename inner::step_type;
  static constexpr int action_dim = inner::action_dim, history = inner::history;
  inner a;
  const observation_type& reset(lans::rng& g) { return a.reset(g); }
  step_type step(const action_type& u) { return a.step(u); }
  [[nodiscard]] const observation_type& observation() const { return a.observation(); }
  [[nodiscard]] double omega() const { return a.omega(); }
  [[nodiscard]] lans::episode_start start_mode() const { return a.start_mode(); }
  [[nodiscard]] int sample_interval(int i, lans::rng& g) const { return a.sample_interval(i, g); }
  [[nodiscard]] action_type action_low() const { return a.action_low(); }
  [[nodiscard]] action_type action_high() const { return a.action_high(); }
};

}  // namespace lans_test
