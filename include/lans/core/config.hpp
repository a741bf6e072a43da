/// @file config.hpp
/// @brief Run-time configurations from one table of fields: parse, validate, print and read a spec,
/// all by iterating the same table; and the `key = value` text format of config files.
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "lans/core/error.hpp"

namespace lans {

/// @brief How a numeric field's bound is checked.
enum class bound_kind {
  none,    ///< unbounded on this side
  closed,  ///< the bound itself is allowed
  open,    ///< the bound itself is excluded
};

/// @brief One field of a configuration: its name, member, the spec constant it defaults to, its range
/// and a one-line description.
///
/// `from_spec` is a generic callable taking `std::type_identity<Spec>` and returning that spec's value.
/// Numeric fields check [lo, hi] with each end closed, open or absent; other field types (strings,
/// enums with `parse_config_value`/`to_string` overloads) check nothing here.
template <class Config, class V, class FromSpec>
struct config_field {
  using value_type = V;                   ///< field type
  std::string_view name;                  ///< key in config files and on command lines
  V Config::*member;                      ///< where the value lives
  FromSpec from_spec;                     ///< spec constant → default value
  std::string_view doc;                   ///< one-line description
  double lo = 0;                          ///< lower bound
  bound_kind lo_kind = bound_kind::none;  ///< lower bound kind
  double hi = 0;                          ///< upper bound
  bound_kind hi_kind = bound_kind::none;  ///< upper bound kind

  /// @brief True when `v` satisfies the bounds (and is finite, for floating point).
  [[nodiscard]] constexpr bool in_range(const V& v) const {
    if constexpr (std::is_arithmetic_v<V>) {
      if constexpr (std::is_floating_point_v<V>) {
        if (!(v == v) || v > std::numeric_limits<V>::max() || v < std::numeric_limits<V>::lowest())
          return false;
      }
      const double x = static_cast<double>(v);
      if (lo_kind == bound_kind::closed && !(x >= lo)) return false;
      if (lo_kind == bound_kind::open && !(x > lo)) return false;
      if (hi_kind == bound_kind::closed && !(x <= hi)) return false;
      if (hi_kind == bound_kind::open && !(x < hi)) return false;
    }
    return true;
  }

  /// @brief The requirement in words, e.g. "must lie in (0, 1]" or "must be at least 1".
  [[nodiscard]] std::string requirement() const {
    const auto num = [](double x) { return detail::format_value(x); };
    if (lo_kind != bound_kind::none && hi_kind != bound_kind::none) {
      return "must lie in " + std::string(lo_kind == bound_kind::closed ? "[" : "(") + num(lo) + ", " +
             num(hi) + (hi_kind == bound_kind::closed ? "]" : ")");
    }
    if (lo_kind == bound_kind::closed) {
      return lo == 0 && std::is_floating_point_v<V> ? "must be non-negative and finite"
                                                    : "must be at least " + num(lo);
    }
    if (lo_kind == bound_kind::open)
      return lo == 0 ? "must be positive and finite" : "must exceed " + num(lo);
    if (hi_kind == bound_kind::closed) return "must be at most " + num(hi);
    if (hi_kind == bound_kind::open) return "must be below " + num(hi);
    return "must be finite";
  }
};

/// @brief A field table entry; see `config_field`.
template <class Config, class V, class FromSpec>
constexpr config_field<Config, V, FromSpec> field(std::string_view name, V Config::*member,
                                                  FromSpec from_spec, std::string_view doc, double lo = 0,
                                                  bound_kind lo_kind = bound_kind::none, double hi = 0,
                                                  bound_kind hi_kind = bound_kind::none) {
  return {name, member, from_spec, doc, lo, lo_kind, hi, hi_kind};
}

/// @brief `s` as a JSON string literal: quoted, its quotes and backslashes escaped, control characters
/// as JSON's u-escapes, UTF-8 passed through (what the schema, diagnostics.json and `lans-train status
/// --json` write).
[[nodiscard]] inline std::string json_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;  // UTF-8 passes through
    }
  }
  return out + "\"";
}

