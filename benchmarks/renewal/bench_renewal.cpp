// Construction of thinned renewal laws: thinning the long-tailed hand-written law
// P(Δ > k) = (k + 1)^-3 with c = 0.5 takes 66 s with the exact O(K²) recursion up to 2^20 terms. The
// target is a ratio against the paper's capped Gamma law thinned the same way, in the same run, and
// an absolute budget of well under a second ("@0.25": a quarter of one).
#include <benchmark/benchmark.h>

#include <cmath>

#include "lans/renewal/discrete_gamma.hpp"
#include "lans/renewal/law.hpp"
#include "lans/renewal/thinned.hpp"
#include "ratio_main.hpp"

namespace {
// That user law, all seven members written by hand.
struct heavy_tail {
  double survival(int k) const { return k < 1 ? 1.0 : std::pow(k + 1.0, -3.0); }
  double pmf(int k) const { return k < 1 ? 0.0 : survival(k - 1) - survival(k); }
  double hazard(int k) const { return k < 1 ? 0.0 : pmf(k) / survival(k - 1); }
  double mean_interval() const { return 1.2020569031595942; }  // ζ(3)
  double rate() const { return 1.0 / mean_interval(); }
  int max_interval() const { return 0; }
  template <class G>
  int sample_interval(G& g) const {
    return static_cast<int>(std::floor(std::pow(lans::random::uniform01_open_left(g), -1.0 / 3.0)));
  }
};

void thin_paper(benchmark::State& state) {
  const auto inner = lans::renewal::discrete_gamma::paper();
  for (auto _ : state) {
    lans::renewal::thinned<lans::renewal::discrete_gamma> t(inner, 0.5);
    benchmark::DoNotOptimize(t.pmf(3));
  }
}

void thin_heavy(benchmark::State& state) {
  for (auto _ : state) {
    lans::renewal::thinned<heavy_tail> t(heavy_tail{}, 0.5);
    benchmark::DoNotOptimize(t.pmf(3));
  }
}

// The same tail defined by its pmf alone (law caps it at K = 10^4), then thinned.
void thin_heavy_from_pmf(benchmark::State& state) {
  const auto inner =
      lans::renewal::from_pmf([](int k) { return std::pow(k, -3.0) - std::pow(k + 1.0, -3.0); });
  for (auto _ : state) {
    lans::renewal::thinned<decltype(inner)> t(inner, 0.5);
    benchmark::DoNotOptimize(t.pmf(3));
  }
}

void build_heavy_from_pmf(benchmark::State& state) {
  for (auto _ : state) {
    auto law = lans::renewal::from_pmf([](int k) { return std::pow(k, -3.0) - std::pow(k + 1.0, -3.0); });
    benchmark::DoNotOptimize(law.mean_interval());
  }
}

// Default unit (ns) for all: ratio_main divides the reported times as they are.
BENCHMARK(thin_paper)->Name("thin_paper");
BENCHMARK(thin_heavy)->Name("thin_heavy");
BENCHMARK(thin_heavy_from_pmf)->Name("thin_heavy_from_pmf");
BENCHMARK(build_heavy_from_pmf)->Name("build_heavy_from_pmf");
}  // namespace

LANS_BENCHMARK_RATIO_MAIN({{"thin_heavy", "thin_paper"},
                           {"thin_heavy_from_pmf", "thin_paper"},
                           {"thin_heavy", "@0.25"},
                           {"thin_heavy_from_pmf", "@0.25"},
                           {"build_heavy_from_pmf", "@0.25"}})
