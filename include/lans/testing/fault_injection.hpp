/// @file fault_injection.hpp
/// @brief `faulty_file_system`: the system's file calls, of which a chosen one fails with a chosen error
/// or is the last before a crash; for testing what storage failures do to checkpoints (SQLite's
/// I/O-error and crash tests, on lans's own durable-write layer).
///
/// Test support (`lans/testing/`): installed with the library for a program's own storage tests, never
/// included by `lans/lans.hpp`. The plan is process-wide (`fault_injection()`), as the `FileSystem` seam
/// is a set of static calls; tests that use it run one at a time in their process.
#pragma once

#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <system_error>
#include <type_traits>
#include <vector>

#include "lans/core/file_system.hpp"

namespace lans {

/// @brief Which call `faulty_file_system` makes fail, how, and what it has seen.
struct fault_plan {
  /// @brief What happens at the chosen call.
  enum class kind {
    error,  ///< the call fails with `error` and does nothing
    crash,  ///< the call is carried out, then the process is as good as killed: every later call does
            ///< nothing and fails with EIO, so the files are left exactly as a crash right there leaves
            ///< them (written data stays in the page cache; a power cut is not modelled)
  };
  std::int64_t fail_at = 0;  ///< the 1-based call that fails (0: none)
  kind what = kind::error;   ///< fail or crash there
  int error = ENOSPC;        ///< the errno of a failure
  bool persistent = false;   ///< every later call that needs space fails too (a disk that stays full)
  std::uint64_t available = ~std::uint64_t{0};  ///< the free space reported, at most the real one

  std::int64_t calls = 0;          ///< calls made so far
  bool crashed = false;            ///< a crash point was passed
  std::vector<std::string> trail;  ///< "<call> <path>" of each call, in order; calls on a file opened
                                   ///< for reading end in " (read-only)"
  std::map<posix_file_system::file, std::string> open_files;  ///< the trail's name of each open file

  /// @brief Forgets the plan and the calls seen: the file system behaves like the real one.
  void clear() { *this = fault_plan{}; }
  /// @brief Makes call `n` (1-based, counted from now) fail with `errno_value`.
  void fail(std::int64_t n, int errno_value, bool stays = false) {
    clear();
    fail_at = n;
    error = errno_value;
    persistent = stays;
  }
  /// @brief Makes call `n` (1-based, counted from now) the last one before a crash.
  void crash_after(std::int64_t n) {
    clear();
    fail_at = n;
    what = kind::crash;
  }
};

/// @brief The plan `faulty_file_system` follows.
inline fault_plan& fault_injection() {
  static fault_plan plan;
  return plan;
}

/// @brief `posix_file_system` with faults injected as `fault_injection()` says.
struct faulty_file_system {
  using file = posix_file_system::file;                        ///< a file descriptor
  static constexpr file invalid = posix_file_system::invalid;  ///< no file

