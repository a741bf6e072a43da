/// @file sensor_log.hpp
/// @brief A log of timestamped sensor readings turned into each channel's renewal intervals.
///
/// Channel i is *read at step k* (k ≥ 1) of a control loop with period Δ started at t₀ when at least one
/// of its readings is stamped in (t₀ + (k−1)Δ, t₀ + kΔ]; the channel's renewal intervals are the
/// differences between its successive read steps, in control steps (≥ 1). This is the AMDP's own
/// semantics (Def. 2, Eq. 2): `async_env` reads channel i at step k exactly when its renewal process
/// fires, and the steps between two firings are one draw of the interval law, so the intervals of a
/// log are what `renewal::fit` needs to recover the law `async_env` should use. Several readings in
/// one step count as one read (the AMDP shows one value per step); how many were collapsed is
/// reported. Times are kept in integer nanoseconds so that step boundaries are exact.
#pragma once

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "lans/core/error.hpp"

namespace lans::logs {

namespace detail {

[[nodiscard]] inline std::string_view trim_blank(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

[[nodiscard]] inline bool is_non_finite_word(std::string_view s) noexcept {
  if (!s.empty() && (s.front() == '+' || s.front() == '-')) s.remove_prefix(1);
  std::string low;
  for (char c : s) low.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  return low == "nan" || low == "inf" || low == "infinity";
}

// Appends digit d to a non-negative value; false on int64 overflow.
[[nodiscard]] inline bool push_digit(std::int64_t& v, int d) noexcept {
  constexpr std::int64_t max = std::numeric_limits<std::int64_t>::max();
  if (v > (max - d) / 10) return false;
  v = v * 10 + d;
  return true;
}

// Decimal seconds ("12.345678901", "-0.5", "1.5e-3") to nanoseconds without going through a double, so
// that a timestamp on a step boundary stays on it. Digits below 1 ns round half away from zero. Returns
// the reason on failure, nullptr on success.
[[nodiscard]] inline const char* parse_seconds_ns(std::string_view s, std::int64_t& out) {
  s = trim_blank(s);
  if (is_non_finite_word(s)) return "is not finite";
  bool negative = false;
  std::size_t i = 0;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
  std::string digits;  // all mantissa digits, the decimal point removed
  int frac = 0;
  bool any = false, point = false;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (c >= '0' && c <= '9') {
      digits.push_back(c);
      any = true;
      if (point) ++frac;
    } else if (c == '.' && !point) {
      point = true;
    } else {
      break;
    }
  }
  if (!any) return "is not a decimal number of seconds";
  long exponent = 0;
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && s[i] == '+') ++i;  // from_chars takes '-' but not '+'
    const auto [ptr, ec] = std::from_chars(s.data() + i, s.data() + s.size(), exponent);
    if (ec != std::errc{} || ptr == s.data() + i) return "is not a decimal number of seconds";
    i = static_cast<std::size_t>(ptr - s.data());
  }
  if (i != s.size()) return "is not a decimal number of seconds";
  if (exponent > 100 || exponent < -100) return "is out of range (int64 nanoseconds)";
  const long shift = 9 - frac + exponent;  // value_ns = digits · 10^shift
  std::int64_t v = 0;
  if (shift >= 0) {
    for (char c : digits)
      if (!push_digit(v, c - '0')) return "is out of range (int64 nanoseconds)";
    for (long k = 0; k < shift; ++k)
      if (v != 0 && !push_digit(v, 0)) return "is out of range (int64 nanoseconds)";
  } else {
    const auto drop = static_cast<std::size_t>(-shift);
    const std::size_t keep = digits.size() > drop ? digits.size() - drop : 0;
    for (std::size_t k = 0; k < keep; ++k)
      if (!push_digit(v, digits[k] - '0')) return "is out of range (int64 nanoseconds)";
    // The first dropped digit decides the rounding; when every digit is dropped and more, it is a 0.
    const bool round_up = drop <= digits.size() && digits[keep] >= '5';
    if (round_up) {
      if (v == std::numeric_limits<std::int64_t>::max()) return "is out of range (int64 nanoseconds)";
      ++v;
    }
  }
  out = negative ? -v : v;
  return nullptr;
}

