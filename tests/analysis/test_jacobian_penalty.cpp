// Tests of the Prop. 2 / Prop. 5 measurement: the policy variance under a noise process against the
// Jacobian penalty tr(J Σ_G Jᵀ); exact on linear policies, agreement to O(‖Δ‖) relative on smooth ones.
#include "lans/analysis/analysis.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include <doctest/doctest.h>

#include "analysis_fixtures.hpp"
#include "lans/amdp/async_env.hpp"
#include "lans/core/random.hpp"
#include "lans/env/point_mass.hpp"
#include "lans/nn/actor.hpp"

using lans::nn::matrix;
using lans::nn::vector;
namespace an = lans::analysis;

namespace {

using small_spec = lans_test::analysis_spec;
template <class T>
using small_actor = lans_test::analysis_actor<T>;
using lans_test::eps;

constexpr Eigen::Index kD = 4, kM = 2;

// Fixed, well-conditioned coefficients (no generator involved).
Eigen::MatrixXd weights() {
  Eigen::MatrixXd w(kM, kD);
  w << 0.8, -0.5, 0.3, 1.1, -0.4, 0.9, -1.2, 0.2;
  return w;
}
Eigen::VectorXd bias() { return Eigen::Vector2d(0.1, -0.3); }
Eigen::MatrixXd quad(int k) {
  Eigen::MatrixXd q(kD, kD);
  if (k == 0) {
    q << 1.0, 0.3, -0.2, 0.0, 0.3, -0.8, 0.5, 0.1, -0.2, 0.5, 0.6, -0.4, 0.0, 0.1, -0.4, 0.9;
  } else {
    q << -0.5, 0.2, 0.0, 0.7, 0.2, 0.4, -0.3, 0.0, 0.0, -0.3, -1.0, 0.2, 0.7, 0.0, 0.2, 0.3;
  }
  return q;
}

// π(o) = W o + b.
template <class T>
auto linear_policy() {
  return an::columnwise<T>([](const vector<T>& o) {
    return vector<T>((weights() * o.template cast<double>() + bias()).template cast<T>());
  });
}

// π(o) = tanh(W o + b) + ½ [oᵀ Q_k o]_k: smooth, with a non-zero Hessian.
template <class T>
auto smooth_policy() {
  return an::columnwise<T>([](const vector<T>& o) {
    const Eigen::VectorXd od = o.template cast<double>();
    Eigen::VectorXd y = (weights() * od + bias()).array().tanh().matrix();
    for (int k = 0; k < kM; ++k) y(k) += 0.5 * od.dot(quad(k) * od);
    return vector<T>(y.template cast<T>());
  });
}
Eigen::MatrixXd smooth_jacobian(const Eigen::VectorXd& o) {
  const Eigen::ArrayXd t = (weights() * o + bias()).array().tanh();
  Eigen::MatrixXd j = (1.0 - t.square()).matrix().asDiagonal() * weights();
  for (int k = 0; k < kM; ++k) j.row(k) += (0.5 * (quad(k) + quad(k).transpose()) * o).transpose();
  return j;
}

Eigen::VectorXd point() { return Eigen::Vector4d(0.3, -0.6, 0.9, -0.2); }
Eigen::VectorXd direction() { return Eigen::Vector4d(0.7, -1.0, 0.5, 0.8); }

// Exact Var_{o*~G(o)} π(o*) for the independent hold-last noise (Eq. 38) by enumerating the 2^d masks.
template <class F, class T>
double exact_variance(F& f, const vector<T>& o, const vector<T>& prev, double p) {
  const Eigen::Index d = o.size();
  const Eigen::Index n = Eigen::Index{1} << d;
  matrix<T> pts(d, n);
  Eigen::VectorXd w(n);
  for (Eigen::Index m = 0; m < n; ++m) {
    w(m) = 1.0;
    for (Eigen::Index i = 0; i < d; ++i) {
      const bool flip = ((m >> i) & 1) != 0;
      pts(i, m) = flip ? prev(i) : o(i);
      w(m) *= flip ? p : 1.0 - p;
    }
  }
  const Eigen::MatrixXd y = matrix<T>(f(pts)).template cast<double>();
  const Eigen::VectorXd mean = y * w;
  return ((y.colwise() - mean).colwise().squaredNorm().transpose().array() * w.array()).sum();
}

// Eq. 40: Σ_i p(1 − p) Δ_i² ‖∂π/∂o_i‖².
double eq40(const Eigen::MatrixXd& jac, const Eigen::VectorXd& delta, double p) {
  double s = 0;
  for (Eigen::Index i = 0; i < delta.size(); ++i)
    s += p * (1 - p) * delta(i) * delta(i) * jac.col(i).squaredNorm();
  return s;
}

// Recorded (input, hidden) pairs of a small actor after a few warm-up steps.
template <class T>
std::vector<an::policy_sample<T>> record(const small_actor<T>& pi, int steps, std::uint64_t seed) {
  lans::rng g(seed);
  auto s = pi.make_step_state();
  std::vector<an::policy_sample<T>> out;
  for (int t = 0; t < steps; ++t) {
    matrix<T> x(pi.obs_dim(), 1);
    for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, 0) = lans::random::uniform<T>(g, T(-1), T(1));
    if (t >= 2) out.push_back(an::capture(x.col(0), s));
    (void)pi.act_deterministic(x, s);
  }
  return out;
}