  /// @brief posix_file_system::open.
  static file open(const std::filesystem::path& p, open_mode m, std::error_code& ec) noexcept {
    if (inject("open", p.string(), ec, m != open_mode::read)) return invalid;
    const file f = done(posix_file_system::open(p, m, ec));
    if (f != invalid) {
      try {
        fault_injection().open_files[f] = p.string() + (m == open_mode::read ? " (read-only)" : "");
      } catch (...) {  // the names are for messages only
      }
    }
    return f;
  }
  /// @brief posix_file_system::read.
  static std::size_t read(file f, void* out, std::size_t n, std::error_code& ec) noexcept {
    if (inject("read", name(f), ec, false)) return 0;
    return done(posix_file_system::read(f, out, n, ec));
  }
  /// @brief posix_file_system::write.
  static void write(file f, const void* in, std::size_t n, std::error_code& ec) noexcept {
    if (inject("write", name(f), ec, true)) return;
    posix_file_system::write(f, in, n, ec);
    after();
  }
  /// @brief posix_file_system::seek.
  static std::uint64_t seek(file f, std::int64_t off, std::error_code& ec) noexcept {
    if (inject("seek", name(f), ec, false)) return 0;
    return done(posix_file_system::seek(f, off, ec));
  }
  /// @brief posix_file_system::size.
  static std::uint64_t size(file f, std::error_code& ec) noexcept {
    if (inject("stat", name(f), ec, false)) return 0;
    return done(posix_file_system::size(f, ec));
  }
  /// @brief posix_file_system::sync.
  static void sync(file f, std::error_code& ec) noexcept {
    if (inject("fsync", name(f), ec, true)) return;
    posix_file_system::sync(f, ec);
    after();
  }
  /// @brief posix_file_system::close (the descriptor is closed even when the call is made to fail, as
  /// POSIX close does, so that a test leaks nothing).
  static void close(file f, std::error_code& ec) noexcept {
    const bool failed = inject("close", name(f), ec, false);
    fault_injection().open_files.erase(f);
    if (failed) {
      std::error_code ignored;
      posix_file_system::close(f, ignored);
      return;
    }
    posix_file_system::close(f, ec);
    after();
  }
  /// @brief posix_file_system::rename.
  static void rename(const std::filesystem::path& from, const std::filesystem::path& to,
                     std::error_code& ec) noexcept {
    if (inject("rename", from.string(), ec, true)) return;
    posix_file_system::rename(from, to, ec);
    after();
  }
  /// @brief posix_file_system::sync_directory.
  static void sync_directory(const std::filesystem::path& dir, std::error_code& ec) noexcept {
    if (inject("fsync-dir", dir.string(), ec, true)) return;
    posix_file_system::sync_directory(dir, ec);
    after();
  }
  /// @brief posix_file_system::remove.
  static void remove(const std::filesystem::path& p, std::error_code& ec) noexcept {
    if (inject("remove", p.string(), ec, false)) return;
    posix_file_system::remove(p, ec);
    after();
  }
  /// @brief posix_file_system::create_directories.
  static void create_directories(const std::filesystem::path& p, std::error_code& ec) noexcept {
    if (inject("mkdir", p.string(), ec, true)) return;
    posix_file_system::create_directories(p, ec);
    after();
  }
  /// @brief posix_file_system::list.
  static std::vector<std::string> list(const std::filesystem::path& dir, std::error_code& ec) {
    if (inject("list", dir.string(), ec, false)) return {};
    return done(posix_file_system::list(dir, ec));
  }
  /// @brief posix_file_system::available, capped by the plan's `available`.
  static std::uint64_t available(const std::filesystem::path& p, std::error_code& ec) noexcept {
    if (inject("statvfs", p.string(), ec, false)) return 0;
    const std::uint64_t real = posix_file_system::available(p, ec);
    after();
    return real < fault_injection().available ? real : fault_injection().available;
  }

 private:
  // Counts the call; true (with ec set) when it must not happen.
  static bool inject(const char* call, const std::string& p, std::error_code& ec, bool needs_space) noexcept {
    fault_plan& plan = fault_injection();
    ++plan.calls;
    try {
      plan.trail.push_back(std::string(call) + " " + p);
    } catch (...) {  // the trail is for messages only
    }
    if (plan.crashed) {
      ec.assign(EIO, std::generic_category());
      return true;
    }
    const bool at = plan.fail_at > 0 && plan.calls == plan.fail_at;
    const bool after_full = plan.persistent && plan.fail_at > 0 && plan.calls > plan.fail_at && needs_space;
    if (plan.what == fault_plan::kind::error && (at || after_full)) {
      ec.assign(plan.error, std::generic_category());
      return true;
    }
    return false;
  }
  static std::string name(file f) noexcept {
    try {
      const auto& files = fault_injection().open_files;
      const auto it = files.find(f);
      return it == files.end() ? std::string("fd ") + std::to_string(f) : it->second;
    } catch (...) {
      return {};
    }
  }
  // Marks the crash once the chosen call has been carried out.
  static void after() noexcept {
    fault_plan& plan = fault_injection();
    if (plan.what == fault_plan::kind::crash && plan.fail_at > 0 && plan.calls == plan.fail_at)
      plan.crashed = true;
  }
  template <class T>
  static T done(T v) noexcept(std::is_nothrow_move_constructible_v<T>) {
    after();
    return v;
  }
};

static_assert(FileSystem<faulty_file_system>, "faulty_file_system must model FileSystem");

}  // namespace lans
