/// @file batch_halves.hpp
/// @brief How the backbone runs a sequence batch: an even batch as two halves of B/2 sequences, one a thread.
#pragma once

#include <Eigen/Core>

#include "lans/nn/parallel.hpp"
#include "lans/nn/types.hpp"

// In detail/: the backbone is its only user, and which columns a half holds is that executor's choice,
// not a layout of types.hpp that callers could rely on; a public header would make it one.
namespace lans::nn::detail {

/// @brief The split of one batch of B sequences (time-major, column t*B + b) into shards run side by side.
///
/// An even B gives two shards, shard s holding sequences [s*B/2, (s+1)*B/2) in its own time-major
/// order (column t*B/2 + b); an odd B gives one shard, the batch itself. The split depends only on B,
/// never on the thread count, so the shards' results do not depend on it either. A matrix of one
/// column per sequence (an initial state, its gradient) splits as a batch of one step. Default: no
/// batch (batch() 0), one shard.
template <class T>
class batch_halves {
 public:
  /// @brief Shards a batch can have; per-shard buffers are arrays of this many.
  static constexpr int max_count = 2;

  /// @brief Splits batches of `batch` sequences from now on (batch > 0).
  void plan(index batch) noexcept {
    batch_ = batch;
    count_ = batch % 2 == 0 ? 2 : 1;
  }
  /// @brief Sequences of the whole batch (0 before the first plan()).
  [[nodiscard]] index batch() const noexcept { return batch_; }
  /// @brief Shards: 2 for an even batch, 1 for an odd one.
  [[nodiscard]] int count() const noexcept { return count_; }
  /// @brief Sequences of each shard.
  [[nodiscard]] index shard_batch() const noexcept { return batch_ / count_; }

  /// @brief dst = shard s's columns of the time-major src, in the shard's order (all of src with one shard).
  template <class Src, class Dst>
  void split(int s, const Eigen::DenseBase<Src>& src, Dst& dst) const {
    if (count_ == 1) {
      dst = src.derived();
      return;
    }
    const index hb = batch_ / 2, steps = src.cols() / batch_, c0 = s * hb;
    dst.resize(src.rows(), steps * hb);
    for (index t = 0; t < steps; ++t) dst.middleCols(t * hb, hb) = src.middleCols(t * batch_ + c0, hb);
  }

  /// @brief Shard s of src without a copy where there is one shard: src itself, else split into buf.
  ///
  /// The result views src or buf, so it is valid while both are. Not copying keeps a one-shard pass
  /// reading the caller's own memory, as a pass without shards would.
  [[nodiscard]] Eigen::Ref<const matrix<T>> part(int s, const Eigen::Ref<const matrix<T>>& src,
                                                 matrix<T>& buf) const {
    if (count_ == 1) return src;
    split(s, src, buf);
    return buf;
  }
  /// @brief Shard s of an optional argument (a mask, an initial state): null stays null, else as part().
  template <class M>
  [[nodiscard]] const M* part(int s, const M* src, M& buf) const {
    if (src == nullptr || count_ == 1) return src;
    split(s, *src, buf);
    return &buf;
  }

  /// @brief Shard s's columns (in its order) into their place in the time-major dst.
  ///
  /// With two shards dst must already have the whole batch's size; with one, dst = src.
  template <class Src, class Dst>
  void merge(int s, const Eigen::DenseBase<Src>& src, Dst& dst) const {
    if (count_ == 1) {
      dst = src.derived();
      return;
    }
    const index hb = batch_ / 2, steps = src.cols() / hb, c0 = s * hb;
    for (index t = 0; t < steps; ++t) dst.middleCols(t * batch_ + c0, hb) = src.middleCols(t * hb, hb);
  }

  /// @brief dst (already of the whole batch's size) from every shard's part(s), step by step.
  template <class Dst, class Part>
  void gather(Dst& dst, Part&& part) const {
    if (count_ == 1) {
      dst = part(0);
      return;
    }
    const index hb = batch_ / 2;
    for (index t = 0; t < dst.cols() / batch_; ++t) {
      for (int s = 0; s < 2; ++s) dst.middleCols(t * batch_ + s * hb, hb) = part(s).middleCols(t * hb, hb);
    }
  }

  /// @brief f(s) for every shard: the two on two threads under OpenMP (parallel_invoke), one directly.
  ///
  /// One shard runs outside any parallel region, so its own column-wise work may still use both cores.
  template <class F>
  void run(F&& f) const {
    if (count_ == 1) {
      f(0);
      return;
    }
    parallel_invoke([&] { f(0); }, [&] { f(1); });
  }

  /// @brief run() for a backward pass: f(s, g) adds shard s's parameter gradients at g (null: none wanted).
  ///
  /// The first shard adds into grads, the second into `second`, which is then added to grads: the shards
  /// may run concurrently, so they cannot add into one vector. `second` is the caller's scratch, zeroed
  /// here, so that passes run in turn can share it.
  template <class F>
  void run_accumulating(vector<T>& grads, vector<T>& second, bool params, F&& f) const {
    if (count_ == 1) {
      f(0, params ? grads.data() : nullptr);
      return;
    }
    if (params) second.setZero(grads.size());
    parallel_invoke([&] { f(0, params ? grads.data() : nullptr); },
                    [&] { f(1, params ? second.data() : nullptr); });
    if (params)
      parallel_cols(grads.size(), [&](index i, index n) { grads.segment(i, n) += second.segment(i, n); });
  }

 private:
  index batch_ = 0;
  int count_ = 1;
};

}  // namespace lans::nn::detail
