#include "lans/nn/backbone.hpp"
#include "lans/nn/parallel.hpp"

#include <doctest/doctest.h>

#include <tuple>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "fd_check.hpp"

using namespace lans::nn;
using lans_test::tiny_spec;

struct narrow_spec : backbone_spec {
  static constexpr int gru_hidden = 64;
};

static_assert(BackboneSpec<backbone_spec> && BackboneSpec<narrow_spec> && BackboneSpec<tiny_spec>);
static_assert(!BackboneSpec<int>);
static_assert(Network<backbone<float>> && Network<backbone<double, tiny_spec>>);
static_assert(!Network<dense<float>>);
static_assert(backbone<float, narrow_spec>::hidden == 64 && backbone<float, narrow_spec>::embed == 32);

TEST_CASE("backbone has the paper's sizes by default") {
  backbone<float> net(40, 12);
  const Eigen::Index expect = (40 * 32 + 32) + 3 * 128 * (32 + 128 + 2) + (40 * 32 + 32) + (160 * 256 + 256) +
                              (256 * 256 + 256) + (256 * 12 + 12);
  CHECK(net.param_count() == expect);
  CHECK(net.shape() == std::vector<std::int64_t>{40, 12, 32, 128, 256, 2, expect});
}

TEST_CASE_TEMPLATE("backbone init is a function of the seed", T, float, double) {
  backbone<T, tiny_spec> a(3, 2, 42), b(3, 2, 42), c(3, 2, 43);
  CHECK(a.params() == b.params());
  CHECK(a.params() != c.params());
  c.init(42);
  CHECK(a.params() == c.params());
}

