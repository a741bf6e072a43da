#include "lans/core/archive.hpp"

#include <doctest/doctest.h>

#include <array>
#include <cstdint>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace {
enum class colour : std::uint8_t { red, green, blue };
}  // namespace

template <>
struct lans::archive_enum<colour> {
  static constexpr colour min = colour::red, max = colour::blue;
};

namespace {
using lans::field;
using lans::same_shape;

// One serialize for both directions: every kind of field the archives know.
template <class T>
struct sample {
  std::int8_t i8 = 0;
  std::uint16_t u16 = 0;
  std::int32_t i32 = 0;
  std::uint64_t u64 = 0;
  float f = 0;
  double d = 0;
  bool flag = false;
  colour c = colour::red;
  std::string name;
  std::vector<std::int64_t> ids;
  std::array<std::uint64_t, 4> state{};
  Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic> m;
  Eigen::Matrix<T, 3, Eigen::Dynamic> fixed_rows;
  Eigen::Matrix<T, Eigen::Dynamic, 1> weights;
  Eigen::Array<bool, 2, Eigen::Dynamic> seen;

  template <class Archive>
  void serialize(Archive& ar) {
    ar(field("i8", i8), field("u16", u16), field("i32", i32), field("u64", u64), field("f", f), field("d", d),
       field("flag", flag), field("colour", c), field("name", name), field("ids", ids), field("state", state),
       field("m", m), field("fixed_rows", fixed_rows), field("weights", same_shape(weights)),
       field("seen", seen));
  }
};

// A type archived by a free serialize, nested in a vector.
struct point {
  std::int32_t x = 0;
  double y = 0;
  friend bool operator==(const point&, const point&) = default;
};
template <class Archive>
void serialize(Archive& ar, point& p) {
  ar(field("x", p.x), field("y", p.y));
}

struct points {
  std::vector<point> all;
  template <class Archive>
  void serialize(Archive& ar) {
    ar(field("points", all));
  }
};

template <class T>
sample<T> filled() {
  sample<T> s;
  s.i8 = -5;
  s.u16 = 65000;
  s.i32 = -123456;
  s.u64 = 1ULL << 60;
  s.f = 0.1f;
  s.d = -2.5e-300;
  s.flag = true;
  s.c = colour::blue;
  s.name = "a name";
  s.ids = {3, -1, 7};
  s.state = {1, 2, 3, 4};
  s.m = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>::Random(2, 5);
  s.fixed_rows = Eigen::Matrix<T, 3, Eigen::Dynamic>::Random(3, 4);
  s.weights = Eigen::Matrix<T, Eigen::Dynamic, 1>::Random(6);
  s.seen.resize(2, 3);
  s.seen << true, false, true, false, false, true;
  return s;
}

// A fresh target for reading: `weights` already of its expected shape.
template <class T>
sample<T> target() {
  sample<T> s;
  s.weights.resize(6);
  return s;
}

template <class T>
std::string read_error(const std::string& bytes, sample<T> into = target<T>()) {
  try {
    lans::from_archive_bytes(bytes, "test.bin: record SMPL", into);
  } catch (const lans::record_error& e) {
    return e.what();
  }
  return "no error";
}

// The payload offset of the colour field of sample<T>, counted by the archive itself.
template <class T>
struct prefix {
  const sample<T>* s;
  template <class Archive>
  void serialize(Archive& ar) {
    auto& v = const_cast<sample<T>&>(*s);
    ar(v.i8, v.u16, v.i32, v.u64, v.f, v.d, v.flag);
  }
};
template <class T>
std::size_t offset_of_colour(const sample<T>& s) {
  return static_cast<std::size_t>(lans::archived_size(prefix<T>{&s}));
}

// One matrix field under the name "m", of type M.
template <class M>
struct one_matrix {
  M m;
  template <class Archive>
  void serialize(Archive& ar) {
    ar(field("m", m));
  }
};

// What a matrix header announcing 2^32 × 2^32 coefficients of T looks like, with nothing after it.
template <class T>
struct huge_header {
  std::uint32_t scalar = sizeof(T);
  std::uint64_t rows = 1ULL << 32, cols = 1ULL << 32;
  template <class Archive>
  void serialize(Archive& ar) {
    ar(scalar, rows, cols);
  }
};

}  // namespace

