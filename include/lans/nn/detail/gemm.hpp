/// @file gemm.hpp
/// @brief Register-blocked matrix products for the network passes: C (+)= A B, A B^T and A^T B.
///
/// Eigen's general product packs both operands into panels on every call and runs a 3-packet x
/// 4-column micro-kernel. At the shapes of this library (weights of at most a few hundred rows and
/// columns times 2,048-column sequence batches, and the GRU's 64 serial products of W_hh with a
/// 32-column state) the operands already sit in L1/L2, so packing is pure overhead. These kernels
/// read the operands in place and keep a block of C in registers: 3 packets x 8 columns with 32
/// vector registers (AVX-512: about 1.4x Eigen's throughput), 2 packets x 6 columns with 16 and FMA
/// (AVX2: 1.3-2.1x Eigen's at the App. B shapes on Zen 2, benchmarks/nn/README.md). Rows that do not
/// fill a packet go to Eigen's product, so any shape is correct on any target; without FMA (the
/// default x86-64 build, SSE2) Eigen's product is as fast and is used throughout. Products with fewer
/// columns than a tile (acting) run a matrix-vector pass with up to 24 row packets in registers, which
/// streams the weights once: the acting step at 1.25x the time of reading its weights from L2 on Zen 5,
/// Eigen's GEMV at 2.0x (docs/performance.md). A dense layer's bias, a ReLU after it and the ReLU's mask
/// on an input gradient go into the tiles (gemm_bias, gemm_at_masked), which saves the passes over C they
/// took on their own and gives the same bits.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "lans/nn/types.hpp"

#ifdef LANS_GEMM_BF16
#include "lans/nn/detail/gemm_bf16.hpp"
#endif

