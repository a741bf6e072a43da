#include "lans/data/sequence_batch.hpp"

#include <doctest/doctest.h>

#include <stdexcept>

#include "lans/space/signaled_space.hpp"

TEST_CASE_TEMPLATE("sequence_batch: time-major columns and sizes", T, float, double) {
  lans::sequence_batch<T, lans::signaled_space<2, 3>> b;
  b.resize(4, 5);
  CHECK(b.values.rows() == 5);
  CHECK(b.values.cols() == 20);
  CHECK(b.received.rows() == 2);
  CHECK(b.prefix_imputed.cols() == 4);
  CHECK(b.prefix_delta.cols() == 4);
  CHECK(b.column(0, 3) == 3);
  CHECK(b.column(2, 1) == 9);
  CHECK_THROWS_WITH_AS(b.resize(0, 5), "lans::sequence_batch::resize: batch = 0 must be at least 1",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(b.resize(2, -1), doctest::Contains("length = -1"), std::invalid_argument);
}