// The 2^d hold-last atoms of o with previous values o + scale · direction().
template <class T>
std::vector<vector<T>> atoms(const vector<T>& o, double scale) {
  const vector<T> prev = (o.template cast<double>() + scale * direction()).template cast<T>();
  std::vector<vector<T>> out;
  for (Eigen::Index m = 0; m < (Eigen::Index{1} << o.size()); ++m) {
    vector<T> x = o;
    for (Eigen::Index i = 0; i < o.size(); ++i) {
      if (((m >> i) & 1) != 0) x(i) = prev(i);
    }
    out.push_back(x);
  }
  return out;
}

// True when every point has the ReLU activation pattern of s.input (both embeddings, every MLP layer)
// from the recorded hidden state: the points then lie on one smooth piece of the actor.
template <class T>
bool same_relu_pattern(const small_actor<T>& pi, const an::policy_sample<T>& s,
                       const std::vector<vector<T>>& pts) {
  matrix<T> x(s.input.size(), static_cast<Eigen::Index>(pts.size()) + 1);
  x.col(0) = s.input;
  for (std::size_t c = 0; c < pts.size(); ++c) x.col(static_cast<Eigen::Index>(c) + 1) = pts[c];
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

}  // namespace

TEST_CASE_TEMPLATE("fd_jacobian matches the analytic Jacobian of the smooth policy", T, float, double) {
  auto f = smooth_policy<T>();
  const vector<T> o = point().cast<T>();
  const Eigen::MatrixXd j = an::fd_jacobian(f, o, an::default_jacobian_step<T>());
  const Eigen::MatrixXd ref = smooth_jacobian(o.template cast<double>());
  // Error ≈ h²/6 |π'''| + ε |π| / h at h = ε^{1/3}: a few ε^{2/3}.
  CHECK((j - ref).cwiseAbs().maxCoeff() <= 20 * std::pow(eps<T>(), 2.0 / 3.0));
}

