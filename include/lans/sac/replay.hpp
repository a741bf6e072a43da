/// @file replay.hpp
/// @brief Sequence replay of whole rollouts of the target A[ω̃] (Sec. 3.2), sampled as B × L windows.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lans/core/archive.hpp"
#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/core/record_io.hpp"
#include "lans/data/rollout.hpp"
#include "lans/data/sequence_batch.hpp"

namespace lans {

/// @brief The episode starts a ROLL record may hold.
template <>
struct archive_enum<episode_start> {
  static constexpr episode_start min = episode_start::all_read;    ///< the first
  static constexpr episode_start max = episode_start::stationary;  ///< the last
};

}  // namespace lans

namespace lans::sac {

namespace detail {

// The ROLL record of one rollout: its identity, T, the end flag, the start, then each member at its
// stored width; on read every member's shape must be the one T gives (T + 1 observations, T steps).
template <class Rollout>
struct rollout_record {
  std::int64_t id;
  Rollout* r;

  template <Archive Ar>
  void serialize(Ar& ar) {
    auto& x = const_cast<std::remove_const_t<Rollout>&>(*r);  // written only when reading
    std::int32_t T = x.transitions();
    ar(field("identity", id), field("transitions", T), field("terminated", x.terminated),
       field("start", x.start));
    if constexpr (Ar::is_reading) {
      if (T < 1) ar.fail("T = " + std::to_string(T) + " (a rollout has at least one transition; corrupt)");
      // Each member's shape must follow from T (checked as it is read), and no larger than what is left.
      if (static_cast<std::uint64_t>(T) > ar.remaining()) ar.fail("T = " + std::to_string(T) + " (corrupt)");
      x.imputed.resize(Eigen::NoChange, T + 1);
      x.received.resize(Eigen::NoChange, T + 1);
      x.delta.resize(Eigen::NoChange, T + 1);
      x.history.resize(Eigen::NoChange, T + 1);
      x.actions.resize(Eigen::NoChange, T);
      x.rewards.resize(Eigen::NoChange, T);
    }
    ar(field("imputed", same_shape(x.imputed)), field("received", same_shape(x.received)),
       field("delta", same_shape(x.delta)), field("history", same_shape(x.history)),
       field("actions", same_shape(x.actions)), field("rewards", same_shape(x.rewards)));
  }
};

}  // namespace detail

/// @brief A sampled training batch: L_w = burn_in + L + 1 observation steps per window, time-major.
template <class Space, int ActionDim, int HistoryK>
struct replay_batch {
  sequence_batch<float, Space> obs;                ///< o_{s} … o_{s+L_w−1}, noise policies act on it
  Eigen::MatrixXf history;                         ///< the windows' raw action histories (rollout::history)
  Eigen::MatrixXf actions;                         ///< a_t per column (0 where padded)
  Eigen::Array<float, 1, Eigen::Dynamic> rewards;  ///< r_t per column
  Eigen::Array<float, 1, Eigen::Dynamic> terminated;  ///< 1 where the transition at t is absorbing
  Eigen::Array<float, 1, Eigen::Dynamic> mask;        ///< 1 where a transition t → t+1 is in the loss
  /// The rollout each window was cut from: pointers into the replay, valid until it next changes.
  std::vector<const rollout<Space::dim, Space::n_channels, ActionDim, HistoryK>*> sources;
  std::vector<int> window_start;  ///< the frame of each window's first step in its rollout
};

/// @brief The recordings behind a sampled batch's windows as a noise policy reads them (a
/// `WindowHistory`): the replay's rollouts, and `Law`'s renewal processes (anything with
/// `sample_interval(i, g)`, e.g. the target AMDP) for what lies before a stationary episode start.
///
/// A view: it holds references to the batch and the law, and the batch's rollout pointers, valid until
/// the replay next changes.
template <class Batch, class Law>
class replay_window_history {
 public:
  static constexpr bool available = true;  ///< recordings behind the windows
  /// @brief The view of `batch`'s windows, with `law` for intervals before an episode.
  replay_window_history(const Batch& batch, const Law& law) : batch_(&batch), law_(&law) {}
  /// @brief δ of channel i at frame f of window b's rollout.
  [[nodiscard]] int delta(int b, int i, int f) const { return source(b).delta(i, f); }
  /// @brief Hold-last value of flat coordinate j at frame f of window b's rollout.
  [[nodiscard]] float value(int b, int j, int f) const { return source(b).imputed(j, f); }
  /// @brief What window b's rollout showed at its first frame.
  [[nodiscard]] episode_start start(int b) const { return source(b).start; }
  /// @brief The frame of window b's first step.
  [[nodiscard]] int window_start(int b) const { return batch_->window_start[static_cast<std::size_t>(b)]; }
  /// @brief An interval of channel i's renewal process.
  [[nodiscard]] int pre_episode_interval(int i, rng& g) const { return law_->sample_interval(i, g); }

