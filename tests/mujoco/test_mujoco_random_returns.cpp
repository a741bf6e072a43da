// Fixed-seed random-policy returns of the five tasks against the published Gymnasium figures.
//
// Reference (gymnasium_tasks.md §6.1): JAT's v4 random scores, mean ± std over the completed
// episodes of ≥ 1,000,000 uniform-random steps. Two derived v4 → v5 shifts are applied: Hopper and
// Walker2d v5 pay no healthy reward on the terminal step (every random episode terminates), so the
// v5 mean is v4 − 1; Ant v5 likewise loses the terminal healthy reward and adds a contact cost of at
// most 78 · 5e-4 = 0.039 per step, which only lowers the return, so it enters as a one-sided allowance.
//
// Tolerance: 4 standard errors of the difference between the two sample means,
//   4 · sqrt(s²/n + σ_ref²/n_ref),
// with s the spread of this test's n episodes and n_ref = 1e6 / (reference episode length). With a
// fixed seed the test is deterministic; 4 SE is the margin a correct implementation clears with
// probability ≈ 0.99994 for any seed.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "lans_mujoco/ant.hpp"
#include "lans_mujoco/half_cheetah.hpp"
#include "lans_mujoco/hopper.hpp"
#include "lans_mujoco/reacher.hpp"
#include "lans_mujoco/walker2d.hpp"

namespace lm = lans_mujoco;

namespace {

struct returns {
  double mean = 0.0;
  double sd = 0.0;
  double mean_length = 0.0;
  int episodes = 0;
};

template <class Task>
returns random_policy_returns(int episodes, std::uint64_t seed) {
  Task env;
  lans::rng g(seed);
  double sum = 0.0;
  double sum2 = 0.0;
  long steps = 0;
  for (int e = 0; e < episodes; ++e) {
    env.reset(g);
    double ret = 0.0;
    for (;;) {
      typename Task::action_type a;
      for (int i = 0; i < Task::action_dim; ++i) a[i] = lans::random::uniform(g, -1.0, 1.0);
      const auto r = env.step(a);
      ret += r.reward;
      ++steps;
      if (r.terminated || r.truncated) break;
    }
    sum += ret;
    sum2 += ret * ret;
  }
  returns out;
  out.episodes = episodes;
  out.mean = sum / episodes;
  out.sd = std::sqrt((sum2 - episodes * out.mean * out.mean) / (episodes - 1));
  out.mean_length = static_cast<double>(steps) / episodes;
  return out;
}

struct reference {
  double mean;             ///< v5 expectation (v4 figure plus the derived shift)
  double sd;               ///< spread over episodes
  double ref_length;       ///< mean episode length behind the reference (1e6 steps in all)
  double allowance_below;  ///< one-sided extra margin (Ant's contact cost)
};

template <class Task>
void check_against(const char* name, int episodes, const reference& ref) {
  const returns r = random_policy_returns<Task>(episodes, 20260101);
  const double n_ref = 1e6 / ref.ref_length;
  const double se = std::sqrt(r.sd * r.sd / r.episodes + ref.sd * ref.sd / n_ref);
  const double tol = 4.0 * se;
  MESSAGE(std::string(name) << ": mean return " << r.mean << " (sd " << r.sd << ", " << r.episodes
                            << " episodes, mean length " << r.mean_length << ") vs reference " << ref.mean
                            << "; tolerance " << tol << " (+" << ref.allowance_below * r.mean_length
                            << " below)");
  CHECK(r.mean <= ref.mean + tol);
  CHECK(r.mean >= ref.mean - tol - ref.allowance_below * r.mean_length);
}

}  // namespace

TEST_CASE("HalfCheetah random policy: about -285") {
  check_against<lm::half_cheetah>("HalfCheetah", 200, {-284.97, 79.83, 1000.0, 0.0});
}
TEST_CASE("Hopper random policy: about 18 (v4) - 1 (v5 terminal step)") {
  check_against<lm::hopper>("Hopper", 2000, {18.38 - 1.0, 17.09, 22.0, 0.0});
}
TEST_CASE("Walker2d random policy: about 3 (v4) - 1 (v5 terminal step)") {
  check_against<lm::walker2d>("Walker2d", 2000, {2.68 - 1.0, 6.06, 21.0, 0.0});
}
TEST_CASE("Ant random policy: about -60 (v4) - 1, minus at most 0.039 per step of contact cost") {
  check_against<lm::ant>("Ant", 150, {-59.95 - 1.0, 99.62, 180.0, 0.039});
}
TEST_CASE("Reacher random policy: about -43") {
  check_against<lm::reacher>("Reacher", 1000, {-43.00, 3.91, 50.0, 0.0});
}
