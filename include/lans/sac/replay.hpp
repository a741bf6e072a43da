/// @file replay.hpp
/// @brief Sequence replay of whole rollouts of the target A[ω̃] (Sec. 3.2), sampled as B × L windows.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <deque>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "lans/core/error.hpp"
#include "lans/core/random.hpp"
#include "lans/core/record_io.hpp"
#include "lans/data/rollout.hpp"
#include "lans/data/sequence_batch.hpp"

namespace lans::sac {

/// @brief A sampled training batch: L_w = burn_in + L + 1 observation steps per window, time-major.
template <class Space, int ActionDim, int HistoryK>
struct replay_batch {
  sequence_batch<float, Space> obs;                   ///< o_{s} … o_{s+L_w−1}, noise policies act on it
  Eigen::MatrixXf history;                            ///< action history rows of the network input
  Eigen::MatrixXf actions;                            ///< a_t per column (0 where padded)
  Eigen::Array<float, 1, Eigen::Dynamic> rewards;     ///< r_t per column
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

  /// @brief Version of the RPLY record (capacity, first identity, count; the ROLL records follow it).
  static constexpr std::uint32_t record_version = 2;
  /// @brief Version of a ROLL record (one rollout).
  static constexpr std::uint32_t rollout_record_version = 2;

  /// @brief Payload bytes of the ROLL record of `r`.
  [[nodiscard]] static std::uint64_t rollout_record_size(const rollout_type& r) {
    const auto T = static_cast<std::uint64_t>(r.transitions());
    return roll_head + (T + 1) * frame_bytes + T * step_bytes;
  }

  /// @brief Writes `r` as one ROLL record carrying its identity `id`, streamed from the rollout's own
  /// storage (no copy); returns the record's checksum.
  static std::uint64_t write_rollout(std::ostream& os, const rollout_type& r, std::int64_t id) {
    record_writer w(os, make_tag("ROLL"), rollout_record_version, rollout_record_size(r));
    w.add_value(id);
    w.add_value(static_cast<std::int32_t>(r.transitions()));
    w.add_value(static_cast<std::uint8_t>(r.terminated));
    w.add_value(static_cast<std::uint8_t>(r.start == episode_start::stationary));
    add_block(w, r.imputed);
    add_block(w, r.received);
    add_block(w, r.delta);
    add_block(w, r.history);
    add_block(w, r.actions);
    add_block(w, r.rewards);
    w.finish();
    return w.checksum();
  }

