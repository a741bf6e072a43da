#include "lans/nn/detail/batch_halves.hpp"

#include <doctest/doctest.h>

#include <atomic>
#include <vector>

using idx = lans::nn::index;
using lans::nn::matrix;
using lans::nn::row_mask;
using lans::nn::vector;
using lans::nn::detail::batch_halves;

namespace {

// A time-major batch whose entry says where it came from: row r, step t, sequence b -> 1000 r + 10 t + b.
template <class T>
matrix<T> labelled(idx rows, idx steps, idx batch) {
  matrix<T> m(rows, steps * batch);
  for (idx r = 0; r < rows; ++r) {
    for (idx t = 0; t < steps; ++t) {
      for (idx b = 0; b < batch; ++b) m(r, t * batch + b) = T(1000 * r + 10 * t + b);
    }
  }
  return m;
}

}  // namespace

TEST_CASE_TEMPLATE("batch_halves: an even batch is two shards of B/2, an odd batch one", T, float, double) {
  batch_halves<T> h;
  CHECK(h.batch() == 0);
  CHECK(h.count() == 1);
  h.plan(6);
  CHECK(h.batch() == 6);
  CHECK(h.count() == 2);
  CHECK(h.shard_batch() == 3);
  h.plan(5);
  CHECK(h.count() == 1);
  CHECK(h.shard_batch() == 5);
  h.plan(1);
  CHECK(h.count() == 1);
  CHECK(batch_halves<T>::max_count == 2);
}

TEST_CASE_TEMPLATE("batch_halves: shard s holds sequences [s B/2, (s+1) B/2), time-major", T, float, double) {
  const idx steps = 3, batch = 4;
  const matrix<T> x = labelled<T>(2, steps, batch);
  batch_halves<T> h;
  h.plan(batch);
  for (int s = 0; s < 2; ++s) {
    matrix<T> part;
    h.split(s, x, part);
    REQUIRE(part.rows() == 2);
    REQUIRE(part.cols() == steps * 2);
    for (idx r = 0; r < 2; ++r) {
      for (idx t = 0; t < steps; ++t) {
        for (idx b = 0; b < 2; ++b) CHECK(part(r, t * 2 + b) == T(1000 * r + 10 * t + (s * 2 + b)));
      }
    }
  }
}

TEST_CASE_TEMPLATE("batch_halves: split then merge or gather returns the matrix exactly", T, float, double) {
  for (const idx batch : {1, 2, 3, 8}) {
    CAPTURE(batch);
    const matrix<T> x = matrix<T>::Random(5, 7 * batch);
    batch_halves<T> h;
    h.plan(batch);
    matrix<T> parts[2];
    for (int s = 0; s < h.count(); ++s) h.split(s, x, parts[s]);
    matrix<T> merged = matrix<T>::Constant(5, x.cols(), T(-7));
    for (int s = 0; s < h.count(); ++s) h.merge(s, parts[s], merged);
    CHECK(merged == x);
    matrix<T> gathered = matrix<T>::Constant(5, x.cols(), T(-7));
    h.gather(gathered, [&](int s) -> const matrix<T>& { return parts[s]; });
    CHECK(gathered == x);
  }
}

TEST_CASE_TEMPLATE("batch_halves: a per-sequence matrix and a mask split as the batch does", T, float,
                   double) {
  batch_halves<T> h;
  h.plan(4);
  // One column per sequence (an initial state): a batch of one step.
  const matrix<T> h0 = labelled<T>(3, 1, 4);
  matrix<T> second;
  h.split(1, h0, second);
  CHECK(second == h0.middleCols(2, 2));
  row_mask<T> mask(1, 8);
  mask << 1, 1, 0, 1, 1, 0, 0, 0;
  row_mask<T> buf;
  const row_mask<T>* m1 = h.part(1, &mask, buf);
  REQUIRE(m1 == &buf);
  REQUIRE(buf.size() == 4);
  CHECK(buf(0) == T(0));
  CHECK(buf(1) == T(1));
  CHECK(buf(2) == T(0));
  CHECK(buf(3) == T(0));
  CHECK(h.part(0, static_cast<const row_mask<T>*>(nullptr), buf) == nullptr);
}

TEST_CASE_TEMPLATE("batch_halves: with one shard part() is the caller's memory, not a copy", T, float,
                   double) {
  const matrix<T> x = matrix<T>::Random(2, 9);
  matrix<T> buf;
  batch_halves<T> h;
  h.plan(3);
  CHECK(h.part(0, x, buf).data() == x.data());
  CHECK(buf.size() == 0);
  const matrix<T>* p = h.part(0, &x, buf);
  CHECK(p == &x);
  h.plan(2);
  const matrix<T> y = matrix<T>::Random(2, 6);
  const Eigen::Ref<const matrix<T>> second = h.part(1, y, buf);
  CHECK(second.data() == buf.data());
  CHECK(matrix<T>(second) == (matrix<T>(2, 3) << y.col(1), y.col(3), y.col(5)).finished());
}

TEST_CASE_TEMPLATE("batch_halves: run calls each shard once", T, float, double) {
  for (const idx batch : {3, 4}) {
    batch_halves<T> h;
    h.plan(batch);
    std::atomic<int> calls[2] = {0, 0};
    h.run([&](int s) { ++calls[s]; });
    CHECK(calls[0].load() == 1);
    CHECK(calls[1].load() == (batch % 2 == 0 ? 1 : 0));
  }
}

TEST_CASE_TEMPLATE("batch_halves: run_accumulating adds the second shard's gradients after the first's", T,
                   float, double) {
  batch_halves<T> h;
  h.plan(2);
  vector<T> grads = vector<T>::Constant(3, T(1));
  vector<T> second = vector<T>::Constant(3, T(99));  // stale scratch: must be zeroed first
  // The shards may run on two threads: no REQUIRE (it throws) inside them.
  h.run_accumulating(grads, second, true, [&](int s, T* g) {
    CHECK(g != nullptr);
    if (g == nullptr) return;
    for (int i = 0; i < 3; ++i) g[i] += T(s == 0 ? 10 : 100) * T(i + 1);
  });
  // grads + first, then + second: (1 + 10 i) + 100 i.
  for (int i = 0; i < 3; ++i) CHECK(grads(i) == T(1) + T(10 * (i + 1)) + T(100 * (i + 1)));
  CHECK(second == (vector<T>(3) << 100, 200, 300).finished());

  // Without parameter gradients every shard gets null and nothing changes.
  const vector<T> before = grads;
  second.setConstant(T(5));
  h.run_accumulating(grads, second, false, [&](int, T* g) { CHECK(g == nullptr); });
  CHECK(grads == before);
  CHECK(second == vector<T>::Constant(3, T(5)));

  // One shard adds straight into grads and leaves the scratch alone.
  h.plan(3);
  h.run_accumulating(grads, second, true, [&](int s, T* g) {
    CHECK(s == 0);
    CHECK(g == grads.data());
    g[0] += T(1);
  });
  CHECK(grads(0) == before(0) + T(1));
  CHECK(second == vector<T>::Constant(3, T(5)));
}
