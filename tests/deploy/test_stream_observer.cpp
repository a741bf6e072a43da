#include "lans/deploy/stream_observer.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <vector>

#include "lans/amdp/async_env.hpp"
#include "lans/amdp/per_channel.hpp"
#include "lans/core/random.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/renewal/bernoulli.hpp"
#include "lans/renewal/discrete_gamma.hpp"

namespace {
using lans::deploy::push_status;
using lans::deploy::stream_observer;
using pm_space = lans::point_mass<double>::space_type;

// Positive and negative checks of the template's constraints.
static_assert(std::is_same_v<typename stream_observer<pm_space, 1, 2>::observation_type,
                             lans::async_observation<double, 3, 2, 1, 2>>);
static_assert(std::is_same_v<typename stream_observer<pm_space, 1, 0, float>::observation_type,
                             lans::async_observation<float, 3, 2, 1, 0>>);
template <class S>
concept observable = requires {
  typename stream_observer<S, 1, 1>;
};
static_assert(observable<pm_space>);
static_assert(!lans::SignaledSpace<int>);  // what the constraint refuses (a non-space)
static_assert(!std::is_copy_constructible_v<stream_observer<pm_space, 1, 1>>);

constexpr std::int64_t period = 10'000'000;  // 10 ms in ns

// Equal in every field; δ of a channel still unread since a stationary start is offset by its age − 1.
template <class Obs>
void check_equal(const Obs& got, const Obs& want, const int* offset = nullptr,
                 const std::vector<bool>* unread = nullptr) {
  CHECK((got.received == want.received).all());
  CHECK(got.values == want.values);
  CHECK(got.imputed == want.imputed);
  CHECK(got.actions == want.actions);
  for (int i = 0; i < static_cast<int>(got.delta.size()); ++i) {
    const bool never = unread != nullptr && (*unread)[static_cast<std::size_t>(i)];
    CHECK(got.delta[i] + (never ? offset[i] : 0) == want.delta[i]);
  }
}

// An async_env episode with random actions, replayed as pushes jittered inside their steps: some on
// the closing boundary, extra earlier readings collapsed, some pushed before the previous tick (stamped
// in the next step, so they wait), channels shuffled within a step.
template <class T>
void run_equivalence(lans::episode_start start, std::uint64_t seed) {
  using env_t = lans::point_mass<T>;
  using amdp_t =
      lans::async_env<env_t, lans::per_channel<lans::renewal::discrete_gamma, lans::renewal::bernoulli>, 2>;
  amdp_t amdp(env_t(60),
              lans::per_channel(lans::renewal::discrete_gamma::paper(), lans::renewal::bernoulli(0.4)),
              lans::async_options{start});
  stream_observer<typename env_t::space_type, 1, 2, T> obs(16);
  lans::rng g(seed), jit(seed + 100);
  std::uint64_t expected_collapsed[2] = {0, 0}, expected_accepted[2] = {0, 0};
  std::int64_t t0 = 1'700'000'000'000'000'000;
  for (int episode = 0; episode < 4; ++episode) {
    CAPTURE(episode);
    std::vector<typename amdp_t::observation_type> os{amdp.reset(g)};
    std::vector<typename amdp_t::action_type> us;
    for (;;) {
      typename amdp_t::action_type u;
      u[0] = static_cast<T>(2.0 * lans::random::uniform01(g) - 1.0);
      us.push_back(u);
      const auto r = amdp.step(u);
      os.push_back(r.observation);
      if (r.terminated || r.truncated) break;
    }
    // The readings of step k (o_k): per channel, the extras then the true reading, in stamp order.
    struct reading {
      int channel;
      std::int64_t ts;
      Eigen::Matrix<T, Eigen::Dynamic, 1> v;
    };
    const auto n = os.size();
    std::vector<std::vector<std::vector<reading>>> steps(n, std::vector<std::vector<reading>>(2));
    for (std::size_t k = 0; k < n; ++k) {
      const std::int64_t end = t0 + static_cast<std::int64_t>(k) * period;
      for (int i = 0; i < 2; ++i) {
        if (!os[k].received[i]) continue;
        const int off = pm_space::offset(i), dim = pm_space::channel_dim(i);
        const double u = lans::random::uniform01(jit);
        const std::int64_t ts =
            u < 0.25 ? end
                     : end - period + 1 + static_cast<std::int64_t>(u * static_cast<double>(period - 2));
        const int extras = lans::random::uniform01(jit) < 0.3 ? 2 : 0;
        for (int e = 0; e < extras; ++e) {
          const std::int64_t ets = end - period + 1 + (ts - (end - period + 1)) * e / 2;  // ≤ ts, in the step
          steps[k][static_cast<std::size_t>(i)].push_back(
              {i, ets, Eigen::Matrix<T, Eigen::Dynamic, 1>::Constant(dim, T(1000 + e))});
        }
        steps[k][static_cast<std::size_t>(i)].push_back({i, ts, os[k].values.segment(off, dim)});
        expected_collapsed[i] += static_cast<std::uint64_t>(extras);
        expected_accepted[i] += static_cast<std::uint64_t>(extras + 1);
      }
    }
    std::vector<std::vector<bool>> pushed(n, std::vector<bool>(2, false));
    auto push_step = [&](std::size_t k, int i) {
      if (pushed[k][static_cast<std::size_t>(i)]) return;
      pushed[k][static_cast<std::size_t>(i)] = true;
      for (const auto& r : steps[k][static_cast<std::size_t>(i)])
        REQUIRE(obs.push(r.channel, r.ts, r.v) == push_status::accepted);
    };
    obs.reset();
    const int age0[2] = {os[0].delta[0], os[0].delta[1]};
    std::vector<bool> unread{!os[0].received[0], !os[0].received[1]};
    for (std::size_t k = 0; k < n; ++k) {
      CAPTURE(k);
      const int first = lans::random::uniform01(jit) < 0.5 ? 0 : 1;  // channel order within the step
      push_step(k, first);
      push_step(k, 1 - first);
      if (k + 1 < n) {
        for (int i = 0; i < 2; ++i)
          if (lans::random::uniform01(jit) < 0.3) push_step(k + 1, i);  // stamped after this tick: waits
      }
      const auto& o = obs.tick(t0 + static_cast<std::int64_t>(k) * period);
      for (int i = 0; i < 2; ++i)
        if (os[k].received[i]) unread[static_cast<std::size_t>(i)] = false;
      if (start == lans::episode_start::all_read) {
        check_equal(o, os[k]);
      } else {
        // A stream cannot know a stationary start's age: a channel unread so far shows δ from age 1.
        const int offset[2] = {age0[0] - 1, age0[1] - 1};
        check_equal(o, os[k], offset, &unread);
      }
      if (k < us.size()) obs.record_action(us[k]);
    }
    t0 += static_cast<std::int64_t>(n + 3) * period;
  }
  for (int i = 0; i < 2; ++i) {
    const auto c = obs.counters(i);
    CHECK(c.accepted == expected_accepted[i]);
    CHECK(c.collapsed == expected_collapsed[i]);
    CHECK(c.consumed == c.accepted);
    CHECK(c.late == 0);
    CHECK(c.overwritten == 0);
  }
}
}  // namespace