TEST_CASE_TEMPLATE("archive: every kind of field round-trips through one serialize", T, float, double) {
  const sample<T> a = filled<T>();
  const std::string bytes = lans::to_archive_bytes(a);
  CHECK(bytes.size() == lans::archived_size(a));
  sample<T> b = target<T>();
  lans::from_archive_bytes(bytes, "test", b);
  CHECK(b.i8 == a.i8);
  CHECK(b.u16 == a.u16);
  CHECK(b.i32 == a.i32);
  CHECK(b.u64 == a.u64);
  CHECK(b.f == a.f);
  CHECK(b.d == a.d);
  CHECK(b.flag == a.flag);
  CHECK(b.c == a.c);
  CHECK(b.name == a.name);
  CHECK(b.ids == a.ids);
  CHECK(b.state == a.state);
  CHECK(b.m == a.m);
  CHECK(b.fixed_rows == a.fixed_rows);
  CHECK(b.weights == a.weights);
  CHECK((b.seen == a.seen).all());
  // The same value writes the same bytes again: writing is a function of the fields alone.
  CHECK(lans::to_archive_bytes(b) == bytes);
}

TEST_CASE("archive: the writer and the reader run the same serialize, so a field added to it is in both") {
  points p{{{1, 0.5}, {-2, 3.25}}};
  const std::string bytes = lans::to_archive_bytes(p);
  // u64 count, then per point an i32 and a double: the counter and the writer agree.
  CHECK(bytes.size() == 8 + 2 * (4 + 8));
  CHECK(lans::archived_size(p) == bytes.size());
  points q;
  lans::from_archive_bytes(bytes, "test", q);
  CHECK(q.all == p.all);
}

TEST_CASE("archive: spans are written with their count and read into spans of that size only") {
  std::vector<float> v{1.f, 2.f, 3.f};
  const std::string bytes = lans::to_archive_bytes(std::span<const float>(v));
  std::vector<float> w(3);
  std::span<float> into(w);
  lans::from_archive_bytes(bytes, "test", into);
  CHECK(w == v);
  std::vector<float> shorter(2);
  std::span<float> small(shorter);
  CHECK_THROWS_WITH_AS(lans::from_archive_bytes(bytes, "ctx", small),
                       doctest::Contains("ctx: holds 3 elements, this build reads 2"), lans::record_error);
}