namespace detail {

[[nodiscard]] inline std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

template <class V>
void parse_config_value(std::string_view where, std::string_view name, std::string_view text, V& out) {
  if constexpr (std::is_same_v<V, std::string>) {
    out = std::string(text);
  } else if constexpr (std::is_same_v<V, bool>) {
    if (text == "true" || text == "1") {
      out = true;
    } else if (text == "false" || text == "0") {
      out = false;
    } else {
      throw std::invalid_argument(std::string(where) + ": " + std::string(name) + " = \"" +
                                  std::string(text) + "\" is not a valid boolean (true or false)");
    }
  } else if constexpr (std::is_arithmetic_v<V>) {
    V v{};
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc{} || ptr != text.data() + text.size() || text.empty()) {
      throw std::invalid_argument(std::string(where) + ": " + std::string(name) + " = \"" +
                                  std::string(text) + "\" is not a valid " +
                                  (std::is_integral_v<V> ? "integer" : "number"));
    }
    out = v;
  } else {
    // Enumerations and other types: found by argument-dependent lookup beside the type.
    parse_config_value(text, out);
  }
}

template <class V>
[[nodiscard]] std::string print_config_value(const V& v) {
  if constexpr (std::is_same_v<V, std::string>) {
    return v;
  } else if constexpr (std::is_same_v<V, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_arithmetic_v<V>) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  } else {
    return std::string(to_string(v));
  }
}

// The schema's name for a field type.
template <class V>
[[nodiscard]] constexpr std::string_view config_type_name() {
  if constexpr (std::is_same_v<V, bool>)
    return "boolean";
  else if constexpr (std::is_integral_v<V>)
    return "integer";
  else if constexpr (std::is_floating_point_v<V>)
    return "number";
  else if constexpr (std::is_same_v<V, std::string>)
    return "string";
  else
    return "choice";
}

// A value as a JSON value: numbers and booleans bare, the rest as strings of their config spelling.
template <class V>
[[nodiscard]] std::string json_value(const V& v) {
  if constexpr (std::is_arithmetic_v<V>)
    return print_config_value(v);
  else
    return json_string(print_config_value(v));
}

// Calls f on each trimmed entry of "a, b, c" in order until f returns true; true if one did.
template <class F>
bool any_list_entry(std::string_view comma_separated, F&& f) {
  while (!comma_separated.empty()) {
    const auto comma = comma_separated.find(',');
    if (f(trim(comma_separated.substr(0, comma)))) return true;
    comma_separated =
        comma == std::string_view::npos ? std::string_view{} : comma_separated.substr(comma + 1);
  }
  return false;
}

// True when `v` is one of the entries of "a, b, c".
[[nodiscard]] inline bool in_list(std::string_view comma_separated, std::string_view v) {
  return any_list_entry(comma_separated, [&](std::string_view e) { return e == v; });
}

// "a, b, c" as a JSON array of strings.
[[nodiscard]] inline std::string json_list(std::string_view comma_separated) {
  std::string out = "[";
  any_list_entry(comma_separated, [&](std::string_view e) {
    if (out.size() > 1) out += ", ";
    out += json_string(e);
    return false;
  });
  return out + "]";
}

}  // namespace detail

/// @brief Operations on a configuration type `Config` whose `Config::fields()` returns its table (a
/// tuple of `config_field`s); `where` prefixes every error message.
template <class Config>
struct config_table {
  /// @brief Calls f(field) for every field, in table order.
  template <class F>
  static constexpr void for_each(F&& f) {
    std::apply([&](const auto&... fd) { (f(fd), ...); }, Config::fields());
  }

  /// @brief Sets every field of `c` to spec S's value (what a configuration's default constructor can
  /// call, so that a default is written once, as the spec's constant).
  template <class S>
  static void assign_spec(Config& c) {
    for_each([&](const auto& fd) { c.*fd.member = fd.from_spec(std::type_identity<S>{}); });
  }

