// Tests of the Sec. 5.3 curvature: the finite-difference Hessian core on functions with known Hessians,
// and the actor curvature against a second scheme (differences of the backpropagated input gradient).
#include "lans/analysis/curvature.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <doctest/doctest.h>

#include "analysis_fixtures.hpp"
#include "lans/core/random.hpp"
#include "lans/nn/actor.hpp"

using lans::nn::matrix;
using lans::nn::vector;
namespace an = lans::analysis;

namespace {

using small_spec = lans_test::analysis_spec;
template <class T>
using small_actor = lans_test::analysis_actor<T>;
using lans_test::eps;

double frob_diff(const std::vector<Eigen::MatrixXd>& a, const std::vector<Eigen::MatrixXd>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]).squaredNorm();
  return std::sqrt(s);
}

// Acts `steps` times from a zero state on inputs drawn from g, so the recorded GRU states are not zero,
// and records (input, hidden) pairs plus a full copy of the state before each recorded step.
template <class T>
struct recording {
  std::vector<an::policy_sample<T>> samples;
  std::vector<typename small_actor<T>::step_state> states;
};
template <class T>
recording<T> record(const small_actor<T>& pi, int steps, std::uint64_t seed) {
  lans::rng g(seed);
  auto s = pi.make_step_state();
  recording<T> r;
  for (int t = 0; t < steps; ++t) {
    matrix<T> x(pi.obs_dim(), 1);
    for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, 0) = lans::random::uniform<T>(g, T(-1.5), T(1.5));
    if (t >= 2) {
      r.samples.push_back(an::capture(x.col(0), s));
      r.states.push_back(s);
    }
    (void)pi.act_deterministic(x, s);
  }
  return r;
}

// True when every stencil point of fd_hessian at step h has the same ReLU activation pattern as the
// centre (both embeddings and every MLP layer): the stencil then samples a single smooth piece.
template <class T>
bool same_relu_pattern(const small_actor<T>& pi, const an::policy_sample<T>& s, double h) {
  const Eigen::Index d = s.input.size();
  std::vector<vector<T>> pts{s.input};
  for (Eigen::Index i = 0; i < d; ++i) {
    for (Eigen::Index j = i; j < d; ++j) {
      for (int si : {-1, 1}) {
        for (int sj : {-1, 1}) {
          vector<T> x = s.input;
          x(i) += static_cast<T>(si * h * std::max(1.0, std::abs(double(s.input(i)))));
          if (j != i) x(j) += static_cast<T>(sj * h * std::max(1.0, std::abs(double(s.input(j)))));
          pts.push_back(x);
        }
      }
    }
  }
  matrix<T> x(d, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t c = 0; c < pts.size(); ++c) x.col(static_cast<Eigen::Index>(c)) = pts[c];
  auto st = pi.make_step_state(x.cols());
  st.net.h.colwise() = s.hidden;
  (void)pi.net().step(x, st.net);
  auto same = [&](const matrix<T>& a) {
    for (Eigen::Index c = 1; c < a.cols(); ++c) {
      if (((a.col(c).array() > T(0)) != (a.col(0).array() > T(0))).any()) return false;
    }
    return true;
  };
  bool ok = same(st.net.e1) && same(st.net.c.bottomRows(small_spec::embed));
  // The ReLUs' outputs (odd layers): positive exactly where their inputs are (the dense layers before them
  // write no output of their own, sequential::workspace).
  for (std::size_t l = 1; l + 1 < st.net.mlp_ws.act.size(); l += 2) ok = ok && same(st.net.mlp_ws.act[l]);
  return ok;
}