TEST_CASE("hold_last_perturbation: frequencies p, Eq. 39 covariance, groups switch together") {
  const vector<double> o = point(), prev = point() + direction();
  const an::hold_last_perturbation<double> g(prev, 0.3);
  const Eigen::MatrixXd sigma = g.covariance(o);
  CHECK((sigma - Eigen::MatrixXd((0.3 * 0.7 * direction().array().square()).matrix().asDiagonal())).norm() <=
        1e-15);
  lans::rng r(5);
  const int n = 100000;
  vector<double> x(kD);
  Eigen::VectorXd hits = Eigen::VectorXd::Zero(kD);
  for (int s = 0; s < n; ++s) {
    x = o;
    g(o, x, r);
    for (Eigen::Index i = 0; i < kD; ++i) hits(i) += x(i) == prev(i) ? 1.0 : 0.0;
  }
  // Binomial standard error sqrt(p(1 − p)/n); 5 of them.
  for (Eigen::Index i = 0; i < kD; ++i) CHECK(std::abs(hits(i) / n - 0.3) <= 5 * std::sqrt(0.21 / n));

  // Groups {0, 1} and {2, 3}: one draw each, full within-group covariance, zero across.
  Eigen::VectorXd p(4);
  p << 0.2, 0.2, 0.6, 0.6;
  const an::hold_last_perturbation<double> gg(prev, p, {0, 0, 1, 1});
  Eigen::MatrixXd emp = Eigen::MatrixXd::Zero(kD, kD);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(kD);
  int split = 0;
  for (int s = 0; s < n; ++s) {
    x = o;
    gg(o, x, r);
    split += (x(0) == prev(0)) != (x(1) == prev(1)) ? 1 : 0;
    const Eigen::VectorXd delta = x - o;
    mean += delta;
    emp += delta * delta.transpose();
  }
  CHECK(split == 0);
  mean /= n;
  emp = emp / n - mean * mean.transpose();
  const double tol = 5 * direction().cwiseAbs().maxCoeff() * direction().cwiseAbs().maxCoeff() / std::sqrt(n);
  CHECK((emp - gg.covariance(o)).cwiseAbs().maxCoeff() <= tol);
  CHECK(gg.covariance(o)(0, 2) == 0.0);
}

TEST_CASE("lans_step_perturbation: covariance of the c_b mixture (Eq. 6)") {
  const vector<double> o = point(), prev = point() + direction();
  const an::lans_step_perturbation<double> g(prev, 0.5, {0, 0, 1, 2});
  lans::rng r(8);
  const int n = 200000;
  vector<double> x(kD);
  Eigen::MatrixXd emp = Eigen::MatrixXd::Zero(kD, kD);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(kD);
  for (int s = 0; s < n; ++s) {
    x = o;
    g(o, x, r);
    const Eigen::VectorXd delta = x - o;
    mean += delta;
    emp += delta * delta.transpose();
  }
  mean /= n;
  emp = emp / n - mean * mean.transpose();
  // q = 1 − c_b ~ U[0, 0.5]: mean masking rate 0.25.
  CHECK(mean(3) / direction()(3) == doctest::Approx(0.25).epsilon(0.02));
  const double tol = 5 * direction().cwiseAbs().maxCoeff() * direction().cwiseAbs().maxCoeff() / std::sqrt(n);
  CHECK((emp - g.covariance(o)).cwiseAbs().maxCoeff() <= tol);
  CHECK(g.covariance(o)(1, 2) != 0.0);  // the shared c_b correlates different groups
}

