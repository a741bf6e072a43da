#include "lans/nn/grad_mode.hpp"

#include <doctest/doctest.h>

using namespace lans::nn;

static_assert(wants_params(grad_mode::params) && !wants_input(grad_mode::params));
static_assert(!wants_params(grad_mode::input) && wants_input(grad_mode::input));
static_assert(wants_params(grad_mode::both) && wants_input(grad_mode::both));

TEST_CASE("grad_mode flags") { CHECK(wants_input(grad_mode::both)); }
