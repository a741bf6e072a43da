// Records rollouts of an async_env and cuts them into a sequence_batch with correct prefixes, the way
// a sequence replay does, so noise-policy tests run on real AMDP data.
#pragma once

#include <memory>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/core/random.hpp"
#include "lans/data/sequence_batch.hpp"

namespace lans_test {

template <class A>
struct recorded_episode {
  std::vector<typename A::observation_type> obs;  // o_0 … o_T
};

// One episode under uniformly random actions.
template <class A>
recorded_episode<A> record_episode(A& amdp, lans::rng& g) {
  recorded_episode<A> ep;
  ep.obs.push_back(amdp.reset(g));
  const auto lo = amdp.env().action_low(), hi = amdp.env().action_high();
  for (bool done = false; !done;) {
    typename A::action_type a;
    for (int j = 0; j < A::action_dim; ++j) a[j] = lans::random::uniform(g, lo[j], hi[j]);
    const auto r = amdp.step(a);
    ep.obs.push_back(r.observation);
    done = r.terminated || r.truncated;
  }
  return ep;
}

// Window b of `batch`: steps w … w + L − 1 of `ep`, and the prefix a replay gives it (before frame 0: ⊥
// with δ_0 − 1 for a channel a stationary start found unread, which is 0 after an all-read start).
template <class A, class Batch>
void copy_window(Batch& batch, int b, const recorded_episode<A>& ep, int w) {
  if (w == 0) {
    batch.prefix_imputed.col(b).setZero();
    batch.prefix_delta.col(b) = (ep.obs[0].delta - 1).max(0);
  } else {
    batch.prefix_imputed.col(b) = ep.obs[static_cast<std::size_t>(w - 1)].imputed;
    batch.prefix_delta.col(b) = ep.obs[static_cast<std::size_t>(w - 1)].delta;
  }
  for (int t = 0; t < batch.length; ++t) {
    const auto& o = ep.obs[static_cast<std::size_t>(w + t)];
    const auto c = batch.column(t, b);
    batch.values.col(c) = o.values;
    batch.received.col(c) = o.received;
    batch.delta.col(c) = o.delta;
    batch.imputed.col(c) = o.imputed;
  }
}

// B windows of length L of one episode at random starts, without a history (the prefix as recorded).
template <class A>
lans::sequence_batch<typename A::scalar_type, typename A::space_type> cut_batch(const recorded_episode<A>& ep,
                                                                                int B, int L, lans::rng& g) {
  lans::sequence_batch<typename A::scalar_type, typename A::space_type> batch;
  batch.resize(B, L);
  const int T = static_cast<int>(ep.obs.size());
  for (int b = 0; b < B; ++b)
    copy_window(batch, b, ep,
                static_cast<int>(lans::random::uniform_index(g, static_cast<std::uint64_t>(T - L + 1))));
  return batch;
}

// The recorded episodes behind a batch's windows, as a noise policy reads them (a lans::WindowHistory).
template <class A>
class episode_history {
 public:
  using S = typename A::scalar_type;
  static constexpr bool available = true;
  std::vector<const recorded_episode<A>*> sources;  // one per window
  std::vector<int> starts;                          // each window's first frame
  lans::episode_start mode = lans::episode_start::all_read;
  const A* amdp = nullptr;  // its renewal laws lie before a stationary start
  [[nodiscard]] int delta(int b, int channel, int frame) const { return at(b, frame).delta[channel]; }
  [[nodiscard]] S value(int b, int coordinate, int frame) const { return at(b, frame).imputed[coordinate]; }
  [[nodiscard]] lans::episode_start start(int) const { return mode; }
  [[nodiscard]] int window_start(int b) const { return starts[static_cast<std::size_t>(b)]; }
  [[nodiscard]] int pre_episode_interval(int i, lans::rng& g) const { return amdp->sample_interval(i, g); }

 private:
  const typename A::observation_type& at(int b, int frame) const {
    return sources[static_cast<std::size_t>(b)]->obs[static_cast<std::size_t>(frame)];
  }
};

// Window b of `eps[b]` starting at frame `starts[b]` (length L), with its prefix as a replay cuts it;
// the prefix before frame 0 is ⊥ with δ_0 − 1 for a channel unread at a stationary start.
template <class A>
lans::sequence_batch<typename A::scalar_type, typename A::space_type> cut_windows(
    const std::vector<recorded_episode<A>>& eps, const std::vector<int>& starts, int L, const A& /*amdp*/) {
  const int B = static_cast<int>(eps.size());
  lans::sequence_batch<typename A::scalar_type, typename A::space_type> batch;
  batch.resize(B, L);
  for (int b = 0; b < B; ++b)
    copy_window(batch, b, eps[static_cast<std::size_t>(b)], starts[static_cast<std::size_t>(b)]);
  return batch;
}

// The history behind the windows cut_windows(eps, starts, L, amdp) made (eps and amdp must outlive it).
template <class A>
episode_history<A> history_of(const std::vector<recorded_episode<A>>& eps, const std::vector<int>& starts,
                              const A& amdp) {
  episode_history<A> h;
  h.mode = amdp.start_mode();
  h.starts = starts;
  h.amdp = &amdp;
  for (const auto& e : eps) h.sources.push_back(&e);
  return h;
}

// Hold-last by definition: search backwards for the last received reading, into the prefix. Returns
// the column of that reading (-1: the prefix) and sets `delta`.
template <class Batch>
Eigen::Index brute_force_source(const Batch& batch, int t, int b, int i, int& delta) {
  for (int u = t; u >= 0; --u) {
    const auto c = batch.column(u, b);
    if (batch.received(i, c)) {
      delta = t - u;
      return c;
    }
  }
  delta = batch.prefix_delta(i, b) + t + 1;
  return -1;
}

// Checks imputed values and δ of `masked` against the definition, with readings from `recorded`.
template <class Batch>
void check_against_brute_force(const Batch& recorded, const Batch& masked) {
  using Space = typename Batch::space_type;
  Batch probe = recorded;
  probe.received = masked.received;
  for (int b = 0; b < masked.batch; ++b)
    for (int t = 0; t < masked.length; ++t)
      for (int i = 0; i < Space::n_channels; ++i) {
        int d = 0;
        const auto src = brute_force_source(probe, t, b, i, d);
        const auto c = masked.column(t, b);
        const int off = Space::offset(i), dim = Space::channel_dim(i);
        CHECK(masked.delta(i, c) == d);
        if (src < 0) {
          CHECK(masked.imputed.col(c).segment(off, dim) == recorded.prefix_imputed.col(b).segment(off, dim));
        } else {
          CHECK(masked.imputed.col(c).segment(off, dim) == recorded.values.col(src).segment(off, dim));
        }
        if (!masked.received(i, c)) CHECK(masked.values.col(c).segment(off, dim).isZero());
      }
}

}  // namespace lans_test