// Integer nanoseconds; returns the reason on failure, nullptr on success.
[[nodiscard]] inline const char* parse_integer_ns(std::string_view s, std::int64_t& out) {
  s = trim_blank(s);
  if (is_non_finite_word(s)) return "is not finite";
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec == std::errc::result_out_of_range) return "is out of range (int64 nanoseconds)";
  if (ec != std::errc{} || ptr != s.data() + s.size() || s.empty())
    return "is not an integer number of nanoseconds";
  return nullptr;
}

// The offset of the first byte no text log holds (a control character other than tab and carriage
// return), or npos; bytes of UTF-8 sequences are text.
[[nodiscard]] inline std::size_t binary_byte(std::string_view line) noexcept {
  for (std::size_t i = 0; i < line.size(); ++i) {
    const auto c = static_cast<unsigned char>(line[i]);
    if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f) return i;
  }
  return std::string_view::npos;
}

// What a file that starts with `head` is when it is a robot log of another format, or "".
[[nodiscard]] inline std::string_view bag_kind(std::string_view head) noexcept {
  if (head.starts_with(std::string_view("SQLite format 3\0", 16))) return "a rosbag2 SQLite bag";
  if (head.starts_with("#ROSBAG V")) return "a ROS 1 bag";
  if (head.starts_with("\x89MCAP")) return "an MCAP file";
  return "";
}

// At most 80 characters of `s` (with "..." when cut), so that an error never echoes a whole line.
[[nodiscard]] inline std::string_view shortened(std::string_view s, std::string& buffer) {
  if (s.size() <= 80) return s;
  buffer.assign(s.substr(0, 77)).append("...");
  return buffer;
}
}  // namespace detail

/// @brief How the CSV reader reads the timestamp column.
enum class time_unit {
  from_header,  ///< `timestamp_ns`, `time_ns` or `t_ns`: nanoseconds; `timestamp`, `time`, `t`,
                ///< `timestamp_s`: seconds
  seconds,      ///< decimal seconds, e.g. `12.0345`
  nanoseconds,  ///< integer nanoseconds, e.g. `12034500000`
};

/// @brief Nanoseconds from decimal seconds, exactly (no float on the way); throws `std::invalid_argument`
/// naming `what` and the text for a non-finite, unparsable or out-of-range value.
[[nodiscard]] inline std::int64_t seconds_to_ns(std::string_view text, std::string_view what = "time") {
  std::int64_t ns = 0;
  if (const char* why = detail::parse_seconds_ns(text, ns))
    throw_invalid("lans::logs::seconds_to_ns", what, lans::quoted(text), why);
  return ns;
}

/// @brief Nanoseconds as decimal seconds with nine decimals (exact), e.g. `1.500000000`.
[[nodiscard]] inline std::string format_seconds(std::int64_t ns) {
  const bool neg = ns < 0;
  // Magnitude as unsigned so that INT64_MIN does not overflow.
  const std::uint64_t m = neg ? 0 - static_cast<std::uint64_t>(ns) : static_cast<std::uint64_t>(ns);
  std::string frac = std::to_string(m % 1000000000u);
  frac.insert(0, 9 - frac.size(), '0');
  // Appended piece by piece: GCC 12 -O2 flags `"-" + std::string&&` with a false -Wrestrict.
  std::string out = neg ? "-" : "";
  out += std::to_string(m / 1000000000u);
  out += '.';
  out += frac;
  return out;
}

/// @brief Timestamped readings grouped by channel, in the order the channels first appear.
///
/// Each channel's timestamps must be non-decreasing (`add` throws otherwise, naming the source and
/// line); readings of different channels may interleave in any order.
class sensor_log {
 public:
  /// @brief An empty log; `source` (e.g. the file name) prefixes every error message.
  explicit sensor_log(std::string source = "<log>") : source_(std::move(source)) {}

