#include "lans/nn/adam.hpp"

#include <cmath>

#include <doctest/doctest.h>

#include "fd_check.hpp"
#include "lans/nn/critic.hpp"

using namespace lans::nn;

TEST_CASE_TEMPLATE("adam matches the bias-corrected update written out", T, float, double) {
  adam_config cfg;
  cfg.lr = 1e-2;
  adam<T> opt(3, cfg);
  vector<T> p(3), g(3);
  p << T(1), T(-2), T(0.5);
  std::array<double, 3> rp{1, -2, 0.5}, m{}, v{};
  for (int t = 1; t <= 5; ++t) {
    g << T(0.3 * t), T(-1.0), T(0.01 * t * t);
    for (int i = 0; i < 3; ++i) {
      const double gi = static_cast<double>(g(i));
      m[i] = 0.9 * m[i] + 0.1 * gi;
      v[i] = 0.999 * v[i] + 0.001 * gi * gi;
      const double mh = m[i] / (1 - std::pow(0.9, t)), vh = v[i] / (1 - std::pow(0.999, t));
      rp[i] -= 1e-2 * mh / (std::sqrt(vh) + 1e-8);
    }
    opt.step(p, g);
    for (int i = 0; i < 3; ++i) CHECK(static_cast<double>(p(i)) == doctest::Approx(rp[i]).epsilon(1e-5));
  }
  CHECK(opt.steps() == 5);
}

// Long enough for two halves on two cores (with OpenMP): each entry's update is its own, so the halves
// give the bits of one pass of the same expressions over the whole vector.
TEST_CASE_TEMPLATE("adam over two halves gives the bits of one pass", T, float, double) {
  const Eigen::Index n = 1000;
  adam_config cfg;
  cfg.lr = 1e-2;
  adam<T> opt(n, cfg);
  vector<T> p = vector<T>::Random(n), rp = p, m = vector<T>::Zero(n), v = vector<T>::Zero(n);
  const vector<T> p0 = p;
  for (int t = 1; t <= 3; ++t) {
    vector<T> g = vector<T>::Random(n);
    const T b1 = T(0.9), b2 = T(0.999);
    const T step_size = static_cast<T>(1e-2 / (1.0 - std::pow(0.9, t)));
    const T inv_sqrt_bc2 = static_cast<T>(1.0 / std::sqrt(1.0 - std::pow(0.999, t)));
    m.array() = b1 * m.array() + (T(1) - b1) * g.array();
    v.array() = b2 * v.array() + (T(1) - b2) * g.array().square();
    rp.array() -= step_size * m.array() / (v.array().sqrt() * inv_sqrt_bc2 + T(1e-8));
    opt.step(p, g);
    CHECK((opt.m().array() == m.array()).all());
    CHECK((opt.v().array() == v.array()).all());
    CHECK((p.array() == rp.array()).all());
  }
  CHECK((p.array() != p0.array()).all());  // every entry moved, in both halves
}

TEST_CASE("adam minimises a quadratic and steps a network") {
  adam_config cfg;
  cfg.lr = 0.05;
  adam<double> opt(4, cfg);
  vector<double> p = vector<double>::Constant(4, 3.0), target(4);
  target << 1, -1, 0.5, 2;
  for (int k = 0; k < 2000; ++k) {
    vector<double> g = 2 * (p - target);
    opt.step(p, g);
  }
  CHECK((p - target).cwiseAbs().maxCoeff() < 1e-3);

  critic<float, lans_test::tiny_spec> q(3, 2, 1);
  adam<float> qo(q);
  const vector<float> before = q.params();
  q.grads().setConstant(1.0f);
  qo.step(q);
  CHECK((before - q.params()).isApproxToConstant(3e-4f, 1e-3f));
}

TEST_CASE("adam clips the gradient when max_grad_norm is set") {
  adam_config cfg;
  cfg.max_grad_norm = 1.0;
  adam<double> opt(2, cfg);
  vector<double> p = vector<double>::Zero(2), g(2);
  g << 3, 4;
  opt.step(p, g);
  CHECK(g.norm() == doctest::Approx(1.0).epsilon(1e-5));
  CHECK(opt.m()(0) == doctest::Approx(0.1 * 0.6).epsilon(1e-5));
}

TEST_CASE("adam rejects bad hyperparameters and sizes, naming the value") {
  adam_config bad;
  bad.lr = -1;
  CHECK_THROWS_WITH_AS(adam<float>(3, bad), doctest::Contains("lr = -1"), std::invalid_argument);
  bad = {};
  bad.beta1 = 1.5;
  CHECK_THROWS_WITH_AS(adam<float>(3, bad), doctest::Contains("beta1 = 1.5"), std::invalid_argument);
  CHECK_THROWS_AS(adam<float>(0), std::invalid_argument);
  adam<float> opt(3);
  vector<float> p(4), g(4);
  CHECK_THROWS_WITH_AS(opt.step(p, g), doctest::Contains("params.size() = 4"), std::invalid_argument);
  vector<float> p3(3);
  CHECK_THROWS_WITH_AS(opt.step(p3, g), doctest::Contains("grads.size() = 4 must equal the optimiser size 3"),
                       std::invalid_argument);
}
