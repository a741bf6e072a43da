// lans-train's output while a run trains (the events of lans::run::train_in_directory) and the closing
// learning-curve summary. The run directory itself is the library's (lans/run/run_directory.hpp).
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <lans/core/file_system.hpp>
#include <lans/run/run_directory.hpp>
#include <lans/sac/trainer.hpp>

namespace lans_train {

namespace fs = std::filesystem;

// A progress bar on a terminal, one log line per evaluation otherwise; the opening lines of a run.
class progress {
 public:
  progress(bool quiet, std::int64_t total, std::string dir, std::string banner)
      : tty_(!quiet && isatty(2)),
        quiet_(quiet),
        total_(total),
        dir_(std::move(dir)),
        banner_(std::move(banner)) {}
  void opened(const lans::run::run_plan& p, std::int64_t rollouts, std::int64_t grad_steps) {
    using k = lans::run::start_kind;
    if (p.kind == k::restart)
      std::fprintf(stderr, "restarting %s: it stopped before its first checkpoint\n", dir_.c_str());
    if (p.kind == k::extend)
      std::fprintf(stderr, "extending %s from %d to %lld rollouts\n", dir_.c_str(), p.stored_rollouts,
                   static_cast<long long>(total_));
    if (p.kind == k::resume || p.kind == k::extend)
      std::fprintf(stderr, "resuming %s at rollout %lld (%lld gradient steps)\n", dir_.c_str(),
                   static_cast<long long>(rollouts), static_cast<long long>(grad_steps));
    std::printf("%s\n", banner_.c_str());
    std::fflush(stdout);
    first_ = rollouts;
  }
  void warning(const std::string& text) { std::fprintf(stderr, "lans-train: warning: %s\n", text.c_str()); }
  void rollout_done(std::int64_t done, double last_return) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = (done - first_) / std::max(el, 1e-9);
    const double eta = rate > 0 ? (total_ - done) / rate : 0.0;
    if (tty_) {
      const int width = 30;
      const int fill = total_ > 0 ? static_cast<int>(width * done / total_) : width;
      std::fprintf(stderr, "\r[%s%s] %lld/%lld rollouts  %.2f/s  ETA %4.0fs  last eval %.2f ",
                   std::string(static_cast<std::size_t>(fill), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - fill), '.').c_str(),
                   static_cast<long long>(done), static_cast<long long>(total_), rate, eta, last_return);
      if (done >= total_) std::fprintf(stderr, "\n");
    }
  }
  void evaluated(const lans::sac::eval_record& e) {
    if (tty_ || quiet_) return;
    std::fprintf(stderr, "rollout %lld/%lld  grad steps %lld  eval return %.2f ± %.2f  alpha %.3f  %.1fs\n",
                 static_cast<long long>(e.rollouts), static_cast<long long>(total_),
                 static_cast<long long>(e.grad_steps), e.return_mean, e.return_std, e.alpha, e.wall_time);
  }

 private:
  bool tty_, quiet_;
  std::int64_t total_, first_ = 0;
  std::string dir_, banner_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// The learning curve of a finished run, about a dozen rows.
inline void print_summary(const fs::path& csv) {
  std::istringstream in(lans::read_file(csv));
  std::string line;
  std::getline(in, line);
  std::vector<std::pair<long long, double>> curve;
  std::vector<double> sds;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    if (f.size() < 6) continue;
    curve.emplace_back(std::stoll(f[2]), std::stod(f[4]));
    sds.push_back(std::stod(f[5]));
  }
  if (curve.empty()) return;
  std::printf("\nlearning curve (evaluation return, deterministic policy, no reward scaling):\n");
  std::printf("  %10s  %12s\n", "grad steps", "return");
  const std::size_t stride = std::max<std::size_t>(1, curve.size() / 12);
  for (std::size_t i = 0; i < curve.size(); i += stride)
    std::printf("  %10lld  %8.2f ± %.2f\n", curve[i].first, curve[i].second, sds[i]);
  if ((curve.size() - 1) % stride != 0)
    std::printf("  %10lld  %8.2f ± %.2f\n", curve.back().first, curve.back().second, sds.back());
  const auto best =
      std::max_element(curve.begin(), curve.end(), [](auto& a, auto& b) { return a.second < b.second; });
  std::printf("untrained %.2f -> final %.2f (best %.2f at %lld gradient steps)\n", curve.front().second,
              curve.back().second, best->second, best->first);
}

}  // namespace lans_train