// The second scheme: central differences of the backpropagated input gradient of tanh(μ_k), via the
// training path (forward from h0, backward with grad_mode::input).
std::vector<Eigen::MatrixXd> gradient_fd_hessian(small_actor<double> pi, const an::policy_sample<double>& s,
                                                 double h) {
  const Eigen::Index d = pi.obs_dim(), m = pi.act_dim();
  const matrix<double> h0 = s.hidden;
  const matrix<double> zeros = matrix<double>::Zero(m, 1);
  const lans::nn::row_vector<double> zlp = lans::nn::row_vector<double>::Zero(1);
  auto grad = [&](const vector<double>& x, Eigen::Index k) {
    pi.forward_with_noise(x, 1, zeros, nullptr, &h0);
    matrix<double> e = matrix<double>::Zero(m, 1);
    e(k, 0) = 1.0;
    pi.backward(zeros, zlp, e, lans::nn::grad_mode::input);
    return vector<double>(pi.obs_grad().col(0));
  };
  std::vector<Eigen::MatrixXd> hess(static_cast<std::size_t>(m), Eigen::MatrixXd(d, d));
  for (Eigen::Index k = 0; k < m; ++k) {
    for (Eigen::Index j = 0; j < d; ++j) {
      const double hj = h * std::max(1.0, std::abs(s.input(j)));
      vector<double> xp = s.input, xm = s.input;
      xp(j) += hj;
      xm(j) -= hj;
      hess[static_cast<std::size_t>(k)].col(j) = (grad(xp, k) - grad(xm, k)) / (xp(j) - xm(j));
    }
    auto& hk = hess[static_cast<std::size_t>(k)];
    hk = (0.5 * (hk + hk.transpose())).eval();
  }
  return hess;
}

}  // namespace

TEST_CASE("summarize_curvature: mean, sample standard deviation and standard error") {
  const auto s = an::summarize_curvature({1.0, 2.0, 3.0, 4.0});
  CHECK(s.count == 4);
  CHECK(s.mean == doctest::Approx(2.5));
  CHECK(s.stddev == doctest::Approx(std::sqrt(5.0 / 3.0)));
  CHECK(s.stderr_mean == doctest::Approx(std::sqrt(5.0 / 3.0) / 2.0));
  CHECK(an::summarize_curvature({7.0}).stddev == 0.0);
}

TEST_CASE("actor curvature agrees with differences of the backpropagated gradient, O(h²) at two steps") {
  const small_actor<double> pi(4, 2, 11);
  const auto rec = record(pi, 14, 3);
  an::actor_function<small_actor<double>> f(pi);
  int smooth = 0;
  for (std::size_t k = 0; k < rec.samples.size(); ++k) {
    const auto& s = rec.samples[k];
    CAPTURE(k);
    // The O(h²) premise needs one smooth piece: no ReLU switches inside the largest stencil.
    if (!same_relu_pattern(pi, s, 2e-2)) continue;
    ++smooth;
    f.set_hidden(s.hidden);
    // Richardson check of the stencil: differences between successive halvings shrink by 4.
    const auto h1 = an::fd_hessian(f, s.input, 2e-2);
    const auto h2 = an::fd_hessian(f, s.input, 1e-2);
    const auto h3 = an::fd_hessian(f, s.input, 5e-3);
    const double r = frob_diff(h1, h2) / frob_diff(h2, h3);
    const double scale = an::hessian_frobenius(h3);
    MESSAGE("sample " << k << ": |H(2h)-H(h)| / |H(h)-H(h/2)| = " << r << ", |H| = " << scale);
    CHECK(r == doctest::Approx(4.0).epsilon(0.1));
    // Second scheme at two steps: both are O(h²) approximations of the same Hessian, so they agree to
    // O(h²), and their Richardson extrapolations (4 H(h/2) − H(h)) / 3 agree far better.
    const auto g1 = gradient_fd_hessian(pi, s, 1e-2);
    const auto g2 = gradient_fd_hessian(pi, s, 5e-3);
    CHECK(frob_diff(h3, g2) <= 1e-4 * scale);
    std::vector<Eigen::MatrixXd> rh, rg;
    for (std::size_t o = 0; o < h2.size(); ++o) {
      rh.push_back((4 * h3[o] - h2[o]) / 3);
      rg.push_back((4 * g2[o] - g1[o]) / 3);
    }
    MESSAGE("  stencil vs gradient scheme: " << frob_diff(h3, g2) / scale << " at h = 5e-3, "
                                             << frob_diff(rh, rg) / scale << " after Richardson");
    CHECK(frob_diff(rh, rg) <= 0.1 * frob_diff(h3, g2));
  }
  MESSAGE(smooth << " of " << rec.samples.size() << " samples have no ReLU switch within h = 2e-2");
  CHECK(smooth >= 4);
}

