// Run directories of lans-train: the metrics CSV, its truncation on resume, progress output and the
// closing learning-curve summary. Checkpoints and atomic writes are the library's (lans/sac/checkpoint.hpp).
#pragma once

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <lans/core/record_io.hpp>
#include <lans/sac/trainer.hpp>

namespace lans_train {

namespace fs = std::filesystem;

inline constexpr const char* csv_header =
    "env_frames,learning_frames,grad_steps,rollouts,eval_return_mean,eval_return_std,critic_loss,actor_loss,"
    "alpha,wall_time_s\n";

inline std::string csv_row(const lans::sac::eval_record& e) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%lld,%lld,%lld,%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.3f\n",
                static_cast<long long>(e.env_frames), static_cast<long long>(e.learning_frames),
                static_cast<long long>(e.grad_steps), static_cast<long long>(e.rollouts), e.return_mean,
                e.return_std, e.critic_loss, e.actor_loss, e.alpha, e.wall_time);
  return buf;
}

// Keeps the first `rows` data rows of a CSV with a header (rows written after the checkpoint are
// produced again by the resumed run).
inline void truncate_csv(const fs::path& path, std::int64_t rows) {
  if (!fs::exists(path)) return;
  std::istringstream in(lans::read_file(path));
  std::string line, out;
  std::int64_t k = -1;
  while (std::getline(in, line) && k < rows) {
    out += line + "\n";
    ++k;
  }
  lans::write_file_atomically(path, out);
}

// A progress bar on a terminal, one log line per evaluation otherwise.
class progress {
 public:
  progress(bool quiet, std::int64_t total) : tty_(!quiet && isatty(2)), quiet_(quiet), total_(total) {}
  void update(std::int64_t done, double last_return) {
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
  void log(const lans::sac::eval_record& e) {
    if (tty_ || quiet_) return;
    std::fprintf(stderr, "rollout %lld/%lld  grad steps %lld  eval return %.2f ± %.2f  alpha %.3f  %.1fs\n",
                 static_cast<long long>(e.rollouts), static_cast<long long>(total_),
                 static_cast<long long>(e.grad_steps), e.return_mean, e.return_std, e.alpha, e.wall_time);
  }
  void start_from(std::int64_t done) { first_ = done; }

 private:
  bool tty_, quiet_;
  std::int64_t total_, first_ = 0;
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