TEST_CASE_TEMPLATE("archive: a damaged payload is refused naming the record and the field", T, float,
                   double) {
  const sample<T> a = filled<T>();
  const std::string good = lans::to_archive_bytes(a);

  SUBCASE("truncated anywhere") {
    for (std::size_t cut = 0; cut < good.size(); cut += 7) {
      CAPTURE(cut);
      const std::string e = read_error<T>(good.substr(0, cut));
      CHECK(e.find("test.bin: record SMPL: field ") == 0);
      CHECK((e.find("truncated") != std::string::npos || e.find("more than the") != std::string::npos));
    }
    CHECK(read_error<T>(good.substr(0, good.size() - 1)).find("field seen") != std::string::npos);
  }
  SUBCASE("bytes after the last field") {
    CHECK(read_error<T>(good + "x").find("test.bin: record SMPL: 1 bytes follow the last field") == 0);
  }
  SUBCASE("a bool that is neither 0 nor 1") {
    std::string s = good;
    s[offset_of_colour(a) - 1] = 2;
    CHECK(read_error<T>(s).find("field flag: holds 2, not a bool") != std::string::npos);
  }
  SUBCASE("an enum value out of its range") {
    std::string s = good;
    s[offset_of_colour(a)] = 3;
    CHECK(read_error<T>(s).find("field colour: holds 3, not a value of the enum (0 to 2)") !=
          std::string::npos);
  }
  SUBCASE("a string longer than the record") {
    std::string s = good;
    const std::uint64_t huge = 1ULL << 40;
    std::memcpy(s.data() + offset_of_colour(a) + 1, &huge, 8);
    CHECK(read_error<T>(s).find("field name: announces 1099511627776 string bytes, more than the") !=
          std::string::npos);
  }
  SUBCASE("a short string") {
    sample<T> x = filled<T>();
    x.name = "ab";
    x.ids.clear();
    x.m.resize(0, 0);
    x.fixed_rows.resize(3, 0);
    x.weights.resize(0);
    x.seen.resize(2, 0);
    const std::string bytes = lans::to_archive_bytes(x);
    std::string s = bytes.substr(0, offset_of_colour(x) + 1);
    const std::uint64_t n = 40;  // more than what follows
    s.append(reinterpret_cast<const char*>(&n), 8).append("ab");
    CHECK(read_error<T>(s).find("field name: announces 40 string bytes, more than the 2 bytes left") !=
          std::string::npos);
  }
  SUBCASE("a wrong shape, a fixed dimension and a checked one") {
    sample<T> x = filled<T>();
    x.weights.resize(5);  // the target expects 6
    CHECK(read_error<T>(lans::to_archive_bytes(x))
              .find("field weights: shape mismatch: 5×1 stored, 6×1 expected") != std::string::npos);
    // A fixed-rows matrix finds 3 rows; stored as 4 rows (a dynamic matrix of the same layout) it is refused.
    one_matrix<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>> dynamic{
        Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>::Zero(4, 2)};
    one_matrix<Eigen::Matrix<T, 3, Eigen::Dynamic>> fixed;
    CHECK_THROWS_WITH_AS(lans::from_archive_bytes(lans::to_archive_bytes(dynamic), "r", fixed),
                         doctest::Contains("r: field m: shape mismatch: 4×2 stored, 3×0 expected"),
                         lans::record_error);
  }
  SUBCASE("coefficients of another scalar") {
    using other = std::conditional_t<std::is_same_v<T, float>, double, float>;
    sample<other> x = filled<other>();
    const std::string e = read_error<T>(lans::to_archive_bytes(x));
    CHECK(e.find("field m: holds " + std::to_string(sizeof(other)) + "-byte coefficients, this build reads " +
                 std::to_string(sizeof(T)) + "-byte ones") != std::string::npos);
  }
  SUBCASE("a matrix larger than the record") {
    one_matrix<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>> o;
    CHECK_THROWS_WITH_AS(lans::from_archive_bytes(lans::to_archive_bytes(huge_header<T>{}), "r", o),
                         doctest::Contains("r: field m: a 4294967296×4294967296 matrix"), lans::record_error);
  }
  SUBCASE("a bool coefficient that is no bool") {
    std::string s = good;
    s[s.size() - 1] = 7;
    CHECK(read_error<T>(s).find("field seen: coefficient 5 is 7, not a bool") != std::string::npos);
  }
}

TEST_CASE("archive records: streamed into one checksummed record, sized by the counter, read back") {
  const sample<double> a = filled<double>();
  std::stringstream ss;
  lans::record_stream sink(ss);
  sink.file_header({'L', 'A', 'N', 'S', 'T', 'E', 'S', 'T'}, 9);
  const std::uint64_t sum = sink(lans::make_tag("SMPL"), 2, a);
  lans::record_count count;
  count.file_header({}, 9);
  count(lans::make_tag("SMPL"), 2, a);
  CHECK(sink.bytes() == ss.str().size());
  CHECK(count.bytes() == ss.str().size());
  static_assert(lans::RecordSink<lans::record_stream> && lans::RecordSink<lans::record_count>);
  static_assert(lans::Archive<lans::input_archive> && lans::Archive<lans::size_archive>);
  ss.seekg(12);
  sample<double> b = target<double>();
  std::uint64_t got = 0;
  lans::read_archive_record(ss, lans::make_tag("SMPL"), 2, "file.bin", b, &got);
  CHECK(got == sum);
  CHECK(b.m == a.m);
  // A field error of a record read from a stream names the stream's place, the record and the field.
  std::stringstream short_one;
  lans::write_record(short_one, lans::make_tag("SMPL"), 2, lans::to_archive_bytes(a).substr(0, 10));
  CHECK_THROWS_WITH_AS(
      lans::read_archive_record(short_one, lans::make_tag("SMPL"), 2, "file.bin", b),
      doctest::Contains("file.bin: record SMPL: field u64: needs 8 bytes, the record has 3 left"),
      lans::record_error);
}