TEST_CASE_TEMPLATE("stream_observer: an async_env episode pushed as jittered readings gives its observations",
                   T, float, double) {
  run_equivalence<T>(lans::episode_start::all_read, 11);
  run_equivalence<T>(lans::episode_start::all_read, 12);
}

TEST_CASE_TEMPLATE("stream_observer: with a stationary start, equal except δ of a channel not yet read", T,
                   float, double) {
  run_equivalence<T>(lans::episode_start::stationary, 31);
  run_equivalence<T>(lans::episode_start::stationary, 32);
  // Pushed at the end of each step, ticking at once (no reset between episodes).
  for (std::uint64_t seed : {21u, 22u, 23u}) {
    CAPTURE(seed);
    using env_t = lans::point_mass<T>;
    using amdp_t =
        lans::async_env<env_t, lans::per_channel<lans::renewal::discrete_gamma, lans::renewal::bernoulli>, 2>;
    amdp_t amdp(env_t(40),
                lans::per_channel(lans::renewal::discrete_gamma::paper(), lans::renewal::bernoulli(0.4)),
                lans::async_options{lans::episode_start::stationary});
    stream_observer<typename env_t::space_type, 1, 2, T> obs;
    lans::rng g(seed);
    auto os = amdp.reset(g);
    for (int i = 0; i < 2; ++i) {
      if (os.received[i])
        CHECK(obs.push(i, 0, os.values.segment(pm_space::offset(i), pm_space::channel_dim(i))) ==
              push_status::accepted);
    }
    const int age[2] = {os.delta[0], os.delta[1]};
    std::vector<bool> unread{!os.received[0], !os.received[1]};
    for (int k = 0; k < 40; ++k) {
      const auto& o = obs.tick(static_cast<std::int64_t>(k) * period);
      CHECK((o.received == os.received).all());
      CHECK(o.values == os.values);
      CHECK(o.imputed == os.imputed);
      CHECK(o.actions == os.actions);
      for (int i = 0; i < 2; ++i) {
        if (os.received[i]) unread[static_cast<std::size_t>(i)] = false;
        CHECK(o.delta[i] + (unread[static_cast<std::size_t>(i)] ? age[i] - 1 : 0) == os.delta[i]);
      }
      typename amdp_t::action_type u;
      u[0] = static_cast<T>(0.5 * std::sin(k));
      obs.record_action(u);
      const auto r = amdp.step(u);
      if (r.terminated || r.truncated) break;
      os = r.observation;
      for (int i = 0; i < 2; ++i) {
        if (os.received[i])
          CHECK(obs.push(i, static_cast<std::int64_t>(k + 1) * period - 7 * i,
                         os.values.segment(pm_space::offset(i), pm_space::channel_dim(i))) ==
                push_status::accepted);
      }
    }
  }
}