TEST_CASE("a ReLU switch inside the stencil shows as a large, step-dependent Hessian") {
  // The actor is piecewise smooth: where a ReLU switches within h the second difference picks up
  // O(slope jump / h), so the value depends on h (documented in curvature.hpp).
  const small_actor<double> pi(4, 2, 11);
  const auto rec = record(pi, 14, 3);
  an::actor_function<small_actor<double>> f(pi);
  bool found = false;
  for (const auto& s : rec.samples) {
    if (same_relu_pattern(pi, s, 2e-2) || !same_relu_pattern(pi, s, 1e-4)) continue;
    found = true;
    f.set_hidden(s.hidden);
    const double c1 = an::hessian_frobenius(an::fd_hessian(f, s.input, 2e-2));
    const double c2 = an::hessian_frobenius(an::fd_hessian(f, s.input, 1e-4));
    MESSAGE("curvature with a switch inside h = 2e-2: " << c1 << ", at h = 1e-4 (no switch): " << c2);
    CHECK(c1 > 2 * c2);
    break;
  }
  CHECK(found);
}

TEST_CASE_TEMPLATE("policy_curvature restores the recorded state: equals copying the step_state", T, float,
                   double) {
  const small_actor<T> pi(4, 2, 5);
  const auto rec = record(pi, 5, 9);
  const double h = an::default_hessian_step<T>();
  const auto stats = an::policy_curvature(pi, rec.samples);
  REQUIRE(stats.count == static_cast<Eigen::Index>(rec.samples.size()));
  for (std::size_t k = 0; k < rec.samples.size(); ++k) {
    // Reference: every column from a fresh copy of the full state recorded before the step.
    auto by_copy = [&](const Eigen::Ref<const matrix<T>>& x) {
      matrix<T> y(pi.act_dim(), x.cols());
      for (Eigen::Index j = 0; j < x.cols(); ++j) {
        auto s = rec.states[k];
        y.col(j) = pi.act_deterministic(x.col(j), s);
      }
      return y;
    };
    const double ref = an::hessian_frobenius(an::fd_hessian(by_copy, rec.samples[k].input, h));
    // Batched and one-column products may round differently: 4 ε / h² per entry, 32 entries.
    const double tol = 4 * std::sqrt(32.0) * 4 * eps<T>() / (h * h);
    CHECK(std::abs(stats.values[k] - ref) <= tol);
  }
  // Chunking does not change the result beyond rounding.
  an::curvature_options small_chunks;
  small_chunks.max_batch = 7;
  const auto chunked = an::policy_curvature(pi, rec.samples, h, small_chunks);
  CHECK(chunked.mean == doctest::Approx(stats.mean).epsilon(1e-3));
  // The hidden state matters: a zero state gives a different curvature.
  auto zeroed = rec.samples;
  for (auto& s : zeroed) s.hidden.setZero();
  CHECK(std::abs(an::policy_curvature(pi, zeroed).mean - stats.mean) > 1e-3 * stats.mean);
}

TEST_CASE("policy_curvature of a float actor matches its double twin at the default float step") {
  const small_actor<double> pd(4, 2, 21);
  small_actor<float> pf(4, 2, 21);
  pf.params() = pd.params().cast<float>();
  const auto rec_d = record(pd, 22, 4);
  std::vector<an::policy_sample<float>> rec_f;
  for (const auto& s : rec_d.samples) rec_f.push_back({s.input.cast<float>(), s.hidden.cast<float>()});
  const double h = an::default_hessian_step<float>();
  // Same step in both: they sample the same smooth pieces and ReLU switches, so only float rounding
  // separates them: each of the four stencil values carries ≈ ε |y| (|y| ≤ 1 for tanh(μ)), divided by h².
  const auto cf = an::policy_curvature(pf, rec_f);
  const auto cd = an::policy_curvature(pd, rec_d.samples, h);
  const auto cd_fine = an::policy_curvature(pd, rec_d.samples, 1e-3);
  const double tol = std::sqrt(2.0 * 16.0) * 4 * eps<float>() / (h * h);
  double worst = 0;
  for (std::size_t k = 0; k < cd.values.size(); ++k)
    worst = std::max(worst, std::abs(cf.values[k] - cd.values[k]));
  MESSAGE("mean curvature at h = " << h << ": float " << cf.mean << ", double " << cd.mean
                                   << "; worst |float - double| " << worst << " (bound " << tol
                                   << "); double at h = 1e-3: " << cd_fine.mean);
  CHECK(worst <= tol);
  CHECK(std::abs(cf.mean - cd.mean) <= tol / std::sqrt(double(cd.count)) + 1e-3 * cd.mean);
}

