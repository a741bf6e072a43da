/// @file stream_observer.hpp
/// @brief Live timestamped sensor readings to AMDP observations (Def. 2): per-channel lock-free rings
/// written by sensor threads, read wait-free by the control thread at each tick (docs/deploy.md).
#pragma once

#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/data/observation.hpp"
#include "lans/space/space_concepts.hpp"

namespace lans::deploy {

/// @brief What `stream_observer::push` did with a reading.
enum class push_status {
  accepted,            ///< stored; a later tick reads it
  accepted_overwrote,  ///< stored, displacing the oldest reading no tick has taken yet (that one is lost)
  non_finite,          ///< a value is NaN or ±∞: refused
  wrong_width,         ///< the number of values is not the channel's dimension: refused
  unknown_channel,     ///< the channel index is outside [0, n): refused
  out_of_order,        ///< stamped before the channel's previous accepted reading: refused
};

/// @brief Whether `push` stored the reading (`accepted` or `accepted_overwrote`).
[[nodiscard]] constexpr bool stored(push_status s) noexcept {
  return s == push_status::accepted || s == push_status::accepted_overwrote;
}

/// @brief Counters of one channel (a snapshot; every field only grows until `reset_counters`).
struct channel_counters {
  std::uint64_t accepted = 0;      ///< pushes accepted
  std::uint64_t non_finite = 0;    ///< pushes refused for a non-finite value
  std::uint64_t wrong_width = 0;   ///< pushes refused for their width
  std::uint64_t out_of_order = 0;  ///< pushes refused for their timestamp
  std::uint64_t consumed = 0;      ///< accepted readings taken by a tick (shown or collapsed)
  std::uint64_t reads = 0;         ///< ticks at which the channel was read
  std::uint64_t collapsed = 0;     ///< readings dropped because a later one fell in the same step
  std::uint64_t late = 0;         ///< readings taken at a tick although stamped at or before the previous one
  std::uint64_t overwritten = 0;  ///< readings lost because the ring filled before a tick took them
};

/// @brief Builds the `async_observation` of each control step from readings pushed by sensor threads.
///
/// Step semantics are those of `renewal::sensor_log` (docs/sensor-logs.md) and of `async_env` (Def. 2,
/// Eq. 2): the tick at time t closes the step (t_prev, t], and channel i is *read* at that tick when a
/// reading newer than the one it last consumed has a timestamp ≤ t. The observation then shows the
/// latest such reading (values and hold-last imputation), δ_i = 0; otherwise ⊥ (values 0), δ_i + 1
/// and the previous hold-last values. A reading stamped after t waits in its channel's ring for a
/// later tick; one stamped at or before t_prev that arrives after that tick is taken at this tick and
/// counted as *late*; several readings taken at one tick collapse to the latest and the others are
/// counted as *collapsed*.
///
/// Start: the first tick after construction or `reset()` is o_0 and takes every waiting reading
/// stamped ≤ t. A channel never read shows ⊥ with δ = 1 at the first tick, growing by one per tick
/// (as if read the step before the start with value 0, the hold-last value before any reading,
/// docs/paper-readings.md §4). When every sensor has delivered by the first tick this is exactly
/// `async_env`'s `episode_start::all_read` o_0; an unread channel matches `episode_start::stationary`
/// with age 1 (a longer age cannot be known from a stream).
///
/// Threads: `push` on channel i may be called by one thread at a time per channel (one writer per
/// channel; different channels from different threads concurrently); it is lock-free and never
/// blocks on the control thread. `tick`, `record_action`, `reset`, `observation` belong to one control
/// thread and are wait-free: bounded by the ring capacity, no lock, no allocation. `counters` may be
/// called from any thread (relaxed snapshot). Everything is allocated by the constructor.
template <SignaledSpace Space, int ActionDim, int HistoryK, class Scalar = double>
class stream_observer {
  static_assert(ActionDim >= 1, "lans::deploy::stream_observer: ActionDim must be at least 1");
  static_assert(HistoryK >= 0, "lans::deploy::stream_observer: HistoryK must be non-negative");
  static_assert(std::is_floating_point_v<Scalar>,
                "lans::deploy::stream_observer: Scalar must be a floating-point type");

