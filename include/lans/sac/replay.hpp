/// @file replay.hpp
/// @brief Sequence replay of whole rollouts of the target A[ω̃] (Sec. 3.2), sampled as B × L windows.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <memory>
#include <istream>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "lans/data/rollout.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/core/record_io.hpp"

namespace lans::sac {

namespace detail {
// The rollouts a batch's windows come from, as the noise policies read them (lans::window_history).
template <class Rollout>
class rollout_history final : public window_history<float> {
 public:
  std::vector<const Rollout*> sources;  // one per window; valid until those rollouts are evicted
  [[nodiscard]] int delta(int b, int channel, int frame) const override {
    return sources[static_cast<std::size_t>(b)]->delta(channel, frame);
  }
  [[nodiscard]] float value(int b, int coordinate, int frame) const override {
    return sources[static_cast<std::size_t>(b)]->imputed(coordinate, frame);
  }
  [[nodiscard]] episode_start start(int b) const override { return sources[static_cast<std::size_t>(b)]->start; }
};
}  // namespace detail

/// @brief A sampled training batch: L_w = burn_in + L + 1 observation steps per window, time-major.
template <class Space, int ActionDim, int HistoryK>
struct replay_batch {
  sequence_batch<float, Space> obs;                   ///< o_{s} … o_{s+L_w−1}, noise policies act on it
  Eigen::MatrixXf history;                            ///< action history rows of the network input
  Eigen::MatrixXf actions;                            ///< a_t per column (0 where padded)
  Eigen::Array<float, 1, Eigen::Dynamic> rewards;     ///< r_t per column
  Eigen::Array<float, 1, Eigen::Dynamic> terminated;  ///< 1 where the transition at t is absorbing
  Eigen::Array<float, 1, Eigen::Dynamic> mask;        ///< 1 where a transition t → t+1 is in the loss
  /// The rollouts the windows were cut from (`obs.history` points here).
  std::shared_ptr<detail::rollout_history<rollout<Space::dim, Space::n_channels, ActionDim, HistoryK>>> sources;
};

/// @brief Whole rollouts in arrival order, bounded by a capacity in frames (oldest leave first), and
/// sampling of B sub-trajectories of length L with validity masks for padding.
///
/// A window starts at a transition drawn uniformly over all stored transitions; the hidden state starts
/// at zero at the window's first step, after an optional burn-in prefix that is not in the loss.
template <class Space, int ActionDim, int HistoryK>
class sequence_replay {
 public:
  using rollout_type = lans::rollout<Space::dim, Space::n_channels, ActionDim, HistoryK>;  ///< stored unit
  using batch_type = replay_batch<Space, ActionDim, HistoryK>;                       ///< sampled unit

  /// @brief A buffer keeping at most `capacity_frames` observations (≥ 1).
  explicit sequence_replay(std::int64_t capacity_frames) : capacity_(capacity_frames) {
    if (capacity_frames < 1)
      throw_invalid("lans::sac::sequence_replay", "capacity", capacity_frames, "must be positive");
  }

  /// @brief Appends a rollout (at least one transition), evicting the oldest ones beyond capacity.
  void add(rollout_type r) {
    if (r.transitions() < 1)
      throw_invalid("lans::sac::sequence_replay::add", "transitions", 0, "must be at least 1");
    frames_ += r.transitions() + 1;
    rollouts_.push_back(std::move(r));
    while (frames_ > capacity_ && rollouts_.size() > 1) {
      frames_ -= rollouts_.front().transitions() + 1;
      rollouts_.pop_front();
    }
    rebuild_index();
  }

  /// @brief Observations stored.
  [[nodiscard]] std::int64_t frames() const noexcept { return frames_; }
  /// @brief Transitions stored.
  [[nodiscard]] std::int64_t transitions() const noexcept {
    return cumulative_.empty() ? 0 : cumulative_.back();
  }
  /// @brief Rollouts stored.
  [[nodiscard]] std::size_t size() const noexcept { return rollouts_.size(); }
  /// @brief Rollout i, oldest first.
  [[nodiscard]] const rollout_type& at(std::size_t i) const { return rollouts_.at(i); }

