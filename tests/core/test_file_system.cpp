#include "lans/core/file_system.hpp"

#include <doctest/doctest.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

#include "lans/testing/fault_injection.hpp"

namespace fs = std::filesystem;

namespace {
fs::path scratch(const char* name) {
  const fs::path d = fs::temp_directory_path() / "lans_test_file_system" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Not a FileSystem: no remove.
struct no_remove {
  using file = int;
  static constexpr file invalid = -1;
  static file open(const fs::path&, lans::open_mode, std::error_code&) noexcept { return invalid; }
};
}  // namespace

static_assert(lans::FileSystem<lans::posix_file_system>);
static_assert(lans::FileSystem<lans::faulty_file_system>);
static_assert(!lans::FileSystem<no_remove>);
static_assert(!lans::FileSystem<int>);

TEST_CASE("input_file: reads and seeks like a string stream, across buffer refills and large reads") {
  const fs::path dir = scratch("reader");
  std::mt19937_64 rng(5);
  std::string bytes(300'000, '\0');
  for (char& c : bytes) c = static_cast<char>(rng());
  lans::write_file_atomically(dir / "data", bytes);
  lans::input_file f(dir / "data");
  CHECK(f.size() == bytes.size());
  std::istream& is = f.stream();
  std::uniform_int_distribution<std::size_t> len(0, 150'000), at(0, bytes.size());
  std::size_t pos = 0;
  for (int k = 0; k < 200; ++k) {
    CAPTURE(k);
    if (k % 3 == 0) {
      pos = at(rng);
      is.seekg(static_cast<std::streamoff>(pos));
    } else if (k % 3 == 1 && pos > 10) {
      is.seekg(-7, std::ios::cur);  // back into what the buffer holds
      pos -= 7;
    }
    REQUIRE(static_cast<std::size_t>(is.tellg()) == pos);
    const std::size_t n = std::min(len(rng), bytes.size() - pos);
    std::string got(n, '\0');
    is.read(got.data(), static_cast<std::streamsize>(n));
    REQUIRE(static_cast<std::size_t>(is.gcount()) == n);
    CHECK(got == bytes.substr(pos, n));
    pos += n;
  }
  // Past the end: eof and fail, never an exception.
  is.seekg(static_cast<std::streamoff>(bytes.size() - 2));
  char tail[4];
  is.read(tail, 4);
  CHECK(is.gcount() == 2);
  CHECK(is.eof());
}

TEST_CASE("write_file_atomically: a failure at any call keeps the old file and removes the temporary") {
  const fs::path dir = scratch("atomic");
  const fs::path f = dir / "state.bin";
  lans::write_file_atomically(f, std::string("old contents"));
  const std::string big(3 << 20, 'n');  // several buffer flushes
  lans::fault_injection().clear();
  lans::write_file_atomically<lans::faulty_file_system>(f, big);
  const std::int64_t calls = lans::fault_injection().calls;
  const auto trail = lans::fault_injection().trail;
  CHECK(calls == 6);  // open, one write (a large one bypasses the buffer), fsync, close, rename, fsync-dir
  for (const int err : {ENOSPC, EIO, EROFS, EDQUOT}) {
    for (std::int64_t n = 1; n <= calls; ++n) {
      CAPTURE(err);
      CAPTURE(n);
      lans::write_file_atomically(f, std::string("old contents"));
      lans::fault_injection().fail(n, err);
      std::string what;
      lans::storage_op op{};
      try {
        lans::write_file_atomically<lans::faulty_file_system>(f, big);
      } catch (const lans::storage_error& e) {
        what = e.what();
        op = e.op();
      }
      lans::fault_injection().clear();
      const std::string call = trail[static_cast<std::size_t>(n - 1)];
      REQUIRE_FALSE(what.empty());
      CHECK(what.find(std::strerror(err)) != std::string::npos);
      if (op == lans::storage_op::fsync_directory) {
        // After the rename: the new file is in place, and the message says it may not be durable.
        CHECK(call.rfind("fsync-dir", 0) == 0);
        CHECK(lans::read_file(f) == big);
        CHECK(what.find("a power cut may still undo that") != std::string::npos);
      } else {
        CHECK(lans::read_file(f) == "old contents");
        CHECK(what.find(f.string() + ".tmp") != std::string::npos);
      }
      CHECK_FALSE(fs::exists(f.string() + ".tmp"));
    }
  }
}

TEST_CASE("append_file and read_file: whole contents, errors name the file and the reason") {
  const fs::path dir = scratch("append");
  const fs::path f = dir / "metrics.csv";
  lans::append_file(f, "a,b\n");
  lans::append_file(f, "1,2\n", true);
  CHECK(lans::read_file(f) == "a,b\n1,2\n");
  lans::fault_injection().fail(2, ENOSPC);  // the write
  CHECK_THROWS_WITH_AS(lans::append_file<lans::faulty_file_system>(f, "3,4\n"),
                       ("write of " + f.string() + " failed: No space left on device").c_str(),
                       lans::storage_error);
  lans::fault_injection().fail(2, EIO);  // the first read
  CHECK_THROWS_WITH_AS((void)lans::read_file<lans::faulty_file_system>(f),
                       ("read of " + f.string() + " failed: Input/output error").c_str(),
                       lans::storage_error);
  lans::fault_injection().clear();
  CHECK(lans::read_file(f) == "a,b\n1,2\n");
  CHECK_THROWS_AS(lans::create_directories(f / "below_a_file"), lans::storage_error);
  CHECK(lans::list_directory(dir) == std::vector<std::string>{"metrics.csv"});
  const lans::storage_error e(lans::storage_op::rename, "a.tmp",
                              std::error_code(EXDEV, std::generic_category()), {}, "b");
  CHECK(std::string(e.with_context("nothing changed").what()) ==
        "rename of a.tmp to b failed: Invalid cross-device link; nothing changed");
}