 private:
  [[nodiscard]] const auto& source(int b) const { return *batch_->sources[static_cast<std::size_t>(b)]; }
  const Batch* batch_;
  const Law* law_;
};

/// @brief Whole rollouts in arrival order, bounded by a capacity in frames (oldest leave first), and
/// sampling of B sub-trajectories of length L with validity masks for padding.
///
/// A window starts at a transition drawn uniformly over all stored transitions; the hidden state starts
/// at zero at the window's first step, after an optional burn-in prefix that is not in the loss
/// (docs/paper-readings.md §14).
template <class Space, int ActionDim, int HistoryK>
class sequence_replay {
 public:
  using rollout_type = lans::rollout<Space::dim, Space::n_channels, ActionDim, HistoryK>;  ///< stored unit
  using batch_type = replay_batch<Space, ActionDim, HistoryK>;                             ///< sampled unit
  /// @brief What a ROLL record archives: a rollout with its identity (`{id, &rollout}`).
  using rollout_record_view = detail::rollout_record<const rollout_type>;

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
      ++first_id_;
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
  /// @brief Capacity in frames.
  [[nodiscard]] std::int64_t capacity() const noexcept { return capacity_; }
  /// @brief Identity of at(0): the number of rollouts evicted so far (rollouts are numbered 0, 1, …
  /// in the order they were added, which is what checkpoint segments record).
  [[nodiscard]] std::int64_t first_id() const noexcept { return first_id_; }
  /// @brief Identity the next added rollout gets: rollouts added so far.
  [[nodiscard]] std::int64_t next_id() const noexcept {
    return first_id_ + static_cast<std::int64_t>(rollouts_.size());
  }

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
    out.sources.resize(static_cast<std::size_t>(B));
    out.window_start.resize(static_cast<std::size_t>(B));
    for (int b = 0; b < B; ++b) {
      const auto pick = static_cast<std::int64_t>(
          lans::random::uniform_index(g, static_cast<std::uint64_t>(transitions())));
      const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), pick);
      const std::size_t ri = static_cast<std::size_t>(it - cumulative_.begin());
      const rollout_type& r = rollouts_[ri];
      const int s = static_cast<int>(pick - (ri == 0 ? 0 : cumulative_[ri - 1]));
      const int w = std::max(0, s - burn_in);  // window start; steps before s only warm the hidden state
      const int T = r.transitions();
      out.sources[static_cast<std::size_t>(b)] = &r;
      out.window_start[static_cast<std::size_t>(b)] = w;
      if (w == 0) {
        // Before the episode: ⊥ = 0, and δ_0 − 1 where a stationary start found the channel unread
        // (docs/paper-readings.md §3, §4).
        out.obs.prefix_imputed.col(b).setZero();
        out.obs.prefix_delta.col(b) = (r.delta.col(0).template cast<int>() - 1).max(0);
      } else {
        out.obs.prefix_imputed.col(b) = r.imputed.col(w - 1);
        out.obs.prefix_delta.col(b) = r.delta.col(w - 1).template cast<int>();
      }
      for (int t = 0; t < Lw; ++t) {
        const int f = w + t;  // frame in the rollout
        if (f > T) break;     // padding: zeros, mask 0
        const Eigen::Index c = out.obs.column(t, b);
        out.obs.imputed.col(c) = r.imputed.col(f);
        out.obs.received.col(c) = r.received.col(f);
        out.obs.delta.col(c) = r.delta.col(f).template cast<int>();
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

  /// @brief Version of a ROLL record (one rollout; 3: the archive's fields).
  static constexpr std::uint32_t rollout_record_version = 3;

  /// @brief Payload bytes of the ROLL record of `r` (counted by the archive that writes it).
  [[nodiscard]] static std::uint64_t rollout_record_size(const rollout_type& r) {
    return archived_size(rollout_record_view{0, &r});
  }

  /// @brief Writes `r` as one ROLL record carrying its identity `id`, streamed from the rollout's own
  /// storage (no copy); returns the record's checksum.
  static std::uint64_t write_rollout(std::ostream& os, const rollout_type& r, std::int64_t id) {
    return write_archive_record(os, make_tag("ROLL"), rollout_record_version, rollout_record_view{id, &r});
  }

  /// @brief Reads one ROLL record, which must carry identity `id`; throws `record_error` naming
  /// `where`, the rollout and the field on a corrupt, short or foreign record. If `sum` is given it
  /// receives the stored checksum.
  [[nodiscard]] static rollout_type read_rollout(std::istream& is, std::int64_t id, std::string_view where,
                                                 std::uint64_t* sum = nullptr) {
    rollout_type r;
    detail::rollout_record<rollout_type> rec{id, &r};
    read_archive_record(is, make_tag("ROLL"), rollout_record_version,
                        lans::detail::at_where(where) + "rollout " + std::to_string(id), rec, sum);
    if (rec.id != id)
      throw record_error(lans::detail::at_where(where) + "rollout " + std::to_string(id) +
                         ": the record is rollout " + std::to_string(rec.id) +
                         " (segment out of order or foreign)");
    return r;
  }

  /// @brief Replaces the contents by `rollouts`, the first of which has identity `first_id` (what a
  /// checkpoint's segments hold); throws `record_error` if they exceed the capacity as `add` would
  /// never leave them.
  void restore(std::int64_t first_id, std::deque<rollout_type> rollouts) {
    std::int64_t frames = 0;
    for (const auto& r : rollouts) frames += r.transitions() + 1;
    if (first_id < 0 || (frames > capacity_ && rollouts.size() > 1)) {
      throw record_error("lans::sac::sequence_replay::restore: " + std::to_string(rollouts.size()) +
                         " rollouts of " + std::to_string(frames) + " frames from rollout " +
                         std::to_string(first_id) + " do not fit a replay of capacity " +
                         std::to_string(capacity_) + " (a checkpoint of another configuration?)");
    }
    first_id_ = first_id;
    rollouts_ = std::move(rollouts);
    frames_ = frames;
    rebuild_index();
  }

 private:
  void rebuild_index() {
    cumulative_.resize(rollouts_.size());
    std::int64_t acc = 0;
    for (std::size_t i = 0; i < rollouts_.size(); ++i) cumulative_[i] = acc += rollouts_[i].transitions();
  }
  std::int64_t capacity_;
  std::int64_t frames_ = 0;
  std::int64_t first_id_ = 0;
  std::deque<rollout_type> rollouts_;
  std::vector<std::int64_t> cumulative_;
};

}  // namespace lans::sac
