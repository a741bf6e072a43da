// The bf16 question, measured: does a bf16-input / fp32-accumulate product (AVX512_BF16's
// VDPBF16PS, two multiply-adds per fp32 lane per instruction) beat the library's fp32 products at the
// gradient step's shapes by enough for the whole step to gain 1.4x?
//
// main first measures, in this process and on one thread, the fp32 FMA peak (../peak_flops.hpp) and the
// bf16 dot-product peak (the same 12 register-resident chains with VDPBF16PS). Then, per App. B shape of
// the step (C = A B, m x k times k x n, all column-major), one thread:
//   BM_fp32/<shape>         the production product, lans::nn::detail::gemm / gemm_bt / gemm_at (tiles);
//   BM_bf16_kernel/<shape>  the bf16 register tile of nn/detail/gemm_bf16.hpp (3 packets x 8 columns, as
//                           the fp32 tiles) on operands converted and packed beforehand (the ceiling:
//                           conversion free);
//   BM_bf16_convert_b/<shape>  the same with B (the sequence batch: activations or gradients, new at
//                           every call) converted and packed inside each call; A (a weight matrix) packed
//                           beforehand, as fp32 master weights converted once per Adam step would be;
//   BM_bf16_convert_ab/<shape> both operands converted and packed inside each call.
// Each bf16 result is checked against a double-precision product of the same bf16-rounded operands (the
// kernel must be exact up to fp32 accumulation) and its error against the fp32 operands' product is
// printed: what bf16 inputs cost in accuracy. On a CPU without AVX512_BF16 the bf16 benchmarks skip with
// a message and only the fp32 ones run. The ratios after the run are bf16 over fp32 time, per shape.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../peak_flops.hpp"
#include "../ratio_main.hpp"
#include "lans/nn/detail/gemm.hpp"
#include "lans/nn/detail/gemm_bf16.hpp"
#include "lans/nn/product_blocking.hpp"