  /// @brief Fills `out` with B windows of L transitions (plus `burn_in` warm-up steps) drawn with `g`.
  void sample(int B, int L, int burn_in, rng& g, batch_type& out) const {
    if (transitions() == 0)
      throw_invalid("lans::sac::sequence_replay::sample", "transitions", 0, "must be positive");
    const int Lw = burn_in + L + 1;
    out.obs.resize(B, Lw);
    const Eigen::Index n = static_cast<Eigen::Index>(B) * Lw;
    out.history.setZero(HistoryK * ActionDim, n);
    out.actions.setZero(ActionDim, n);
    out.rewards.setZero(1, n);
    out.terminated.setZero(1, n);
    out.mask.setZero(1, n);
    out.obs.values.setZero();
    out.obs.imputed.setZero();
    out.obs.received.setConstant(false);
    out.obs.delta.setZero();
    // A fresh view when someone else still holds the previous batch's.
    if (!out.sources || out.sources.use_count() > 2)
      out.sources = std::make_shared<detail::rollout_history<rollout_type>>();
    out.sources->sources.resize(static_cast<std::size_t>(B));
    out.obs.history = out.sources;
    out.obs.window_start.resize(static_cast<std::size_t>(B));
    for (int b = 0; b < B; ++b) {
      const auto pick = static_cast<std::int64_t>(
          lans::random::uniform_index(g, static_cast<std::uint64_t>(transitions())));
      const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), pick);
      const std::size_t ri = static_cast<std::size_t>(it - cumulative_.begin());
      const rollout_type& r = rollouts_[ri];
      const int s = static_cast<int>(pick - (ri == 0 ? 0 : cumulative_[ri - 1]));
      const int w = std::max(0, s - burn_in);  // window start; steps before s only warm the hidden state
      const int T = r.transitions();
      out.sources->sources[static_cast<std::size_t>(b)] = &r;
      out.obs.window_start[static_cast<std::size_t>(b)] = w;
      if (w == 0) {
        // Before the episode: ⊥ = 0, and δ_0 − 1 where a stationary start found the channel unread.
        out.obs.prefix_imputed.col(b).setZero();
        out.obs.prefix_delta.col(b) = (r.delta.col(0) - 1).max(0);
      } else {
        out.obs.prefix_imputed.col(b) = r.imputed.col(w - 1);
        out.obs.prefix_delta.col(b) = r.delta.col(w - 1);
      }
      for (int t = 0; t < Lw; ++t) {
        const int f = w + t;  // frame in the rollout
        if (f > T) break;     // padding: zeros, mask 0
        const Eigen::Index c = out.obs.column(t, b);
        out.obs.imputed.col(c) = r.imputed.col(f);
        out.obs.received.col(c) = r.received.col(f);
        out.obs.delta.col(c) = r.delta.col(f);
        for (int i = 0; i < Space::n_channels; ++i) {
          if (out.obs.received(i, c)) {
            out.obs.values.col(c).segment(Space::offset(i), Space::channel_dim(i)) =
                r.imputed.col(f).segment(Space::offset(i), Space::channel_dim(i));
          }
        }
        if constexpr (HistoryK * ActionDim > 0) out.history.col(c) = r.history.col(f);
        if (f < T) {
          out.actions.col(c) = r.actions.col(f);
          out.rewards(c) = r.rewards(f);
          out.terminated(c) = (r.terminated && f == T - 1) ? 1.f : 0.f;
          // In the loss: transitions from s on, within the L steps after the burn-in.
          const int rel = f - s;
          out.mask(c) = (rel >= 0 && rel < L) ? 1.f : 0.f;
        }
      }
    }
  }

  /// @brief Version of the RPLY record.
  static constexpr std::uint32_t record_version = 2;

  /// @brief Writes every rollout as one RPLY record (for checkpoints).
  void save(std::ostream& out) const {
    std::ostringstream os;
    write(os, capacity_);
    write(os, static_cast<std::uint64_t>(rollouts_.size()));
    for (const auto& r : rollouts_) {
      write(os, static_cast<std::int64_t>(r.transitions()));
      write(os, static_cast<std::uint8_t>(r.terminated));
      write(os, static_cast<std::uint8_t>(r.start));
      write_block(os, r.imputed);
      write_block(os, r.received);
      write_block(os, r.delta);
      write_block(os, r.history);
      write_block(os, r.actions);
      write_block(os, r.rewards);
    }
    write_record(out, make_tag("RPLY"), record_version, os.str());
  }
  /// @brief Replaces the contents with what save() wrote; throws `record_error` (or
  /// `std::runtime_error`) on a corrupt or short record, and then leaves the replay unchanged.
  void load(std::istream& in) {
    std::istringstream is(read_record(in, make_tag("RPLY"), record_version, "lans::sac::sequence_replay::load"));
    std::deque<rollout_type> loaded;
    std::int64_t cap = 0;
    std::uint64_t count = 0;
    read(is, cap);
    read(is, count);
    if (cap < 1 || count > (std::uint64_t{1} << 32))
      throw std::runtime_error("lans::sac::sequence_replay::load: corrupt header");
    for (std::uint64_t k = 0; k < count; ++k) {
      rollout_type r;
      std::int64_t T = 0;
      std::uint8_t term = 0;
      read(is, T);
      read(is, term);
      std::uint8_t start = 0;
      read(is, start);
      if (start > 1) throw std::runtime_error("lans::sac::sequence_replay::load: corrupt episode start");
      r.start = start == 0 ? episode_start::all_read : episode_start::stationary;
      if (T < 1 || T > (std::int64_t{1} << 31))
        throw std::runtime_error("lans::sac::sequence_replay::load: corrupt rollout length");
      r.terminated = term != 0;
      read_block(is, r.imputed, T + 1);
      read_block(is, r.received, T + 1);
      read_block(is, r.delta, T + 1);
      read_block(is, r.history, T + 1);
      read_block(is, r.actions, T);
      read_block(is, r.rewards, T);
      loaded.push_back(std::move(r));
    }
    if (is.peek() != std::char_traits<char>::eof())
      throw std::runtime_error("lans::sac::sequence_replay::load: trailing bytes after the last rollout");
    capacity_ = cap;
    rollouts_ = std::move(loaded);
    frames_ = 0;
    for (const auto& r : rollouts_) frames_ += r.transitions() + 1;
    rebuild_index();
  }

 private:
  void rebuild_index() {
    cumulative_.resize(rollouts_.size());
    std::int64_t acc = 0;
    for (std::size_t i = 0; i < rollouts_.size(); ++i) cumulative_[i] = acc += rollouts_[i].transitions();
  }
  template <class V>
  static void write(std::ostream& os, const V& v) {
    os.write(reinterpret_cast<const char*>(&v), sizeof(V));
  }
  template <class V>
  static void read(std::istream& is, V& v) {
    if (!is.read(reinterpret_cast<char*>(&v), sizeof(V)))
      throw std::runtime_error("lans::sac::sequence_replay::load: truncated");
  }
  template <class M>
  static void write_block(std::ostream& os, const M& m) {
    os.write(reinterpret_cast<const char*>(m.data()),
             static_cast<std::streamsize>(sizeof(typename M::Scalar) * m.size()));
  }
  template <class M>
  static void read_block(std::istream& is, M& m, std::int64_t cols) {
    static_assert(M::RowsAtCompileTime != Eigen::Dynamic, "rollout blocks have fixed row counts");
    m.resize(M::RowsAtCompileTime, static_cast<Eigen::Index>(cols));
    if (!is.read(reinterpret_cast<char*>(m.data()),
                 static_cast<std::streamsize>(sizeof(typename M::Scalar) * m.size())))
      throw std::runtime_error("lans::sac::sequence_replay::load: truncated rollout");
  }

  std::int64_t capacity_;
  std::int64_t frames_ = 0;
  std::deque<rollout_type> rollouts_;
  std::vector<std::int64_t> cumulative_;
};

}  // namespace lans::sac