TEST_CASE_TEMPLATE("linear policy: (a) equals sampled (b) exactly and Eq. 39/40 (b) up to MC error", T, float,
                   double) {
  auto f = linear_policy<T>();
  const vector<T> o = point().cast<T>();
  const double p = 0.3;
  for (double scale : {1.0, 0.1}) {
    CAPTURE(scale);
    const vector<T> prev = (point() + scale * direction()).cast<T>();
    const an::hold_last_perturbation<T> g(prev, p);
    lans::rng r(17);
    an::penalty_options opt;
    opt.samples = 20000;
    const auto e = an::jacobian_penalty_at(f, o, g, r, opt);
    // π(o*) − E π = W (Δ − E Δ) exactly: the two sides coincide draw by draw (float: rounding of π and J).
    const double tol_same = std::is_same_v<T, float> ? 2e-4 : 1e-9;
    CHECK(e.variance == doctest::Approx(e.trace_sampled).epsilon(tol_same));
    // Model side: Eq. 40 with the squared Δ (docs/paper-readings.md §8), and the exact enumeration equals it.
    const Eigen::VectorXd delta = (prev - o).template cast<double>();
    const double model = eq40(weights(), delta, p);
    CHECK(e.trace_model == doctest::Approx(model).epsilon(tol_same));
    CHECK(exact_variance(f, o, prev, p) ==
          doctest::Approx(model).epsilon(std::is_same_v<T, float> ? 1e-5 : 1e-12));
    // MC: within 4 standard errors, and the standard error is about sqrt(Var(z)/N).
    MESSAGE("linear, scale " << scale << ": (a) = " << e.variance << " ± " << e.variance_stderr
                             << ", (b) model = " << e.trace_model << ", ratio " << e.ratio_model());
    CHECK(std::abs(e.variance - model) <= 4 * e.variance_stderr);
    CHECK(e.variance_stderr <= 0.05 * model);
  }
}

TEST_CASE("exact enumeration agrees with the Monte-Carlo (a) within its standard error") {
  auto f = smooth_policy<double>();
  const vector<double> o = point(), prev = point() + 0.3 * direction();
  const an::hold_last_perturbation<double> g(prev, 0.3);
  const double exact = exact_variance(f, o, prev, 0.3);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    lans::rng r(seed);
    an::penalty_options opt;
    opt.samples = 5000;
    const auto e = an::jacobian_penalty_at(f, o, g, r, opt);
    CHECK(std::abs(e.variance - exact) <= 4 * e.variance_stderr);
  }
}

TEST_CASE_TEMPLATE("smooth policy: (a)/(b) − 1 shrinks like O(‖Δ‖) (Prop. 5 to second order)", T, float,
                   double) {
  auto f = smooth_policy<T>();
  const vector<T> o = point().cast<T>();
  const double p = 0.3;
  std::vector<double> gap_exact, gap_sampled;
  for (double scale : {0.4, 0.2, 0.1, 0.05}) {
    const vector<T> prev = (point() + scale * direction()).cast<T>();
    const an::hold_last_perturbation<T> g(prev, p);
    // Same seed at every scale: the masks are common random numbers, only Δ is rescaled.
    lans::rng r(23);
    an::penalty_options opt;
    opt.samples = 20000;
    const auto e = an::jacobian_penalty_at(f, o, g, r, opt);
    const double exact = exact_variance(f, o, prev, p);
    gap_exact.push_back(exact / e.trace_model - 1.0);
    gap_sampled.push_back(e.ratio_sampled() - 1.0);
    MESSAGE("scale " << scale << ": exact (a) " << exact << ", MC (a) " << e.variance << " ± "
                     << e.variance_stderr << ", (b) model " << e.trace_model << ", (b) sampled "
                     << e.trace_sampled << "; exact (a)/(b) = " << exact / e.trace_model
                     << ", MC (a)/(b sampled) = " << e.ratio_sampled());
    CHECK(std::abs(e.variance - exact) <= 4 * e.variance_stderr);
  }
  for (std::size_t k = 0; k + 1 < gap_exact.size(); ++k) {
    CAPTURE(k);
    // Halving Δ halves the relative gap (leading term Cov(JΔ, ½ ΔᵀHΔ) / tr(JΣJᵀ) = O(‖Δ‖)).
    CHECK(gap_exact[k] / gap_exact[k + 1] == doctest::Approx(2.0).epsilon(0.2));
    // Sampled Σ shares the draws with (a): the same O(‖Δ‖) gap, MC error ≈ 1/sqrt(N) of it.
    CHECK(gap_sampled[k] / gap_sampled[k + 1] == doctest::Approx(2.0).epsilon(0.2));
  }
  CHECK(std::abs(gap_exact.back()) < std::abs(gap_exact.front()) / 6);
}

