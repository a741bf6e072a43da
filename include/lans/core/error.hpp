/// @file error.hpp
/// @brief Argument checks that throw `std::invalid_argument` naming the parameter and its value.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace lans {

namespace detail {
template <class V>
[[nodiscard]] std::string format_value(const V& v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}
}  // namespace detail

/// @brief Throws `std::invalid_argument("<where>: <name> = <value> <requirement>")`.
template <class V>
[[noreturn]] void throw_invalid(std::string_view where, std::string_view name, const V& value,
                                std::string_view requirement) {
  std::string msg;
  msg.append(where).append(": ").append(name).append(" = ").append(detail::format_value(value));
  msg.append(" ").append(requirement);
  throw std::invalid_argument(msg);
}

/// @brief Checks that a value is finite (not NaN, not infinite).
template <class V>
void require_finite(std::string_view where, std::string_view name, V value) {
  if (!std::isfinite(static_cast<double>(value))) throw_invalid(where, name, value, "must be finite");
}

/// @brief Checks lo < value <= hi (open below, closed above), finite.
template <class V>
void require_in_open_closed(std::string_view where, std::string_view name, V value, V lo, V hi) {
  if (!(value > lo && value <= hi)) {
    throw_invalid(where, name, value,
                  "must lie in (" + detail::format_value(lo) + ", " + detail::format_value(hi) + "]");
  }
}

/// @brief Checks lo <= value <= hi, finite.
template <class V>
void require_in_closed(std::string_view where, std::string_view name, V value, V lo, V hi) {
  if (!(value >= lo && value <= hi)) {
    throw_invalid(where, name, value,
                  "must lie in [" + detail::format_value(lo) + ", " + detail::format_value(hi) + "]");
  }
}

/// @brief Checks value > 0, finite.
template <class V>
void require_positive(std::string_view where, std::string_view name, V value) {
  if (!(value > V{0}) || !std::isfinite(static_cast<double>(value))) {
    throw_invalid(where, name, value, "must be positive and finite");
  }
}

}  // namespace lans