  /// @brief Appends a reading of `channel` at `time_ns` with its values; `line` is where it came from
  /// (0: not from a file). Throws `std::invalid_argument` for an empty channel name, a timestamp
  /// earlier than the channel's previous one, or a value count unlike the channel's earlier readings.
  void add(std::string_view channel, std::int64_t time_ns, std::span<const double> values = {},
           long line = 0) {
    if (channel.empty()) throw_invalid(where(line), "channel", "\"\"", "must not be empty");
    int c = find(channel);
    if (c < 0) {
      c = static_cast<int>(names_.size());
      names_.emplace_back(channel);
      channels_.push_back({});
      channels_.back().width = values.size();
    }
    auto& ch = channels_[static_cast<std::size_t>(c)];
    if (!ch.times.empty() && time_ns < ch.times.back()) {
      throw_invalid(where(line), "timestamp of channel \"" + std::string(channel) + "\"",
                    format_seconds(time_ns) + " s",
                    "is earlier than the channel's previous reading (" + format_seconds(ch.times.back()) +
                        " s" + (ch.lines.back() > 0 ? ", line " + std::to_string(ch.lines.back()) : "") +
                        "): each channel's timestamps must be non-decreasing");
    }
    if (values.size() != ch.width) {
      throw_invalid(where(line), "number of values of channel \"" + std::string(channel) + "\"",
                    values.size(), "differs from its earlier readings' " + std::to_string(ch.width));
    }
    ch.times.push_back(time_ns);
    ch.lines.push_back(line);
    ch.values.insert(ch.values.end(), values.begin(), values.end());
  }

  /// @brief Number of channels.
  [[nodiscard]] int channel_count() const noexcept { return static_cast<int>(names_.size()); }
  /// @brief Channel names, in order of first appearance.
  [[nodiscard]] const std::vector<std::string>& channel_names() const noexcept { return names_; }
  /// @brief Index of the channel called `name`, or −1.
  [[nodiscard]] int find(std::string_view name) const noexcept {
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == name) return static_cast<int>(i);
    return -1;
  }
  /// @brief Channel c's timestamps in nanoseconds, non-decreasing.
  [[nodiscard]] std::span<const std::int64_t> times_ns(int c) const { return at(c).times; }
  /// @brief Source line of each of channel c's readings (0 where not from a file).
  [[nodiscard]] std::span<const long> lines(int c) const { return at(c).lines; }
  /// @brief Channel c's values, `value_width(c)` per reading, reading after reading.
  [[nodiscard]] std::span<const double> values(int c) const { return at(c).values; }
  /// @brief Values per reading of channel c.
  [[nodiscard]] std::size_t value_width(int c) const { return at(c).width; }
  /// @brief Total number of readings.
  [[nodiscard]] std::size_t size() const noexcept {
    std::size_t n = 0;
    for (const auto& ch : channels_) n += ch.times.size();
    return n;
  }
  /// @brief Where the readings came from (the prefix of error messages).
  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  /// @brief "source:line" (or the source alone for line 0), the prefix of this log's error messages.
  [[nodiscard]] std::string where(long line) const {
    // Appended, not `":" + std::to_string(line)`: GCC 12 -O2 flags that with a false -Wrestrict.
    std::string out = "lans::logs::sensor_log: " + source_;
    if (line > 0) (out += ':') += std::to_string(line);
    return out;
  }

 private:
  struct channel_data {
    std::vector<std::int64_t> times;
    std::vector<long> lines;
    std::vector<double> values;
    std::size_t width = 0;
  };
  [[nodiscard]] const channel_data& at(int c) const {
    if (c < 0 || c >= channel_count())
      throw_invalid("lans::logs::sensor_log", "channel index", c,
                    "must lie in [0, " + std::to_string(channel_count()) + ")");
    return channels_[static_cast<std::size_t>(c)];
  }
  std::string source_;
  std::vector<std::string> names_;
  std::vector<channel_data> channels_;
};

/// @brief Options of `parse_csv` / `read_csv`.
struct csv_options {
  time_unit unit = time_unit::from_header;  ///< how the timestamp column is read
};