TEST_CASE_TEMPLATE("small actor, hidden state fixed: (a)/(b) − 1 = O(‖Δ‖)", T, float, double) {
  const small_actor<T> pi(kD, kM, 13);
  const auto samples = record(pi, 12, 6);
  an::actor_function<small_actor<T>> f(pi);
  const double p = 0.3;
  const std::vector<double> scales{0.2, 0.1, 0.05, 0.025};
  // The actor is piecewise smooth (ReLU): the O(‖Δ‖) statement concerns one smooth piece, so use the
  // first recorded step whose 2^d hold-last atoms at the largest scale all share its ReLU pattern
  // (smaller scales then lie inside the same box).
  const an::policy_sample<T>* s = nullptr;
  for (const auto& c : samples) {
    if (same_relu_pattern(pi, c, atoms(c.input, scales[0]))) {
      s = &c;
      break;
    }
  }
  REQUIRE(s != nullptr);
  f.set_hidden(s->hidden);
  std::vector<double> gaps;
  for (double scale : scales) {
    const vector<T> prev = (s->input.template cast<double>() + scale * direction()).template cast<T>();
    const an::hold_last_perturbation<T> g(prev, p);
    lans::rng r(31);
    an::penalty_options opt;
    opt.samples = 20000;
    const auto e = an::jacobian_penalty_at(f, s->input, g, r, opt);
    const double exact = exact_variance(f, s->input, prev, p);
    gaps.push_back(exact / e.trace_model - 1.0);
    MESSAGE("actor scale " << scale << ": exact (a) " << exact << ", MC (a) " << e.variance << " ± "
                           << e.variance_stderr << ", (b) model " << e.trace_model << "; exact (a)/(b) = "
                           << exact / e.trace_model << ", MC (a)/(b sampled) = " << e.ratio_sampled());
    CHECK(std::abs(e.variance - exact) <= 4 * e.variance_stderr);
  }
  if constexpr (std::is_same_v<T, double>) {
    for (std::size_t k = 0; k + 1 < gaps.size(); ++k) {
      CAPTURE(k);
      CHECK(gaps[k] / gaps[k + 1] == doctest::Approx(2.0).epsilon(0.25));
    }
  } else {
    // This actor's gaps (≤ 1e-3) are below what float resolves on the (b) side: the Jacobian's rounding
    // error ε |π| / (h |J|) is about 1e-3 of |J| here. Float still agrees with Prop. 2 to that level.
    for (double gap : gaps) CHECK(std::abs(gap) <= 2e-3);
  }
}

TEST_CASE("small actor: hold-last atoms across a ReLU switch break the second-order agreement") {
  // The same actor and scale as above, on a recorded step whose atoms do cross a switch: the gap is
  // then O(1) rather than O(‖Δ‖), which is what realistic sensor jumps can do to Prop. 2.
  const small_actor<double> pi(kD, kM, 13);
  const auto samples = record(pi, 12, 6);
  an::actor_function<small_actor<double>> f(pi);
  bool found = false;
  for (const auto& c : samples) {
    if (same_relu_pattern(pi, c, atoms(c.input, 0.2))) continue;
    f.set_hidden(c.hidden);
    const vector<double> prev = c.input + 0.2 * direction();
    lans::rng r(31);
    const auto e = an::jacobian_penalty_at(f, c.input, an::hold_last_perturbation<double>(prev, 0.3), r);
    const double ratio = exact_variance(f, c.input, prev, 0.3) / e.trace_model;
    MESSAGE("step with a ReLU switch among its atoms: exact (a)/(b) = " << ratio);
    CHECK(std::abs(ratio - 1.0) > 0.05);
    found = true;
    break;
  }
  CHECK(found);
}

