// This CPU's fp32 FMA peak at the build's vector width, measured in the benchmark's own process:
// the yardstick the benchmarks divide their GFLOP/s by. 12 independent FMA chains per thread (named
// register variables, so none is spilled: two FMA pipes x 4-5 cycles of latency need at least 10), each
// chain acc = acc * a + b, for 1 and 2 threads (std::thread, one chain set each, pinned to CPUs 0 and 1
// when the affinity call succeeds), best of a few repetitions of ~80 ms. Also whether the CPU has
// AVX512_BF16 (runtime CPUID), for bench_bf16's question. And the other yardstick, for a product
// that reads its weights once per call (acting: one column): `read_once`, the time to read a buffer with
// vector loads, and the per-core L2 size that decides where such a buffer stays between calls.
//
// Check that the kernel stays in registers after a change (the inner loop must be vfmadd on registers
// only, no memory operands, no spills):
//   objdump -d --no-show-raw-insn <benchmark> | awk '/fma_chains_kernel/,/ret/'
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <immintrin.h>
#endif
#if defined(__linux__)
#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>
#endif

namespace lans_bench {

namespace detail {

// 12 independent accumulators, spelled out so that the compiler keeps each in its own register
// (a loop over an array of vectors that it does not unroll is spilled to the stack: ~5x low).
#define LANS_PEAK_CHAINS(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11)
constexpr int peak_chains = 12;

#if defined(__AVX512F__)
constexpr int peak_lanes = 16;
constexpr const char* peak_isa = "AVX-512 (zmm, 16 floats)";
using peak_vec = __m512;
inline peak_vec peak_set1(float x) { return _mm512_set1_ps(x); }
inline peak_vec peak_fma(peak_vec acc, peak_vec a, peak_vec b) { return _mm512_fmadd_ps(acc, a, b); }
inline peak_vec peak_add(peak_vec x, peak_vec y) { return _mm512_add_ps(x, y); }
inline peak_vec peak_load(const float* p) { return _mm512_loadu_ps(p); }
#elif defined(__AVX2__) && defined(__FMA__)
constexpr int peak_lanes = 8;
constexpr const char* peak_isa = "AVX2/FMA (ymm, 8 floats)";
using peak_vec = __m256;
inline peak_vec peak_set1(float x) { return _mm256_set1_ps(x); }
inline peak_vec peak_fma(peak_vec acc, peak_vec a, peak_vec b) { return _mm256_fmadd_ps(acc, a, b); }
inline peak_vec peak_add(peak_vec x, peak_vec y) { return _mm256_add_ps(x, y); }
inline peak_vec peak_load(const float* p) { return _mm256_loadu_ps(p); }
#elif defined(__SSE2__)
constexpr int peak_lanes = 4;
constexpr const char* peak_isa = "SSE2 (xmm, 4 floats, multiply + add: no FMA in this build)";
using peak_vec = __m128;
inline peak_vec peak_set1(float x) { return _mm_set1_ps(x); }
inline peak_vec peak_fma(peak_vec acc, peak_vec a, peak_vec b) { return _mm_add_ps(_mm_mul_ps(acc, a), b); }
inline peak_vec peak_add(peak_vec x, peak_vec y) { return _mm_add_ps(x, y); }
inline peak_vec peak_load(const float* p) { return _mm_loadu_ps(p); }
#else
constexpr int peak_lanes = 1;
constexpr const char* peak_isa = "scalar";
using peak_vec = float;
inline peak_vec peak_set1(float x) { return x; }
inline peak_vec peak_fma(peak_vec acc, peak_vec a, peak_vec b) { return acc * a + b; }
inline peak_vec peak_add(peak_vec x, peak_vec y) { return x + y; }
inline peak_vec peak_load(const float* p) { return *p; }
#endif

// The lanes' sum, through memory for every width (not _mm512_reduce_add_ps: GCC 12's version of that
// trips -Wuninitialized, PR 105593).
static_assert(sizeof(peak_vec) == sizeof(float) * peak_lanes, "a vector is its lanes");
inline float peak_sum(peak_vec x) {
  float v[peak_lanes];
  std::memcpy(v, &x, sizeof v);
  float s = 0;
  for (float e : v) s += e;
  return s;
}

// `iters` x 2 rounds x 12 chains of acc = acc * a + b. With a = 1 - 2^-20 and b = 2^-20 every chain stays
// near 1 (no overflow, no denormals). Not inlined, so that objdump shows it by name.
[[gnu::noinline]] inline float fma_chains_kernel(std::int64_t iters, float a_in, float b_in) {
  const peak_vec a = peak_set1(a_in), b = peak_set1(b_in);
#define LANS_PEAK_DECL(i) peak_vec acc##i = peak_set1(1.0f + static_cast<float>(i) * 1e-3f);
#define LANS_PEAK_STEP(i) acc##i = peak_fma(acc##i, a, b);
  LANS_PEAK_CHAINS(LANS_PEAK_DECL)
  for (std::int64_t k = 0; k < iters; ++k) {
    LANS_PEAK_CHAINS(LANS_PEAK_STEP)
    LANS_PEAK_CHAINS(LANS_PEAK_STEP)
  }
  const peak_vec s = peak_add(peak_add(peak_add(peak_add(acc0, acc1), peak_add(acc2, acc3)),
                                       peak_add(peak_add(acc4, acc5), peak_add(acc6, acc7))),
                              peak_add(peak_add(acc8, acc9), peak_add(acc10, acc11)));
#undef LANS_PEAK_DECL
#undef LANS_PEAK_STEP
  return peak_sum(s);
}
#undef LANS_PEAK_CHAINS

// Reads p[0, n) once with vector loads into 4 independent sums (enough to keep both load ports busy:
// an add's latency is 3-4 cycles) and returns their total; n is rounded down to 4 vectors. What a
// matrix-vector product whose weights are read once per call cannot beat: the time to read them.
[[gnu::noinline]] inline float read_kernel(const float* p, std::int64_t n) {
  peak_vec s0 = peak_set1(0), s1 = s0, s2 = s0, s3 = s0;
  for (std::int64_t k = 0; k + 4 * peak_lanes <= n; k += 4 * peak_lanes) {
    s0 = peak_add(s0, peak_load(p + k));
    s1 = peak_add(s1, peak_load(p + k + peak_lanes));
    s2 = peak_add(s2, peak_load(p + k + 2 * peak_lanes));
    s3 = peak_add(s3, peak_load(p + k + 3 * peak_lanes));
  }
  return peak_sum(peak_add(peak_add(s0, s1), peak_add(s2, s3)));
}

// FLOPs of one kernel iteration: 2 rounds x 12 chains x lanes x (multiply + add).
constexpr double flops_per_iter = 2.0 * peak_chains * peak_lanes * 2.0;

inline void pin_to_cpu([[maybe_unused]] int cpu) {
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<unsigned>(cpu) % CPU_SETSIZE, &set);
  (void)pthread_setaffinity_np(pthread_self(), sizeof(set), &set);  // best effort
#endif
}

// CPU time of the calling thread in seconds (0 where not available).
inline double thread_cpu_seconds() {
#if defined(__linux__)
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0) {
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
#endif
  return 0;
}

inline volatile float peak_sink = 0;

}  // namespace detail

