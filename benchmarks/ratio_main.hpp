// A Google Benchmark main that, after the usual console table, prints the ratio of named pairs of
// benchmarks measured in the same run: benchmark targets are ratios against a baseline, never
// absolute times. Use: LANS_BENCHMARK_RATIO_MAIN({{"wrapped", "raw"}, {"x", "@0.05"}}); times are in ns
// instead of BENCHMARK_MAIN().
#pragma once

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace lans_bench {

class ratio_reporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs) {
      // Aggregates (mean/median) replace single runs when repetitions are requested.
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      times[r.run_name.function_name + (r.run_name.args.empty() ? "" : "/" + r.run_name.args)] =
          r.GetAdjustedRealTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> times;
};

inline int ratio_main(int argc, char** argv, const std::vector<std::pair<std::string, std::string>>& pairs) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  ratio_reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf("\nratios (same run, real time):\n");
  for (const auto& [num, den] : pairs) {
    const auto a = reporter.times.find(num);
    if (a == reporter.times.end()) continue;
    if (!den.empty() && den[0] == '@') {
      // "@<seconds>": a fixed budget rather than another benchmark, e.g. "@0.05" for a 50 ms step.
      const double budget_ns = std::stod(den.substr(1)) * 1e9;
      std::printf("  %-40s / budget %-25s = %.5f\n", num.c_str(), den.substr(1).append(" s").c_str(),
                  a->second / budget_ns);
      continue;
    }
    const auto b = reporter.times.find(den);
    if (b == reporter.times.end()) continue;
    std::printf("  %-40s / %-32s = %.3f\n", num.c_str(), den.c_str(), a->second / b->second);
  }
  benchmark::Shutdown();
  return 0;
}

}  // namespace lans_bench

#define LANS_BENCHMARK_RATIO_MAIN(...) \
  int main(int argc, char** argv) { return lans_bench::ratio_main(argc, argv, __VA_ARGS__); }