TEST_CASE("backbone gradients match finite differences over padded sequences with h0") {
  const Eigen::Index in = 3, out = 4, L = 4, B = 3;
  backbone<double, tiny_spec> net(in, out, 8);
  net.params() *= 2.0;
  matrix<double> x = matrix<double>::Random(in, L * B), w = matrix<double>::Random(out, L * B);
  matrix<double> h0 = matrix<double>::Random(tiny_spec::gru_hidden, B);
  const row_mask<double> mask = lans_test::test_mask(L, B);
  net.forward(x, B, &mask, &h0);
  net.zero_grad();
  net.backward(w, grad_mode::both);
  const vector<double> g = net.grads();
  const matrix<double> dx = net.input_grad();
  auto loss = [&] { return (net.forward(x, B, &mask, &h0).array() * w.array()).sum(); };
  CHECK(lans_test::fd_max_rel_err(net.params(), g, loss) < 1e-6);
  Eigen::Map<vector<double>> xf(x.data(), x.size());
  Eigen::Map<const vector<double>> dxf(dx.data(), dx.size());
  CHECK(lans_test::fd_max_rel_err(xf, dxf, loss) < 1e-6);

  SUBCASE("grad_mode::input leaves the parameter gradients untouched") {
    net.forward(x, B, &mask, &h0);
    net.zero_grad();
    net.backward(w, grad_mode::input);
    CHECK(net.grads().isZero());
    CHECK((net.input_grad() - dx).cwiseAbs().maxCoeff() < 1e-12);
  }
  SUBCASE("grad_mode::params gives the same parameter gradients; gradients accumulate") {
    net.forward(x, B, &mask, &h0);
    net.zero_grad();
    net.backward(w, grad_mode::params);
    CHECK((net.grads() - g).cwiseAbs().maxCoeff() < 1e-12);
    net.backward(w, grad_mode::params);
    CHECK((net.grads() - 2 * g).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("backbone with an even batch runs two halves: gradients, dL/dh0 and outputs stay exact") {
  // An even batch is split into halves of B/2 sequences with their own tapes and gradient buffers.
  const Eigen::Index in = 3, out = 4, L = 4, B = 4, H = tiny_spec::gru_hidden;
  backbone<double, tiny_spec> net(in, out, 11);
  net.params() *= 2.0;
  matrix<double> x = matrix<double>::Random(in, L * B), w = matrix<double>::Random(out, L * B);
  matrix<double> h0 = matrix<double>::Random(H, B);
  const row_mask<double> mask = lans_test::test_mask(L, B);
  const matrix<double> y = net.forward(x, B, &mask, &h0);
  net.zero_grad();
  net.backward(w, grad_mode::both);
  const vector<double> g = net.grads();
  const matrix<double> dx = net.input_grad(), dh0 = net.h0_grad();
  auto loss = [&] { return (net.forward(x, B, &mask, &h0).array() * w.array()).sum(); };
  CHECK(lans_test::fd_max_rel_err(net.params(), g, loss) < 1e-6);
  Eigen::Map<vector<double>> xf(x.data(), x.size());
  Eigen::Map<const vector<double>> dxf(dx.data(), dx.size());
  CHECK(lans_test::fd_max_rel_err(xf, dxf, loss) < 1e-6);
  Eigen::Map<vector<double>> hf(h0.data(), h0.size());
  Eigen::Map<const vector<double>> dhf(dh0.data(), dh0.size());
  CHECK(lans_test::fd_max_rel_err(hf, dhf, loss) < 1e-6);

  // Each half alone (its sequences as a batch of B/2) gives the same outputs and final states.
  net.forward(x, B, &mask, &h0);
  const matrix<double> gru_all = net.gru_output();
  for (Eigen::Index half = 0; half < 2; ++half) {
    const Eigen::Index hb = B / 2;
    matrix<double> xs(in, L * hb), gs(H, L * hb);
    row_mask<double> ms(L * hb);
    for (Eigen::Index t = 0; t < L; ++t) {
      xs.middleCols(t * hb, hb) = x.middleCols(t * B + half * hb, hb);
      ms.segment(t * hb, hb) = mask.segment(t * B + half * hb, hb);
    }
    const matrix<double> h0s = h0.middleCols(half * hb, hb);
    backbone<double, tiny_spec> alone(in, out, 11);
    alone.params() = net.params();
    const matrix<double> ys = alone.forward(xs, hb, &ms, &h0s);
    for (Eigen::Index t = 0; t < L; ++t) {
      CHECK((ys.middleCols(t * hb, hb) - y.middleCols(t * B + half * hb, hb)).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((alone.gru_output().middleCols(t * hb, hb) - gru_all.middleCols(t * B + half * hb, hb))
                .cwiseAbs()
                .maxCoeff() < 1e-12);
    }
  }
}

TEST_CASE_TEMPLATE("backbone single steps with carried state equal the sequence forward", T, float, double) {
  const Eigen::Index in = 40, out = 12, L = 16;
  for (Eigen::Index B : {1, 4}) {
    backbone<T> net(in, out, 5);
    matrix<T> x = matrix<T>::Random(in, L * B);
    const matrix<T> y = net.forward(x, B);
    auto s = net.make_step_state(B);
    T worst = 0;
    for (Eigen::Index t = 0; t < L; ++t) {
      const matrix<T>& ys = net.step(x.middleCols(t * B, B), s);
      worst = std::max(worst, (ys - y.middleCols(t * B, B)).cwiseAbs().maxCoeff());
    }
    CAPTURE(B);
    CHECK(worst <= T(1e-6));
    CHECK((s.h - net.gru_output().rightCols(B)).cwiseAbs().maxCoeff() <= T(1e-6));
    s.reset();
    CHECK(s.h.isZero());
  }
}

TEST_CASE("backbone rejects inputs of the wrong width") {
  backbone<float, tiny_spec> net(3, 2);
  matrix<float> x(4, 6);
  CHECK_THROWS_WITH_AS(net.forward(x, 2), doctest::Contains("x.rows() = 4"), std::invalid_argument);
  CHECK_THROWS_AS(net.make_step_state(0), std::invalid_argument);
  const matrix<float> good = matrix<float>::Random(3, 6);
  static_cast<void>(net.forward(good, 2));
  CHECK_THROWS_WITH_AS(net.backward(matrix<float>::Zero(1, 6)),
                       doctest::Contains("dy is 1 x 6, must be 2 x 6 (the last forward's output)"),
                       std::invalid_argument);
  CHECK_NOTHROW(net.backward(matrix<float>::Zero(2, 6)));
}

#ifdef _OPENMP
TEST_CASE("backbone outputs and gradients do not depend on the number of OpenMP threads") {
  // The halves and column splits are fixed by the shapes, never by the thread count.
  for (Eigen::Index B : {6, 3}) {
    const Eigen::Index in = 40, out = 12, L = 16;
    backbone<float> net(in, out, 3);
    const matrix<float> x = matrix<float>::Random(in, L * B), w = matrix<float>::Random(out, L * B);
    auto run = [&](int threads) {
      // As every training binary runs (lans-train): OpenMP threads for lans's own split, Eigen's products
      // on one thread. Eigen's threaded product blocks by other depths, which on a 48 KiB L1 changed the
      // sums between one and two threads (the Zen 5 machine of 2026-12-18).
      lans::nn::use_network_level_threading(threads);
      const matrix<float> y = net.forward(x, B);
      net.zero_grad();
      net.backward(w, grad_mode::both);
      return std::make_tuple(y, vector<float>(net.grads()), matrix<float>(net.input_grad()));
    };
    const auto [y1, g1, dx1] = run(1);
    const auto [y2, g2, dx2] = run(2);
    CAPTURE(B);
    CHECK(y1 == y2);
    CHECK(g1 == g2);
    CHECK(dx1 == dx2);
  }
}
#endif
