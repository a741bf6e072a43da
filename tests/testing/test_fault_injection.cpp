#include "lans/testing/fault_injection.hpp"

#include <doctest/doctest.h>

#include <cerrno>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;

TEST_CASE("faulty_file_system: call N fails with the chosen errno and does nothing; the others are real") {
  const fs::path dir = fs::temp_directory_path() / "lans_test_fault_injection";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto& plan = lans::fault_injection();
  plan.fail(2, EDQUOT);
  std::error_code ec;
  const auto f = lans::faulty_file_system::open(dir / "x", lans::open_mode::truncate, ec);
  REQUIRE_FALSE(ec);
  lans::faulty_file_system::write(f, "abc", 3, ec);
  CHECK(ec.value() == EDQUOT);
  lans::faulty_file_system::write(f, "abc", 3, ec);
  CHECK_FALSE(ec);
  lans::faulty_file_system::close(f, ec);
  CHECK_FALSE(ec);
  CHECK(plan.calls == 4);
  CHECK(plan.trail[1] == "write " + (dir / "x").string());
  CHECK(fs::file_size(dir / "x") == 3);  // the failed write wrote nothing

  // A disk that stays full: every later call that needs space fails, reads and removals do not.
  plan.fail(1, ENOSPC, true);
  (void)lans::faulty_file_system::open(dir / "y", lans::open_mode::truncate, ec);
  CHECK(ec.value() == ENOSPC);
  lans::faulty_file_system::rename(dir / "x", dir / "z", ec);
  CHECK(ec.value() == ENOSPC);
  const auto r = lans::faulty_file_system::open(dir / "x", lans::open_mode::read, ec);
  CHECK_FALSE(ec);
  char buf[8];
  CHECK(lans::faulty_file_system::read(r, buf, sizeof buf, ec) == 3);
  CHECK(plan.trail.back() == "read " + (dir / "x").string() + " (read-only)");
  lans::faulty_file_system::close(r, ec);

  // A crash after call 1: that call happens, every later one does nothing and fails with EIO.
  plan.crash_after(1);
  lans::faulty_file_system::rename(dir / "x", dir / "z", ec);
  CHECK_FALSE(ec);
  CHECK(plan.crashed);
  lans::faulty_file_system::remove(dir / "z", ec);
  CHECK(ec.value() == EIO);
  CHECK(fs::exists(dir / "z"));

  // The free space reported is capped by the plan.
  plan.clear();
  plan.available = 12;
  CHECK(lans::faulty_file_system::available(dir, ec) == 12);
  plan.clear();
  CHECK(lans::faulty_file_system::available(dir, ec) > 12);
  fs::remove_all(dir);
}