TEST_CASE("policy_output selects tanh(μ), μ or [μ; log σ]") {
  const small_actor<double> pi(3, 2, 8);
  const auto rec = record(pi, 4, 1);
  const auto& s = rec.samples[0];
  an::actor_function<small_actor<double>> fa(pi, an::policy_output::action), fm(pi, an::policy_output::mean),
      fp(pi, an::policy_output::parameters);
  for (auto* f : {&fa, &fm, &fp}) f->set_hidden(s.hidden);
  const matrix<double> x = s.input;
  const matrix<double> ya = fa(x), ym = fm(x), yp = fp(x);
  CHECK(fp.out_dim() == 4);
  CHECK((ya - ym.array().tanh().matrix()).norm() <= 1e-14);
  CHECK((yp.topRows(2) - ym).norm() <= 1e-14);
  CHECK((yp.bottomRows(2).array() <= pi.log_std_max()).all());
  an::curvature_options opt;
  opt.output = an::policy_output::parameters;
  CHECK(an::policy_curvature(pi, rec.samples, 1e-3, opt).count == 2);
}

TEST_CASE("curvature bad input throws std::invalid_argument naming the value") {
  const small_actor<double> pi(3, 1, 2);
  const auto rec = record(pi, 3, 2);
  CHECK_THROWS_WITH_AS((void)an::policy_curvature(pi, rec.samples, 0.0), doctest::Contains("h = 0"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::policy_curvature(pi, rec.samples, -1e-3), doctest::Contains("h = -0.001"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::policy_curvature(pi, rec.samples, std::nan("")),
                       doctest::Contains("h = nan"), std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::policy_curvature(pi, {}), doctest::Contains("samples.size() = 0"),
                       std::invalid_argument);
  auto bad = rec.samples;
  bad[0].input = vector<double>::Zero(4);
  CHECK_THROWS_WITH_AS((void)an::policy_curvature(pi, bad), doctest::Contains("samples[0].input.size() = 4"),
                       std::invalid_argument);
  bad = rec.samples;
  bad[0].hidden = vector<double>::Zero(2);
  CHECK_THROWS_WITH_AS((void)an::policy_curvature(pi, bad), doctest::Contains("samples[0].hidden.size() = 2"),
                       std::invalid_argument);
  an::curvature_options opt;
  opt.coords = {0, 3};
  CHECK_THROWS_WITH_AS((void)an::policy_curvature(pi, rec.samples, 1e-3, opt),
                       doctest::Contains("coords[1] = 3"), std::invalid_argument);
  opt.coords = {1, 1};
  CHECK_THROWS_WITH_AS((void)an::policy_curvature(pi, rec.samples, 1e-3, opt),
                       doctest::Contains("is repeated"), std::invalid_argument);
  opt.coords = {};
  opt.max_batch = 0;
  CHECK_THROWS_WITH_AS((void)an::policy_curvature(pi, rec.samples, 1e-3, opt),
                       doctest::Contains("max_batch = 0"), std::invalid_argument);
  const auto f =
      an::columnwise<float>([](const vector<float>& x) { return vector<float>(x.array().square()); });
  CHECK_THROWS_WITH_AS((void)an::function_curvature(f, std::vector<vector<float>>{}, 1e-2),
                       doctest::Contains("points.size() = 0"), std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::summarize_curvature({}), doctest::Contains("values.size() = 0"),
                       std::invalid_argument);
  an::actor_function<small_actor<double>> fa(pi);
  CHECK_THROWS_WITH_AS(fa.set_hidden(vector<double>::Zero(3)), doctest::Contains("h.size() = 3"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)fa(matrix<double>::Zero(2, 1)), doctest::Contains("x.rows() = 2"),
                       std::invalid_argument);
}
