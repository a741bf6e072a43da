// The bf16 measurement switch: gemm.hpp built with LANS_GEMM_BF16 sends float products to gemm_bf16.hpp.
// float only: bf16 operands with fp32 accumulators are a float path (double products never take it).
#define LANS_GEMM_BF16 1
#include "lans/nn/detail/gemm_bf16.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>

#include "lans/nn/detail/gemm.hpp"

using idx = lans::nn::index;
using fmat = lans::nn::matrix<float>;
namespace bf16 = lans::nn::detail::bf16;

namespace {

struct shape {
  idx m, n, k;
};
// Rows in 1, 2 and 3 packets of 16 and past them (the rest goes to Eigen), columns around the 8 of a
// tile, odd contractions (a zero pair pads them) and one longer than a 512-step depth block.
constexpr shape shapes[] = {{16, 8, 2},   {32, 9, 3},     {48, 16, 17},   {50, 33, 5},
                            {96, 17, 40}, {160, 64, 256}, {384, 32, 128}, {64, 20, 1100}};

fmat random(idx rows, idx cols, std::mt19937& g) {
  std::normal_distribution<float> d(0.f, 1.f);
  fmat x(rows, cols);
  for (idx i = 0; i < x.size(); ++i) x.data()[i] = d(g);
  return x;
}

// Checks C (computed from C0 with `accumulate`) against the double product: of the bf16-rounded operands
// on the first rows that fill 16-row packets (`bf16_rows`), of the fp32 operands on the rest. Each entry
// within k 2^-24 sum |a b| (+ |C0| 2^-24) of it: fp32 accumulation, whoever multiplied.
void check_entries(const fmat& c, const fmat& c0, bool accumulate, const fmat& a, const fmat& b, bool nt,
                   idx bf16_rows) {
  const idx k = a.cols();
  for (idx i = 0; i < c.rows(); ++i) {
    for (idx j = 0; j < c.cols(); ++j) {
      double ref = accumulate ? c0(i, j) : 0.0, mag = accumulate ? std::abs(c0(i, j)) : 0.0;
      for (idx t = 0; t < k; ++t) {
        float x = a(i, t), y = nt ? b(j, t) : b(t, j);
        if (i < bf16_rows) x = bf16::rounded(x), y = bf16::rounded(y);
        ref += static_cast<double>(x) * y;
        mag += std::abs(static_cast<double>(x) * y);
      }
      const double tol = static_cast<double>(k + 1) * 0x1p-24 * (mag + 1.0);
      REQUIRE_MESSAGE(std::abs(c(i, j) - ref) <= tol, "C(" << i << ", " << j << ") of " << c.rows() << " x "
                                                           << c.cols() << " x " << k
                                                           << (nt ? " (A B^T)" : " (A B)"));
    }
  }
}

}  // namespace

TEST_CASE("bf16 rounding is to nearest, ties to even") {
  CHECK(bf16::rounded(1.0f) == 1.0f);
  CHECK(bf16::rounded(1.0f + 0x1p-8f) == 1.0f);                       // halfway, 1.0's mantissa is even
  CHECK(bf16::rounded(1.0f + 0x1p-8f + 0x1p-20f) == 1.0f + 0x1p-7f);  // above halfway
  CHECK(bf16::rounded(1.0f + 3 * 0x1p-8f) == 1.0f + 0x1p-6f);         // halfway, up to the even neighbour
  CHECK(bf16::rounded(-2.5f) == -2.5f);                               // exact in bf16
  CHECK(bf16::round_bits(1.0f) == 0x3f80);
}

TEST_CASE("with LANS_GEMM_BF16, float products multiply bf16 operands where the CPU has AVX512_BF16") {
  std::mt19937 g(20261218);
  for (const shape& s : shapes) {
    for (const bool nt : {false, true}) {
      for (const bool accumulate : {false, true}) {
        CAPTURE(s.m);
        CAPTURE(s.n);
        CAPTURE(s.k);
        CAPTURE(nt);
        CAPTURE(accumulate);
        // Blocks of larger matrices, so that every leading dimension exceeds its rows.
        const fmat big_a = random(s.m + 3, s.k + 1, g),
                   big_b = nt ? random(s.n + 5, s.k, g) : random(s.k + 2, s.n, g);
        const fmat a = big_a.topRows(s.m).leftCols(s.k);
        const fmat c0 = random(s.m, s.n, g);
        fmat big_c = random(s.m + 4, s.n, g);
        big_c.topRows(s.m) = c0;
        const fmat below = big_c.bottomRows(4);
        auto c = big_c.topRows(s.m);
        const auto a_view = big_a.topRows(s.m).leftCols(s.k);
        if (nt) {
          lans::nn::detail::gemm_bt<float>(c, a_view, big_b.topRows(s.n), accumulate);
        } else {
          lans::nn::detail::gemm<float>(c, a_view, big_b.topRows(s.k), accumulate);
        }
        const fmat b = nt ? fmat(big_b.topRows(s.n)) : fmat(big_b.topRows(s.k));
        // The fp32 product as gemm / gemm_bt compute it without the switch, for comparison.
        using traits = lans::nn::detail::gemm_traits<float>;
        const idx m_main = !traits::prefer_tiles || (!nt && s.n < traits::nr) ? 0 : s.m - s.m % traits::ps;
        fmat fp32 = c0;
        if (nt) {
          lans::nn::detail::tiles_then_eigen<float, true>(fp32, a, b, accumulate, m_main, s.k);
        } else {
          lans::nn::detail::tiles_then_eigen<float, false>(fp32, a, b, accumulate, m_main, s.k);
        }
        if (bf16::available()) {
          check_entries(c, c0, accumulate, a, b, nt, s.m - s.m % 16);
          // bf16 operands are not the fp32 ones: the product moved (by about 2^-9 of its terms).
          CHECK((fmat(c).array() != fp32.array()).any());
        } else {
          // Without the instruction the switch does nothing: the fp32 tiles' result, bit for bit.
          CHECK((fmat(c).array() == fp32.array()).all());
          CHECK_FALSE(bf16::gemm(fp32.data(), fp32.outerStride(), false, 16, 8, 2, a.data(), a.outerStride(),
                                 b.data(), b.outerStride(), nt));
        }
        // The rows below C's block are untouched.
        CHECK((big_c.bottomRows(4).array() == below.array()).all());
      }
    }
  }
  const std::string what = bf16::available() ? "available: the bf16 products were checked"
                                             : "not available: the fp32 fallback was checked";
  MESSAGE("AVX512_BF16 " << what);
}