/// The measured fp32 peak of this process's CPU at the build's vector width.
struct peak_flops {
  double gflops_1t = 0;                       ///< one thread, best repetition
  double gflops_2t = 0;                       ///< two threads side by side (sum of both), best repetition
  double cpu_share_1t = 1, cpu_share_2t = 1;  ///< CPU time / wall time of the threads in those repetitions
  /// The peak for `threads` threads (1 or 2; more is taken as 2).
  [[nodiscard]] double for_threads(int threads) const { return threads <= 1 ? gflops_1t : gflops_2t; }
};

/// One measurement: GFLOP/s of the best repetition and the threads' CPU share in it.
struct peak_run {
  double gflops = 0;
  double cpu_share = 1;  ///< < 1: the threads were preempted (another process on the cores)
};

/// GFLOP/s of `threads` threads each running the FMA chains for ~`seconds`, best of `reps`.
inline peak_run measure_peak_gflops(int threads, double seconds = 0.08, int reps = 5) {
  using clock = std::chrono::steady_clock;
  // Calibrate the iteration count on this thread (~10 ms), then scale to `seconds`.
  std::int64_t iters = 1 << 16;
  for (;;) {
    const auto t0 = clock::now();
    detail::peak_sink = detail::fma_chains_kernel(iters, 1.0f - 0x1p-20f, 0x1p-20f);
    const double s = std::chrono::duration<double>(clock::now() - t0).count();
    if (s > 0.01) {
      iters = std::max<std::int64_t>(1, static_cast<std::int64_t>(static_cast<double>(iters) * seconds / s));
      break;
    }
    iters *= 2;
  }
  peak_run best;
  for (int r = 0; r < reps; ++r) {
    std::atomic<int> ready{0};
    std::atomic<bool> go{false};
    std::vector<double> secs(static_cast<std::size_t>(threads), 0.0), cpu(secs);
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
      pool.emplace_back([&, t] {
        if (threads > 1) detail::pin_to_cpu(t);
        ready.fetch_add(1);
        while (!go.load(std::memory_order_acquire)) {
        }
        const auto t0 = clock::now();
        const double c0 = detail::thread_cpu_seconds();
        const float v = detail::fma_chains_kernel(iters, 1.0f - 0x1p-20f, 0x1p-20f);
        cpu[static_cast<std::size_t>(t)] = detail::thread_cpu_seconds() - c0;
        secs[static_cast<std::size_t>(t)] = std::chrono::duration<double>(clock::now() - t0).count();
        if (v == 0.0f) detail::peak_sink = v;  // never true; keeps the result live
      });
    }
    while (ready.load() < threads) {
    }
    go.store(true, std::memory_order_release);
    for (auto& th : pool) th.join();
    // The threads' FLOPs over the slowest thread's time: what `threads` cores deliver together.
    const double slowest = *std::max_element(secs.begin(), secs.end());
    const double g = threads * static_cast<double>(iters) * detail::flops_per_iter / slowest * 1e-9;
    if (g > best.gflops) {
      double c = 0, w = 0;
      for (std::size_t t = 0; t < secs.size(); ++t) c += cpu[t], w += secs[t];
      best = {g, c > 0 ? c / w : 1.0};
    }
  }
  return best;
}