  /// @brief The values of spec S, as its static constants give them.
  template <class S>
  [[nodiscard]] static Config from_spec() {
    Config c{};
    assign_spec<S>(c);
    return c;
  }

  /// @brief True when every constant of spec S lies in its field's range (usable in static_assert).
  template <class S>
  [[nodiscard]] static constexpr bool spec_in_range() {
    return first_spec_out_of_range<S>().empty();
  }

  /// @brief Name of the first constant of spec S outside its range ("" if none).
  template <class S>
  [[nodiscard]] static constexpr std::string_view first_spec_out_of_range() {
    std::string_view bad;
    for_each([&](const auto& fd) {
      // Only numeric fields have a range; evaluating a string field's default would build a
      // std::string in a constant expression, which clang 14 refuses with libstdc++ 12.
      using V = typename std::remove_cvref_t<decltype(fd)>::value_type;
      if constexpr (std::is_arithmetic_v<V>) {
        if (bad.empty() && !fd.in_range(fd.from_spec(std::type_identity<S>{}))) bad = fd.name;
      }
    });
    return bad;
  }

  /// @brief True when `key` names a field.
  [[nodiscard]] static bool has(std::string_view key) {
    bool found = false;
    for_each([&](const auto& fd) { found = found || fd.name == key; });
    return found;
  }

  /// @brief The field names, comma-separated.
  [[nodiscard]] static std::string names() {
    std::string s;
    for_each([&](const auto& fd) { s.append(s.empty() ? "" : ", ").append(fd.name); });
    return s;
  }

  /// @brief Checks one field's own requirement: a number's range, and a string's choices when
  /// `Config` declares them closed (`static constexpr bool closed_choices = true`; otherwise
  /// `Config::choices` only describes the field in the schema); throws `std::invalid_argument`.
  template <class Field, class V>
  static void check_field(const Field& fd, const V& v) {
    if constexpr (std::is_arithmetic_v<V>) {
      if (!fd.in_range(v)) throw_invalid(Config::where, fd.name, v, fd.requirement());
    } else if constexpr (std::is_same_v<V, std::string> && requires { Config::closed_choices; }) {
      if constexpr (Config::closed_choices) {
        const std::string_view known = Config::choices(fd.name);
        if (!known.empty() && !detail::in_list(known, v)) {
          throw std::invalid_argument(std::string(Config::where) + ": " + std::string(fd.name) + " = \"" + v +
                                      "\" is unknown; known: " + std::string(known));
        }
      }
    }
  }

  /// @brief Sets field `key` of `c` from text (surrounding blanks ignored); throws
  /// `std::invalid_argument` naming an unknown key, a value that does not parse or one out of its
  /// range, and then leaves `c` unchanged. Constraints between fields are `validate`'s, once every
  /// field is set.
  static void set(Config& c, std::string_view key, std::string_view value) {
    bool found = false;
    const std::string_view text = detail::trim(value);
    for_each([&](const auto& fd) {
      if (fd.name != key) return;
      found = true;
      auto v = c.*fd.member;
      detail::parse_config_value(Config::where, fd.name, text, v);
      check_field(fd, v);
      c.*fd.member = std::move(v);
    });
    if (!found) {
      throw std::invalid_argument(std::string(Config::where) + ": unknown " + std::string(Config::key_kind) +
                                  " \"" + std::string(key) + "\"; known: " + names());
    }
  }

  /// @brief Checks every field's range, then the constraints between fields (`validate_relations`, if
  /// `Config` has one); throws `std::invalid_argument` naming the first bad field.
  static void validate(const Config& c) {
    for_each([&](const auto& fd) { check_field(fd, c.*fd.member); });
    // Constraints between fields, if the configuration has any.
    if constexpr (requires { c.validate_relations(); }) c.validate_relations();
  }

  /// @brief `key = value` lines of every field, in table order (17 significant digits: parses back
  /// to the same values).
  [[nodiscard]] static std::string to_string(const Config& c) {
    std::string s;
    for_each([&](const auto& fd) {
      s.append(fd.name).append(" = ").append(detail::print_config_value(c.*fd.member)).append("\n");
    });
    return s;
  }

