#include "lans/nn/detail/gemm.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

using idx = lans::nn::index;
using lans::nn::matrix;

namespace {

// Shapes around the tile sizes of every target (packets of 2..16 scalars, 6 or 8 columns), the
// paper's shapes, a contraction longer than one depth block, and gemm_at on both sides of
// transpose_min_cols.
struct shape {
  idx m, n, k;
};
constexpr shape shapes[] = {{1, 1, 1},    {3, 5, 7},     {16, 8, 4},   {17, 9, 3},     {48, 8, 16},
                            {49, 33, 5},  {96, 17, 40},  {100, 3, 12}, {160, 64, 256}, {384, 32, 128},
                            {31, 600, 2}, {64, 1030, 9}, {20, 7, 1100}};

// Rounding bound of a length-k dot product: k eps sum |a_i b_i| (plus the accumulated C).
template <class T>
T bound(const matrix<T>& abs_product, idx k) {
  return T(2) * static_cast<T>(k + 1) * std::numeric_limits<T>::epsilon() * (abs_product.maxCoeff() + T(1));
}

}  // namespace

// Both paths are tested on every target: the tiles even where Eigen's product is the default.
template <class T, bool Tiles>
void check_products() {
  for (const shape s : shapes) {
    CAPTURE(s.m);
    CAPTURE(s.n);
    CAPTURE(s.k);
    const matrix<T> a = matrix<T>::Random(s.m, s.k);
    const matrix<T> b = matrix<T>::Random(s.k, s.n);
    const matrix<T> c0 = matrix<T>::Random(s.m, s.n);
    const T tol = bound<T>(a.cwiseAbs() * b.cwiseAbs(), s.k);

    matrix<T> c = c0;
    lans::nn::detail::gemm<T, Tiles>(c, a, b, true);
    CHECK((c - (c0 + a * b)).cwiseAbs().maxCoeff() <= tol);
    c = c0;
    lans::nn::detail::gemm<T, Tiles>(c, a, b, false);
    CHECK((c - a * b).cwiseAbs().maxCoeff() <= tol);

    // A B^T with B stored k x n as the transpose of a n x k operand.
    const matrix<T> bt = b.transpose();
    c = c0;
    lans::nn::detail::gemm_bt<T, Tiles>(c, a, bt, true);
    CHECK((c - (c0 + a * b)).cwiseAbs().maxCoeff() <= tol);
    c = c0;
    lans::nn::detail::gemm_bt<T, Tiles>(c, a, bt, false);
    CHECK((c - a * b).cwiseAbs().maxCoeff() <= tol);

    // A^T B with A stored transposed.
    const matrix<T> at = a.transpose();
    c = c0;
    lans::nn::detail::gemm_at<T, Tiles>(c, at, b, true);
    CHECK((c - (c0 + a * b)).cwiseAbs().maxCoeff() <= tol);
    c = c0;
    lans::nn::detail::gemm_at<T, Tiles>(c, at, b, false);
    CHECK((c - a * b).cwiseAbs().maxCoeff() <= tol);
  }
}

TEST_CASE_TEMPLATE("gemm, gemm_bt and gemm_at equal Eigen's products within rounding", T, float, double) {
  SUBCASE("register tiles") { check_products<T, true>(); }
  SUBCASE("Eigen's product") { check_products<T, false>(); }
  SUBCASE("the target's default") { check_products<T, lans::nn::detail::gemm_traits<T>::prefer_tiles>(); }
}

TEST_CASE_TEMPLATE("gemm reads and writes blocks with outer strides and leaves the rest alone", T, float,
                   double) {
  // Operands inside larger buffers, as the backbone passes row blocks of its concatenation.
  matrix<T> big_a = matrix<T>::Random(70, 50), big_b = matrix<T>::Random(60, 90);
  matrix<T> big_c = matrix<T>::Random(80, 100);
  const matrix<T> before = big_c;
  auto a = big_a.block(3, 2, 41, 37);
  auto b = big_b.block(5, 1, 37, 65);
  auto c = big_c.block(7, 4, 41, 65);
  const matrix<T> expected = matrix<T>(c) + matrix<T>(a) * matrix<T>(b);
  lans::nn::detail::gemm<T, true>(c, a, b, true);
  const T tol = bound<T>(matrix<T>(a).cwiseAbs() * matrix<T>(b).cwiseAbs(), 37);
  CHECK((matrix<T>(c) - expected).cwiseAbs().maxCoeff() <= tol);
  matrix<T> outside = big_c - before;
  outside.block(7, 4, 41, 65).setZero();
  CHECK(outside.isZero(0));
}

