#include "lans/nn/types.hpp"

#include <type_traits>

#include <doctest/doctest.h>

using namespace lans::nn;

static_assert(!matrix<float>::IsRowMajor, "sequence batches are column-major");
static_assert(row_vector<double>::RowsAtCompileTime == 1);
static_assert(std::is_same_v<Eigen::Index, Eigen::Index>);

TEST_CASE("a time slice of the time-major layout is a contiguous block") {
  const Eigen::Index L = 3, B = 2;
  matrix<float> x(1, L * B);
  for (Eigen::Index t = 0; t < L; ++t)
    for (Eigen::Index b = 0; b < B; ++b) x(0, t * B + b) = static_cast<float>(10 * t + b);
  CHECK(x.middleCols(2 * B, B)(0, 1) == 21.0f);
  CHECK(x.middleCols(1 * B, B).data() == x.data() + B);
}
