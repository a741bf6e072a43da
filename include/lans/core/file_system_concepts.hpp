/// @file file_system_concepts.hpp
/// @brief The `FileSystem` concept: the few system calls under every durable write and checkpoint read.
#pragma once

#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

namespace lans {

/// @brief How `FileSystem::open` opens a file.
enum class open_mode {
  read,      ///< an existing file, for reading
  truncate,  ///< for writing, created or emptied
  append,    ///< for writing at its end, created if missing
};

/// @brief A set of static file operations that report failure through a `std::error_code` and never
/// throw: what `write_file_atomically`, `read_file` and the checkpoint directory call, and nothing else.
///
/// Satisfied by `posix_file_system` (the system's calls) and `faulty_file_system` (the same, with a
/// chosen call made to fail or the process to stop right after it, for tests).
// clang-format off
template <class F>
concept FileSystem = requires(typename F::file f, const std::filesystem::path& p, void* out, const void* in,
                              std::size_t n, std::int64_t off, open_mode m, std::error_code& ec) {
  typename F::file;
  { F::invalid } -> std::convertible_to<typename F::file>;
  { F::open(p, m, ec) } noexcept -> std::same_as<typename F::file>;
  { F::read(f, out, n, ec) } noexcept -> std::same_as<std::size_t>;
  { F::write(f, in, n, ec) } noexcept -> std::same_as<void>;
  { F::seek(f, off, ec) } noexcept -> std::same_as<std::uint64_t>;
  { F::size(f, ec) } noexcept -> std::same_as<std::uint64_t>;
  { F::sync(f, ec) } noexcept -> std::same_as<void>;
  { F::close(f, ec) } noexcept -> std::same_as<void>;
  { F::rename(p, p, ec) } noexcept -> std::same_as<void>;
  { F::sync_directory(p, ec) } noexcept -> std::same_as<void>;
  { F::remove(p, ec) } noexcept -> std::same_as<void>;
  { F::create_directories(p, ec) } noexcept -> std::same_as<void>;
  { F::list(p, ec) } -> std::same_as<std::vector<std::string>>;
  { F::available(p, ec) } noexcept -> std::same_as<std::uint64_t>;
};
// clang-format on

}  // namespace lans