 public:
  using space_type = Space;                             ///< channel layout
  using scalar_type = Scalar;                           ///< value type of readings and actions
  static constexpr int state_dim = Space::dim;          ///< Σ dim S_i
  static constexpr int n_channels = Space::n_channels;  ///< n
  static constexpr int action_dim = ActionDim;          ///< |A|
  static constexpr int history = HistoryK;              ///< k
  /// @brief The observation of one step.
  using observation_type = async_observation<Scalar, state_dim, n_channels, ActionDim, HistoryK>;
  /// @brief An action as fed back by `record_action` (the environment's action, as `async_env` keeps it).
  using action_type = Eigen::Matrix<Scalar, ActionDim, 1>;

  /// @brief An observer whose channels each buffer up to `capacity` (≥ 2) readings between ticks.
  explicit stream_observer(int capacity = 64) : capacity_(capacity) {
    if (capacity < 2)
      throw_invalid("lans::deploy::stream_observer", "capacity", capacity, "must be at least 2");
    for (int i = 0; i < n_channels; ++i) {
      auto& c = ch_[idx(i)];
      c.slots = std::make_unique<slot[]>(static_cast<std::size_t>(capacity));
      for (int s = 0; s < capacity; ++s)
        c.slots[static_cast<std::size_t>(s)].values =
            std::make_unique<std::atomic<Scalar>[]>(static_cast<std::size_t>(Space::channel_dim(i)));
    }
    reset();
  }

  stream_observer(const stream_observer&) = delete;             ///< sensor threads hold references
  stream_observer& operator=(const stream_observer&) = delete;  ///< sensor threads hold references

  /// @brief The ring capacity of each channel.
  [[nodiscard]] int capacity() const noexcept { return capacity_; }