TEST_CASE_TEMPLATE("jacobian_penalty and hold_last_penalty on recorded actor steps", T, float, double) {
  const small_actor<T> pi(kD, kM, 13);
  const auto samples = record(pi, 8, 6);
  std::vector<vector<T>> prev;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    prev.push_back((samples[k].input.template cast<double>() + 0.02 * direction()).template cast<T>());
  }
  lans::rng r(3);
  an::penalty_options opt;
  opt.samples = 4000;
  const auto sum = an::hold_last_penalty(pi, samples, prev, 0.3, r, opt);
  REQUIRE(sum.count == static_cast<Eigen::Index>(samples.size()));
  double v = 0, tm = 0;
  for (const auto& e : sum.per_observation) {
    v += e.variance;
    tm += e.trace_model;
  }
  CHECK(sum.variance == doctest::Approx(v / samples.size()));
  CHECK(sum.trace_model == doctest::Approx(tm / samples.size()));
  MESSAGE(samples.size() << " recorded actor steps, Δ = 0.02 d: mean (a) " << sum.variance << " ± "
                         << sum.variance_stderr << ", (b) model " << sum.trace_model << ", ratio "
                         << sum.ratio_model() << ", sampled ratio " << sum.ratio_sampled());
  CHECK(std::abs(sum.variance - sum.trace_model) <= 4 * sum.variance_stderr + 0.05 * sum.trace_model);
  CHECK(sum.ratio_sampled() == doctest::Approx(1.0).epsilon(0.05));
  // The generic overload with the same noise and seed gives the same numbers.
  lans::rng r2(3);
  const auto gen = an::jacobian_penalty(
      pi, samples, [&](std::size_t k) { return an::hold_last_perturbation<T>(prev[k], 0.3); }, r2, opt);
  CHECK(gen.variance == sum.variance);
  CHECK(gen.trace_sampled == sum.trace_sampled);
  // A noise without a covariance model leaves trace_model NaN.
  lans::rng r3(3);
  auto plain = [&](std::size_t k) {
    return [&, k](const vector<T>& o, vector<T>& out, lans::rng& g) {
      for (Eigen::Index i = 0; i < o.size(); ++i)
        out(i) = lans::random::bernoulli(g, 0.3) ? prev[k](i) : o(i);
    };
  };
  const auto nm = an::jacobian_penalty(pi, samples, plain, r3, opt);
  CHECK(std::isnan(nm.trace_model));
  CHECK(nm.ratio_sampled() == doctest::Approx(sum.ratio_sampled()).epsilon(0.05));
}

// The network input of an observation and its one-step masked form, as the library encodes them.
template <class A>
vector<typename A::scalar_type> input_of(const A&, const typename A::observation_type& o) {
  const lans::encoding_for<A> enc;
  vector<typename A::scalar_type> x(enc.dim);
  enc.encode(o, x);
  return x;
}
template <class A>
vector<typename A::scalar_type> masked_of(const A&, const typename A::observation_type& prev,
                                          const typename A::observation_type& cur) {
  const lans::encoding_for<A> enc;
  vector<typename A::scalar_type> x(enc.dim);
  enc.encode_masked(prev, cur, x);
  return x;
}

