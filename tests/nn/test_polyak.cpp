#include "lans/nn/polyak.hpp"

#include <doctest/doctest.h>

#include "fd_check.hpp"
#include "lans/nn/critic.hpp"

using namespace lans::nn;

TEST_CASE_TEMPLATE("polyak_update moves the target by tau towards the source", T, float, double) {
  vector<T> tgt = vector<T>::Constant(3, T(1)), src = vector<T>::Constant(3, T(3));
  polyak_update<T>(tgt, src, T(0.25));
  CHECK(tgt.isApproxToConstant(T(1.5)));
  polyak_update<T>(tgt, src, T(1));
  CHECK(tgt == src);
  CHECK_THROWS_WITH_AS(polyak_update<T>(tgt, src, T(2)), doctest::Contains("tau = 2"), std::invalid_argument);
  vector<T> short_src(2);
  CHECK_THROWS_AS(polyak_update<T>(tgt, short_src, T(0.1)), std::invalid_argument);
}

TEST_CASE("polyak_update of two networks") {
  critic<float, lans_test::tiny_spec> q(3, 2, 1), target(3, 2, 2);
  const vector<float> t0 = target.params();
  polyak_update(target, q, 5e-3f);
  CHECK((target.params() - (0.995f * t0 + 5e-3f * q.params())).cwiseAbs().maxCoeff() < 1e-7f);
  critic<float, lans_test::tiny_spec> other(3, 1, 1);
  CHECK_THROWS_AS(polyak_update(other, q, 0.1f), std::invalid_argument);
}