  /// @brief The table as a JSON array, one object per field in table order: `key`, `type` (boolean,
  /// integer, number, string or choice), `default` (the value in `defaults`), `min`/`max` with
  /// `min_inclusive`/`max_inclusive` (null when unbounded), `choices` (the values a choice or a
  /// restricted string accepts, else null) and `help`: what tools read instead of listing keys.
  ///
  /// A field's choices come from `config_choices(V{})` (found beside an enumeration by
  /// argument-dependent lookup) or, for other types, `Config::choices(key)`; both return
  /// "a, b, c" (empty: unrestricted).
  [[nodiscard]] static std::string schema(const Config& defaults = Config{}) {
    std::string s = "[";
    for_each([&](const auto& fd) {
      using V = typename std::remove_cvref_t<decltype(fd)>::value_type;
      std::string_view choices;
      if constexpr (requires { config_choices(V{}); })
        choices = config_choices(V{});
      else if constexpr (requires { Config::choices(fd.name); })
        choices = Config::choices(fd.name);
      const auto bound = [](double x, bound_kind k) {
        return k == bound_kind::none ? std::string("null") : detail::print_config_value(x);
      };
      s += s.size() > 1 ? ",\n " : "\n ";
      s += "{\"key\": " + json_string(fd.name);
      s += ", \"type\": " + json_string(detail::config_type_name<V>());
      s += ", \"default\": " + detail::json_value(defaults.*fd.member);
      s += ", \"min\": " + bound(fd.lo, fd.lo_kind);
      s += ", \"min_inclusive\": " + std::string(fd.lo_kind == bound_kind::closed ? "true" : "false");
      s += ", \"max\": " + bound(fd.hi, fd.hi_kind);
      s += ", \"max_inclusive\": " + std::string(fd.hi_kind == bound_kind::closed ? "true" : "false");
      s += ", \"choices\": " + (choices.empty() ? std::string("null") : detail::json_list(choices));
      s += ", \"help\": " + json_string(fd.doc) + "}";
    });
    return s + "\n]";
  }

  /// @brief `name — description [requirement]` lines, for `--help` texts and documentation.
  [[nodiscard]] static std::string describe() {
    std::string s;
    for_each([&](const auto& fd) {
      s.append(fd.name).append(": ").append(fd.doc);
      if constexpr (std::is_arithmetic_v<typename std::remove_cvref_t<decltype(fd)>::value_type>) {
        if (fd.lo_kind != bound_kind::none || fd.hi_kind != bound_kind::none)
          s.append(" (").append(fd.requirement()).append(")");
      }
      s.append("\n");
    });
    return s;
  }
};

/// @brief One `key = value` entry of a config text, with where it came from.
struct config_entry {
  std::string key;    ///< left of the first '='
  std::string value;  ///< right of it
  int line = 0;       ///< 1-based line number
};

/// @brief Parses `key = value` lines ('#' starts a comment, blank lines are skipped); throws
/// `std::invalid_argument` naming `source` and the line of an entry without '=' or without a key.
[[nodiscard]] inline std::vector<config_entry> parse_key_values(std::string_view text,
                                                                std::string_view source) {
  std::vector<config_entry> out;
  int n = 0;
  while (!text.empty()) {
    const auto nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    ++n;
    line = detail::trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    const auto eq = line.find('=');
    const std::string at = std::string(source) + ":" + std::to_string(n);
    if (eq == std::string_view::npos)
      throw std::invalid_argument(at + ": expected key = value, got \"" + std::string(line) + "\"");
    const auto key = detail::trim(line.substr(0, eq));
    if (key.empty()) throw std::invalid_argument(at + ": the key before '=' is empty");
    out.push_back({std::string(key), std::string(detail::trim(line.substr(eq + 1))), n});
  }
  return out;
}

}  // namespace lans