TEST_CASE_TEMPLATE("stream_observer: every bad push returns its status, is counted and changes nothing", T,
                   float, double) {
  stream_observer<pm_space, 1, 1, T> obs;
  const T two[2] = {T(1), T(2)};
  const T one[1] = {T(3)};
  const T nan2[2] = {T(1), std::numeric_limits<T>::quiet_NaN()};
  const T inf1[1] = {std::numeric_limits<T>::infinity()};
  CHECK(obs.push(0, 100, std::span<const T>(two)) == push_status::accepted);
  CHECK(obs.push(0, 110, std::span<const T>(nan2)) == push_status::non_finite);
  CHECK(obs.push(1, 110, std::span<const T>(inf1)) == push_status::non_finite);
  CHECK(obs.push(0, 110, std::span<const T>(one)) == push_status::wrong_width);
  CHECK(obs.push(1, 110, std::span<const T>(two)) == push_status::wrong_width);
  CHECK(obs.push(1, 110, Eigen::Matrix<T, 5, 1>::Ones()) == push_status::wrong_width);
  CHECK(obs.push(2, 110, std::span<const T>(one)) == push_status::unknown_channel);
  CHECK(obs.push(-1, 110, std::span<const T>(one)) == push_status::unknown_channel);
  CHECK(obs.push(0, 99, std::span<const T>(two)) == push_status::out_of_order);
  CHECK(obs.push(0, 100, std::span<const T>(two)) == push_status::accepted);  // an equal stamp is in order
  const auto c0 = obs.counters(0), c1 = obs.counters(1);
  CHECK(c0.accepted == 2);
  CHECK(c0.non_finite == 1);
  CHECK(c0.wrong_width == 1);
  CHECK(c0.out_of_order == 1);
  CHECK(c1.accepted == 0);
  CHECK(c1.non_finite == 1);
  CHECK(c1.wrong_width == 2);
  CHECK(obs.unknown_channel_count() == 2);
  CHECK_THROWS_AS((void)obs.counters(2), std::invalid_argument);
  const auto& o = obs.tick(200);
  CHECK(o.received[0]);
  CHECK_FALSE(o.received[1]);
  CHECK(o.values[0] == T(1));
  CHECK(o.values[1] == T(2));
  CHECK(o.delta[1] == 1);  // never read: δ starts at 1
  CHECK(obs.counters(0).collapsed == 1);
  CHECK(obs.counters(0).reads == 1);
}

