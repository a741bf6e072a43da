/// @file noise_concepts.hpp
/// @brief The `NoisePolicy` concept: what is done to a sampled batch before each gradient step.
#pragma once

#include <concepts>
#include <string_view>

#include "lans/core/random.hpp"
#include "lans/data/sequence_batch.hpp"
#include "lans/space/signaled_space.hpp"

namespace lans {

/// @brief A transformation of a recorded `sequence_batch` applied before every gradient step (Algorithm 1's
/// NOISESIMULATION), leaving `imputed` and `delta` consistent with what the networks should see.
///
/// Requires `apply(sequence_batch<S, Space>&, lans::rng&) const` for any scalar and space, and a
/// `static constexpr std::string_view name`. Satisfied by `lans::lans_masking`, `lans::dae_masking`,
/// `lans::gaussian_noise` and `lans::no_noise`.
template <class P>
concept NoisePolicy = std::copy_constructible<P> &&
    requires(const P& p, sequence_batch<float, signaled_space<1>>& bf,
             sequence_batch<double, signaled_space<2, 1>>& bd, rng& g) {
  p.apply(bf, g);
  p.apply(bd, g);
  { P::name } -> std::convertible_to<std::string_view>;
};

}  // namespace lans