TEST_CASE_TEMPLATE("gemm with an empty contraction zeroes or keeps C", T, float, double) {
  const matrix<T> a(4, 0), b(0, 3);
  const matrix<T> c0 = matrix<T>::Random(4, 3);
  matrix<T> c = c0;
  lans::nn::detail::gemm<T>(c, a, b, true);
  CHECK(c == c0);
  lans::nn::detail::gemm<T>(c, a, b, false);
  CHECK(c.isZero(0));
}

TEST_CASE("gemm is deterministic and independent of how the columns are split") {
  // parallel_cols relies on this: each column of C depends only on its column of B.
  const matrix<float> a = matrix<float>::Random(100, 64), b = matrix<float>::Random(64, 300);
  matrix<float> whole(100, 300), parts(100, 300);
  lans::nn::detail::gemm<float, true>(whole, a, b, false);
  for (idx c0 : {0, 16, 144}) {
    const idx nc = c0 == 0 ? 16 : (c0 == 16 ? 128 : 156);
    auto dst = parts.middleCols(c0, nc);
    lans::nn::detail::gemm<float, true>(dst, a, b.middleCols(c0, nc), false);
  }
  CHECK(whole == parts);
}

namespace {

// One row's sum as the tiles run it: a single chain over the contraction in order, starting from C,
// each step one fused multiply-add where the target has FMA (else a product, then a sum).
template <class T>
T chain(T acc, const matrix<T>& a, const matrix<T>& b, idx i, idx j) {
  for (idx kk = 0; kk < a.cols(); ++kk) {
    if constexpr (lans::nn::detail::gemm_traits<T>::fma) {
      acc = std::fma(a(i, kk), b(kk, j), acc);
    } else {
      const T p = a(i, kk) * b(kk, j);
      acc = acc + p;
    }
  }
  return acc;
}

}  // namespace

TEST_CASE_TEMPLATE("gemm sums each row that fills a packet in one chain, for a few columns as for many", T,
                   float, double) {
  // The acting step multiplies one column at a time, training whole batches: both must give a column
  // the same bits. 600 rows are more packets than one matrix-vector pass holds in registers.
  using traits = lans::nn::detail::gemm_traits<T>;
  // 256 and 160 rows end with a single AVX-512 float packet after the 3-packet tiles (split as 2 + 2).
  for (const idx m : {idx(16), idx(160), idx(256), idx(384), idx(600), idx(37)}) {
    for (const idx n : {idx(1), idx(3), idx(traits::nr), idx(20)}) {
      CAPTURE(m);
      CAPTURE(n);
      const idx k = 130;
      const matrix<T> a = matrix<T>::Random(m, k), b = matrix<T>::Random(k, n);
      const matrix<T> c0 = matrix<T>::Random(m, n);
      matrix<T> c = c0;
      lans::nn::detail::gemm<T, true>(c, a, b, true);
      const idx m_main = m - m % traits::ps;
      idx differ = 0;
      for (idx j = 0; j < n; ++j) {
        for (idx i = 0; i < m_main; ++i) differ += c(i, j) != chain<T>(c0(i, j), a, b, i, j) ? 1 : 0;
      }
      CHECK(differ == 0);
      // Without accumulation the chain starts from zero.
      lans::nn::detail::gemm<T, true>(c, a, b, false);
      differ = 0;
      for (idx j = 0; j < n; ++j) {
        for (idx i = 0; i < m_main; ++i) differ += c(i, j) != chain<T>(T(0), a, b, i, j) ? 1 : 0;
      }
      CHECK(differ == 0);
      // The rows below the last full packet still equal the product within rounding.
      const T tol = bound<T>(a.cwiseAbs() * b.cwiseAbs(), k);
      CHECK((c - a * b).cwiseAbs().maxCoeff() <= tol);
    }
  }
}