/// @brief Reads a CSV log from `in`; `source` names it in errors (see `read_csv` for the format).
[[nodiscard]] inline sensor_log parse_csv(std::istream& in, const std::string& source,
                                          csv_options options = {}) {
  sensor_log log(source);
  std::string text;
  long line_no = 0;
  auto fields_of = [](std::string_view line) {
    std::vector<std::string_view> f;
    std::size_t pos = 0;
    while (true) {
      const std::size_t comma = line.find(',', pos);
      f.push_back(
          detail::trim_blank(line.substr(pos, comma == std::string_view::npos ? comma : comma - pos)));
      if (comma == std::string_view::npos) break;
      pos = comma + 1;
    }
    return f;
  };
  auto skipped = [](std::string_view line) {
    line = detail::trim_blank(line);
    return line.empty() || line.front() == '#';
  };
  // The header: the first line that is neither blank nor a comment.
  std::vector<std::string_view> header;
  std::string header_text;
  auto check_text = [&](std::string_view line) {
    if (const std::size_t at = detail::binary_byte(line); at != std::string_view::npos)
      throw_invalid(log.where(line_no), "byte " + std::to_string(at + 1),
                    "0x" + std::string(1, "0123456789abcdef"[static_cast<unsigned char>(line[at]) >> 4]) +
                        "0123456789abcdef"[static_cast<unsigned char>(line[at]) & 15],
                    "is not text: a sensor log is a CSV text file (convert a bag with scripts/lans-log2csv, "
                    "docs/sensor-logs.md)");
  };
  while (std::getline(in, text)) {
    ++line_no;
    // A spreadsheet's UTF-8 byte order mark is not part of the first column's name.
    if (line_no == 1 && text.starts_with("\xEF\xBB\xBF")) text.erase(0, 3);
    check_text(text);
    if (skipped(text)) continue;
    header_text = text;
    header = fields_of(header_text);
    break;
  }
  if (header.empty()) throw_invalid(log.where(0), "header", "(none)", "is missing: the log has no lines");
  const long header_line = line_no;
  if (header.size() < 2 || header[0] != "channel") {
    std::string cut;
    throw_invalid(log.where(header_line), "header",
                  lans::quoted(detail::shortened(detail::trim_blank(header_text), cut)),
                  "must start with the columns channel,timestamp (then any value columns)");
  }
  bool ns = options.unit == time_unit::nanoseconds;
  if (options.unit == time_unit::from_header) {
    const std::string_view t = header[1];
    if (t == "timestamp_ns" || t == "time_ns" || t == "t_ns") {
      ns = true;
    } else if (t == "timestamp" || t == "time" || t == "t" || t == "timestamp_s") {
      ns = false;
    } else {
      throw_invalid(log.where(header_line), "timestamp column", lans::quoted(t),
                    "is not a known name: timestamp_ns, time_ns, t_ns (integer nanoseconds) or timestamp, "
                    "time, t, timestamp_s (decimal seconds)");
    }
  }
  std::vector<double> values(header.size() - 2);
  while (std::getline(in, text)) {
    ++line_no;
    check_text(text);
    if (skipped(text)) continue;
    const auto f = fields_of(text);
    if (f.size() != header.size()) {
      throw_invalid(log.where(line_no), "number of fields", f.size(),
                    "differs from the header's " + std::to_string(header.size()));
    }
    std::int64_t t = 0;
    if (const char* why = ns ? detail::parse_integer_ns(f[1], t) : detail::parse_seconds_ns(f[1], t)) {
      throw_invalid(log.where(line_no), std::string(header[1]), lans::quoted(f[1]), why);
    }
    for (std::size_t j = 2; j < f.size(); ++j) {
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(f[j].data(), f[j].data() + f[j].size(), v);
      if (ec != std::errc{} || ptr != f[j].data() + f[j].size() || f[j].empty())
        throw_invalid(log.where(line_no), "value column " + std::string(header[j]), lans::quoted(f[j]),
                      "is not a number");
      values[j - 2] = v;
    }
    log.add(f[0], t, values, line_no);
  }
  if (log.size() == 0)
    throw_invalid(log.where(0), "readings", 0, "must be at least 1: the log has only a header");
  return log;
}