namespace lans::nn::detail {

template <class T>
struct gemm_traits {
  using packet = typename Eigen::internal::packet_traits<T>::type;
  static constexpr index ps = Eigen::internal::packet_traits<T>::size;
  static constexpr bool many_registers = EIGEN_ARCH_DEFAULT_NUMBER_OF_REGISTERS >= 32;
#ifdef EIGEN_VECTORIZE_FMA
  static constexpr bool fma = true;
#else
  static constexpr bool fma = false;
#endif
  // Accumulators mr x nr, mr packets of A and one broadcast must fit the register file: 24 + 3 + 1 of
  // 32, or 12 + 2 + 1 of 16. With 16 registers the 2 x 6 tile loads 8 values per 12 FMAs, which
  // Zen 2's two load ports sustain; a 3 x 4 tile (7 per 12) is no faster than Eigen's 3 x 4 kernel,
  // because it has the same shape and also pays the pass over B's columns in steps of 4.
  static constexpr int mr = many_registers ? 3 : 2;
  static constexpr int nr = many_registers ? 8 : 6;
  // With 32 registers (AVX-512; also NEON on AArch64, not measured there) the 3 x 8 tile is about 1.4x
  // Eigen's, with 16 and FMA (AVX2) the 2 x 6 tile 1.3-2.1x; without FMA (SSE2) the products are
  // load-bound and no tile beats Eigen's.
  // LANS_GEMM_TILES=0 or 1 overrides the choice (the benchmarks build both to compare them).
#ifdef LANS_GEMM_TILES
  static constexpr bool prefer_tiles = LANS_GEMM_TILES != 0;
#else
  static constexpr bool prefer_tiles = many_registers || fma;
#endif
  // Columns of B (and C) per cache block: B's block then stays in L2 while every row block of A
  // passes over it.
  static constexpr index column_block = 256;
  // Steps of the contraction per block in A B^T, for the same reason.
  static constexpr index depth_block = 512;
};

// What a tile starts its sums from and what it does to them on the way out. A fused start or end gives
// the bits of the separate pass it replaces: a bias written into C first and then loaded is the same
// start, and max(., 0) or the select on a mask is the same operation on the finished sums.
enum class tile_init { zero, load_c, bias };
enum class tile_end { store, relu, mask };

// The operands of a fused start or end, at the tile's own row (and column): bias rows, and the mask m
// (column-major, leading dimension ldm) whose positive entries keep C's entries.
template <class T>
struct tile_extra {
  const T* bias = nullptr;
  const T* mask = nullptr;
  index ldm = 0;
  [[nodiscard]] tile_extra at(index i, index j) const {
    return {bias == nullptr ? nullptr : bias + i, mask == nullptr ? nullptr : mask + i + j * ldm, ldm};
  }
};

// C[0:MP*ps, 0:NR] (+)= A[0:MP*ps, 0:depth] * B[0:depth, 0:NR], or with NT A * B[0:NR, 0:depth]^T;
// all column-major with leading dimensions. Only where B's entry of step kk and column j lives differs.
template <class T, int MP, int NR, tile_init Init, tile_end End, bool NT>
inline void tile_kernel(index depth, const T* a, index lda, const T* b, index ldb, T* c, index ldc,
                        const tile_extra<T>& ex) {
  using P = typename gemm_traits<T>::packet;
  constexpr index ps = gemm_traits<T>::ps;
  namespace ei = Eigen::internal;
  // The accumulators live in registers only if every loop over them is unrolled: GCC peels at most 16
  // iterations by itself, and the matrix-vector tile has up to 24 (kept on the stack, it took about three
  // times as long per weight as the 16-packet tile).
  P acc[MP][NR];
#pragma GCC unroll 32
  for (int j = 0; j < NR; ++j) {
#pragma GCC unroll 32
    for (int r = 0; r < MP; ++r) {
      if constexpr (Init == tile_init::load_c) {
        acc[r][j] = ei::ploadu<P>(c + r * ps + j * ldc);
      } else if constexpr (Init == tile_init::bias) {
        acc[r][j] = ei::ploadu<P>(ex.bias + r * ps);
      } else {
        acc[r][j] = ei::pset1<P>(T(0));
      }
    }
  }
  for (index kk = 0; kk < depth; ++kk, a += lda) {
    P av[MP];
#pragma GCC unroll 32
    for (int r = 0; r < MP; ++r) av[r] = ei::ploadu<P>(a + r * ps);
#pragma GCC unroll 32
    for (int j = 0; j < NR; ++j) {
      const P bv = ei::pset1<P>(NT ? b[kk * ldb + j] : b[kk + j * ldb]);
#pragma GCC unroll 32
      for (int r = 0; r < MP; ++r) acc[r][j] = ei::pmadd(av[r], bv, acc[r][j]);
    }
  }
#pragma GCC unroll 32
  for (int j = 0; j < NR; ++j) {
#pragma GCC unroll 32
    for (int r = 0; r < MP; ++r) {
      P v = acc[r][j];
      if constexpr (End == tile_end::relu) {
        // Eigen's cwiseMax(0) computes pmax(x, 0) with x first; the same call gives the same bits.
        v = ei::pmax(v, ei::pset1<P>(T(0)));
      } else if constexpr (End == tile_end::mask) {
        const P m = ei::ploadu<P>(ex.mask + r * ps + j * ex.ldm);
        v = ei::pselect(ei::pcmp_lt(ei::pset1<P>(T(0)), m), v, ei::pset1<P>(T(0)));
      }
      ei::pstoreu(c + r * ps + j * ldc, v);
    }
  }
}

// Picks the tile for mp row packets and nr columns (both at most the maxima) at run time.
template <class T, bool NT, tile_init Init, tile_end End, int MP, int NR = gemm_traits<T>::nr>
inline void tile_cols(int nr, index depth, const T* a, index lda, const T* b, index ldb, T* c, index ldc,
                      const tile_extra<T>& ex) {
  if constexpr (NR >= 1) {
    if (nr == NR) {
      tile_kernel<T, MP, NR, Init, End, NT>(depth, a, lda, b, ldb, c, ldc, ex);
      return;
    }
    tile_cols<T, NT, Init, End, MP, NR - 1>(nr, depth, a, lda, b, ldb, c, ldc, ex);
  }
}
template <class T, bool NT, tile_init Init, tile_end End>
inline void tile(int mp, int nr, index depth, const T* a, index lda, const T* b, index ldb, T* c, index ldc,
                 const tile_extra<T>& ex) {
  // Only the row blocks the target's tile can hold are instantiated (3 packets would spill on 16).
  if constexpr (gemm_traits<T>::mr >= 3) {
    if (mp == 3) {
      tile_cols<T, NT, Init, End, 3>(nr, depth, a, lda, b, ldb, c, ldc, ex);
      return;
    }
  }
  if (mp == 2) {
    tile_cols<T, NT, Init, End, 2>(nr, depth, a, lda, b, ldb, c, ldc, ex);
  } else {
    tile_cols<T, NT, Init, End, 1>(nr, depth, a, lda, b, ldb, c, ldc, ex);
  }
}

// Packets of rows one matrix-vector pass keeps in registers: all but a few of the register file, so that
// as many independent FMA chains as possible hide the FMA latency (24 of 32 on AVX-512, 12 of 16).
template <class T>
inline constexpr int gemv_packets = gemm_traits<T>::many_registers ? 24 : 12;

// Picks the one-column tile of mp row packets (1 <= mp <= MP) at run time.
template <class T, bool Acc, int MP = gemv_packets<T>>
inline void gemv_tile(int mp, index depth, const T* a, index lda, const T* x, T* c) {
  if constexpr (MP >= 1) {
    if (mp == MP) {
      tile_kernel<T, MP, 1, Acc ? tile_init::load_c : tile_init::zero, tile_end::store, false>(
          depth, a, lda, x, depth, c, 0, {});
      return;
    }
    gemv_tile<T, Acc, MP - 1>(mp, depth, a, lda, x, c);
  }
}

// Rows [0, m_main) of c (+)= A x for one column x (acting on one observation), m_main a multiple of the
// packet size. A block of up to gemv_packets row packets stays in registers while A streams past once in
// memory order; each row's sum is one FMA chain over the columns in order, as in the tiles, so that a
// column gets the same bits whether it is multiplied alone or inside a batch.
template <class T, bool Acc>
void gemv_main(index m_main, index k, const T* a, index lda, const T* x, T* c) {
  constexpr index ps = gemm_traits<T>::ps;
  const index packets = m_main / ps;
  // Blocks of equal size (24 + 24 rather than 32 + 16): the last block's chains hide the latency too.
  const index blocks = (packets + gemv_packets<T> - 1) / gemv_packets<T>;
  for (index b = 0, p0 = 0; b < blocks; ++b) {
    const index p1 = packets * (b + 1) / blocks;
    gemv_tile<T, Acc>(static_cast<int>(p1 - p0), k, a + p0 * ps, lda, x, c + p0 * ps);
    p0 = p1;
  }
}

// Row packets of the tile that starts `done` packets into a product of `packets`: mr at a time, except
// that a single packet left after the 3-packet tiles (256 rows of AVX-512 floats are 5 x 3 + 1) goes
// with the tile before it as 2 + 2. A one-packet tile has 8 FMA chains, as many as the FMA latency
// needs, and issues one load per FMA; the MLP's forward spent 2% of the step in it. Each row's sums run
// as in any tile, so the split changes no bits.
template <class T>
constexpr int row_tile_packets(index done, index packets) {
  constexpr index mr = gemm_traits<T>::mr;
  const index left = packets - done;
  if (mr == 3 && left == 4) return 2;
  return static_cast<int>(std::min(mr, left));
}

// Rows [0, m_main) of C (+)= A B by tiles, m_main a multiple of the packet size; Init and End as the
// tiles' (ex holds the bias and mask of the whole product).
template <class T, tile_init Init, tile_end End>
void gemm_nn_main(index m_main, index n, index k, const T* a, index lda, const T* b, index ldb, T* c,
                  index ldc, const tile_extra<T>& ex) {
  constexpr index ps = gemm_traits<T>::ps;
  constexpr index nr = gemm_traits<T>::nr;
  for (index j0 = 0; j0 < n; j0 += gemm_traits<T>::column_block) {
    const index j1 = std::min(n, j0 + gemm_traits<T>::column_block);
    for (index i = 0, mp = 0; i < m_main; i += mp * ps) {
      mp = row_tile_packets<T>(i / ps, m_main / ps);
      for (index j = j0; j < j1; j += nr) {
        const int cols = static_cast<int>(std::min(nr, j1 - j));
        tile<T, false, Init, End>(static_cast<int>(mp), cols, k, a + i, lda, b + j * ldb, ldb,
                                  c + i + j * ldc, ldc, ex.at(i, j));
      }
    }
  }
}

// Rows [0, m_main) of C (+)= A B^T by tiles; the contraction runs in blocks, later blocks accumulate.
template <class T, bool Acc>
void gemm_nt_main(index m_main, index kr, index n, const T* a, index lda, const T* b, index ldb, T* c,
                  index ldc) {
  constexpr index ps = gemm_traits<T>::ps;
  constexpr index nr = gemm_traits<T>::nr;
  for (index t0 = 0; t0 < n; t0 += gemm_traits<T>::depth_block) {
    const index nt = std::min(gemm_traits<T>::depth_block, n - t0);
    const bool acc = Acc || t0 > 0;
    for (index i = 0, mp = 0; i < m_main; i += mp * ps) {
      mp = row_tile_packets<T>(i / ps, m_main / ps);
      for (index j = 0; j < kr; j += nr) {
        const int cols = static_cast<int>(std::min(nr, kr - j));
        const T* ai = a + i + t0 * lda;
        const T* bj = b + j + t0 * ldb;
        T* cij = c + i + j * ldc;
        if (acc) {
          tile<T, true, tile_init::load_c, tile_end::store>(static_cast<int>(mp), cols, nt, ai, lda, bj, ldb,
                                                            cij, ldc, {});
        } else {
          tile<T, true, tile_init::zero, tile_end::store>(static_cast<int>(mp), cols, nt, ai, lda, bj, ldb,
                                                          cij, ldc, {});
        }
      }
    }
  }
}

// Grows only, so that alternating shapes do not reallocate; one per thread for parallel callers.
template <class T>
T* transpose_scratch(index size) {
  thread_local std::vector<T> buf;
  if (buf.size() < static_cast<std::size_t>(size)) buf.resize(static_cast<std::size_t>(size));
  return buf.data();
}

// Rows [m_main, m) of C (+)= A B, or A B^T when NT, by Eigen's product.
template <class T, bool NT>
void eigen_rows_from(Eigen::Ref<matrix<T>> c, const Eigen::Ref<const matrix<T>>& a,
                     const Eigen::Ref<const matrix<T>>& b, bool accumulate, index m_main) {
  const index rest = c.rows() - m_main;
  if (rest == 0) return;
  auto c_rest = c.bottomRows(rest);
  const auto a_rest = a.bottomRows(rest);
  if constexpr (NT) {
    if (accumulate) {
      c_rest.noalias() += a_rest * b.transpose();
    } else {
      c_rest.noalias() = a_rest * b.transpose();
    }
  } else {
    if (accumulate) {
      c_rest.noalias() += a_rest * b;
    } else {
      c_rest.noalias() = a_rest * b;
    }
  }
}

// Rows [0, m_main) of C by tiles, the rest (and everything when m_main = 0) by Eigen's product:
// C (+)= A B, or A B^T when NT; `depth` is the length of the contraction.
template <class T, bool NT>
void tiles_then_eigen(Eigen::Ref<matrix<T>> c, const Eigen::Ref<const matrix<T>>& a,
                      const Eigen::Ref<const matrix<T>>& b, bool accumulate, index m_main, index depth) {
  auto tiles = [&]<bool Acc>() {
    if constexpr (NT) {
      gemm_nt_main<T, Acc>(m_main, c.cols(), depth, a.data(), a.outerStride(), b.data(), b.outerStride(),
                           c.data(), c.outerStride());
    } else {
      gemm_nn_main<T, Acc ? tile_init::load_c : tile_init::zero, tile_end::store>(
          m_main, c.cols(), depth, a.data(), a.outerStride(), b.data(), b.outerStride(), c.data(),
          c.outerStride(), {});
    }
  };
  if (m_main > 0) {
    if (accumulate) {
      tiles.template operator()<true>();
    } else {
      tiles.template operator()<false>();
    }
  }
  eigen_rows_from<T, NT>(c, a, b, accumulate, m_main);
}

#ifdef LANS_GEMM_BF16
// The measurement switch of gemm_bf16.hpp: a float product's rows that fill 16-row packets with bf16
// operands, the rest by Eigen's product in fp32; false (nothing done) where the CPU has no AVX512_BF16.
template <bool NT>
bool bf16_then_eigen(Eigen::Ref<matrix<float>> c, const Eigen::Ref<const matrix<float>>& a,
                     const Eigen::Ref<const matrix<float>>& b, bool accumulate, index depth) {
  const index m16 = c.rows() - c.rows() % 16;
  if (m16 == 0 || !bf16::gemm(c.data(), c.outerStride(), accumulate, m16, c.cols(), depth, a.data(),
                              a.outerStride(), b.data(), b.outerStride(), NT))
    return false;
  eigen_rows_from<float, NT>(c, a, b, accumulate, m16);
  return true;
}
#endif

/// @brief C = A B (accumulate = false) or C += A B; A is m x k, B k x n, C m x n, columns contiguous.
///
/// Tiles = false is Eigen's product; the default picks the faster one for the target.
template <class T, bool Tiles = gemm_traits<T>::prefer_tiles>
void gemm(Eigen::Ref<matrix<T>> c, const Eigen::Ref<const matrix<T>>& a, const Eigen::Ref<const matrix<T>>& b,
          bool accumulate) {
  eigen_assert(a.rows() == c.rows() && b.cols() == c.cols() && a.cols() == b.rows());
  const index m = c.rows(), n = c.cols(), k = a.cols();
  if (m == 0 || n == 0) return;
  if (k == 0) {
    if (!accumulate) c.setZero();
    return;
  }
#ifdef LANS_GEMM_BF16
  if constexpr (std::is_same_v<T, float>) {
    if (n >= gemm_traits<T>::nr && bf16_then_eigen<false>(c, a, b, accumulate, k)) return;
  }
#endif
  const index m_main = Tiles ? m - m % gemm_traits<T>::ps : 0;
  // Fewer columns than a tile (acting on a few observations): a tile of so few columns would run one
  // short FMA chain per row block and be latency-bound; the matrix-vector pass runs many, column by
  // column, summing in the tiles' order.
  if (m_main > 0 && n < gemm_traits<T>::nr) {
    for (index j = 0; j < n; ++j) {
      const T* x = b.data() + j * b.outerStride();
      T* cj = c.data() + j * c.outerStride();
      if (accumulate) {
        gemv_main<T, true>(m_main, k, a.data(), a.outerStride(), x, cj);
      } else {
        gemv_main<T, false>(m_main, k, a.data(), a.outerStride(), x, cj);
      }
    }
    eigen_rows_from<T, false>(c, a, b, accumulate, m_main);
    return;
  }
  tiles_then_eigen<T, false>(c, a, b, accumulate, m_main, k);
}

/// @brief C = A B^T or C += A B^T; A is m x n, B k x n, C m x k (e.g. a weight gradient dY X^T).
template <class T, bool Tiles = gemm_traits<T>::prefer_tiles>
void gemm_bt(Eigen::Ref<matrix<T>> c, const Eigen::Ref<const matrix<T>>& a,
             const Eigen::Ref<const matrix<T>>& b, bool accumulate) {
  eigen_assert(a.rows() == c.rows() && b.rows() == c.cols() && a.cols() == b.cols());
  const index m = c.rows(), kr = c.cols(), n = a.cols();
  if (m == 0 || kr == 0) return;
  if (n == 0) {
    if (!accumulate) c.setZero();
    return;
  }
#ifdef LANS_GEMM_BF16
  if constexpr (std::is_same_v<T, float>) {
    if (bf16_then_eigen<true>(c, a, b, accumulate, n)) return;
  }
#endif
  const index m_main = Tiles ? m - m % gemm_traits<T>::ps : 0;
  tiles_then_eigen<T, true>(c, a, b, accumulate, m_main, n);
}

/// @brief C = A B + bias (every column), then max(C, 0) with `relu`: a dense layer's forward in one pass.
///
/// The same bits as writing the bias into C, gemm(c, a, b, true) and then cwiseMax(0): the tiles start
/// their sums from the bias and apply the ReLU to the finished sums instead of passing over C twice more.
template <class T, bool Tiles = gemm_traits<T>::prefer_tiles>
void gemm_bias(Eigen::Ref<matrix<T>> c, const Eigen::Ref<const matrix<T>>& a,
               const Eigen::Ref<const matrix<T>>& b, const Eigen::Ref<const vector<T>>& bias, bool relu) {
  eigen_assert(a.rows() == c.rows() && b.cols() == c.cols() && a.cols() == b.rows() &&
               bias.size() == c.rows());
  const index m = c.rows(), n = c.cols(), k = a.cols();
  if (m == 0 || n == 0) return;
  const index m_main = Tiles ? m - m % gemm_traits<T>::ps : 0;
  bool fused = m_main > 0 && n >= gemm_traits<T>::nr && k > 0;
#ifdef LANS_GEMM_BF16
  // The bf16 switch replaces whole products; it sees the separate passes.
  fused = fused && !std::is_same_v<T, float>;
#endif
  if (!fused) {
    c.colwise() = bias;
    gemm<T, Tiles>(c, a, b, true);
    if (relu) c = c.cwiseMax(T(0));
    return;
  }
  const tile_extra<T> ex{bias.data(), nullptr, 0};
  if (relu) {
    gemm_nn_main<T, tile_init::bias, tile_end::relu>(m_main, n, k, a.data(), a.outerStride(), b.data(),
                                                     b.outerStride(), c.data(), c.outerStride(), ex);
  } else {
    gemm_nn_main<T, tile_init::bias, tile_end::store>(m_main, n, k, a.data(), a.outerStride(), b.data(),
                                                      b.outerStride(), c.data(), c.outerStride(), ex);
  }
  const index rest = m - m_main;
  if (rest == 0) return;
  auto c_rest = c.bottomRows(rest);
  c_rest.colwise() = bias.tail(rest);
  eigen_rows_from<T, false>(c, a, b, true, m_main);
  if (relu) c_rest = c_rest.cwiseMax(T(0));
}

// Fewest columns of B for which gemm_at transposes A into the tiles' layout.
inline constexpr index transpose_min_cols = 64;

// The GCC warning is about the vector type's alignment attribute, which a PacketBlock member keeps.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wignored-attributes"
/// @brief dst (cols x rows, leading dimension cols) = src^T (src rows x cols, leading dimension lda).
///
/// In blocks of one packet square, transposed in registers (Eigen's ptranspose); the rows and columns
/// that do not fill a packet are copied one by one. A copy, so the bits do not depend on the blocks.
template <class T>
void transpose_into(const T* src, index rows, index cols, index lda, T* dst) {
  namespace ei = Eigen::internal;
  using P = typename gemm_traits<T>::packet;
  constexpr index ps = gemm_traits<T>::ps;
  const index rm = rows - rows % ps, cm = cols - cols % ps;
  // A band of ps source rows at a time, across all columns: the stores then fill ps rows of dst in
  // order. Going down the source's columns instead stores ps lines a power of two apart when cols is
  // one (the MLP's 256 x 256 weight), which took three times as long with AVX2 on Zen 5.
  for (index i0 = 0; i0 < rm; i0 += ps) {
    for (index j0 = 0; j0 < cm; j0 += ps) {
      ei::PacketBlock<P, static_cast<int>(ps)> blk;
#pragma GCC unroll 16
      for (index j = 0; j < ps; ++j) blk.packet[j] = ei::ploadu<P>(src + i0 + (j0 + j) * lda);
      ei::ptranspose(blk);
#pragma GCC unroll 16
      for (index r = 0; r < ps; ++r) ei::pstoreu(dst + j0 + (i0 + r) * cols, blk.packet[r]);
    }
  }
  for (index j = 0; j < cm; ++j) {
    for (index i = rm; i < rows; ++i) dst[j + i * cols] = src[i + j * lda];
  }
  for (index j = cm; j < cols; ++j) {
    for (index i = 0; i < rows; ++i) dst[j + i * cols] = src[i + j * lda];
  }
}
#pragma GCC diagnostic pop

// The transposes kept on one thread while a transpose_reuse is alive.
template <class T>
struct transpose_memo {
  static constexpr int capacity = 8;
  struct entry {
    const T* src = nullptr;
    index rows = 0, cols = 0, lda = 0;
    std::vector<T> at;
  };
  std::array<entry, capacity> entries;
  int used = 0;
  int depth = 0;
};

template <class T>
transpose_memo<T>& thread_transpose_memo() {
  thread_local transpose_memo<T> memo;
  return memo;
}

/// @brief While one is alive on a thread, transposed() there transposes each matrix once and hands out
/// that transpose again for the same matrix (same data, shape and stride).
///
/// For a backward pass that reads the same weights in two column ranges and again further down; the
/// matrices transposed in its lifetime must not change in it. Scopes nest; the outermost one's end
/// forgets the transposes and keeps their buffers.
template <class T>
class transpose_reuse {
 public:
  transpose_reuse() noexcept { ++thread_transpose_memo<T>().depth; }
  ~transpose_reuse() {
    auto& memo = thread_transpose_memo<T>();
    if (--memo.depth > 0) return;
    for (int e = 0; e < memo.used; ++e) memo.entries[static_cast<std::size_t>(e)].src = nullptr;
    memo.used = 0;
  }
  transpose_reuse(const transpose_reuse&) = delete;
  transpose_reuse& operator=(const transpose_reuse&) = delete;
};

/// @brief A^T (A is rows x cols) in a per-thread buffer, cols x rows: valid until this thread's next
/// transposed() outside a transpose_reuse, or the end of the transpose_reuse it was made in.
template <class T>
Eigen::Map<const matrix<T>> transposed(const Eigen::Ref<const matrix<T>>& a) {
  const index rows = a.rows(), cols = a.cols(), lda = a.outerStride();
  auto& memo = thread_transpose_memo<T>();
  if (memo.depth > 0) {
    for (int e = 0; e < memo.used; ++e) {
      const auto& en = memo.entries[static_cast<std::size_t>(e)];
      if (en.src == a.data() && en.rows == rows && en.cols == cols && en.lda == lda)
        return {en.at.data(), cols, rows};
    }
    if (memo.used < transpose_memo<T>::capacity) {
      auto& en = memo.entries[static_cast<std::size_t>(memo.used++)];
      if (en.at.size() < static_cast<std::size_t>(rows * cols))
        en.at.resize(static_cast<std::size_t>(rows * cols));
      transpose_into<T>(a.data(), rows, cols, lda, en.at.data());
      en.src = a.data();
      en.rows = rows;
      en.cols = cols;
      en.lda = lda;
      return {en.at.data(), cols, rows};
    }
  }
  T* at = transpose_scratch<T>(rows * cols);
  transpose_into<T>(a.data(), rows, cols, lda, at);
  return {at, cols, rows};
}

/// @brief C = A^T B or C += A^T B; A is k x m (e.g. a weight matrix), B k x n, C m x n.
///
/// A is transposed into a per-thread buffer first (A is small next to B), so that C's rows are
/// contiguous in it.
template <class T, bool Tiles = gemm_traits<T>::prefer_tiles>
void gemm_at(Eigen::Ref<matrix<T>> c, const Eigen::Ref<const matrix<T>>& a,
             const Eigen::Ref<const matrix<T>>& b, bool accumulate) {
  eigen_assert(a.cols() == c.rows() && b.cols() == c.cols() && a.rows() == b.rows());
  // With few columns (a GRU step's state: 16-32) the transpose of A costs more than the tiles gain:
  // Eigen's product is 1.1-1.4x faster there on AVX2 (benchmarks/nn/README.md).
  if (!Tiles || c.cols() < transpose_min_cols) {
    if (accumulate) {
      c.noalias() += a.transpose() * b;
    } else {
      c.noalias() = a.transpose() * b;
    }
    return;
  }
  gemm<T, true>(c, transposed<T>(a), b, accumulate);
}

/// @brief C = A^T B where mask > 0, else 0 (mask m x n): an input gradient through a ReLU whose output
/// is `mask`, in one pass.
///
/// The same bits as gemm_at(c, a, b, false) followed by select(mask > 0, c, 0).
template <class T, bool Tiles = gemm_traits<T>::prefer_tiles>
void gemm_at_masked(Eigen::Ref<matrix<T>> c, const Eigen::Ref<const matrix<T>>& a,
                    const Eigen::Ref<const matrix<T>>& b, const Eigen::Ref<const matrix<T>>& mask) {
  eigen_assert(a.cols() == c.rows() && b.cols() == c.cols() && a.rows() == b.rows() &&
               mask.rows() == c.rows() && mask.cols() == c.cols());
  const index m = c.rows(), n = c.cols(), k = a.rows();
  if (m == 0 || n == 0) return;
  const index m_main = Tiles ? m - m % gemm_traits<T>::ps : 0;
  bool fused = m_main > 0 && n >= transpose_min_cols && k > 0;
#ifdef LANS_GEMM_BF16
  fused = fused && !std::is_same_v<T, float>;
#endif
  if (!fused) {
    gemm_at<T, Tiles>(c, a, b, false);
    c = (mask.array() > T(0)).select(c, T(0));
    return;
  }
  const auto at = transposed<T>(a);
  gemm_nn_main<T, tile_init::zero, tile_end::mask>(m_main, n, k, at.data(), at.outerStride(), b.data(),
                                                   b.outerStride(), c.data(), c.outerStride(),
                                                   {nullptr, mask.data(), mask.outerStride()});
  const index rest = m - m_main;
  if (rest == 0) return;
  eigen_rows_from<T, false>(c, at, b, false, m_main);
  auto c_rest = c.bottomRows(rest);
  c_rest = (mask.bottomRows(rest).array() > T(0)).select(c_rest, T(0));
}

}  // namespace lans::nn::detail