TEST_CASE_TEMPLATE("the row tiles cover every packet once, with no one-packet tile where a wider one fits", T,
                   float, double) {
  namespace d = lans::nn::detail;
  constexpr int mr = d::gemm_traits<T>::mr;
  for (idx packets = 1; packets <= 40; ++packets) {
    CAPTURE(packets);
    idx done = 0;
    int tiles = 0, singles = 0;
    while (done < packets) {
      const int mp = d::row_tile_packets<T>(done, packets);
      REQUIRE(mp >= 1);
      REQUIRE(mp <= mr);
      singles += mp == 1 ? 1 : 0;
      done += mp;
      ++tiles;
    }
    CHECK(done == packets);
    // As few tiles as mr-packet tiles allow, plus at most the one that splits 4 packets as 2 + 2.
    CHECK(tiles <= (packets + mr - 1) / mr + 1);
    if (mr == 3) CHECK(singles == (packets == 1 ? 1 : 0));
    if (mr == 2) CHECK(singles == packets % 2);
  }
}

TEST_CASE_TEMPLATE("gemm_bt's rows are the same bits whichever row tile holds them", T, float, double) {
  // 256 rows run as 5 x 3 + 1 packets before the 2 + 2 split (AVX-512 floats); each block of 16 rows
  // alone is a tile of its own, which must give its rows the bits they get inside the whole product.
  namespace d = lans::nn::detail;
  constexpr idx ps = d::gemm_traits<T>::ps;
  const idx m = 256, k = 40, n = 600;
  const matrix<T> a = matrix<T>::Random(m, n), b = matrix<T>::Random(k, n), c0 = matrix<T>::Random(m, k);
  matrix<T> whole = c0;
  d::gemm_bt<T, true>(whole, a, b, true);
  matrix<T> parts = c0;
  for (idx i = 0; i < m; i += ps) {
    auto rows = parts.middleRows(i, ps);
    d::gemm_bt<T, true>(rows, a.middleRows(i, ps), b, true);
  }
  CHECK((whole.array() == parts.array()).all());
  const T tol = bound<T>(c0.cwiseAbs() + a.cwiseAbs() * b.cwiseAbs().transpose(), n);
  CHECK((whole - (c0 + a * b.transpose())).cwiseAbs().maxCoeff() <= tol);
}

namespace {

// The fused forms against the passes they replace, bit for bit: every shape, with and without tiles.
template <class T, bool Tiles>
void check_fused() {
  namespace d = lans::nn::detail;
  for (const shape s : shapes) {
    CAPTURE(s.m);
    CAPTURE(s.n);
    CAPTURE(s.k);
    const matrix<T> a = matrix<T>::Random(s.m, s.k), b = matrix<T>::Random(s.k, s.n);
    const lans::nn::vector<T> bias = lans::nn::vector<T>::Random(s.m);
    for (const bool relu : {false, true}) {
      CAPTURE(relu);
      matrix<T> ref(s.m, s.n);
      ref.colwise() = bias;
      d::gemm<T, Tiles>(ref, a, b, true);
      if (relu) ref = ref.cwiseMax(T(0));
      matrix<T> c = matrix<T>::Constant(s.m, s.n, T(7));
      d::gemm_bias<T, Tiles>(c, a, b, bias, relu);
      CHECK((c.array() == ref.array()).all());
      // About half the entries of a ReLU's output are 0, so the check sees both sides of the kink.
      if (relu && s.m * s.n >= 100) CHECK((c.array() == T(0)).count() > s.m * s.n / 4);
    }
    // A^T B through a ReLU whose output is the mask: random signs, so about half the entries are cut.
    const matrix<T> at = a.transpose();
    const matrix<T> mask = matrix<T>::Random(s.m, s.n);
    matrix<T> ref(s.m, s.n);
    d::gemm_at<T, Tiles>(ref, at, b, false);
    ref = (mask.array() > T(0)).select(ref, T(0));
    matrix<T> c = matrix<T>::Constant(s.m, s.n, T(7));
    d::gemm_at_masked<T, Tiles>(c, at, b, mask);
    CHECK((c.array() == ref.array()).all());
    CHECK(((mask.array() <= T(0)) && (c.array() != T(0))).count() == 0);
  }
}

}  // namespace

