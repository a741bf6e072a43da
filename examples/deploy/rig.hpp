// The sensor rig: one thread steps a plant in real time, one sensor thread per channel samples its state
// at that sensor's own rate (or at intervals drawn from a renewal law) and pushes it to an observer, and
// a control thread ticks with sleep_until, all on one steady clock (docs/deploy.md). What a sensor is
// asked for (sensor_spec, blind spells), the control thread's command slot and a reading as logged are
// here too.
//
// The rig is generic over a setup, which provides (the concept RigSetup below states it): the plant
// type (a lans::Environment) and its space; the observer type the sensors push to (a stream_observer);
// n_channels, action_dim and width (the widest channel); the control period and the plant's lag after
// each tick, in ns; one sensor_spec per channel; and make_plant(max_steps). plant.hpp has the point
// mass's and the MuJoCo tasks'; another plant needs only a setup of its own.
#pragma once

#include <lans/core/random.hpp>
#include <lans/deploy/stream_observer.hpp>
#include <lans/env/environment_concepts.hpp>
#include <lans/renewal/any_process.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

namespace deploy_example {

using clock_type = std::chrono::steady_clock;

// What each sensor thread is asked for.
struct sensor_spec {
  std::string name;
  double hz;              // periodic: the rate; drawn intervals: the mean rate, law.rate() / Δ
  std::int64_t phase_ns;  // periodic: first sample after the session's start
  bool blind_spells;      // silent for dropout_len_s of every dropout_cycle_s
  // When set, the intervals between samples are drawn from this law, in control steps (a MuJoCo run's
  // own law for the channel), each sample at a random point of its step after the plant's step.
  std::optional<lans::renewal::any_process> law = std::nullopt;
};
inline constexpr double dropout_cycle_s = 10.0, dropout_from_s = 4.0, dropout_len_s = 2.0;

inline bool blind_at(std::int64_t t_ns) {
  const double s = std::fmod(static_cast<double>(t_ns) * 1e-9, dropout_cycle_s);
  return s >= dropout_from_s && s < dropout_from_s + dropout_len_s;
}

// The share of [0, seconds) a sensor with blind spells is blind.
inline double blind_share(double seconds) {
  const double cycles = std::floor(seconds / dropout_cycle_s), rest = seconds - cycles * dropout_cycle_s;
  const double blind = cycles * dropout_len_s + std::clamp(rest - dropout_from_s, 0.0, dropout_len_s);
  return blind / seconds;
}

// The newest command of the control thread for the plant, a seqlock: posting never waits (the control
// thread's path), reading retries while a post is under way (the plant's side).
template <int ActionDim>
class command_slot {
 public:
  struct command {
    std::int64_t tick = -1;  // the tick that posted it
    int episode = -1;        // a new episode id asks for a reset
    std::array<double, ActionDim> action{};
  };
  void post(const command& c) noexcept {
    const std::uint64_t v = version_.load(std::memory_order_relaxed);
    version_.store(v + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    tick_.store(c.tick, std::memory_order_relaxed);
    episode_.store(c.episode, std::memory_order_relaxed);
    for (int k = 0; k < ActionDim; ++k) action_[k].store(c.action[k], std::memory_order_relaxed);
    version_.store(v + 2, std::memory_order_release);
  }
  [[nodiscard]] command read() const noexcept {
    for (;;) {
      const std::uint64_t v = version_.load(std::memory_order_acquire);
      if (v % 2 == 1) continue;
      command c{tick_.load(std::memory_order_relaxed), episode_.load(std::memory_order_relaxed), {}};
      for (int k = 0; k < ActionDim; ++k) c.action[k] = action_[k].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (version_.load(std::memory_order_relaxed) == v) return c;
    }
  }

 private:
  std::atomic<std::uint64_t> version_{0};
  std::atomic<std::int64_t> tick_{-1};
  std::atomic<int> episode_{-1};
  std::array<std::atomic<double>, ActionDim> action_{};
};

// One reading as the sensor took it (stamp in ns since the session's start).
template <int Width>
struct reading {
  std::int64_t t;
  std::array<double, Width> value;  // the channel's values first; the rest unused
  bool stale;  // taken after a tick but before the plant's step: it shows the state of the step before
};

// clang-format 14 misparses requires-expressions (as the library's concepts note); formatted by hand.
// clang-format off
/// @brief What the rig runs: a plant, a sensor per channel of its space, the control period and the
/// observer the sensors push to.
///
/// Requirements: `plant_type` (a lans::Environment) and `space_type` (its space); `observer_type`,
/// whose `push(channel, t_ns, std::span<const double>)` returns a lans::deploy::push_status (a
/// stream_observer); `static constexpr int n_channels` and `action_dim` (the plant's) and `width` (at
/// least the widest channel's dimension: a reading's values); members `period_ns` (the control period)
/// and `plant_lag_ns` (how long after each tick the plant steps), `sensors` (a
/// `std::vector<sensor_spec>`, one per channel in the space's order) and `make_plant(int max_steps)`
/// giving the plant. Satisfied by `plant_setup<Plant, Spec>` of plant.hpp (the point mass, the MuJoCo
/// tasks) for any lans::Environment `Plant`.
template <class S>
concept RigSetup = requires {
  typename S::plant_type;
  typename S::space_type;
  typename S::observer_type;
  requires lans::Environment<typename S::plant_type>;
  requires std::same_as<typename S::space_type, typename S::plant_type::space_type>;
  requires S::n_channels == S::space_type::n_channels;
  requires S::action_dim == S::plant_type::action_dim;
  requires S::width >= *std::max_element(S::space_type::dims.begin(), S::space_type::dims.end());
} && requires(const S& s, int max_steps, typename S::observer_type& o, std::int64_t t, std::span<const double> v) {
  { s.period_ns } -> std::convertible_to<std::int64_t>;
  { s.plant_lag_ns } -> std::convertible_to<std::int64_t>;
  { s.sensors } -> std::convertible_to<const std::vector<sensor_spec>&>;
  { s.make_plant(max_steps) } -> std::same_as<typename S::plant_type>;
  { o.push(0, t, v) } -> std::same_as<lans::deploy::push_status>;
};
// clang-format on

// One phase of the rig: the plant thread, the sensor threads and the control thread, sharing a clock.
template <RigSetup Setup>
class rig {
 public:
  using plant_type = typename Setup::plant_type;
  using space_type = typename Setup::space_type;
  using observer_type = typename Setup::observer_type;
  using slot_type = command_slot<Setup::action_dim>;
  using reading_type = reading<Setup::width>;
  static constexpr int n_channels = Setup::n_channels;

