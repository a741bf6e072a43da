// Tests of the checkpoint's file format: segment file names and their numbers, the invariants a SEGS
// list must keep, the record order of a state file, and the file headers, each refused by what is wrong.
#include "lans/sac/checkpoint_format.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {
namespace fs = std::filesystem;
using lans::sac::segment_info;
using lans::sac::segment_list;

// Three records' worth of small fields, standing for TRNR and AGNT.
struct counters {
  std::int64_t a = 1, b = 2;
  template <lans::Archive Ar>
  void serialize(Ar& ar) {
    ar(lans::field("a", a), lans::field("b", b));
  }
};

// A trainer that saves two small records, as the state file's TRNR and AGNT.
struct fake_trainer {
  template <lans::RecordSink Sink>
  void save_state(Sink& out) const {
    out(lans::make_tag("TRNR"), 1, counters{});
    out(lans::make_tag("AGNT"), 4, counters{});
  }
};

// A list of two segments holding rollouts 10-14 and 15-19, the oldest live rollout 12.
segment_list two_segments() {
  segment_list s;
  s.capacity = 1000;
  s.first_live = 12;
  s.next_id = 20;
  s.next_number = 5;
  s.live = {segment_info{3, 10, 5, 100, 1}, segment_info{4, 15, 5, 100, 2}};
  return s;
}

std::string state_bytes(const segment_list& segs) {
  std::ostringstream os;
  lans::record_stream out(os);
  lans::sac::detail::write_state(out, fake_trainer{}, segs);
  return os.str();
}

fs::path put(const std::string& name, const std::string& bytes) {
  const fs::path d = fs::temp_directory_path() / "lans_test_checkpoint_format";
  fs::create_directories(d);
  std::ofstream(d / name, std::ios::binary | std::ios::trunc) << bytes;
  return d / name;
}
}  // namespace

TEST_CASE("checkpoint format: segment files are named by number, and only those names are segments") {
  namespace d = lans::sac::detail;
  CHECK(lans::sac::segment_path("ck", 7) == fs::path("ck") / "replay-000007.seg");
  CHECK(lans::sac::state_path("ck") == fs::path("ck") / "state.bin");
  for (std::uint64_t n : {0ull, 7ull, 123456ull, 9999999ull})
    CHECK(d::segment_number(lans::sac::segment_path("ck", n).filename().string()) == n);
  for (const char* name : {"replay-.seg", "replay-12.tmp", "replay-1a.seg", "state.bin", "xreplay-1.seg",
                           "replay-1234567890123456789.seg"})
    CHECK_FALSE(d::segment_number(name).has_value());
}

TEST_CASE("checkpoint format: a SEGS list must continue itself and hold the live rollouts") {
  namespace d = lans::sac::detail;
  CHECK_NOTHROW(d::check_segs(two_segments()));
  struct damage {
    const char* what;
    void (*apply)(segment_list&);
    const char* message;
  };
  const damage cases[] = {
      {"gap", [](segment_list& s) { s.live[1].first = 16; }, "segment 1 does not continue the list"},
      {"renumbered", [](segment_list& s) { s.live[1].number = 9; }, "segment 1 does not continue the list"},
      {"empty segment", [](segment_list& s) { s.live[0].count = 0; }, "segment 0 does not continue the list"},
      {"short", [](segment_list& s) { s.next_id = 21; }, "the segments end at rollout 20, not 21"},
      {"oldest missing", [](segment_list& s) { s.first_live = 9; },
       "the first segment does not hold the oldest"},
      {"no capacity", [](segment_list& s) { s.capacity = 0; }, "corrupt header"},
      {"number beyond", [](segment_list& s) { s.next_number = 4; }, "segment 1 does not continue the list"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.what);
    segment_list s = two_segments();
    c.apply(s);
    CHECK_THROWS_WITH_AS(d::check_segs(s), doctest::Contains(c.message), lans::record_error);
  }
}

TEST_CASE("checkpoint format: a state file is TRNR, AGNT, SEGS, END and nothing else") {
  namespace d = lans::sac::detail;
  const std::string good = state_bytes(two_segments());
  {
    lans::input_file<lans::posix_file_system> f(put("good.bin", good));
    segment_list read;
    d::check_state(f, &read);
    CHECK(read.live == two_segments().live);
    CHECK(read.next_id == 20);
  }
  auto refused = [](const std::string& bytes, const char* message) {
    lans::input_file<lans::posix_file_system> f(put("bad.bin", bytes));
    CHECK_THROWS_WITH_AS(d::check_state(f, nullptr), doctest::Contains(message), lans::record_error);
  };
  refused(good + "x", "1 trailing bytes after the END record");
  refused(good.substr(0, good.size() - 40), "truncated");
  std::string swapped = good;
  swapped[12] = 'A';  // the first record's tag: ARNR
  refused(swapped, "expected record TRNR, found ARNR");
  std::string magic = good;
  magic[0] = 'X';
  refused(magic, "bad magic: not a lans checkpoint state");
  std::string version = good;
  version[8] = 5;
  refused(version, "a version-5 checkpoint state of a later lans; this build reads version 4");
}
