#include "lans/nn/sequential.hpp"

#include <type_traits>

#include <doctest/doctest.h>

#include "fd_check.hpp"

using namespace lans::nn;

static_assert(
    std::is_same_v<mlp_t<float, 2>,
                   sequential<float, dense<float>, relu<float>, dense<float>, relu<float>, dense<float>>>);
static_assert(std::is_same_v<mlp_t<double, 0>, sequential<double, dense<double>>>);
static_assert(mlp_t<float, 1>::size == 3);

TEST_CASE("make_mlp builds the spec's layers with linked sizes") {
  auto m = make_mlp<float, 2>(7, 5, 3);
  CHECK(m.in_dim() == 7);
  CHECK(m.out_dim() == 3);
  CHECK(m.layer<0>().out_dim() == 5);
  CHECK(m.layer<2>().in_dim() == 5);
  CHECK(m.param_count() == (7 * 5 + 5) + (5 * 5 + 5) + (5 * 3 + 3));
  CHECK(m.offset(2) == 40);
}

TEST_CASE("sequential rejects mismatched layer sizes") {
  CHECK_THROWS_WITH_AS(
      (sequential<float, dense<float>, dense<float>>(dense<float>(2, 3), dense<float>(4, 1))),
      doctest::Contains("layer 1 in_dim = 4"), std::invalid_argument);
}

TEST_CASE("sequential gradients match finite differences") {
  auto m = make_mlp<double, 2>(4, 6, 2);
  vector<double> p(m.param_count()), g = vector<double>::Zero(m.param_count());
  lans::rng gen(5);
  m.init(p.data(), gen);
  matrix<double> x = matrix<double>::Random(4, 7), w = matrix<double>::Random(2, 7), dx(4, 7);
  decltype(m)::workspace ws;
  m.forward(p.data(), x, ws);
  m.backward(p.data(), g.data(), x, w, ws, dx);
  auto loss = [&] {
    decltype(m)::workspace w2;
    return (m.forward(p.data(), x, w2).array() * w.array()).sum();
  };
  CHECK(lans_test::fd_max_rel_err(p, g, loss) < 1e-6);
  Eigen::Map<vector<double>> xf(x.data(), x.size()), dxf(dx.data(), dx.size());
  CHECK(lans_test::fd_max_rel_err(xf, dxf, loss) < 1e-6);
}

TEST_CASE_TEMPLATE("sequential forward equals the layers applied by hand", T, float, double) {
  auto m = make_mlp<T, 1>(3, 4, 2);
  vector<T> p(m.param_count());
  lans::rng gen(9);
  m.init(p.data(), gen);
  matrix<T> x = matrix<T>::Random(3, 5);
  typename decltype(m)::workspace ws;
  const matrix<T> y = m.forward(p.data(), x, ws);
  matrix<T> h(4, 5), r(4, 5), out(2, 5);
  m.template layer<0>().forward(p.data(), x, h);
  m.template layer<1>().forward(nullptr, h, r);
  m.template layer<2>().forward(p.data() + m.offset(2), r, out);
  CHECK(y == out);
}

TEST_CASE("the split forms (column ranges, input chain then parameters) equal the whole passes") {
  auto m = make_mlp<double, 2>(4, 6, 3);
  vector<double> p(m.param_count());
  lans::rng gen(12);
  m.init(p.data(), gen);
  const Eigen::Index n = 40;
  matrix<double> x = matrix<double>::Random(4, n), dy = matrix<double>::Random(3, n), dx(4, n), dx2(4, n);
  decltype(m)::workspace ws, ws2;
  const matrix<double> y = m.forward(p.data(), x, ws);
  vector<double> g = vector<double>::Zero(p.size()), g2 = vector<double>::Zero(p.size());
  m.backward(p.data(), g.data(), x, dy, ws, dx);
  m.reserve(ws2, n);
  m.forward_cols(p.data(), x, ws2, 0, 16);
  m.forward_cols(p.data(), x, ws2, 16, n - 16);
  CHECK(ws2.act[4] == y);
  m.backward_input_cols(p.data(), x, dy, ws2, dx2, 0, 16);
  m.backward_input_cols(p.data(), x, dy, ws2, dx2, 16, n - 16);
  m.backward_params(g2.data(), x, dy, ws2);
  CHECK(dx2 == dx);
  CHECK((g2 - g).cwiseAbs().maxCoeff() < 1e-12);
}