TEST_CASE_TEMPLATE("gemm_bias and gemm_at_masked give the bits of the separate bias, ReLU and mask passes", T,
                   float, double) {
  SUBCASE("register tiles") { check_fused<T, true>(); }
  SUBCASE("Eigen's product") { check_fused<T, false>(); }
}

TEST_CASE_TEMPLATE("transpose_into copies A^T exactly, for blocks with and without a full packet", T, float,
                   double) {
  namespace d = lans::nn::detail;
  constexpr idx ps = d::gemm_traits<T>::ps;
  // Shapes that fill whole packet squares, leave rows or columns over, or are smaller than a packet,
  // and the weights of the default networks (256 x 256 has the power-of-two stride).
  const idx dims[][2] = {{1, 1},          {ps, ps},    {ps + 1, ps}, {ps, 2 * ps + 3},
                         {3, 2 * ps - 1}, {2 * ps, 1}, {256, 256},   {256, 160},
                         {384, 32},       {12, 256},   {255, 161},   {ps - 1, 7}};
  for (const auto& dm : dims) {
    const idx rows = dm[0], cols = dm[1];
    CAPTURE(rows);
    CAPTURE(cols);
    // A block of a taller matrix, so the source's leading dimension is not its row count.
    const matrix<T> whole = matrix<T>::Random(rows + 5, cols);
    const auto a = whole.topRows(rows);
    const T guard = T(-7.25);
    std::vector<T> out(static_cast<std::size_t>(rows * cols + 3), guard);
    d::transpose_into<T>(a.data(), rows, cols, whole.rows(), out.data());
    const Eigen::Map<const matrix<T>> at(out.data(), cols, rows);
    CHECK((at.array() == a.transpose().array()).all());
    for (std::size_t i = static_cast<std::size_t>(rows * cols); i < out.size(); ++i) CHECK(out[i] == guard);
  }
}

TEST_CASE_TEMPLATE("transpose_reuse hands out one transpose a matrix within its scope and none after", T,
                   float, double) {
  namespace d = lans::nn::detail;
  matrix<T> w = matrix<T>::Random(40, 24);
  const matrix<T> v = matrix<T>::Random(24, 40);
  SUBCASE("outside a scope every call transposes anew") {
    const T* first = d::transposed<T>(w).data();
    w(3, 5) = T(11);
    const auto again = d::transposed<T>(w);
    CHECK(again.data() == first);  // the one scratch buffer
    CHECK(again(5, 3) == T(11));
  }
  SUBCASE("inside, the same matrix gives the same buffer; another matrix its own") {
    const d::transpose_reuse<T> reuse;
    const auto a1 = d::transposed<T>(w);
    const auto b1 = d::transposed<T>(v);
    const auto a2 = d::transposed<T>(w);
    CHECK(a2.data() == a1.data());
    CHECK(b1.data() != a1.data());
    CHECK((a2.array() == w.transpose().array()).all());
    CHECK((b1.array() == v.transpose().array()).all());
    // A block of w with the same data pointer but other rows is another matrix.
    const auto top = d::transposed<T>(w.topRows(10));
    CHECK(top.data() != a1.data());
    CHECK((top.array() == w.topRows(10).transpose().array()).all());
  }
  SUBCASE("a nested scope keeps the outer one's transposes; the outer end forgets them") {
    {
      const d::transpose_reuse<T> outer;
      const T* kept = d::transposed<T>(w).data();
      {
        const d::transpose_reuse<T> inner;
        CHECK(d::transposed<T>(w).data() == kept);
      }
      CHECK(d::transposed<T>(w).data() == kept);
    }
    w(0, 1) = T(-3);
    const d::transpose_reuse<T> next;
    const auto fresh = d::transposed<T>(w);
    CHECK(fresh(1, 0) == T(-3));
    CHECK((fresh.array() == w.transpose().array()).all());
  }
  SUBCASE("more matrices than the memo holds are still transposed correctly") {
    const d::transpose_reuse<T> reuse;
    std::vector<matrix<T>> many;
    for (int i = 0; i < 2 * d::transpose_memo<T>::capacity; ++i) many.push_back(matrix<T>::Random(9 + i, 5));
    for (int pass = 0; pass < 2; ++pass) {
      for (const auto& m : many) CHECK((d::transposed<T>(m).array() == m.transpose().array()).all());
    }
  }
}
