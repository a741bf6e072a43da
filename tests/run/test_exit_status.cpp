#include "lans/run/exit_status.hpp"

#include <doctest/doctest.h>

#include <stdexcept>
#include <string>
#include <system_error>

using lans::run::exit_status;
using lans::run::failure_of;

TEST_CASE("each way a run ends has its status") {
  CHECK(lans::run::exit_code(lans::run::exit_status_of(lans::run::run_status::finished)) == 0);
  CHECK(lans::run::exit_code(lans::run::exit_status_of(lans::run::run_status::stopped)) == 75);
  CHECK(lans::run::exit_code(lans::run::exit_status_of(lans::run::run_status::diverged)) == 4);
  CHECK(lans::run::exit_code(exit_status::usage) == 2);
  CHECK(lans::run::exit_code(exit_status::storage) == 74);
}

TEST_CASE("failure_of tells bad input from a failing device from an unreadable record") {
  const auto usage = failure_of(std::invalid_argument("--seed = x"));
  CHECK(usage.status == exit_status::usage);
  CHECK(usage.message == "--seed = x");
  const lans::storage_error full(lans::storage_op::write, "/d/state.bin.tmp",
                                 std::make_error_code(std::errc::no_space_on_device),
                                 "nothing of this save took effect");
  const auto storage = failure_of(full);
  CHECK(storage.status == exit_status::storage);
  CHECK(storage.message.find("storage error: ") == 0);
  CHECK(storage.message.find("/d/state.bin.tmp") != std::string::npos);
  CHECK(storage.message.find("\nfix the storage") != std::string::npos);
  CHECK(failure_of(lans::record_error("state.bin: bad checksum")).status == exit_status::error);
  CHECK(failure_of(lans::sac::divergence_error(12, "the critic loss", 1.0 / 0.0)).status ==
        exit_status::diverged);
  CHECK(failure_of(std::runtime_error("else")).message == "error: else");
}