TEST_CASE("end to end on an async_env rollout: hold_last_penalty and lans_step_penalty with channel groups") {
  using env_t = lans::point_mass<double>;
  lans::async_env<env_t, lans::renewal::discrete_gamma, 1> amdp(env_t(300),
                                                                lans::renewal::discrete_gamma::paper());
  const small_actor<double> pi(lans::encoding_for<decltype(amdp)>::dim, 1, 4);
  auto st = pi.make_step_state();
  lans::rng g(12);
  auto prev = amdp.reset(g);
  (void)pi.act_deterministic(input_of(amdp, prev), st);
  std::vector<an::policy_sample<double>> rec;
  std::vector<vector<double>> masked;
  for (int t = 0; t < 60; ++t) {
    const auto cur = amdp.step(pi.act_deterministic(input_of(amdp, prev), st).col(0)).observation;
    // Only steps where some channel was read carry noise; record before the step that consumes cur.
    if (cur.received.any()) {
      rec.push_back(an::capture(input_of(amdp, cur), st));
      masked.push_back(masked_of(amdp, prev, cur));
    }
    prev = cur;
  }
  REQUIRE(rec.size() > 10);
  an::penalty_options opt;
  opt.samples = 2000;
  lans::rng r(1);
  const auto groups = lans::encoding_for<decltype(amdp)>().groups();
  const auto hl = an::hold_last_penalty(pi, rec, masked, 0.25, groups, r, opt);
  const auto ls = an::lans_step_penalty(pi, rec, masked, 0.5, groups, r, opt);
  MESSAGE("point-mass rollout, " << rec.size() << " steps: hold-last p = 0.25: (a) " << hl.variance << " ± "
                                 << hl.variance_stderr << ", (b) model " << hl.trace_model << ", (a)/(b) "
                                 << hl.ratio_model() << ", sampled " << hl.ratio_sampled()
                                 << "; LANS c = 0.5: (a)/(b) " << ls.ratio_model() << ", sampled "
                                 << ls.ratio_sampled());
  CHECK(hl.variance > 0);
  CHECK(std::isfinite(hl.ratio_model()));
  CHECK(std::isfinite(ls.ratio_model()));
  // A masked reading moves the δ entry by (δ_{t−1} + 1)·delta_scale ≥ 0.25: not a small perturbation, and
  // it crosses ReLU switches of this actor, so (a)/(b) is far from 1. Scaling Δ down recovers Prop. 2.
  std::vector<double> gaps;
  for (double scale : {0.1, 0.02}) {
    std::vector<vector<double>> ms;
    for (std::size_t k = 0; k < rec.size(); ++k)
      ms.push_back(rec[k].input + scale * (masked[k] - rec[k].input));
    const auto e = an::hold_last_penalty(pi, rec, ms, 0.25, groups, r, opt);
    MESSAGE("  Δ scaled by " << scale << ": (a)/(b) " << e.ratio_model() << ", sampled "
                             << e.ratio_sampled());
    gaps.push_back(std::abs(e.ratio_model() - 1.0));
  }
  CHECK(gaps[1] < gaps[0]);
  CHECK(gaps[1] < 0.05);
  CHECK_THROWS_WITH_AS((void)an::lans_step_penalty(pi, rec, masked, 0.0, {}, r), doctest::Contains("c = 0"),
                       std::invalid_argument);
}