/// @brief Reads a CSV log file: a header line, then one reading per line, `channel,timestamp[,values…]`.
///
/// The timestamp column's header picks its unit (`csv_options::unit` can force one): `timestamp_ns`,
/// `time_ns` or `t_ns` for integer nanoseconds; `timestamp`, `time`, `t` or `timestamp_s` for decimal
/// seconds (read exactly to the nanosecond). Fields are separated by commas without quoting; blank lines
/// and lines starting with `#` are skipped. Throws `std::invalid_argument` naming the file, the line and
/// the bad value for a wrong field count, an unparsable, non-finite or out-of-range time or value, an
/// empty channel name, a timestamp earlier than its channel's previous one, or a log without readings;
/// and, before reading a line, for a directory, a bag (ROS 1, rosbag2 SQLite, MCAP: convert it with
/// `scripts/lans-log2csv`) and a file that is not text (a control byte other than tab).
[[nodiscard]] inline sensor_log read_csv(const std::string& path, csv_options options = {}) {
  constexpr std::string_view where = "lans::logs::read_csv";
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw_invalid(where, "file", lans::quoted(path),
                  "is a directory, not a CSV log (a rosbag2 directory? convert it with scripts/lans-log2csv "
                  "DIR log.csv)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_invalid(where, "file", lans::quoted(path), "cannot be opened");
  char head[16] = {};
  in.read(head, sizeof head);
  const std::string_view kind =
      detail::bag_kind(std::string_view(head, static_cast<std::size_t>(in.gcount())));
  if (!kind.empty())
    throw_invalid(where, "file", lans::quoted(path),
                  "is " + std::string(kind) + ", not a CSV log: convert it first with scripts/lans-log2csv " +
                      path + " log.csv (docs/sensor-logs.md)");
  in.clear();
  in.seekg(0);
  return parse_csv(in, path, options);
}

/// @brief One entry of a channel mapping: log channels whose name matches `pattern` (`*` any run of
/// characters, `?` one character) are read as the AMDP channel `target`.
struct channel_rule {
  std::string pattern;  ///< glob over log channel names
  std::string target;   ///< the channel they become (a name or an index, kept as text)
};

/// @brief Whether `name` matches the glob `pattern` (`*` any run, `?` any one character).
[[nodiscard]] inline bool glob_match(std::string_view pattern, std::string_view name) noexcept {
  // Iterative matcher with one backtrack point: linear in practice, no recursion.
  std::size_t p = 0, n = 0, star = std::string_view::npos, mark = 0;
  while (n < name.size()) {
    if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == name[n])) {
      ++p;
      ++n;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      mark = n;
    } else if (star != std::string_view::npos) {
      p = star + 1;
      n = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

/// @brief Parses `"imu=0,joint_*=1"` into rules; throws `std::invalid_argument` for an entry without
/// `=` or with an empty side.
[[nodiscard]] inline std::vector<channel_rule> parse_channel_map(std::string_view text) {
  std::vector<channel_rule> rules;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string_view entry =
        detail::trim_blank(text.substr(pos, comma == std::string_view::npos ? comma : comma - pos));
    pos = comma == std::string_view::npos ? text.size() + 1 : comma + 1;
    if (entry.empty()) continue;
    const std::size_t eq = entry.find('=');
    const std::string_view pat = eq == std::string_view::npos ? "" : detail::trim_blank(entry.substr(0, eq));
    const std::string_view tgt = eq == std::string_view::npos ? "" : detail::trim_blank(entry.substr(eq + 1));
    if (pat.empty() || tgt.empty())
      throw_invalid("lans::logs::parse_channel_map", "entry", lans::quoted(entry),
                    "must read pattern=channel, e.g. imu=0 or joint_*=1");
    rules.push_back({std::string(pat), std::string(tgt)});
  }
  if (rules.empty())
    throw_invalid("lans::logs::parse_channel_map", "mapping", lans::quoted(text), "has no entries");
  return rules;
}

/// @brief The channel log channel `c` is read as: the target of the first of `rules` that matches its
/// name, or its own name when there are no rules. Throws `std::invalid_argument` naming the channel and
/// the line of its first reading when no rule matches.
[[nodiscard]] inline std::string target_of(const sensor_log& log, int c,
                                           std::span<const channel_rule> rules) {
  const std::string& name = log.channel_names()[static_cast<std::size_t>(c)];
  if (rules.empty()) return name;
  const auto rule = std::find_if(rules.begin(), rules.end(),
                                 [&](const channel_rule& r) { return glob_match(r.pattern, name); });
  if (rule == rules.end()) {
    std::string patterns;
    for (const auto& r : rules) patterns.append(patterns.empty() ? "" : ", ").append(r.pattern);
    throw_invalid(log.where(log.lines(c).front()), "channel", lans::quoted(name),
                  "is unknown: it matches none of the patterns " + patterns);
  }
  return rule->target;
}

/// @brief The log read through `rules`: every log channel goes to the target of the first rule that
/// matches it, and the readings of log channels with the same target are merged into one channel.
///
/// Output channels are the targets in the order they first appear in `rules`. Values are not carried
/// (the channels merged may have different widths). Throws `std::invalid_argument` for a log channel no
/// rule matches (an unknown channel, named with the line of its first reading) and for a target that
/// receives no reading (an empty channel).
[[nodiscard]] inline sensor_log map_channels(const sensor_log& log, std::span<const channel_rule> rules) {
  std::vector<std::string> targets;
  for (const auto& r : rules)
    if (std::find(targets.begin(), targets.end(), r.target) == targets.end()) targets.push_back(r.target);
  std::vector<std::vector<std::pair<std::int64_t, long>>> merged(targets.size());
  for (int c = 0; c < log.channel_count(); ++c) {
    const std::string target = target_of(log, c, rules);
    const auto t =
        static_cast<std::size_t>(std::find(targets.begin(), targets.end(), target) - targets.begin());
    for (std::size_t j = 0; j < log.times_ns(c).size(); ++j)
      merged[t].emplace_back(log.times_ns(c)[j], log.lines(c)[j]);
  }
  sensor_log out(log.source());
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (merged[t].empty()) {
      std::string patterns;
      for (const auto& r : rules)
        if (r.target == targets[t]) patterns.append(patterns.empty() ? "" : ", ").append(r.pattern);
      throw_invalid(log.where(0), "channel", lans::quoted(targets[t]),
                    "is empty: no channel of the log matches " + patterns);
    }
    std::stable_sort(merged[t].begin(), merged[t].end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [time, line] : merged[t]) out.add(targets[t], time, {}, line);
  }
  return out;
}

