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

TEST_CASE_TEMPLATE("dense + ReLU pairs run fused with the bits of the layers one by one", T, float, double) {
  // Sizes that fill the tiles of every target (and a row remainder), so that the fused passes run.
  auto m = make_mlp<T, 2>(40, 70, 20);
  vector<T> p(m.param_count());
  lans::rng gen(21);
  m.init(p.data(), gen);
  const Eigen::Index n = 96;
  const matrix<T> x = matrix<T>::Random(40, n), dy = matrix<T>::Random(20, n);
  typename decltype(m)::workspace ws;
  const matrix<T> y = m.forward(p.data(), x, ws);
  vector<T> g = vector<T>::Zero(p.size());
  matrix<T> dx(40, n);
  m.backward(p.data(), g.data(), x, dy, ws, dx);

  const auto& l0 = m.template layer<0>();
  const auto& l2 = m.template layer<2>();
  const auto& l4 = m.template layer<4>();
  const relu<T> r(70);
  matrix<T> h0(70, n), r0(70, n), h2(70, n), r2(70, n), out(20, n);
  l0.forward(p.data(), x, h0);
  r.forward(nullptr, h0, r0);
  l2.forward(p.data() + m.offset(2), r0, h2);
  r.forward(nullptr, h2, r2);
  l4.forward(p.data() + m.offset(4), r2, out);
  CHECK((y.array() == out.array()).all());
  CHECK((ws.act[1].array() == r0.array()).all());
  CHECK((ws.act[3].array() == r2.array()).all());

  vector<T> g_ref = vector<T>::Zero(p.size());
  matrix<T> d3(70, n), d2(70, n), d1(70, n), d0(70, n), dx_ref(40, n);
  l4.backward(p.data() + m.offset(4), g_ref.data() + m.offset(4), r2, out, dy, d3);
  r.backward(nullptr, nullptr, h2, r2, d3, d2);
  l2.backward(p.data() + m.offset(2), g_ref.data() + m.offset(2), r0, h2, d2, d1);
  r.backward(nullptr, nullptr, h0, r0, d1, d0);
  l0.backward(p.data(), g_ref.data(), x, h0, d0, dx_ref);
  CHECK((dx.array() == dx_ref.array()).all());
  CHECK((g.array() == g_ref.array()).all());
  // The ReLUs cut a good share of the gradient, so the masks were exercised.
  CHECK((d0.array() == T(0)).count() > d0.size() / 4);
}
