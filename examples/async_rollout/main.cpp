// Runs the point-mass AMDP under several renewal settings and prints the measured fraction of received
// readings beside the exact ω (Eq. 4) — Prop. 1 made visible. Usage: async_rollout [--steps N] [--seed S]
#include <lans/lans.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {
template <class A>
double measured_omega(A& amdp, long steps, lans::rng& g) {
  amdp.reset(g);
  long hits = 0;
  for (long t = 0; t < steps; ++t) {
    const auto r = amdp.step(Eigen::Matrix<double, 1, 1>(lans::random::uniform(g, -1.0, 1.0)));
    hits += r.observation.received.count();
    if (r.truncated || r.terminated) amdp.reset(g);
  }
  return double(hits) / (double(steps) * A::n_channels);
}
}  // namespace

int main(int argc, char** argv) {
  long steps = 200000;
  std::uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--steps") && i + 1 < argc) {
      steps = std::strtol(argv[++i], nullptr, 10);
    } else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: %s [--steps N] [--seed S]\n", argv[0]);
      return 2;
    }
  }
  if (steps < 1) {
    std::fprintf(stderr, "async_rollout: --steps = %ld must be at least 1\n", steps);
    return 2;
  }
  lans::rng g(seed);
  using env_t = lans::point_mass<double>;
  const lans::async_options stationary{lans::episode_start::stationary};
  std::printf("%-44s %10s %10s\n", "renewal setting (point mass, 2 channels)", "exact ω", "measured");
  bool ok = true;
  auto report = [&](const char* name, auto amdp) {
    const double m = measured_omega(amdp, steps, g);
    std::printf("%-44s %10.5f %10.5f\n", name, amdp.omega(), m);
    ok = ok && std::abs(m - amdp.omega()) < 0.01;
  };
  lans::async_env<env_t> paper(env_t(1000), lans::renewal::discrete_gamma::paper(), stationary);
  report("gamma(1,1) capped at 4 (paper, Sec. 5.1)", paper);
  report(
      "gamma(1,1) conditioned on X < 4",
      lans::async_env<env_t>(env_t(1000), {1.0, 1.0, 4, lans::renewal::truncation::condition}, stationary));
  report("A[0.2] of the paper's setting (thinning)", lans::at_omega(paper, 0.2));
  report("bernoulli(0.5)", lans::async_env<env_t, lans::renewal::bernoulli>(
                               env_t(1000), lans::renewal::bernoulli(0.5), stationary));
  report("from_string(\"empirical(0.1,0.6,0.3)\")",
         lans::async_env<env_t, lans::renewal::any_process>(
             env_t(1000), lans::renewal::from_string("empirical(0.1,0.6,0.3)"), stationary));
  std::printf("%s\n", ok ? "all measured fractions within 0.01 of the exact omega"
                         : "MISMATCH between measured and exact omega");
  return ok ? 0 : 1;
}
