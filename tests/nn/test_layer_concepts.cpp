#include "lans/nn/layer_concepts.hpp"

#include <doctest/doctest.h>

#include "lans/nn/dense.hpp"
#include "lans/nn/gru.hpp"
#include "lans/nn/relu.hpp"

using namespace lans::nn;

namespace {
struct no_backward {
  using scalar = float;
  Eigen::Index in_dim() const { return 1; }
  Eigen::Index out_dim() const { return 1; }
  Eigen::Index param_count() const { return 0; }
  void init(float*, lans::rng&) const {}
  void forward(const float*, const Eigen::Ref<const matrix<float>>&, Eigen::Ref<matrix<float>>) const {}
};
}  // namespace

static_assert(NnScalar<float> && NnScalar<double>);
static_assert(!NnScalar<int> && !NnScalar<long double>);
static_assert(ColumnLayer<dense<float>> && ColumnLayer<relu<double>>);
static_assert(!ColumnLayer<no_backward>);
static_assert(!ColumnLayer<gru<float>>, "the GRU is a sequence layer, not a column layer");

TEST_CASE("layer concepts are compile-time checks") { CHECK(true); }