namespace {

using lans::nn::index;
using fmat = lans::nn::matrix<float>;

// How the step's product reads its operands: A B (forward, W x), A B^T (weight gradient, dy x^T: B is
// given as its n x k transpose), A^T B (input gradient, W^T dy: A is given as its k x m transpose).
enum class form { nn, nt, tn };

struct shape {
  const char* name;
  index m, k, n;
  form f;
};

// The App. B products of one step (obs 40, act 6; E 32, H 128, M 256; 2,048 frames a batch), each of
// the three forms, and one step of the GRU's serial recurrence: W_hh times a 32-column state (a whole
// batch's; each core's half batch has 16).
constexpr shape shapes[] = {
    {"mlp_fwd_256x256x2048", 256, 256, 2048, form::nn},  // MLP hidden layer forward
    {"mlp_fwd_256x160x2048", 256, 160, 2048, form::nn},  // MLP input layer forward ((H + E) -> M)
    {"gru_ih_384x32x2048", 384, 32, 2048, form::nn},     // GRU input projection forward
    {"dw_256x2048x160", 256, 2048, 160, form::nt},       // MLP input layer weight gradient
    {"dw_256x2048x256", 256, 2048, 256, form::nt},       // MLP hidden layer weight gradient
    {"dx_160x256x2048", 160, 256, 2048, form::tn},       // MLP input layer input gradient
    {"w_hh_384x128x32", 384, 128, 32, form::nn},         // one step of the GRU recurrence
};

// The operands as the step holds them: A (or its transpose) and B (or its transpose) in fp32.
struct operands {
  fmat a, b;  // a: m x k (nn, nt) or k x m (tn); b: k x n (nn, tn) or n x k (nt)
  fmat c;     // m x n
  explicit operands(const shape& s) {
    std::mt19937 gen(20261218);
    std::normal_distribution<float> d(0.f, 1.f);
    a = s.f == form::tn ? fmat(s.k, s.m) : fmat(s.m, s.k);
    b = s.f == form::nt ? fmat(s.n, s.k) : fmat(s.k, s.n);
    for (fmat* x : {&a, &b})
      for (index i = 0; i < x->size(); ++i) x->data()[i] = d(gen);
    c = fmat::Zero(s.m, s.n);
  }
  // A[i, kk] and B[kk, j] whatever the form.
  [[nodiscard]] float a_at(form f, index i, index kk) const { return f == form::tn ? a(kk, i) : a(i, kk); }
  [[nodiscard]] float b_at(form f, index kk, index j) const { return f == form::nt ? b(j, kk) : b(kk, j); }
};

void fp32_product(const shape& s, operands& o) {
  namespace d = lans::nn::detail;
  switch (s.f) {
    case form::nn:
      d::gemm<float>(o.c, o.a, o.b, false);
      break;
    case form::nt:
      d::gemm_bt<float>(o.c, o.a, o.b, false);
      break;
    case form::tn:
      d::gemm_at<float>(o.c, o.a, o.b, false);
      break;
  }
}

#ifdef LANS_DETAIL_BF16_X86
#define LANS_BF16_TARGET LANS_DETAIL_BF16_TARGET
constexpr bool bf16_compiled = true;
namespace impl = lans::nn::detail::bf16::impl;

// The operands packed as the library's bf16 products pack them (nn/detail/gemm_bf16.hpp); for the input
// gradient, A^T is first transposed into a buffer in fp32, as gemm_at does before its product.
struct packed {
  std::vector<std::uint32_t> a, b;
  fmat a_transposed;
};

void pack(const shape& s, const operands& o, packed& pk, bool a_too, bool b_too) {
  if (a_too) {
    if (s.f == form::tn) {
      pk.a_transposed.noalias() = o.a.transpose();
      impl::pack_a(pk.a_transposed.data(), pk.a_transposed.outerStride(), s.m, s.k, pk.a);
    } else {
      impl::pack_a(o.a.data(), o.a.outerStride(), s.m, s.k, pk.a);
    }
  }
  if (b_too) {
    if (s.f == form::nt) {
      impl::pack_bt(o.b.data(), o.b.outerStride(), s.n, s.k, pk.b);
    } else {
      impl::pack_b(o.b.data(), o.b.outerStride(), s.k, s.n, pk.b);
    }
  }
}

void bf16_gemm(const shape& s, const packed& pk, fmat& c) {
  const impl::b_layout bl = s.f == form::nt ? impl::b_layout{1, s.n} : impl::b_layout{impl::pairs(s.k), 1};
  impl::gemm_packed(s.m, s.n, s.k, pk.a.data(), pk.b.data(), bl, c.data(), c.outerStride(), false);
}

// The bf16 peak: 12 chains of VDPBF16PS on registers, 2 x 16 multiply-adds per lane pair each.
#define LANS_BF16_CHAINS(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11)
[[gnu::noinline]] LANS_BF16_TARGET float bf16_chains_kernel(std::int64_t iters, float a_in, float b_in) {
  const __m512bh a = _mm512_cvtne2ps_pbh(_mm512_set1_ps(a_in), _mm512_set1_ps(a_in));
  const __m512bh b = _mm512_cvtne2ps_pbh(_mm512_set1_ps(b_in), _mm512_set1_ps(b_in));
#define LANS_BF16_DECL(i) __m512 acc##i = _mm512_set1_ps(static_cast<float>(i));
#define LANS_BF16_STEP(i) acc##i = _mm512_dpbf16_ps(acc##i, a, b);
  LANS_BF16_CHAINS(LANS_BF16_DECL)
  for (std::int64_t k = 0; k < iters; ++k) {
    LANS_BF16_CHAINS(LANS_BF16_STEP)
    LANS_BF16_CHAINS(LANS_BF16_STEP)
  }
  const __m512 s =
      _mm512_add_ps(_mm512_add_ps(_mm512_add_ps(_mm512_add_ps(acc0, acc1), _mm512_add_ps(acc2, acc3)),
                                  _mm512_add_ps(_mm512_add_ps(acc4, acc5), _mm512_add_ps(acc6, acc7))),
                    _mm512_add_ps(_mm512_add_ps(acc8, acc9), _mm512_add_ps(acc10, acc11)));
#undef LANS_BF16_DECL
#undef LANS_BF16_STEP
  float v[16];
  _mm512_storeu_ps(v, s);
  float t = 0;
  for (float e : v) t += e;
  return t;
}
#undef LANS_BF16_CHAINS
// 2 rounds x 12 chains x 16 lanes x 2 multiply-adds x 2 FLOPs per iteration.
constexpr double bf16_flops_per_iter = 2.0 * 12 * 16 * 2 * 2;
#else
constexpr bool bf16_compiled = false;
struct packed {};
void pack(const shape&, const operands&, packed&, bool, bool) {}
void bf16_gemm(const shape&, const packed&, fmat&) {}
float bf16_chains_kernel(std::int64_t, float, float) { return 0; }
constexpr double bf16_flops_per_iter = 0;
#endif

bool bf16_here() { return bf16_compiled && lans_bench::query_bf16().available(); }

// GFLOP/s of one thread's bf16 chains for ~`seconds`, best of 5 (0 without AVX512_BF16).
double bf16_peak_gflops(double seconds = 0.08) {
  if (!bf16_here()) return 0;
  using clock = std::chrono::steady_clock;
  std::int64_t iters = 1 << 16;
  double best = 0;
  volatile float sink = 0;
  for (;;) {
    const auto t0 = clock::now();
    sink = bf16_chains_kernel(iters, 1.0f, 0.0f);
    const double sec = std::chrono::duration<double>(clock::now() - t0).count();
    if (sec > 0.01) {
      iters =
          std::max<std::int64_t>(1, static_cast<std::int64_t>(static_cast<double>(iters) * seconds / sec));
      break;
    }
    iters *= 2;
  }
  for (int r = 0; r < 5; ++r) {
    const auto t0 = clock::now();
    sink = bf16_chains_kernel(iters, 1.0f, 0.0f);
    const double sec = std::chrono::duration<double>(clock::now() - t0).count();
    best = std::max(best, static_cast<double>(iters) * bf16_flops_per_iter / sec * 1e-9);
  }
  (void)sink;
  return best;
}

double flops(const shape& s) {
  return 2.0 * static_cast<double>(s.m) * static_cast<double>(s.k) * static_cast<double>(s.n);
}

void set_rate(benchmark::State& st, const shape& s) {
  st.counters["GFLOP/s"] = benchmark::Counter(flops(s) * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
}

// The bf16 result against the double product of the bf16-rounded operands (the kernel's own error: fp32
// accumulation, a few units of 2^-24 times sum |a b|) and against the double product of the fp32 operands
// (what bf16 inputs cost); aborts if the kernel is wrong.
void check_bf16(const shape& s, const operands& o) {
  double worst_kernel = 0, worst_input = 0;
  for (index j = 0; j < s.n; j += std::max<index>(1, s.n / 13)) {
    for (index i = 0; i < s.m; i += std::max<index>(1, s.m / 17)) {
      double rounded = 0, exact = 0, magnitude = 0;
      for (index kk = 0; kk < s.k; ++kk) {
        const float x = o.a_at(s.f, i, kk), y = o.b_at(s.f, kk, j);
        rounded +=
            static_cast<double>(lans::nn::detail::bf16::rounded(x)) * lans::nn::detail::bf16::rounded(y);
        exact += static_cast<double>(x) * y;
        magnitude += std::abs(static_cast<double>(x) * y);
      }
      const double got = o.c(i, j);
      worst_kernel = std::max(worst_kernel, std::abs(got - rounded) / magnitude);
      worst_input = std::max(worst_input, std::abs(got - exact) / magnitude);
    }
  }
  // fp32 accumulation over k steps: at most k x 2^-24 of sum |a b| (Higham), far above what happens.
  const double bound = static_cast<double>(s.k) * 0x1p-24;
  std::printf("bf16 %-22s error / sum|a b|: kernel %.2e (bound %.1e), against fp32 operands %.2e\n", s.name,
              worst_kernel, bound, worst_input);
  if (!(worst_kernel <= bound)) {
    std::fprintf(stderr, "bench_bf16: the bf16 kernel is wrong on %s (%.3e > %.3e)\n", s.name, worst_kernel,
                 bound);
    std::exit(1);
  }
}

void BM_fp32(benchmark::State& st, shape s) {
  operands o(s);
  for (auto _ : st) {
    fp32_product(s, o);
    benchmark::DoNotOptimize(o.c.data());
    benchmark::ClobberMemory();
  }
  set_rate(st, s);
}

// mode 0: kernel on packed operands; 1: B packed in the loop; 2: both packed in the loop.
void bf16_bench(benchmark::State& st, const shape& s, int mode) {
  if (!bf16_here()) {
    st.SkipWithError("no AVX512_BF16 on this CPU (or not an x86-64 GCC/clang build): nothing to measure");
    return;
  }
  operands o(s);
  packed pk;
  pack(s, o, pk, true, true);
  bf16_gemm(s, pk, o.c);
  static bool checked[std::size(shapes)] = {};
  const auto at = static_cast<std::size_t>(&s - shapes);
  if (at < std::size(shapes) && !checked[at]) {
    check_bf16(s, o);
    checked[at] = true;
  }
  for (auto _ : st) {
    if (mode > 0) pack(s, o, pk, mode == 2, true);
    bf16_gemm(s, pk, o.c);
    benchmark::DoNotOptimize(o.c.data());
    benchmark::ClobberMemory();
  }
  set_rate(st, s);
}

void register_all() {
  for (const shape& s : shapes) {
    const std::string n = s.name;
    benchmark::RegisterBenchmark(("BM_fp32/" + n).c_str(), [&s](benchmark::State& st) {
      BM_fp32(st, s);
    })->UseRealTime();
    benchmark::RegisterBenchmark(("BM_bf16_kernel/" + n).c_str(), [&s](benchmark::State& st) {
      bf16_bench(st, s, 0);
    })->UseRealTime();
    benchmark::RegisterBenchmark(("BM_bf16_convert_b/" + n).c_str(), [&s](benchmark::State& st) {
      bf16_bench(st, s, 1);
    })->UseRealTime();
    benchmark::RegisterBenchmark(("BM_bf16_convert_ab/" + n).c_str(), [&s](benchmark::State& st) {
      bf16_bench(st, s, 2);
    })->UseRealTime();
  }
}

}  // namespace

// One thread throughout: the ratios are per core, as the step's products run (two networks or two half
// batches side by side, one per core).
int main(int argc, char** argv) {
  lans::nn::pin_product_blocking();
  Eigen::setNbThreads(1);
  if (!lans_bench::times_nothing(argc, argv)) {
    const lans_bench::peak_run fp32 = lans_bench::measure_peak_gflops(1);
    std::printf("fp32 FMA peak, one thread, %s: %.1f GFLOP/s (CPU share %.2f)\n",
                lans_bench::detail::peak_isa, fp32.gflops, fp32.cpu_share);
    if (bf16_here()) {
      const double bf = bf16_peak_gflops();
      std::printf("bf16 VDPBF16PS peak, one thread, zmm: %.1f GFLOP/s, %.2fx the fp32 peak\n", bf,
                  bf / fp32.gflops);
    } else {
      std::printf(
          "bf16: no AVX512_BF16 on this CPU (or this build cannot emit it): only the fp32 products run\n");
    }
    std::fflush(stdout);
  }
  register_all();
  std::vector<std::pair<std::string, std::string>> ratios;
  for (const shape& s : shapes) {
    const std::string n = s.name;
    for (const char* v : {"BM_bf16_kernel/", "BM_bf16_convert_b/", "BM_bf16_convert_ab/"})
      ratios.emplace_back(v + n, "BM_fp32/" + n);
  }
  return lans_bench::ratio_main(argc, argv, ratios);
}
