/// @file summary.hpp
/// @brief Mean, sample standard deviation and standard error of a list of values.
#pragma once

#include <cmath>
#include <cstddef>
#include <span>

#include "lans/core/error.hpp"

namespace lans {

/// @brief What `summarize` says of n values.
struct sample_summary {
  std::size_t count = 0;     ///< n
  double mean = 0.0;         ///< arithmetic mean
  double stddev = 0.0;       ///< sample standard deviation (divisor n − 1; 0 for one value)
  double stderr_mean = 0.0;  ///< stddev / √n, the standard error of the mean
};

/// @brief The summary of `values` (in order: the sums run first to last); throws `std::invalid_argument`
/// for an empty list.
[[nodiscard]] inline sample_summary summarize(std::span<const double> values) {
  if (values.empty()) throw_invalid("lans::summarize", "values.size()", 0, "must be positive");
  sample_summary s;
  s.count = values.size();
  double sum = 0.0;
  for (const double v : values) sum += v;
  s.mean = sum / static_cast<double>(s.count);
  if (s.count > 1) {
    double ss = 0.0;
    for (const double v : values) ss += (v - s.mean) * (v - s.mean);
    s.stddev = std::sqrt(ss / static_cast<double>(s.count - 1));
    s.stderr_mean = s.stddev / std::sqrt(static_cast<double>(s.count));
  }
  return s;
}

}  // namespace lans
