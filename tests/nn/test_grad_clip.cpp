#include "lans/nn/grad_clip.hpp"

#include <doctest/doctest.h>

using namespace lans::nn;

TEST_CASE_TEMPLATE("clip_grad_norm scales down only above the bound", T, float, double) {
  vector<T> g(2);
  g << T(3), T(4);
  CHECK(clip_grad_norm<T>(g, T(10)) == doctest::Approx(5));
  CHECK(g(0) == T(3));
  CHECK(clip_grad_norm<T>(g, T(1)) == doctest::Approx(5));
  CHECK(g.norm() == doctest::Approx(1).epsilon(1e-5));
  CHECK_THROWS_WITH_AS(clip_grad_norm<T>(g, T(0)), doctest::Contains("max_norm = 0"), std::invalid_argument);
}
