#include "lans/nn/gru.hpp"

#include <cmath>
#include <limits>

#include <doctest/doctest.h>

#include "fd_check.hpp"

using namespace lans::nn;

TEST_CASE_TEMPLATE("gru step follows PyTorch's r, z, n equations", T, float, double) {
  gru<T> cell(2, 3);
  CHECK(cell.param_count() == 3 * 3 * 2 + 3 * 3 * 3 + 6 * 3);
  vector<T> p(cell.param_count());
  lans::rng g(3);
  cell.init(p.data(), g);
  matrix<T> x = matrix<T>::Random(2, 1), h = matrix<T>::Random(3, 1);
  const matrix<T> h_in = h;
  typename gru<T>::step_buffers buf;
  buf.resize(3, 1);
  cell.step(p.data(), x, h, buf);
  const auto wi = cell.w_ih(p.data());
  const auto wh = cell.w_hh(p.data());
  const auto bi = cell.b_ih(p.data());
  const auto bh = cell.b_hh(p.data());
  for (int k = 0; k < 3; ++k) {
    auto sig = [](T v) { return T(1) / (T(1) + std::exp(-v)); };
    const T r = sig(wi.row(k).dot(x.col(0)) + bi(k) + wh.row(k).dot(h_in.col(0)) + bh(k));
    const T z = sig(wi.row(3 + k).dot(x.col(0)) + bi(3 + k) + wh.row(3 + k).dot(h_in.col(0)) + bh(3 + k));
    const T n =
        std::tanh(wi.row(6 + k).dot(x.col(0)) + bi(6 + k) + r * (wh.row(6 + k).dot(h_in.col(0)) + bh(6 + k)));
    CHECK(h(k, 0) == doctest::Approx((1 - z) * n + z * h_in(k, 0)).epsilon(1e-5));
  }
}

TEST_CASE("gru BPTT gradients (params, inputs, h0) match finite differences over padded sequences") {
  const Eigen::Index in = 3, hid = 4, L = 4, B = 3;
  gru<double> cell(in, hid);
  vector<double> p(cell.param_count()), g = vector<double>::Zero(cell.param_count());
  lans::rng gen(11);
  cell.init(p.data(), gen);
  // Larger weights than the default init so that the gates are far from linear.
  p *= 3.0;
  matrix<double> x = matrix<double>::Random(in, L * B), h0 = matrix<double>::Random(hid, B);
  matrix<double> w = matrix<double>::Random(hid, L * B), out(hid, L * B), dx(in, L * B);
  const row_mask<double> mask = lans_test::test_mask(L, B);
  gru<double>::tape tp;
  cell.forward(p.data(), x, B, &mask, &h0, tp, out);
  cell.backward(p.data(), g.data(), x, out, w, tp, dx);
  const matrix<double> dh0 = tp.dh;
  auto loss = [&] {
    gru<double>::tape t2;
    matrix<double> o(hid, L * B);
    cell.forward(p.data(), x, B, &mask, &h0, t2, o);
    return (o.array() * w.array()).sum();
  };
  CHECK(lans_test::fd_max_rel_err(p, g, loss) < 1e-6);
  Eigen::Map<vector<double>> xf(x.data(), x.size()), dxf(dx.data(), dx.size());
  CHECK(lans_test::fd_max_rel_err(xf, dxf, loss) < 1e-6);
  Eigen::Map<vector<double>> hf(h0.data(), h0.size());
  Eigen::Map<const vector<double>> dhf(dh0.data(), dh0.size());
  CHECK(lans_test::fd_max_rel_err(hf, dhf, loss) < 1e-6);
  // Padded columns carry the state and pass no gradient into their inputs.
  CHECK(out.col(2 * B + 1) == out.col(1 * B + 1));
  CHECK(out.col(3 * B + 1) == out.col(1 * B + 1));
  CHECK(dx.col(2 * B + 1).isZero());
}

TEST_CASE_TEMPLATE("gru single steps with carried state reproduce the sequence forward", T, float, double) {
  const Eigen::Index in = 5, hid = 8, L = 6, B = 2;
  gru<T> cell(in, hid);
  vector<T> p(cell.param_count());
  lans::rng gen(2);
  cell.init(p.data(), gen);
  matrix<T> x = matrix<T>::Random(in, L * B), out(hid, L * B);
  typename gru<T>::tape tp;
  cell.forward(p.data(), x, B, nullptr, nullptr, tp, out);
  matrix<T> h = matrix<T>::Zero(hid, B);
  typename gru<T>::step_buffers buf;
  buf.resize(hid, B);
  T worst = 0;
  for (Eigen::Index t = 0; t < L; ++t) {
    cell.step(p.data(), x.middleCols(t * B, B), h, buf);
    worst = std::max(worst, (h - out.middleCols(t * B, B)).cwiseAbs().maxCoeff());
  }
  CHECK(worst <= T(1e-6));
}

