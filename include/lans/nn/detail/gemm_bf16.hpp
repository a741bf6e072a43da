/// @file gemm_bf16.hpp
/// @brief bf16-input, fp32-accumulate products (AVX512_BF16's VDPBF16PS): C (+)= A B and A B^T in float.
///
/// A measurement switch, not a precision option: lans trains in fp32. Built with LANS_GEMM_BF16, gemm.hpp
/// sends the rows of its float products that fill 16-row packets here when the CPU reports AVX512_BF16,
/// so that a benchmark (bench_nn_bf16) can time the whole gradient step with bf16 operands. Both operands
/// are rounded to bf16 (to nearest even) and packed inside every call, so the step it times is a lower
/// bound on what a bf16 path that packs each weight matrix once per Adam step would gain. The code is
/// compiled per function by target attribute and runs only after a runtime CPUID check, so the header
/// builds in every x86-64 build; elsewhere available() is false.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "lans/nn/types.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define LANS_DETAIL_BF16_X86 1
#define LANS_DETAIL_BF16_TARGET __attribute__((target("avx512f,avx512bw,avx512vl,avx512bf16")))
#endif

namespace lans::nn::detail::bf16 {

/// @brief Whether this CPU runs VDPBF16PS (and the build can emit it).
inline bool available() {
#ifdef LANS_DETAIL_BF16_X86
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512bf16") != 0;
  }();
  return yes;
#else
  return false;
#endif
}

/// @brief fp32 -> bf16 rounded to nearest even (finite x), as VCVTNEPS2BF16 rounds.
inline std::uint16_t round_bits(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  u += 0x7fffu + ((u >> 16) & 1u);
  return static_cast<std::uint16_t>(u >> 16);
}