/// @brief The control loop's clock: step k ≥ 1 covers (start_ns + (k−1)·period_ns, start_ns + k·period_ns].
struct step_grid {
  std::int64_t period_ns;  ///< Δ in nanoseconds, > 0
  std::int64_t start_ns;   ///< t₀ in nanoseconds
};

/// @brief The step k whose interval (t₀ + (k−1)Δ, t₀ + kΔ] holds `time_ns`; 0 or less at or before t₀.
[[nodiscard]] inline std::int64_t step_of(std::int64_t time_ns, step_grid grid) {
  if (grid.period_ns <= 0)
    throw_invalid("lans::logs::step_of", "period_ns", grid.period_ns, "must be positive");
  // Ceiling division of (t − t₀) by Δ, written without overflow for either sign.
  const std::int64_t d = time_ns - grid.start_ns;
  return d / grid.period_ns + (d % grid.period_ns > 0 ? 1 : 0);
}

/// @brief The default t₀: the grid of multiples of Δ, started at the step that holds the log's first
/// reading (t₀ = ⌈t_min/Δ⌉·Δ − Δ, so t_min ∈ (t₀, t₀ + Δ]).
[[nodiscard]] inline std::int64_t default_start_ns(const sensor_log& log, std::int64_t period_ns) {
  if (period_ns <= 0)
    throw_invalid("lans::logs::default_start_ns", "period_ns", period_ns, "must be positive");
  if (log.size() == 0) throw_invalid(log.where(0), "readings", 0, "must be at least 1");
  std::int64_t first = std::numeric_limits<std::int64_t>::max();
  for (int c = 0; c < log.channel_count(); ++c)
    if (!log.times_ns(c).empty()) first = std::min(first, log.times_ns(c).front());
  return step_of(first, {period_ns, 0}) * period_ns - period_ns;
}

/// @brief One channel's readings on the control clock.
struct channel_steps {
  std::vector<std::int64_t> read_steps;  ///< the distinct steps k ≥ 1 at which the channel is read
  std::vector<int> intervals;            ///< differences of successive read steps (renewal intervals, ≥ 1)
  std::size_t readings = 0;              ///< readings given
  std::size_t collapsed = 0;             ///< readings that fell in a step already read (counted once)
  std::size_t before_start = 0;          ///< readings at or before t₀ (ignored)
};

/// @brief Read steps and renewal intervals of one channel's non-decreasing timestamps on `grid`.
///
/// Throws `std::invalid_argument` for a non-positive period, unsorted timestamps, or an interval that
/// does not fit in an `int`.
[[nodiscard]] inline channel_steps to_steps(std::span<const std::int64_t> times_ns, step_grid grid) {
  constexpr const char* where = "lans::logs::to_steps";
  if (grid.period_ns <= 0) throw_invalid(where, "period_ns", grid.period_ns, "must be positive");
  channel_steps out;
  out.readings = times_ns.size();
  for (std::size_t j = 0; j < times_ns.size(); ++j) {
    if (j > 0 && times_ns[j] < times_ns[j - 1])
      throw_invalid(where, "times_ns[" + std::to_string(j) + "]", times_ns[j],
                    "is below the previous timestamp");
    const std::int64_t k = step_of(times_ns[j], grid);
    if (k <= 0) {
      ++out.before_start;
    } else if (!out.read_steps.empty() && out.read_steps.back() == k) {
      ++out.collapsed;
    } else {
      if (!out.read_steps.empty()) {
        const std::int64_t gap = k - out.read_steps.back();
        if (gap > std::numeric_limits<int>::max())
          throw_invalid(where, "interval (steps)", gap, "does not fit in an int");
        out.intervals.push_back(static_cast<int>(gap));
      }
      out.read_steps.push_back(k);
    }
  }
  return out;
}