  /// @brief Reads one ROLL record, which must carry identity `id`; throws `record_error` naming
  /// `where` on a corrupt, short or foreign record. If `sum` is given it receives the stored checksum.
  [[nodiscard]] static rollout_type read_rollout(std::istream& is, std::int64_t id, std::string_view where,
                                                 std::uint64_t* sum = nullptr) {
    const std::string w(where);
    const std::string p = read_record(is, make_tag("ROLL"), rollout_record_version, where, sum);
    const auto fail = [&](const std::string& what) -> void {
      throw record_error(w + ": rollout " + std::to_string(id) + ": " + what);
    };
    if (p.size() < roll_head) fail("record shorter than its header");
    std::int64_t got = 0;
    std::int32_t T = 0;
    std::uint8_t term = 0;
    std::memcpy(&got, p.data(), 8);
    std::memcpy(&T, p.data() + 8, 4);
    std::memcpy(&term, p.data() + 12, 1);
    std::uint8_t start = 0;
    std::memcpy(&start, p.data() + 13, 1);
    if (got != id)
      fail("the record is rollout " + std::to_string(got) + " (segment out of order or foreign)");
    if (T < 1 || term > 1 || start > 1) fail("corrupt header (T = " + std::to_string(T) + ")");
    const auto Tu = static_cast<std::uint64_t>(T);
    if (p.size() != roll_head + (Tu + 1) * frame_bytes + Tu * step_bytes)
      fail(std::to_string(p.size()) + " payload bytes do not match T = " + std::to_string(T));
    // A byte other than 0 or 1 is not a bool: refuse it rather than hold an invalid value.
    const auto* flags = reinterpret_cast<const unsigned char*>(p.data() + roll_head + (Tu + 1) * float_frame);
    for (std::uint64_t k = 0; k < (Tu + 1) * Space::n_channels; ++k)
      if (flags[k] > 1) fail("corrupt received flag");
    rollout_type r;
    r.terminated = term != 0;
    r.start = start != 0 ? episode_start::stationary : episode_start::all_read;
    std::size_t at = roll_head;
    take_block(p, at, r.imputed, T + 1);
    take_block(p, at, r.received, T + 1);
    take_block(p, at, r.delta, T + 1);
    take_block(p, at, r.history, T + 1);
    take_block(p, at, r.actions, T);
    take_block(p, at, r.rewards, T);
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

  /// @brief Writes the whole replay: an RPLY record (capacity, first identity, count), then one ROLL
  /// record per rollout, streamed without copying the replay.
  void save(std::ostream& out) const {
    record_writer w(out, make_tag("RPLY"), record_version, 24);
    w.add_value(capacity_);
    w.add_value(first_id_);
    w.add_value(static_cast<std::uint64_t>(rollouts_.size()));
    w.finish();
    for (std::size_t i = 0; i < rollouts_.size(); ++i)
      write_rollout(out, rollouts_[i], first_id_ + static_cast<std::int64_t>(i));
  }
  /// @brief Replaces the contents with what save() wrote; throws `record_error` on a corrupt or short
  /// record, and then leaves the replay unchanged.
  void load(std::istream& in) {
    constexpr const char* where = "lans::sac::sequence_replay::load";
    const std::string h = read_record(in, make_tag("RPLY"), record_version, where);
    if (h.size() != 24)
      throw record_error(std::string(where) + ": record RPLY has " + std::to_string(h.size()) +
                         " bytes, expected 24");
    std::int64_t cap = 0, first = 0;
    std::uint64_t count = 0;
    std::memcpy(&cap, h.data(), 8);
    std::memcpy(&first, h.data() + 8, 8);
    std::memcpy(&count, h.data() + 16, 8);
    if (cap < 1 || first < 0 || count > (std::uint64_t{1} << 32))
      throw record_error(std::string(where) + ": corrupt RPLY header");
    std::deque<rollout_type> loaded;
    for (std::uint64_t k = 0; k < count; ++k)
      loaded.push_back(read_rollout(in, first + static_cast<std::int64_t>(k), where));
    sequence_replay next(cap);
    next.restore(first, std::move(loaded));
    *this = std::move(next);
  }

 private:
  void rebuild_index() {
    cumulative_.resize(rollouts_.size());
    std::int64_t acc = 0;
    for (std::size_t i = 0; i < rollouts_.size(); ++i) cumulative_[i] = acc += rollouts_[i].transitions();
  }
  // Bytes of one observation's members and one transition's, as write_rollout lays them out.
  static constexpr std::uint64_t roll_head = 8 + 4 + 1 + 1;
  static constexpr std::uint64_t float_frame = sizeof(float) * Space::dim;
  static constexpr std::uint64_t frame_bytes = float_frame + sizeof(bool) * Space::n_channels +
                                               sizeof(typename rollout_type::delta_type) * Space::n_channels +
                                               sizeof(float) * HistoryK * ActionDim;
  static constexpr std::uint64_t step_bytes = sizeof(float) * ActionDim + sizeof(float);
  static_assert(sizeof(bool) == 1, "received flags are stored as one byte each");

  template <class M>
  static void add_block(record_writer& w, const M& m) {
    w.add(m.data(), sizeof(typename M::Scalar) * static_cast<std::size_t>(m.size()));
  }
  template <class M>
  static void take_block(const std::string& p, std::size_t& at, M& m, std::int64_t cols) {
    static_assert(M::RowsAtCompileTime != Eigen::Dynamic, "rollout blocks have fixed row counts");
    m.resize(M::RowsAtCompileTime, static_cast<Eigen::Index>(cols));
    const std::size_t n = sizeof(typename M::Scalar) * static_cast<std::size_t>(m.size());
    if (n > 0) std::memcpy(static_cast<void*>(m.data()), p.data() + at, n);
    at += n;
  }

  std::int64_t capacity_;
  std::int64_t frames_ = 0;
  std::int64_t first_id_ = 0;
  std::deque<rollout_type> rollouts_;
  std::vector<std::int64_t> cumulative_;
};

}  // namespace lans::sac
