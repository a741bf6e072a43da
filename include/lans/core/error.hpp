/// @file error.hpp
/// @brief Argument checks that throw `std::invalid_argument` naming the parameter and its value.
#pragma once

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

namespace lans {

namespace detail {
/// @brief A value as the user would have written it: numbers in the shortest form that reads back to
/// the same value (`std::to_chars`), so 0.9 prints as "0.9", never "0.90000000000000002".
template <class V>
[[nodiscard]] std::string format_value(const V& v) {
  if constexpr (std::is_arithmetic_v<V> && !std::is_same_v<V, bool>) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  } else {
    std::ostringstream os;
    os << v;
    return os.str();
  }
}

/// @brief A computed value (not one the user wrote) to `digits` significant digits, e.g. ω̃ = 0.3917.
[[nodiscard]] inline std::string format_significant(double v, int digits) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  return std::string(buf, r.ptr);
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