TEST_CASE_TEMPLATE("stream_observer: late, collapsed, waiting and overwritten readings", T, float, double) {
  stream_observer<pm_space, 1, 1, T> obs(4);
  auto one = [](T v) { return Eigen::Matrix<T, 1, 1>::Constant(v); };
  auto two = [](T v) { return Eigen::Matrix<T, 2, 1>::Constant(v); };
  // Step 1 = (0, 100]: channel 1 gets three readings, the latest wins; one stamped after the tick waits.
  CHECK(obs.push(1, 10, one(T(1))) == push_status::accepted);
  CHECK(obs.push(1, 50, one(T(2))) == push_status::accepted);
  CHECK(obs.push(1, 100, one(T(3))) == push_status::accepted);  // on the closing boundary: this step
  CHECK(obs.push(1, 101, one(T(4))) == push_status::accepted);  // next step: waits
  auto o = obs.tick(100);
  CHECK(o.received[1]);
  CHECK(o.values[2] == T(3));
  CHECK(o.delta[1] == 0);
  CHECK_FALSE(o.received[0]);
  CHECK(o.delta[0] == 1);
  CHECK(obs.counters(1).collapsed == 2);
  CHECK(obs.counters(1).late == 0);
  // Step 2 = (100, 200]: the waiting reading; channel 0 gets a reading stamped 90 (late: ≤ previous tick).
  CHECK(obs.push(0, 90, two(T(7))) == push_status::accepted);
  o = obs.tick(200);
  CHECK(o.received[1]);
  CHECK(o.values[2] == T(4));
  CHECK(o.received[0]);
  CHECK(o.imputed[0] == T(7));
  CHECK(obs.counters(0).late == 1);
  CHECK(obs.counters(1).late == 0);
  // Step 3: nothing: ⊥, δ grows, hold-last values stay, values are 0.
  o = obs.tick(300);
  CHECK_FALSE(o.received.any());
  CHECK(o.delta[0] == 1);
  CHECK(o.delta[1] == 1);
  CHECK(o.values.isZero());
  CHECK(o.imputed[0] == T(7));
  CHECK(o.imputed[2] == T(4));
  o = obs.tick(400);
  CHECK(o.delta[0] == 2);
  // Six readings into a ring of 4 before a tick: the fifth and sixth each displace the oldest unread one,
  // and say so; the two lost readings are counted at the tick.
  for (int k = 0; k < 6; ++k)
    CHECK(obs.push(1, 401 + k, one(T(10 + k))) ==
          (k < 4 ? push_status::accepted : push_status::accepted_overwrote));
  o = obs.tick(500);
  CHECK(o.values[2] == T(15));
  CHECK(obs.counters(1).overwritten == 2);
  CHECK(obs.counters(1).collapsed == 2 + 3);
  CHECK(obs.counters(1).consumed + obs.counters(1).overwritten == obs.counters(1).accepted);
  CHECK(lans::deploy::stored(push_status::accepted_overwrote));
  CHECK_FALSE(lans::deploy::stored(push_status::out_of_order));
  // A tick not after the previous one is a control-loop bug.
  CHECK_THROWS_AS(obs.tick(500), std::invalid_argument);
  CHECK_THROWS_AS((stream_observer<pm_space, 1, 1>(1)), std::invalid_argument);
  // reset: the next tick is o_0 again (δ of an unread channel from 1, history zero, nothing late).
  obs.record_action(Eigen::Matrix<T, 1, 1>::Constant(T(0.5)));
  CHECK(obs.tick(600).actions(0, 0) == T(0.5));
  obs.reset();
  CHECK(obs.push(0, 550, two(T(8))) == push_status::accepted);
  o = obs.tick(700);
  CHECK(o.received[0]);
  CHECK(o.delta[1] == 1);
  CHECK(o.imputed[2] == T(0));
  CHECK(o.actions(0, 0) == T(0));
  CHECK(obs.counters(0).late == 1);
}

TEST_CASE("stream_observer: sensor threads at different rates, no torn reading, the counters add up") {
  using space = lans::signaled_space<6, 3, 9>;
  stream_observer<space, 1, 1, double> obs(8);
  std::atomic<bool> stop{false};
  std::uint64_t pushed[3] = {0, 0, 0};
  std::atomic<std::uint64_t> refused{0};
  const auto now_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
  std::vector<std::thread> threads;
  for (int i = 0; i < 3; ++i) {
    threads.emplace_back([&, i] {
      std::vector<double> v(static_cast<std::size_t>(space::channel_dim(i)));
      std::uint64_t n = 0;
      while (!stop.load(std::memory_order_relaxed)) {
        ++n;
        std::fill(v.begin(), v.end(), static_cast<double>(n));
        if (!lans::deploy::stored(obs.push(i, now_ns(), std::span<const double>(v)))) refused.fetch_add(1);
        pushed[i] = n;
        // Channel 0 as fast as it can (it laps the ring), 1 and 2 at about 20 kHz and 2 kHz.
        if (i == 1) std::this_thread::sleep_for(std::chrono::microseconds(50));
        if (i == 2) std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
    });
  }
  int torn = 0, backwards = 0, ticks = 0;
  double last[3] = {0, 0, 0};
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  while (std::chrono::steady_clock::now() < until) {
    const auto& o = obs.tick(now_ns());
    ++ticks;
    for (int i = 0; i < 3; ++i) {
      const auto seg = o.imputed.segment(space::offset(i), space::channel_dim(i));
      if ((seg.array() != seg[0]).any()) ++torn;
      if (o.received[i]) {
        if (seg[0] <= last[i]) ++backwards;
        last[i] = seg[0];
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  stop = true;
  for (auto& t : threads) t.join();
  (void)obs.tick(std::numeric_limits<std::int64_t>::max());  // drains every ring
  CHECK(ticks > 10);
  CHECK(torn == 0);
  CHECK(backwards == 0);
  CHECK(refused.load() == 0);
  for (int i = 0; i < 3; ++i) {
    CAPTURE(i);
    const auto c = obs.counters(i);
    CHECK(c.accepted == pushed[i]);
    CHECK(c.consumed + c.overwritten == c.accepted);
    CHECK(c.consumed == c.reads + c.collapsed);
    CHECK(c.reads > 0);
    // The last reading of every channel is shown after the drain.
    CHECK(obs.observation().imputed[space::offset(i)] == static_cast<double>(pushed[i]));
  }
}
