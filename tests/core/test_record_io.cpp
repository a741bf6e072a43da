#include "lans/core/record_io.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <sstream>
#include <string>

#include "lans/core/archive.hpp"

namespace fs = std::filesystem;

TEST_CASE("records: written, read back, skipped; corruption and truncation are named") {
  std::stringstream ss;
  lans::write_record(ss, lans::make_tag("ABCD"), 3, "payload one");
  lans::write_record(ss, lans::make_tag("EFGH"), 1, std::string(1000, 'z'));
  lans::write_record(ss, lans::make_tag("IJKL"), 1, "");
  const std::string bytes = ss.str();
  {
    std::istringstream is(bytes);
    CHECK(lans::read_record(is, lans::make_tag("ABCD"), 3, "test") == "payload one");
    const auto h = lans::read_record_header(is, "test");
    CHECK(lans::tag_string(h.tag) == "EFGH");
    CHECK(h.size == 1000);
    lans::skip_record(is, h, "test");
    CHECK(lans::read_record(is, lans::make_tag("IJKL"), 1, "test").empty());
  }
  {
    std::istringstream is(bytes);
    CHECK_THROWS_WITH_AS(lans::read_record(is, lans::make_tag("WXYZ"), 3, "test"),
                         "test: expected record WXYZ, found ABCD (not a lans file of this kind, or corrupt)",
                         lans::record_error);
  }
  {
    std::istringstream is(bytes);
    CHECK_THROWS_WITH_AS(lans::read_record(is, lans::make_tag("ABCD"), 4, "test"),
                         "test: record ABCD has version 3; this build reads version 4", lans::record_error);
  }
  {
    std::string bad = bytes;
    bad[20] ^= 1;  // inside the first payload
    std::istringstream is(bad);
    CHECK_THROWS_WITH_AS(lans::read_record(is, lans::make_tag("ABCD"), 3, "test"),
                         "test: record ABCD: checksum mismatch (the data is corrupt)", lans::record_error);
  }
  {
    std::istringstream is(bytes.substr(0, 22));
    CHECK_THROWS_WITH_AS(lans::read_record(is, lans::make_tag("ABCD"), 3, "test"),
                         "test: record ABCD is truncated: 6 of 11 payload bytes", lans::record_error);
  }
  {
    std::istringstream is(bytes.substr(0, 10));
    CHECK_THROWS_WITH_AS(lans::read_record(is, lans::make_tag("ABCD"), 3, "test"),
                         doctest::Contains("truncated: the stream ends inside a record header"),
                         lans::record_error);
  }
  {
    // A corrupt size beyond the limit is refused before anything is allocated.
    std::istringstream is(bytes);
    const auto h = lans::read_record_header(is, "test");
    CHECK_THROWS_WITH_AS(lans::read_record_payload(is, h, "test", 4),
                         doctest::Contains("more than the 4 it may hold"), lans::record_error);
  }
}

TEST_CASE("write_file_atomically: replaces the file whole and leaves no temporary") {
  const fs::path dir = fs::temp_directory_path() / "lans_test_record_io";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path f = dir / "state.bin";
  lans::write_file_atomically(f, std::string("first"));
  CHECK(lans::read_file(f) == "first");
  lans::write_file_atomically(f, [](std::ostream& os) { os << "second, longer"; });
  CHECK(lans::read_file(f) == "second, longer");
  CHECK_FALSE(fs::exists(dir / "state.bin.tmp"));
  // A missing file or directory is the system refusing an operation: storage_error, naming both.
  const std::string missing = "open of " + (dir / "missing").string() + " failed: No such file or directory";
  CHECK_THROWS_WITH_AS(lans::read_file(dir / "missing"), doctest::Contains(missing.c_str()),
                       lans::storage_error);
  const std::string no_dir = "open of " + (dir / "no_such_dir" / "x.tmp").string() + " failed";
  CHECK_THROWS_WITH_AS(lans::write_file_atomically(dir / "no_such_dir" / "x", std::string("y")),
                       doctest::Contains(no_dir.c_str()), lans::storage_error);
  fs::remove_all(dir);
}

TEST_CASE("record_writer: a streamed payload equals write_record's; a short or long one is refused") {
  std::stringstream a, b;
  lans::write_record(a, lans::make_tag("ABCD"), 3, "hello world");
  {
    lans::record_writer w(b, lans::make_tag("ABCD"), 3, 11);
    w.add("hello", 5);
    w.add_value(' ');
    w.add("world", 5);
    w.finish();
    CHECK(w.checksum() == lans::detail::checksum64::of("hello world", 11));
  }
  CHECK(a.str() == b.str());
  std::uint64_t sum = 0;
  CHECK(lans::read_record(b, lans::make_tag("ABCD"), 3, "test", &sum) == "hello world");
  CHECK(sum == lans::detail::checksum64::of("hello world", 11));
  std::stringstream c;
  lans::record_writer shorter(c, lans::make_tag("ABCD"), 3, 4);
  shorter.add("abc", 3);
  CHECK_THROWS_WITH_AS(shorter.finish(), doctest::Contains("3 payload bytes written, 4 announced"),
                       lans::record_error);
  lans::record_writer longer(c, lans::make_tag("ABCD"), 3, 2);
  CHECK_THROWS_WITH_AS(longer.add("abc", 3), doctest::Contains("more payload than the announced 2 bytes"),
                       lans::record_error);
}

TEST_CASE("skip_record: returns the stored checksum, refuses a size that would wrap the seek") {
  std::stringstream s;
  lans::write_record(s, lans::make_tag("ABCD"), 1, "xyz");
  const auto h = lans::read_record_header(s, "test");
  CHECK(lans::skip_record(s, h, "test") == lans::detail::checksum64::of("xyz", 3));
  lans::record_header huge = h;
  huge.size = ~std::uint64_t{0};
  std::stringstream t("whatever");
  CHECK_THROWS_WITH_AS(lans::skip_record(t, huge, "test"), doctest::Contains("corrupt header"),
                       lans::record_error);
}

TEST_CASE("end_record: the END record is a record of no payload, read back by the archive") {
  std::stringstream a, b;
  lans::write_record(a, lans::make_tag("END "), 0, "");
  lans::write_archive_record(b, lans::make_tag("END "), 0, lans::end_record{});
  CHECK(a.str() == b.str());
  CHECK(b.str().size() == lans::record_bytes(0));
  lans::end_record end;
  lans::read_archive_record(b, lans::make_tag("END "), 0, "test", end);
  CHECK(b.peek() == std::istream::traits_type::eof());
}