/// @brief The float a bf16 value stands for (what the products multiply).
inline float rounded(float x) {
  const std::uint32_t u = static_cast<std::uint32_t>(round_bits(x)) << 16;
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

#ifdef LANS_DETAIL_BF16_X86
namespace impl {

// A is packed in row blocks of 48 (3 packets of 16 rows); within a block, per pair p of contraction
// steps, each row's 32-bit pair (bf16 of A[i, 2p] low, of A[i, 2p + 1] high): one block's pair is three
// 64-byte loads. B's pair (j, p) is one 32-bit broadcast, at j * j_stride + p * p_stride: column runs
// from a column-major B, pair-major runs from a B given transposed (each converts without a transpose).
constexpr index block_rows = 48;
constexpr index pairs(index k) { return (k + 1) / 2; }

struct b_layout {
  index j_stride, p_stride;
};

// No vector parameters or returns here, and vector types converted by memcpy (register moves): GCC
// warns that a vector-returning function changes the ABI of a build without AVX-512.
// dst[0, 16) = pairs (bf16(lo[i]) low half, bf16(hi[i]) high half); hi null: zero high halves.
LANS_DETAIL_BF16_TARGET inline void store_interleaved(std::uint32_t* dst, const float* lo, const float* hi) {
  const __m256bh lb = _mm512_cvtneps_pbh(_mm512_loadu_ps(lo));
  const __m256bh hb =
      hi != nullptr ? _mm512_cvtneps_pbh(_mm512_loadu_ps(hi)) : _mm512_cvtneps_pbh(_mm512_setzero_ps());
  __m256i l, h;
  std::memcpy(&l, &lb, sizeof l);
  std::memcpy(&h, &hb, sizeof h);
  _mm512_storeu_si512(
      dst, _mm512_or_si512(_mm512_cvtepu16_epi32(l), _mm512_slli_epi32(_mm512_cvtepu16_epi32(h), 16)));
}

// dst[0, 8) = the pairs of src[0, 16), consecutive values paired.
LANS_DETAIL_BF16_TARGET inline void store_pairs(std::uint32_t* dst, const float* src) {
  const __m256bh v = _mm512_cvtneps_pbh(_mm512_loadu_ps(src));
  std::memcpy(dst, &v, sizeof v);
}

inline std::uint32_t pair(float lo, float hi) {
  return static_cast<std::uint32_t>(round_bits(lo)) | static_cast<std::uint32_t>(round_bits(hi)) << 16;
}

// dst[0, count) = pairs (bf16(lo[i]), bf16(hi[i])), 16 at a time and the rest one by one; hi null: zero
// high halves. One contraction pair of a row block of A, or of every column of a transposed B.
LANS_DETAIL_BF16_TARGET inline void store_interleaved_run(std::uint32_t* dst, const float* lo,
                                                          const float* hi, index count) {
  index i = 0;
  for (; i + 16 <= count; i += 16) store_interleaved(dst + i, lo + i, hi ? hi + i : nullptr);
  for (; i < count; ++i) dst[i] = pair(lo[i], hi ? hi[i] : 0.f);
}

// A: m x k column-major (lda), m a multiple of 16. Column pair by column pair, each read once.
LANS_DETAIL_BF16_TARGET inline void pack_a(const float* a, index lda, index m, index k,
                                           std::vector<std::uint32_t>& out) {
  const index p_n = pairs(k);
  out.resize(static_cast<std::size_t>(m * p_n));
  for (index p = 0; p < p_n; ++p) {
    const float* lo = a + 2 * p * lda;
    const float* hi = 2 * p + 1 < k ? lo + lda : nullptr;
    for (index i0 = 0; i0 < m; i0 += block_rows) {
      const index rows = std::min(block_rows, m - i0);
      store_interleaved_run(out.data() + i0 * p_n + p * rows, lo + i0, hi ? hi + i0 : nullptr, rows);
    }
  }
}

// B: k x n column-major (ldb); column j's pairs run contiguously ([j][p]).
LANS_DETAIL_BF16_TARGET inline void pack_b(const float* b, index ldb, index k, index n,
                                           std::vector<std::uint32_t>& out) {
  const index p_n = pairs(k);
  out.resize(static_cast<std::size_t>(n * p_n));
  for (index j = 0; j < n; ++j) {
    const float* col = b + j * ldb;
    std::uint32_t* dst = out.data() + j * p_n;
    index kk = 0;
    for (; kk + 16 <= k; kk += 16) store_pairs(dst + kk / 2, col + kk);
    for (; kk < k; kk += 2) dst[kk / 2] = pair(col[kk], kk + 1 < k ? col[kk + 1] : 0.f);
  }
}

// B given as its n x k transpose (ldbt): columns 2p and 2p + 1 of it are the pairs of every column of
// B at once ([p][j]).
LANS_DETAIL_BF16_TARGET inline void pack_bt(const float* bt, index ldbt, index n, index k,
                                            std::vector<std::uint32_t>& out) {
  const index p_n = pairs(k);
  out.resize(static_cast<std::size_t>(n * p_n));
  for (index p = 0; p < p_n; ++p) {
    const float* lo = bt + 2 * p * ldbt;
    const float* hi = 2 * p + 1 < k ? lo + ldbt : nullptr;
    store_interleaved_run(out.data() + p * n, lo, hi, n);
  }
}

// C[one block's MP packets, NR columns] (+)= the pairs [p0, p1).
template <int MP, int NR>
LANS_DETAIL_BF16_TARGET inline void tile(index p0, index p1, const std::uint32_t* a, index rows,
                                         const std::uint32_t* b, b_layout bl, float* c, index ldc, bool acc) {
  __m512 s[MP][NR];
  for (int j = 0; j < NR; ++j)
    for (int r = 0; r < MP; ++r) s[r][j] = acc ? _mm512_loadu_ps(c + r * 16 + j * ldc) : _mm512_setzero_ps();
  for (index p = p0; p < p1; ++p) {
    __m512bh av[MP];
    for (int r = 0; r < MP; ++r) std::memcpy(&av[r], a + p * rows + r * 16, sizeof av[r]);
    for (int j = 0; j < NR; ++j) {
      const __m512i bi = _mm512_set1_epi32(static_cast<int>(b[j * bl.j_stride + p * bl.p_stride]));
      __m512bh bv;
      std::memcpy(&bv, &bi, sizeof bv);
      for (int r = 0; r < MP; ++r) s[r][j] = _mm512_dpbf16_ps(s[r][j], av[r], bv);
    }
  }
  for (int j = 0; j < NR; ++j)
    for (int r = 0; r < MP; ++r) _mm512_storeu_ps(c + r * 16 + j * ldc, s[r][j]);
}

template <int MP, int NR = 8>
LANS_DETAIL_BF16_TARGET inline void tile_cols(int nr, index p0, index p1, const std::uint32_t* a, index rows,
                                              const std::uint32_t* b, b_layout bl, float* c, index ldc,
                                              bool acc) {
  if constexpr (NR >= 1) {
    if (nr == NR) {
      tile<MP, NR>(p0, p1, a, rows, b, bl, c, ldc, acc);
      return;
    }
    tile_cols<MP, NR - 1>(nr, p0, p1, a, rows, b, bl, c, ldc, acc);
  }
}

// C (m x n, m a multiple of 16) (+)= packed A times packed B, in blocks of 256 pairs and 256 columns
// (B's block stays in L2 while A's row blocks pass over it), 3 packets x 8 columns a tile.
LANS_DETAIL_BF16_TARGET inline void gemm_packed(index m, index n, index k, const std::uint32_t* a,
                                                const std::uint32_t* b, b_layout bl, float* c, index ldc,
                                                bool accumulate) {
  const index p_n = pairs(k);
  constexpr index depth_block = 256, column_block = 256, nr = 8;
  for (index p0 = 0; p0 < p_n; p0 += depth_block) {
    const index p1 = std::min(p_n, p0 + depth_block);
    const bool acc = accumulate || p0 > 0;
    for (index j0 = 0; j0 < n; j0 += column_block) {
      const index j1 = std::min(n, j0 + column_block);
      for (index i0 = 0; i0 < m; i0 += block_rows) {
        const index rows = std::min(block_rows, m - i0);
        const std::uint32_t* ai = a + i0 * p_n;
        for (index j = j0; j < j1; j += nr) {
          const int cols = static_cast<int>(std::min(nr, j1 - j));
          float* cij = c + i0 + j * ldc;
          const std::uint32_t* bj = b + j * bl.j_stride;
          if (rows == 48) {
            tile_cols<3>(cols, p0, p1, ai, rows, bj, bl, cij, ldc, acc);
          } else if (rows == 32) {
            tile_cols<2>(cols, p0, p1, ai, rows, bj, bl, cij, ldc, acc);
          } else {
            tile_cols<1>(cols, p0, p1, ai, rows, bj, bl, cij, ldc, acc);
          }
        }
      }
    }
  }
}

// Grow only; one pair per thread for parallel callers.
inline std::vector<std::uint32_t>& scratch(int which) {
  thread_local std::vector<std::uint32_t> buf[2];
  return buf[which];
}

}  // namespace impl
#endif

/// @brief C (+)= A B with bf16 operands: A m x k (lda), B k x n (ldb), or with `b_transposed` B given as
/// its n x k transpose (ldb), all column-major; C m x n (ldc). m must be a multiple of 16 and
/// available() true (else it does nothing and returns false).
inline bool gemm(float* c, index ldc, bool accumulate, index m, index n, index k, const float* a, index lda,
                 const float* b, index ldb, bool b_transposed) {
#ifdef LANS_DETAIL_BF16_X86
  if (!available() || m % 16 != 0 || m == 0 || n == 0 || k == 0) return false;
  auto& pa = impl::scratch(0);
  auto& pb = impl::scratch(1);
  impl::pack_a(a, lda, m, k, pa);
  impl::b_layout bl{};
  if (b_transposed) {
    impl::pack_bt(b, ldb, n, k, pb);
    bl = {1, n};
  } else {
    impl::pack_b(b, ldb, k, n, pb);
    bl = {impl::pairs(k), 1};
  }
  impl::gemm_packed(m, n, k, pa.data(), pb.data(), bl, c, ldc, accumulate);
  return true;
#else
  (void)c, (void)ldc, (void)accumulate, (void)m, (void)n, (void)k, (void)a, (void)lda, (void)b, (void)ldb,
      (void)b_transposed;
  return false;
#endif
}

}  // namespace lans::nn::detail::bf16
