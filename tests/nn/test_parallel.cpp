#include "lans/nn/parallel.hpp"

#include <doctest/doctest.h>

TEST_CASE("parallel_invoke runs both tasks") {
  int a = 0, b = 0;
  lans::nn::parallel_invoke([&] { a = 1; }, [&] { b = 2; });
  CHECK(a == 1);
  CHECK(b == 2);
}