/// @brief The most control steps a period may put between two successive readings of one channel: what
/// an AMDP's δ counts (`lans::rollout::max_delta`), and what keeps a fit's and a replay's cost bounded by
/// the readings rather than by the period.
inline constexpr std::int64_t max_steps_between_readings = 65'535;

/// @brief Checks that the control period `period_ns` suits `log` (given on the command line as `option`
/// = `text`): throws `std::invalid_argument` naming both, the channel and the numbers when two successive
/// readings of a channel lie more than `max_steps_between_readings` steps apart (a period far below the
/// sensors' intervals), or when the period is longer than the log from its first reading to its last (a
/// period far above them: every reading would collapse into one or two steps). Linear in the readings,
/// whatever the period.
inline void check_period(const sensor_log& log, std::int64_t period_ns, std::string_view option,
                         std::string_view text) {
  const std::string what = std::string(option) + " = " + std::string(text) + " s";
  if (period_ns <= 0) throw std::invalid_argument(what + " must be positive");
  std::int64_t first = std::numeric_limits<std::int64_t>::max(),
               last = std::numeric_limits<std::int64_t>::min();
  for (int c = 0; c < log.channel_count(); ++c) {
    const auto t = log.times_ns(c);
    if (t.empty()) continue;
    first = std::min(first, t.front());
    last = std::max(last, t.back());
    for (std::size_t j = 1; j < t.size(); ++j) {
      // Steps from one reading's step to the next one's: at most ceil(gap / period) + 1. The difference
      // of two sorted int64 stamps fits an uint64 even when it does not fit an int64.
      const std::uint64_t gap = static_cast<std::uint64_t>(t[j]) - static_cast<std::uint64_t>(t[j - 1]);
      if (gap / static_cast<std::uint64_t>(period_ns) >=
          static_cast<std::uint64_t>(max_steps_between_readings))
        throw std::invalid_argument(
            what + " puts about " + std::to_string(gap / static_cast<std::uint64_t>(period_ns)) +
            " steps between two readings of channel \"" + log.channel_names()[static_cast<std::size_t>(c)] +
            "\" (" + format_seconds(t[j - 1]) + " s and " + format_seconds(t[j]) +
            " s); an AMDP counts at most " + std::to_string(max_steps_between_readings) +
            " steps without a reading: use the control loop's period");
    }
  }
  const std::uint64_t span = static_cast<std::uint64_t>(last) - static_cast<std::uint64_t>(first);
  if (first < last && span < static_cast<std::uint64_t>(period_ns))
    throw std::invalid_argument(
        what + " is longer than the whole log (" + format_seconds(static_cast<std::int64_t>(span)) +
        " s from its first reading to its last): its readings would collapse into one or "
        "two steps; use the control loop's period");
}

/// @brief `--period`'s text as nanoseconds, refusing a non-positive period, and naming the rounding when a
/// positive text rounds to 0 ns (the clocks count whole nanoseconds).
[[nodiscard]] inline std::int64_t period_to_ns(std::string_view text, std::string_view option = "--period") {
  const std::int64_t ns = seconds_to_ns(text, option);
  if (ns > 0) return ns;
  const std::string t(text);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (v > 0 && end != t.c_str())
    throw std::invalid_argument(std::string(option) + " = " + t +
                                " s rounds to 0 ns; the clocks count whole "
                                "nanoseconds, so a period is at least 1e-9 s");
  throw std::invalid_argument(std::string(option) + " = " + t + " must be positive");
}

/// @brief `to_steps` for every channel of `log`, in channel order.
[[nodiscard]] inline std::vector<channel_steps> to_steps(const sensor_log& log, step_grid grid) {
  std::vector<channel_steps> out;
  out.reserve(static_cast<std::size_t>(log.channel_count()));
  for (int c = 0; c < log.channel_count(); ++c) out.push_back(to_steps(log.times_ns(c), grid));
  return out;
}

}  // namespace lans::logs
