// Eigen's own allocations go through malloc, not operator new: turn its runtime no-malloc check
// into an exception (also in release builds) so that the acting test sees them too.
#include <stdexcept>
#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                                    \
  do {                                                     \
    if (!(x)) throw std::logic_error("eigen_assert: " #x); \
  } while (false)

#include "lans/nn/actor.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <numbers>

#include <doctest/doctest.h>

#include "fd_check.hpp"

namespace {
std::atomic<long> g_new_calls{0};
}  // namespace

// Counting replacements of the global allocation functions.
void* operator new(std::size_t n) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace lans::nn;
using lans_test::tiny_spec;

struct tiny_actor_spec : tiny_spec {
  static constexpr double log_std_min = -0.4;
  static constexpr double log_std_max = 0.3;
};

static_assert(Network<actor<float>> && Network<actor<double, tiny_actor_spec>>);

TEST_CASE("actor log-prob is log N(u; mu, sigma) minus the tanh Jacobian") {
  actor<double> pi(5, 3, 2);
  matrix<double> obs = matrix<double>::Random(5, 12);
  lans::rng g(1);
  pi.forward(obs, 4, g);
  const matrix<double> mu = pi.mean();
  for (Eigen::Index j = 0; j < 12; ++j) {
    double lp = 0;
    for (Eigen::Index i = 0; i < 3; ++i) {
      const double s = std::exp(pi.log_std()(i, j));
      const double u = mu(i, j) + s * pi.noise()(i, j);
      CHECK(pi.action()(i, j) == doctest::Approx(std::tanh(u)));
      lp += -0.5 * std::pow((u - mu(i, j)) / s, 2) - std::log(s) - 0.5 * std::log(2 * std::numbers::pi);
      lp -= std::log(1 - std::tanh(u) * std::tanh(u));
    }
    CHECK(pi.log_prob()(j) == doctest::Approx(lp).epsilon(1e-9));
    CHECK(pi.mean_action().col(j).isApprox(mu.col(j).array().tanh().matrix()));
  }
}

TEST_CASE_TEMPLATE("actor forward draws its noise as normal<T> draws column by column, on any thread count",
                   T, float, double) {
  // 300 columns: enough for the transform to run as two column halves under OpenMP.
  actor<T> pi(5, 3, 2);
  const matrix<T> obs = matrix<T>::Random(5, 300);
  lans::rng g(21), h(21);
  pi.forward(obs, 4, g);
  matrix<T> eps(3, 300);
  for (Eigen::Index j = 0; j < eps.cols(); ++j) {
    for (Eigen::Index i = 0; i < eps.rows(); ++i) eps(i, j) = lans::random::normal<T>(h);
  }
  CHECK((pi.noise().array() == eps.array()).all());
  CHECK(g() == h());  // and it leaves the generator where the serial draws do
}

TEST_CASE("actor log-std is clamped to its bounds") {
  actor<double, tiny_actor_spec> pi(3, 2, 1);
  CHECK(pi.log_std_min() == -0.4);
  pi.params() *= 4.0;
  matrix<double> obs = matrix<double>::Random(3, 40);
  lans::rng g(4);
  pi.forward(obs, 4, g);
  CHECK(pi.log_std().minCoeff() >= -0.4);
  CHECK(pi.log_std().maxCoeff() <= 0.3);
  CHECK_THROWS_WITH_AS((actor<float>(3, 2, 0, 1.0f, 1.0f)), doctest::Contains("log_std_min = 1"),
                       std::invalid_argument);
  CHECK_THROWS_AS(actor<float>(3, 0), std::invalid_argument);
}

TEST_CASE("actor rejects noise and gradients of the wrong shape, giving both dimensions") {
  actor<float, tiny_actor_spec> pi(3, 2, 1);
  const matrix<float> obs = matrix<float>::Random(3, 8);
  CHECK_THROWS_WITH_AS(pi.forward_with_noise(obs, 2, matrix<float>::Zero(3, 8)),
                       doctest::Contains("eps is 3 x 8, must be 2 x 8 (act_dim x obs.cols())"),
                       std::invalid_argument);
  pi.forward_with_noise(obs, 2, matrix<float>::Zero(2, 8));
  CHECK_THROWS_WITH_AS(pi.backward(matrix<float>::Zero(2, 7), row_vector<float>::Zero(8)),
                       doctest::Contains("d_action is 2 x 7, must be 2 x 8"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(pi.backward(matrix<float>::Zero(2, 8), row_vector<float>::Zero(6)),
                       doctest::Contains("d_log_prob is 1 x 6, must be 1 x 8"), std::invalid_argument);
  CHECK_NOTHROW(pi.backward(matrix<float>::Zero(2, 8), row_vector<float>::Zero(8)));
}

TEST_CASE("actor gradients through the sample, log-prob, tanh and mean action match finite differences") {
  const Eigen::Index O = 3, A = 2, L = 4, B = 3;
  // Tight log-std bounds so that some entries sit in the clamp (zero gradient) and some do not.
  actor<double, tiny_actor_spec> pi(O, A, 6);
  pi.params() *= 2.0;
  matrix<double> obs = matrix<double>::Random(O, L * B);
  lans::rng g(8);
  matrix<double> eps(A, L * B);
  for (Eigen::Index k = 0; k < eps.size(); ++k) eps(k) = lans::random::normal(g);
  const row_mask<double> mask = lans_test::test_mask(L, B);
  const matrix<double> wa = matrix<double>::Random(A, L * B), wm = matrix<double>::Random(A, L * B);
  const row_vector<double> wl = row_vector<double>::Random(L * B);
  auto loss = [&] {
    pi.forward_with_noise(obs, B, eps, &mask);
    return (pi.action().array() * wa.array()).sum() + pi.log_prob().dot(wl) +
           (pi.mean_action().array() * wm.array()).sum();
  };
  loss();
  const double raw_clamped =
      (pi.net().output().bottomRows(A).array() < -0.4 || pi.net().output().bottomRows(A).array() > 0.3)
          .cast<double>()
          .sum();
  CHECK(raw_clamped > 0);
  CHECK(raw_clamped < A * L * B);
  pi.zero_grad();
  pi.backward(wa, wl, wm, grad_mode::both);
  const vector<double> gr = pi.grads();
  const matrix<double> dobs = pi.obs_grad();
  CHECK(lans_test::fd_max_rel_err(pi.params(), gr, loss) < 1e-6);
  Eigen::Map<vector<double>> of(obs.data(), obs.size());
  Eigen::Map<const vector<double>> dof(dobs.data(), dobs.size());
  CHECK(lans_test::fd_max_rel_err(of, dof, loss) < 1e-6);

  SUBCASE("without the mean-action term") {
    auto loss2 = [&] {
      pi.forward_with_noise(obs, B, eps, &mask);
      return (pi.action().array() * wa.array()).sum() + pi.log_prob().dot(wl);
    };
    loss2();
    pi.zero_grad();
    pi.backward(wa, wl);
    const vector<double> g2 = pi.grads();
    CHECK(lans_test::fd_max_rel_err(pi.params(), g2, loss2) < 1e-6);
  }
}

TEST_CASE_TEMPLATE("actor acting steps reproduce the sequence forward", T, float, double) {
  const Eigen::Index O = 40, A = 6, L = 12, B = 2;
  actor<T> pi(O, A, 3);
  matrix<T> obs = matrix<T>::Random(O, L * B);
  lans::rng g1(77), g2(77);
  pi.forward(obs, B, g1);
  auto s = pi.make_step_state(B);
  T worst = 0, worst_det = 0;
  for (Eigen::Index t = 0; t < L; ++t) {
    const matrix<T> a = pi.act(obs.middleCols(t * B, B), s, g2);
    worst = std::max(worst, (a - pi.action().middleCols(t * B, B)).cwiseAbs().maxCoeff());
  }
  s.reset();
  for (Eigen::Index t = 0; t < L; ++t) {
    const matrix<T>& a = pi.act_deterministic(obs.middleCols(t * B, B), s);
    worst_det = std::max(worst_det, (a - pi.mean_action().middleCols(t * B, B)).cwiseAbs().maxCoeff());
  }
  CHECK(worst <= T(1e-6));
  CHECK(worst_det <= T(1e-6));
  CHECK(g1 == g2);
}

TEST_CASE("the acting path performs no heap allocation") {
  actor<float> pi(40, 6, 3);
  auto s = pi.make_step_state();
  matrix<float> obs = matrix<float>::Random(40, 100);
  lans::rng g(5);
  pi.act(obs.col(0), s, g);  // warm-up
  const long before = g_new_calls.load();
  Eigen::internal::set_is_malloc_allowed(false);
  float sum = 0;
  CHECK_NOTHROW([&] {
    for (Eigen::Index t = 0; t < 100; ++t) {
      sum += pi.act(obs.col(t), s, g)(0, 0);
      sum += pi.act_deterministic(obs.col(t), s)(0, 0);
    }
  }());
  Eigen::internal::set_is_malloc_allowed(true);
  const long after = g_new_calls.load();
  CHECK(after == before);
  CHECK(std::isfinite(sum));
  // The counter and the Eigen check do fire on an allocation.
  Eigen::internal::set_is_malloc_allowed(false);
  CHECK_THROWS_AS(matrix<float>(3, 3), std::logic_error);
  Eigen::internal::set_is_malloc_allowed(true);
  auto* v = new std::vector<int>(3);
  CHECK(g_new_calls.load() > after);
  delete v;
}