/// Measures the 1- and 2-thread peaks (about 1 s in all).
inline peak_flops measure_peak() {
  const peak_run one = measure_peak_gflops(1), two = measure_peak_gflops(2);
  return {one.gflops, two.gflops, one.cpu_share, two.cpu_share};
}

/// Whether this CPU can run bf16 dot products (AVX512_BF16's VDPBF16PS), by runtime CPUID.
struct bf16_support {
  bool avx512f = false;     ///< AVX-512 foundation (OS-enabled, as GCC's __builtin_cpu_supports checks)
  bool avx512bf16 = false;  ///< __builtin_cpu_supports("avx512bf16")
  bool cpuid_bit = false;   ///< CPUID leaf 7 subleaf 1, EAX bit 5 (AVX512_BF16)
  [[nodiscard]] bool available() const { return avx512bf16 && cpuid_bit; }
};

inline bf16_support query_bf16() {
  bf16_support s;
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  s.avx512f = __builtin_cpu_supports("avx512f") != 0;
  s.avx512bf16 = __builtin_cpu_supports("avx512bf16") != 0;
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (__get_cpuid_count(7, 1, &a, &b, &c, &d) != 0) s.cpuid_bit = ((a >> 5) & 1u) != 0;
#endif
  return s;
}

/// Prints the peak and the bf16 answer (the header of a benchmark's output).
inline void print_peak(const peak_flops& p) {
  std::printf("fp32 FMA peak measured in this process, %s, %d independent chains per thread:\n",
              detail::peak_isa, detail::peak_chains);
  std::printf("  1 thread  %8.1f GFLOP/s  (CPU share %.2f: %.1f GFLOP per CPU-second)\n", p.gflops_1t,
              p.cpu_share_1t, p.gflops_1t / p.cpu_share_1t);
  std::printf("  2 threads %8.1f GFLOP/s  (CPU share %.2f; %.2fx one thread, ~2x expected on 2 idle cores)\n",
              p.gflops_2t, p.cpu_share_2t, p.gflops_2t / p.gflops_1t);
  if (p.cpu_share_1t < 0.95 || p.cpu_share_2t < 0.95 || p.gflops_2t < 1.7 * p.gflops_1t) {
    std::printf(
        "  warning: the peak threads did not have their cores to themselves (CPU share < 0.95 or 2 "
        "threads < 1.7x one): the machine is loaded, fractions of peak below are not the hardware's\n");
  }
  const bf16_support b = query_bf16();
  if (b.available()) {
    std::printf("bf16: AVX512_BF16 available (VDPBF16PS); bf16 dot products can be measured on this CPU\n");
  } else {
    std::printf(
        "bf16: no AVX512_BF16 on this CPU (CPUID 7.1 EAX bit 5 = %d, __builtin_cpu_supports(\"avx512bf16\") "
        "= "
        "%d, AVX-512F %s): the bf16 measurement is skipped; no bf16 dot-product instruction exists here to "
        "measure (it needs AVX512_BF16, e.g. Zen 4/5 or Cooper Lake and later)\n",
        b.cpuid_bit ? 1 : 0, b.avx512bf16 ? 1 : 0, b.avx512f ? "present" : "absent");
  }
  std::fflush(stdout);
}

/// True when the command line only lists the benchmarks or asks for help: nothing is timed, so
/// neither is the peak (it takes about a second).
inline bool times_nothing(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h" || a == "--benchmark_list_tests" || a == "--benchmark_list_tests=true" ||
        a == "--benchmark_list_tests=1")
      return true;
  }
  return false;
}

/// Sum of p[0, n) read once with vector loads (read_kernel); use it as a benchmark's work.
inline float read_once(const float* p, std::int64_t n) { return detail::read_kernel(p, n); }

/// This core's L2 cache in bytes as the C library reports it (0 when it does not).
inline long l2_cache_bytes() {
#if defined(__linux__) && defined(_SC_LEVEL2_CACHE_SIZE)
  const long b = sysconf(_SC_LEVEL2_CACHE_SIZE);
  return b > 0 ? b : 0;
#else
  return 0;
#endif
}

}  // namespace lans_bench