  // `observer` null: the readings are logged only.
  rig(const Setup& setup, int ticks, int episodes, std::uint64_t seed, observer_type* observer)
      : setup_(setup),
        ticks_(ticks),
        returns_(static_cast<std::size_t>(episodes), 0.0),
        plant_steps_(static_cast<std::size_t>(episodes), 0),
        observer_(observer),
        plant_rng_(seed),
        sensor_seed_(seed),
        plant_(setup.make_plant(1 << 30)) {
    // Sized for the phase up front: a sensor thread does not allocate while it runs.
    const double seconds = (ticks + 2) * 1e-9 * static_cast<double>(setup_.period_ns);
    for (int i = 0; i < n_channels; ++i)
      log_[static_cast<std::size_t>(i)].reserve(
          static_cast<std::size_t>(seconds * setup_.sensors[static_cast<std::size_t>(i)].hz * 1.5) + 16);
    state_ = plant_.reset(plant_rng_);
  }

  // Runs the phase: `control(j, t_ns)` is called by the control thread at tick j, at t_ns = (j+1)·Δ
  // after the start, and posts the plant's command through `post`.
  template <class Control>
  void run(Control&& control) {
    start_ = clock_type::now() + std::chrono::milliseconds(50);  // every thread is up by then
    std::thread plant([&] { plant_loop(); });
    std::vector<std::thread> sens;
    for (int i = 0; i < n_channels; ++i) sens.emplace_back([this, i] { sensor_loop(i); });
    std::thread ctl([&] {
      for (int j = 0; j < ticks_; ++j) {
        const std::int64_t t = static_cast<std::int64_t>(j + 1) * setup_.period_ns;
        std::this_thread::sleep_until(start_ + std::chrono::nanoseconds(t));
        control(j, t);
      }
      stop_.store(true, std::memory_order_release);
    });
    ctl.join();
    plant.join();
    for (auto& s : sens) s.join();
  }

  void post(const typename slot_type::command& c) noexcept { cmd_.post(c); }
  [[nodiscard]] clock_type::time_point start() const noexcept { return start_; }
  [[nodiscard]] std::int64_t now_ns() const noexcept {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(clock_type::now() - start_).count();
  }
  [[nodiscard]] const std::array<std::vector<reading_type>, n_channels>& log() const noexcept { return log_; }
  [[nodiscard]] const std::vector<double>& returns() const noexcept { return returns_; }
  [[nodiscard]] const std::vector<int>& plant_steps() const noexcept { return plant_steps_; }
  [[nodiscard]] long held_actions() const noexcept { return held_; }
  [[nodiscard]] long late_commands() const noexcept { return late_; }
  [[nodiscard]] long terminations() const noexcept { return terminated_; }
  [[nodiscard]] std::uint64_t refused(int i) const noexcept {
    return refused_[static_cast<std::size_t>(i)].load(std::memory_order_relaxed);
  }