TEST_CASE("gru rejects bad shapes, naming the value") {
  gru<float> cell(3, 4);
  vector<float> p = vector<float>::Zero(cell.param_count());
  matrix<float> x(3, 10), out(4, 10);
  gru<float>::tape tp;
  CHECK_THROWS_WITH_AS(cell.forward(p.data(), x, 3, nullptr, nullptr, tp, out),
                       doctest::Contains("x.cols() = 10"), std::invalid_argument);
  matrix<float> x2(2, 10);
  CHECK_THROWS_WITH_AS(cell.forward(p.data(), x2, 5, nullptr, nullptr, tp, out),
                       doctest::Contains("x.rows() = 2"), std::invalid_argument);
  row_mask<float> m(7);
  CHECK_THROWS_WITH_AS(cell.forward(p.data(), x, 5, &m, nullptr, tp, out),
                       doctest::Contains("mask.size() = 7"), std::invalid_argument);
  const matrix<float> h0(4, 3);
  CHECK_THROWS_WITH_AS(cell.forward(p.data(), x, 5, nullptr, &h0, tp, out),
                       doctest::Contains("h0 is 4 x 3, must be 4 x 5 (hidden x batch)"),
                       std::invalid_argument);
  matrix<float> short_out(4, 9);
  CHECK_THROWS_WITH_AS(cell.forward(p.data(), x, 5, nullptr, nullptr, tp, short_out),
                       doctest::Contains("out is 4 x 9, must be 4 x 10"), std::invalid_argument);
  CHECK_THROWS_AS(gru<float>(0, 4), std::invalid_argument);
}

TEST_CASE_TEMPLATE("gru branch from a kept tape reproduces forward's states and steps", T, float, double) {
  const Eigen::Index in = 3, hid = 4, L = 5, B = 3, n = L * B;
  gru<T> cell(in, hid);
  vector<T> p(cell.param_count());
  lans::rng g(12);
  cell.init(p.data(), g);
  const matrix<T> x = matrix<T>::Random(in, n), x2 = matrix<T>::Random(in, n), h0 = matrix<T>::Random(hid, B);
  const row_mask<T> mask = lans_test::test_mask(L, B).template cast<T>();
  typename gru<T>::tape tp;
  typename gru<T>::branch_tape bt;
  matrix<T> out(hid, n), hb(hid, n);
  cell.forward(p.data(), x, B, &mask, &h0, tp, out);
  CHECK_THROWS_WITH_AS(cell.branch_begin(tp, bt), doctest::Contains("tp.keep_recurrent = 0"),
                       std::invalid_argument);
  tp.keep_recurrent = true;
  cell.forward(p.data(), x, B, &mask, &h0, tp, out);
  cell.branch_begin(tp, bt);
  // Two column ranges, one of them straddling the end of the first step.
  cell.branch_project(p.data(), x, bt, 0, n);
  cell.branch_cell(tp, out, bt, hb, 0, B + 1);
  cell.branch_cell(tp, out, bt, hb, B + 1, n - B - 1);
  CHECK((hb - out).cwiseAbs().maxCoeff() <= T(8) * std::numeric_limits<T>::epsilon());
  // A different input at one column: that column's state is one step of step() from h_{t-1}.
  cell.branch_project(p.data(), x2, bt, 0, n);
  cell.branch_cell(tp, out, bt, hb, 0, n);
  const Eigen::Index t = 2, b = 0, c = t * B + b;
  matrix<T> h = out.col(c - B);
  typename gru<T>::step_buffers buf;
  buf.resize(hid, 1);
  cell.step(p.data(), x2.col(c), h, buf);
  CHECK((hb.col(c) - h).cwiseAbs().maxCoeff() <= T(16) * std::numeric_limits<T>::epsilon());
  // Padded columns carry h_{t-1} whatever the input.
  CHECK(hb.col(3 * B + 1) == out.col(2 * B + 1));
}
