#include "lans/noise/noise_concepts.hpp"

#include <doctest/doctest.h>

#include "lans/noise/noise.hpp"

namespace {
struct no_name {
  template <class S, class Sp>
  void apply(lans::sequence_batch<S, Sp>&, lans::rng&) const {}
};
struct only_double {
  // Present so that only the float instantiation is missing; never read.
  [[maybe_unused]] static constexpr std::string_view name = "d";
  template <class Sp>
  void apply(lans::sequence_batch<double, Sp>&, lans::rng&) const {}
};
}  // namespace

static_assert(lans::NoisePolicy<lans::lans_masking>);
static_assert(lans::NoisePolicy<lans::dae_masking>);
static_assert(lans::NoisePolicy<lans::gaussian_noise>);
static_assert(lans::NoisePolicy<lans::no_noise>);
static_assert(!lans::NoisePolicy<no_name>);
static_assert(!lans::NoisePolicy<only_double>);

template <lans::NoisePolicy P>
std::string_view method_name(const P&) {
  return P::name;
}

TEST_CASE("NoisePolicy: the four methods by name") {
  CHECK(method_name(lans::lans_masking{}) == "lans");
  CHECK(method_name(lans::no_noise{}) == "gru_sac");
  CHECK(method_name(lans::dae_masking{}) == "dae");
  CHECK(method_name(lans::gaussian_noise{}) == "gauss");
}