TEST_CASE("Prop. 2 measurement bad input throws std::invalid_argument naming the value") {
  const vector<double> o = point(), prev = point() + direction();
  using hl = an::hold_last_perturbation<double>;
  CHECK_THROWS_WITH_AS(hl(prev, -0.1), doctest::Contains("p[0] = -0.1"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(hl(prev, 1.5), doctest::Contains("p[0] = 1.5"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(hl(prev, std::nan("")), doctest::Contains("p[0] = nan"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(hl(prev, Eigen::VectorXd::Constant(3, 0.2)), doctest::Contains("p.size() = 3"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(hl(prev, Eigen::VectorXd::Constant(1, 0.2), {0, 1}),
                       doctest::Contains("group.size() = 2"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(hl(prev, Eigen::VectorXd::Constant(1, 0.2), {0, 1, 2, 4}),
                       doctest::Contains("group[3] = 4"), std::invalid_argument);
  Eigen::VectorXd p(4);
  p << 0.1, 0.2, 0.3, 0.3;
  CHECK_THROWS_WITH_AS(hl(prev, p, {0, 0, 1, 1}), doctest::Contains("p[1] = 0.2"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(hl(vector<double>(), 0.2), doctest::Contains("previous.size() = 0"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(an::lans_step_perturbation<double>(prev, 0.0), doctest::Contains("c = 0"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(an::lans_step_perturbation<double>(prev, 1.5), doctest::Contains("c = 1.5"),
                       std::invalid_argument);

  // Dimension mismatch between o and the noise's previous values.
  auto f = linear_policy<double>();
  const hl g(prev, 0.3);
  lans::rng r(1);
  const vector<double> o3 = vector<double>::Zero(3);
  CHECK_THROWS_WITH_AS((void)an::jacobian_penalty_at(f, o3, g, r), doctest::Contains("o.size() = 3"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)g.covariance(o3), doctest::Contains("o.size() = 3"), std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::jacobian_penalty_at(f, matrix<double>::Zero(4, 2), g, r),
                       "lans::analysis::jacobian_penalty_at: o is 4 x 2, must be a non-empty column (d x 1)",
                       std::invalid_argument);
  // A user's noise whose stated covariance has the wrong size.
  struct bad_cov {
    void operator()(const vector<double>& in, vector<double>& out, lans::rng&) const { out = in; }
    [[nodiscard]] Eigen::MatrixXd covariance(const vector<double>& in) const {
      return Eigen::MatrixXd::Zero(in.size(), in.size() + 1);
    }
  };
  static_assert(an::PerturbationWithCovariance<bad_cov, double>);
  CHECK_THROWS_WITH_AS((void)an::jacobian_penalty_at(f, o, bad_cov{}, r),
                       doctest::Contains("covariance(o) is 4 x 5, must be 4 x 4 (o.size() x o.size())"),
                       std::invalid_argument);
  an::penalty_options opt;
  opt.samples = 1;
  CHECK_THROWS_WITH_AS((void)an::jacobian_penalty_at(f, o, g, r, opt), doctest::Contains("samples = 1"),
                       std::invalid_argument);
  opt = {};
  opt.jacobian_step = 0.0;
  CHECK_THROWS_WITH_AS((void)an::jacobian_penalty_at(f, o, g, r, opt), doctest::Contains("jacobian_step = 0"),
                       std::invalid_argument);
  opt.jacobian_step = -1e-3;
  CHECK_THROWS_WITH_AS((void)an::jacobian_penalty_at(f, o, g, r, opt),
                       doctest::Contains("jacobian_step = -0.001"), std::invalid_argument);

  // Actor overloads: empty set, p outside [0, 1], previous list and sizes.
  const small_actor<double> pi(kD, kM, 1);
  const auto samples = record(pi, 4, 2);
  std::vector<vector<double>> prevs(samples.size(), prev);
  CHECK_THROWS_WITH_AS((void)an::hold_last_penalty(pi, {}, {}, 0.3, r),
                       doctest::Contains("samples.size() = 0"), std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::hold_last_penalty(pi, samples, prevs, 1.2, r), doctest::Contains("p = 1.2"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::hold_last_penalty(pi, samples, prevs, -0.5, r),
                       doctest::Contains("p = -0.5"), std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::hold_last_penalty(pi, samples, {prev}, 0.3, r),
                       doctest::Contains("previous.size() = 1"), std::invalid_argument);
  prevs[1] = o3;
  CHECK_THROWS_WITH_AS((void)an::hold_last_penalty(pi, samples, prevs, 0.3, r),
                       doctest::Contains("previous[1].size() = 3"), std::invalid_argument);
  auto bad = samples;
  bad[0].input = o3;
  CHECK_THROWS_WITH_AS(
      (void)an::hold_last_penalty(pi, bad, std::vector<vector<double>>(bad.size(), prev), 0.3, r),
      doctest::Contains("previous[0].size() = 4"), std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::jacobian_penalty(
                           pi, bad, [&](std::size_t) { return g; }, r),
                       doctest::Contains("samples[0].input.size() = 3"), std::invalid_argument);
  CHECK_THROWS_WITH_AS((void)an::summarize_penalty({}), doctest::Contains("estimates.size() = 0"),
                       std::invalid_argument);
}