 private:
  // The plant at slot j (Δ·(j+1) + lag): applies the newest command: a reset when it opens a new
  // episode, else its action, or the last action again when no command came since (zero-order hold).
  // A plant that terminates (a MuJoCo walker falls) stands still until the next reset, as the AMDP's
  // episode ends there.
  void plant_loop() {
    std::int64_t applied = -1;
    int episode = -1;
    bool ended = false;
    typename plant_type::action_type held = plant_type::action_type::Zero();
    for (std::int64_t j = 0; !stop_.load(std::memory_order_acquire); ++j) {
      std::this_thread::sleep_until(
          start_ + std::chrono::nanoseconds((j + 1) * setup_.period_ns + setup_.plant_lag_ns));
      if (stop_.load(std::memory_order_acquire)) return;
      const auto c = cmd_.read();
      if (c.episode != episode) {
        episode = c.episode;
        applied = c.tick;
        held.setZero();
        ended = false;
        if (c.tick != j) ++late_;
        const auto s = plant_.reset(plant_rng_);
        publish(s, j);
        continue;
      }
      if (episode < 0 || ended) {
        publish(state_, j);
        continue;
      }
      if (c.tick > applied) {
        for (int k = 0; k < Setup::action_dim; ++k) held[k] = c.action[static_cast<std::size_t>(k)];
        applied = c.tick;
        if (c.tick != j) ++late_;
      } else {
        ++held_;
      }
      const auto r = plant_.step(held);
      if (episode < static_cast<int>(returns_.size())) {
        returns_[static_cast<std::size_t>(episode)] += static_cast<double>(r.reward);
        ++plant_steps_[static_cast<std::size_t>(episode)];
      }
      if (r.terminated) {
        ended = true;
        ++terminated_;
      }
      publish(r.state, j);
    }
  }

  void publish(const typename plant_type::state_type& s, std::int64_t slot) {
    const std::lock_guard<std::mutex> lock(state_mutex_);
    state_ = s;
    slot_ = slot;
  }

  // Sensor i samples the plant at its own period from its phase, or at intervals drawn from its law:
  // the stamp is the clock when it woke, so the machine's scheduling jitter is in the data.
  void sensor_loop(int i) {
    const auto& spec = setup_.sensors[static_cast<std::size_t>(i)];
    const std::int64_t period_ns = setup_.period_ns, lag_ns = setup_.plant_lag_ns;
    const auto period = static_cast<std::int64_t>(std::llround(1e9 / spec.hz));
    lans::rng g(sensor_seed_, static_cast<std::uint64_t>(i) + 1);
    // Drawn intervals: the channel is read at step `step`, i.e. sampled in (step−1)Δ + lag + (0.1 … 0.9)
    // of (Δ − lag), after the plant's step of that tick: the AMDP's reading of that step.
    std::int64_t step = spec.law ? spec.law->sample_interval(g) : 0;
    auto wake_at = [&](std::int64_t n) {
      if (!spec.law) return spec.phase_ns + n * period;
      const double u = lans::random::uniform(g, 0.1, 0.9);
      return (step - 1) * period_ns + lag_ns +
             static_cast<std::int64_t>(u * static_cast<double>(period_ns - lag_ns));
    };
    const int off = space_type::offset(i), dim = space_type::channel_dim(i);
    for (std::int64_t n = 0;; ++n) {
      std::this_thread::sleep_until(start_ + std::chrono::nanoseconds(wake_at(n)));
      if (spec.law) step += spec.law->sample_interval(g);
      if (stop_.load(std::memory_order_acquire)) return;
      const std::int64_t t = now_ns();
      if (spec.blind_spells && blind_at(t)) continue;
      std::array<double, Setup::width> value{};
      std::int64_t slot = 0;
      {
        const std::lock_guard<std::mutex> lock(state_mutex_);
        for (int k = 0; k < dim; ++k)
          value[static_cast<std::size_t>(k)] = static_cast<double>(state_[off + k]);
        slot = slot_;
      }
      // The tick closing (jΔ, (j+1)Δ] shows the state after plant slot j − 1, which ran at jΔ + lag;
      // a reading taken before that slot shows the state of the step before.
      const std::int64_t j = (t + period_ns - 1) / period_ns - 1;
      const bool stale = slot < j - 1;
      if (observer_ != nullptr &&
          !lans::deploy::stored(
              observer_->push(i, t, std::span<const double>(value.data(), static_cast<std::size_t>(dim)))))
        refused_[static_cast<std::size_t>(i)].fetch_add(1, std::memory_order_relaxed);
      log_[static_cast<std::size_t>(i)].push_back({t, value, stale});
    }
  }

  const Setup& setup_;
  int ticks_;
  std::vector<double> returns_;
  std::vector<int> plant_steps_;
  observer_type* observer_;
  std::array<std::vector<reading_type>, n_channels> log_;
  lans::rng plant_rng_;
  std::uint64_t sensor_seed_;
  plant_type plant_;  // episodes are the control loop's; the plant never truncates
  clock_type::time_point start_;
  slot_type cmd_;
  std::atomic<bool> stop_{false};
  std::mutex state_mutex_;
  typename plant_type::state_type state_;
  std::int64_t slot_ = -1;
  long held_ = 0, late_ = 0, terminated_ = 0;  // plant thread only; read after join
  std::array<std::atomic<std::uint64_t>, n_channels> refused_{};
};

}  // namespace deploy_example