  /// @brief Offers channel `channel`'s reading `values` stamped `timestamp_ns`; never throws, never
  /// blocks. One writer per channel at a time (see the class). Returns `accepted_overwrote` when the
  /// ring was full of readings no tick had taken, so that storing this one lost the oldest of them (the
  /// sensor outpaces the control loop, or the ring is too small); the tick counts it as overwritten.
  push_status push(int channel, std::int64_t timestamp_ns, std::span<const Scalar> values) noexcept {
    if (channel < 0 || channel >= n_channels) {
      unknown_.fetch_add(1, std::memory_order_relaxed);
      return push_status::unknown_channel;
    }
    auto& c = ch_[idx(channel)];
    if (values.size() != static_cast<std::size_t>(Space::channel_dim(channel))) {
      c.wrong_width.fetch_add(1, std::memory_order_relaxed);
      return push_status::wrong_width;
    }
    for (const Scalar v : values) {
      if (!std::isfinite(v)) {
        c.non_finite.fetch_add(1, std::memory_order_relaxed);
        return push_status::non_finite;
      }
    }
    // Per-channel order is what makes "the latest reading ≤ t" a prefix of the ring (sensor_log.hpp
    // requires the same of a log); equal stamps are allowed.
    const std::uint64_t w = c.head.load(std::memory_order_relaxed);  // only this writer stores head
    // The control thread's position, as far as this writer can see it: a tick taking readings at this
    // moment may free the slot an instant later, so the answer errs towards reporting a loss.
    const bool displaces =
        w - c.tail.load(std::memory_order_acquire) >= static_cast<std::uint64_t>(capacity_);
    if (w > 0 && timestamp_ns < c.last_ts.load(std::memory_order_relaxed)) {
      c.out_of_order.fetch_add(1, std::memory_order_relaxed);
      return push_status::out_of_order;
    }
    // Seqlock write of slot w mod N: odd while writing, then 2·(generation + 1), so that a reader can
    // tell both a torn copy and a slot already reused for a later reading.
    slot& s = c.slots[static_cast<std::size_t>(w % static_cast<std::uint64_t>(capacity_))];
    const std::uint64_t gen = w / static_cast<std::uint64_t>(capacity_);
    s.seq.store(2 * gen + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    s.ts.store(timestamp_ns, std::memory_order_relaxed);
    for (std::size_t j = 0; j < values.size(); ++j) s.values[j].store(values[j], std::memory_order_relaxed);
    s.seq.store(2 * gen + 2, std::memory_order_release);
    c.last_ts.store(timestamp_ns, std::memory_order_relaxed);
    c.head.store(w + 1, std::memory_order_release);
    c.accepted.fetch_add(1, std::memory_order_relaxed);
    return displaces ? push_status::accepted_overwrote : push_status::accepted;
  }

  /// @brief `push` from any Eigen vector (copied to a stack buffer when it fits the channel).
  template <class Derived>
  push_status push(int channel, std::int64_t timestamp_ns,
                   const Eigen::MatrixBase<Derived>& values) noexcept {
    std::array<Scalar, static_cast<std::size_t>(state_dim)> buf{};
    const auto n = static_cast<std::size_t>(values.size());
    // Too long for any channel: an empty span gives the same wrong_width (or unknown_channel) answer.
    if (n > buf.size()) return push(channel, timestamp_ns, std::span<const Scalar>(buf.data(), 0));
    for (std::size_t j = 0; j < n; ++j) buf[j] = static_cast<Scalar>(values(static_cast<Eigen::Index>(j)));
    return push(channel, timestamp_ns, std::span<const Scalar>(buf.data(), n));
  }

  /// @brief Closes the step ending at `t_ns` and returns its observation (control thread; wait-free,
  /// no allocation). Throws `std::invalid_argument` when `t_ns` is not after the previous tick (a
  /// control-loop bug, not a sensor fault).
  const observation_type& tick(std::int64_t t_ns) {
    if (started_ && t_ns <= prev_t_)
      throw_invalid("lans::deploy::stream_observer::tick", "t_ns", t_ns,
                    "must be after the previous tick (" + std::to_string(prev_t_) + ")");
    for (int i = 0; i < n_channels; ++i) take(i, t_ns);
    obs_.actions = actions_;
    prev_t_ = t_ns;
    started_ = true;
    return obs_;
  }

  /// @brief Appends the action taken after the last tick to the history of the next observations.
  template <class Derived>
  void record_action(const Eigen::MatrixBase<Derived>& a) noexcept {
    if constexpr (HistoryK > 0) {
      for (int k = 0; k + 1 < HistoryK; ++k) actions_.col(k) = actions_.col(k + 1);
      for (int j = 0; j < ActionDim; ++j) actions_(j, HistoryK - 1) = static_cast<Scalar>(a(j));
    }
  }

  /// @brief Starts a new episode: the next tick is o_0; action history zero. Waiting readings stay
  /// (the next tick takes those stamped before it); counters stay.
  void reset() noexcept {
    started_ = false;
    prev_t_ = 0;
    actions_.setZero();
    obs_.values.setZero();
    obs_.imputed.setZero();
    obs_.actions.setZero();
    obs_.received.setConstant(false);
    obs_.delta.setConstant(0);
  }

  /// @brief The observation of the last tick.
  [[nodiscard]] const observation_type& observation() const noexcept { return obs_; }

  /// @brief Counters of `channel` (any thread; throws `std::invalid_argument` for a bad index).
  [[nodiscard]] channel_counters counters(int channel) const {
    if (channel < 0 || channel >= n_channels)
      throw_invalid("lans::deploy::stream_observer::counters", "channel", channel,
                    "must lie in [0, " + std::to_string(n_channels) + ")");
    const auto& c = ch_[idx(channel)];
    constexpr auto r = std::memory_order_relaxed;
    return {c.accepted.load(r),     c.non_finite.load(r), c.wrong_width.load(r),
            c.out_of_order.load(r), c.consumed.load(r),   c.reads.load(r),
            c.collapsed.load(r),    c.late.load(r),       c.overwritten.load(r)};
  }

  /// @brief Pushes refused because their channel does not exist.
  [[nodiscard]] std::uint64_t unknown_channel_count() const noexcept {
    return unknown_.load(std::memory_order_relaxed);
  }

 private:
  static constexpr std::size_t idx(int i) noexcept { return static_cast<std::size_t>(i); }

  struct slot {
    std::atomic<std::uint64_t> seq{0};
    std::atomic<std::int64_t> ts{0};
    std::unique_ptr<std::atomic<Scalar>[]> values;
  };

  struct channel_state {
    std::unique_ptr<slot[]> slots;
    // Written by the channel's writer only.
    std::atomic<std::uint64_t> head{0};
    std::atomic<std::int64_t> last_ts{0};
    std::atomic<std::uint64_t> accepted{0}, non_finite{0}, wrong_width{0}, out_of_order{0};
    // Written by the control thread only (atomic so that `counters`, and for `tail` the writer's
    // overwrite check, may read them from elsewhere).
    std::atomic<std::uint64_t> tail{0};
    std::atomic<std::uint64_t> consumed{0}, reads{0}, collapsed{0}, late{0}, overwritten{0};
  };

  static void bump(std::atomic<std::uint64_t>& a, std::uint64_t by) noexcept {
    a.store(a.load(std::memory_order_relaxed) + by, std::memory_order_relaxed);  // single writer
  }

  // Takes channel i's waiting readings stamped ≤ t: at most `capacity_` slot copies, no retry, so the
  // control thread never waits for a writer. A slot found mid-write or reused was overwritten by a
  // writer that lapped the ring: its reading is lost and counted.
  void take(int i, std::int64_t t) noexcept {
    auto& c = ch_[idx(i)];
    const auto cap = static_cast<std::uint64_t>(capacity_);
    const std::uint64_t head = c.head.load(std::memory_order_acquire);
    std::uint64_t tail = c.tail.load(std::memory_order_relaxed);  // only this thread stores tail
    if (head - tail > cap) {
      bump(c.overwritten, head - tail - cap);
      tail = head - cap;
    }
    const int off = Space::offset(i), dim = Space::channel_dim(i);
    std::uint64_t taken = 0, late = 0;
    for (; tail < head; ++tail) {
      const slot& s = c.slots[static_cast<std::size_t>(tail % cap)];
      const std::uint64_t want = 2 * (tail / cap) + 2;
      const std::uint64_t s1 = s.seq.load(std::memory_order_acquire);
      if (s1 != want) {
        bump(c.overwritten, 1);
        continue;
      }
      const std::int64_t ts = s.ts.load(std::memory_order_relaxed);
      for (int j = 0; j < dim; ++j)
        scratch_[j] = s.values[static_cast<std::size_t>(j)].load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (s.seq.load(std::memory_order_relaxed) != s1) {
        bump(c.overwritten, 1);
        continue;
      }
      if (ts > t) break;  // its step is still open: it waits for a later tick
      ++taken;
      if (started_ && ts <= prev_t_) ++late;
      for (int j = 0; j < dim; ++j) latest_[off + j] = scratch_[j];
    }
    c.tail.store(tail, std::memory_order_release);
    if (taken > 0) {
      obs_.received[i] = true;
      obs_.delta[i] = 0;
      for (int j = off; j < off + dim; ++j) obs_.values[j] = obs_.imputed[j] = latest_[j];
      bump(c.consumed, taken);
      bump(c.reads, 1);
      bump(c.collapsed, taken - 1);
      bump(c.late, late);
    } else {
      obs_.received[i] = false;
      // Never read at the first tick: δ = 1 (see the class); otherwise one more step without a reading.
      obs_.delta[i] = started_ ? obs_.delta[i] + 1 : 1;
      for (int j = off; j < off + dim; ++j) obs_.values[j] = Scalar(0);
    }
  }

  int capacity_;
  std::array<channel_state, static_cast<std::size_t>(n_channels)> ch_{};
  std::atomic<std::uint64_t> unknown_{0};
  bool started_ = false;
  std::int64_t prev_t_ = 0;
  Eigen::Matrix<Scalar, ActionDim, HistoryK> actions_{};
  Eigen::Matrix<Scalar, state_dim, 1> scratch_{}, latest_{};
  observation_type obs_{};
};

}  // namespace lans::deploy
