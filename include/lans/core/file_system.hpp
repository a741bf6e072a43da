/// @file file_system.hpp
/// @brief Storage failures that say what failed, the system's file calls behind one seam, and the
/// durable file operations of every checkpoint and run directory: atomic replacement, reading, appending.
///
/// Every call goes through a `FileSystem` type given as a template parameter (default
/// `posix_file_system`), so a test can substitute `faulty_file_system` (testing/fault_injection.hpp) and make
/// any one call fail or stop the process after it, while production code calls the system directly: no
/// virtual call, no branch.
#pragma once

#include <algorithm>
#include <cerrno>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <istream>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "lans/core/file_system_concepts.hpp"

namespace lans {

/// @brief The file operations a `storage_error` can name.
enum class storage_op {
  open,                ///< opening a file
  read,                ///< reading from it
  write,               ///< writing to it
  seek,                ///< moving its offset
  stat,                ///< asking its size
  fsync,               ///< flushing it to the device
  close,               ///< closing it (where delayed write errors surface)
  rename,              ///< replacing a file by its temporary
  fsync_directory,     ///< making a rename durable
  remove,              ///< deleting a file
  create_directories,  ///< creating a directory
  list_directory,      ///< listing a directory
  free_space,          ///< asking a file system's free space
};

/// @brief The name of an operation as messages print it, e.g. "write", "fsync of the directory".
[[nodiscard]] constexpr std::string_view op_name(storage_op op) noexcept {
  switch (op) {
    case storage_op::open:
      return "open";
    case storage_op::read:
      return "read";
    case storage_op::write:
      return "write";
    case storage_op::seek:
      return "seek";
    case storage_op::stat:
      return "stat";
    case storage_op::fsync:
      return "fsync";
    case storage_op::close:
      return "close";
    case storage_op::rename:
      return "rename";
    case storage_op::fsync_directory:
      return "fsync of the directory";
    case storage_op::remove:
      return "removal";
    case storage_op::create_directories:
      return "creation of the directory";
    case storage_op::list_directory:
      return "listing of the directory";
    case storage_op::free_space:
      return "free-space query";
  }
  return "operation";
}

/// @brief A file operation the system refused (full disk, I/O error, read-only or over quota, ...): the
/// data on the device is not at fault, the device is. what() reads
/// "<operation> of <path> failed: <the system's reason>[; <context>]".
class storage_error : public std::runtime_error {
 public:
  /// @brief The failure of `op` on `path` (and `to`, for a rename) with the system's `code`.
  storage_error(storage_op op, std::filesystem::path path, std::error_code code, std::string context = {},
                std::filesystem::path to = {})
      : std::runtime_error(message(op, path, to, code, context)),
        op_(op),
        path_(std::move(path)),
        to_(std::move(to)),
        code_(code),
        context_(std::move(context)) {}
  /// @brief The same failure with `more` appended to its context (what it means for the caller's data).
  [[nodiscard]] storage_error with_context(std::string_view more) const {
    std::string c = context_;
    if (!c.empty() && !more.empty()) c += "; ";
    c += more;
    return storage_error(op_, path_, code_, std::move(c), to_);
  }
  [[nodiscard]] storage_op op() const noexcept { return op_; }                        ///< what failed
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }  ///< on which file
  [[nodiscard]] std::error_code code() const noexcept { return code_; }               ///< the reason

 private:
  static std::string message(storage_op op, const std::filesystem::path& p, const std::filesystem::path& to,
                             std::error_code code, const std::string& context) {
    std::string m(op_name(op));
    m += " of " + p.string();
    if (!to.empty()) m += " to " + to.string();
    m += " failed: " + code.message();
    if (!context.empty()) m += "; " + context;
    return m;
  }
  storage_op op_;
  std::filesystem::path path_, to_;
  std::error_code code_;
  std::string context_;
};

/// @brief The system's own file calls (POSIX), each retried on EINTR; errors go to the `error_code`.
struct posix_file_system {
  using file = int;                    ///< a file descriptor
  static constexpr file invalid = -1;  ///< no file

  /// @brief Opens `p` as `m` says; `invalid` and `ec` set on failure.
  static file open(const std::filesystem::path& p, open_mode m, std::error_code& ec) noexcept {
    const int flags = m == open_mode::read       ? O_RDONLY
                      : m == open_mode::truncate ? O_WRONLY | O_CREAT | O_TRUNC
                                                 : O_WRONLY | O_CREAT | O_APPEND;
    int fd;
    do fd = ::open(p.c_str(), flags | O_CLOEXEC, 0644);
    while (fd < 0 && errno == EINTR);
    set(ec, fd < 0);
    return fd < 0 ? invalid : fd;
  }
  /// @brief Reads up to `n` bytes; returns how many (0 at the end of the file).
  static std::size_t read(file f, void* out, std::size_t n, std::error_code& ec) noexcept {
    ssize_t r;
    do r = ::read(f, out, n);
    while (r < 0 && errno == EINTR);
    set(ec, r < 0);
    return r < 0 ? 0 : static_cast<std::size_t>(r);
  }
  /// @brief Writes all `n` bytes (a short write is continued; no progress is ENOSPC).
  static void write(file f, const void* in, std::size_t n, std::error_code& ec) noexcept {
    const char* p = static_cast<const char*>(in);
    while (n > 0) {
      const ssize_t w = ::write(f, p, n);
      if (w < 0 && errno == EINTR) continue;
      if (w <= 0) {
        ec.assign(w < 0 ? errno : ENOSPC, std::generic_category());
        return;
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
    ec.clear();
  }
  /// @brief Moves the offset to `off` bytes from the start; returns it.
  static std::uint64_t seek(file f, std::int64_t off, std::error_code& ec) noexcept {
    const off_t r = ::lseek(f, static_cast<off_t>(off), SEEK_SET);
    set(ec, r < 0);
    return r < 0 ? 0 : static_cast<std::uint64_t>(r);
  }
  /// @brief The file's size in bytes.
  static std::uint64_t size(file f, std::error_code& ec) noexcept {
    struct stat st {};
    const int r = ::fstat(f, &st);
    set(ec, r != 0);
    return r != 0 ? 0 : static_cast<std::uint64_t>(st.st_size);
  }
  /// @brief Flushes the file's data and metadata to the device.
  static void sync(file f, std::error_code& ec) noexcept { set(ec, ::fsync(f) != 0); }
  /// @brief Closes the file (once, whatever the result: POSIX leaves the descriptor closed).
  static void close(file f, std::error_code& ec) noexcept { set(ec, ::close(f) != 0 && errno != EINTR); }
  /// @brief Renames `from` over `to`, atomically.
  static void rename(const std::filesystem::path& from, const std::filesystem::path& to,
                     std::error_code& ec) noexcept {
    set(ec, ::rename(from.c_str(), to.c_str()) != 0);
  }
  /// @brief Flushes the directory `dir` to the device, so that renames and creations in it are durable.
  static void sync_directory(const std::filesystem::path& dir, std::error_code& ec) noexcept {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return set(ec, true);
    const int r = ::fsync(fd);
    const int e = errno;
    ::close(fd);
    if (r != 0) errno = e;
    set(ec, r != 0);
  }
  /// @brief Deletes the file `p`.
  static void remove(const std::filesystem::path& p, std::error_code& ec) noexcept {
    set(ec, ::unlink(p.c_str()) != 0);
  }
  /// @brief Creates `p` and its missing parents.
  static void create_directories(const std::filesystem::path& p, std::error_code& ec) noexcept {
    std::filesystem::create_directories(p, ec);
  }
  /// @brief The names in directory `dir` (no "." or "..").
  static std::vector<std::string> list(const std::filesystem::path& dir, std::error_code& ec) {
    std::vector<std::string> out;
    DIR* d = ::opendir(dir.c_str());
    if (d == nullptr) {
      set(ec, true);
      return out;
    }
    errno = 0;
    while (const dirent* e = ::readdir(d)) {
      const std::string_view n = e->d_name;
      if (n != "." && n != "..") out.emplace_back(n);
    }
    const int err = errno;
    ::closedir(d);
    ec.assign(err, std::generic_category());
    return out;
  }
  /// @brief Bytes an unprivileged writer may still use on the file system holding `p`.
  static std::uint64_t available(const std::filesystem::path& p, std::error_code& ec) noexcept {
    struct statvfs s {};
    const int r = ::statvfs(p.c_str(), &s);
    set(ec, r != 0);
    return r != 0 ? 0 : static_cast<std::uint64_t>(s.f_bavail) * static_cast<std::uint64_t>(s.f_frsize);
  }

 private:
  static void set(std::error_code& ec, bool failed) noexcept {
    if (failed)
      ec.assign(errno, std::generic_category());
    else
      ec.clear();
  }
};

static_assert(FileSystem<posix_file_system>, "posix_file_system must model FileSystem");

namespace detail {

// Throws the storage_error of `op` on `p` if `ec` holds an error.
inline void check(const std::error_code& ec, storage_op op, const std::filesystem::path& p) {
  if (ec) throw storage_error(op, p, ec);
}

// An output stream buffer over one file of FS: large writes go straight to the file, small ones
// through a buffer. A failure throws storage_error (a stream with exceptions(badbit) passes it on) and
// is kept, so that finish() reports it even to a writer whose stream swallowed it.
template <FileSystem FS>
class file_writer : public std::streambuf {
 public:
  file_writer(std::filesystem::path path, open_mode m, std::size_t buffer_bytes = std::size_t{1} << 20)
      : path_(std::move(path)), buffer_(buffer_bytes) {
    std::error_code ec;
    f_ = FS::open(path_, m, ec);
    check(ec, storage_op::open, path_);
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  file_writer(const file_writer&) = delete;
  file_writer& operator=(const file_writer&) = delete;
  ~file_writer() override {
    if (f_ != FS::invalid) {
      std::error_code ignored;  // only on the way out of a failure, which is already being reported
      FS::close(f_, ignored);
    }
  }
  /// Writes out the buffer, fsyncs if asked, and closes; throws the first failure. Returns the bytes
  /// written.
  std::uint64_t finish(bool durable) {
    if (failed_) throw *failed_;
    drain();
    std::error_code ec;
    if (durable) {
      FS::sync(f_, ec);
      check(ec, storage_op::fsync, path_);
    }
    const auto f = std::exchange(f_, FS::invalid);
    FS::close(f, ec);
    check(ec, storage_op::close, path_);
    return written_;
  }

 protected:
  int_type overflow(int_type c) override {
    drain();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n >= static_cast<std::streamsize>(buffer_.size() / 2)) {
      drain();
      put(s, static_cast<std::size_t>(n));
      return n;
    }
    return std::streambuf::xsputn(s, n);
  }
  int sync() override {
    drain();
    return 0;
  }

 private:
  void drain() {
    const auto n = static_cast<std::size_t>(pptr() - pbase());
    if (n > 0) put(pbase(), n);
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  void put(const char* s, std::size_t n) {
    if (failed_) throw *failed_;
    std::error_code ec;
    FS::write(f_, s, n, ec);
    if (ec) {
      failed_ = std::make_unique<storage_error>(storage_op::write, path_, ec);
      throw *failed_;
    }
    written_ += n;
  }
  std::filesystem::path path_;
  std::vector<char> buffer_;
  std::uint64_t written_ = 0;
  typename FS::file f_ = FS::invalid;
  std::unique_ptr<storage_error> failed_;
};

// An input stream buffer over one file of FS, seekable (tellg, seekg). A failed read throws
// storage_error, which a stream with exceptions(badbit) passes on; the end of the file is not a failure.
template <FileSystem FS>
class file_reader : public std::streambuf {
 public:
  explicit file_reader(std::filesystem::path path, std::size_t buffer_bytes = std::size_t{1} << 16)
      : path_(std::move(path)), buffer_(buffer_bytes) {
    std::error_code ec;
    f_ = FS::open(path_, open_mode::read, ec);
    check(ec, storage_op::open, path_);
    setg(buffer_.data(), buffer_.data(), buffer_.data());
  }
  file_reader(const file_reader&) = delete;
  file_reader& operator=(const file_reader&) = delete;
  ~file_reader() override {
    std::error_code ignored;  // nothing was written: a failed close loses nothing
    if (f_ != FS::invalid) FS::close(f_, ignored);
  }
  /// The file's size in bytes.
  [[nodiscard]] std::uint64_t size() const {
    std::error_code ec;
    const std::uint64_t n = FS::size(f_, ec);
    check(ec, storage_op::stat, path_);
    return n;
  }
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    const std::size_t n = fill(buffer_.data(), buffer_.size());
    setg(buffer_.data(), buffer_.data(), buffer_.data() + n);
    return n == 0 ? traits_type::eof() : traits_type::to_int_type(*gptr());
  }
  std::streamsize xsgetn(char* s, std::streamsize n) override {
    // What the buffer holds first, then large remainders straight into the caller's memory.
    std::streamsize done = std::min<std::streamsize>(n, egptr() - gptr());
    std::memcpy(s, gptr(), static_cast<std::size_t>(done));
    gbump(static_cast<int>(done));
    if (n - done >= static_cast<std::streamsize>(buffer_.size())) {
      while (done < n) {
        const std::size_t k = fill(s + done, static_cast<std::size_t>(n - done));
        if (k == 0) break;
        done += static_cast<std::streamsize>(k);
      }
      // The buffer no longer ends where the file offset is: empty it, so that a seek back is not
      // served from it.
      setg(buffer_.data(), buffer_.data(), buffer_.data());
      return done;
    }
    return done + std::streambuf::xsgetn(s + done, n - done);
  }
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override {
    const std::int64_t here = static_cast<std::int64_t>(pos_) - (egptr() - gptr());
    std::int64_t target = off;
    if (dir == std::ios_base::cur) target = here + off;
    if (dir == std::ios_base::end) target = static_cast<std::int64_t>(size()) + off;
    if (target < 0) return pos_type(off_type(-1));
    return seekpos(pos_type(target), std::ios_base::in);
  }
  pos_type seekpos(pos_type p, std::ios_base::openmode) override {
    const auto target = static_cast<std::int64_t>(off_type(p));
    const auto buffer_start = static_cast<std::int64_t>(pos_) - (egptr() - eback());
    if (target >= buffer_start && target <= static_cast<std::int64_t>(pos_)) {
      setg(eback(), eback() + (target - buffer_start), egptr());  // inside what was read: no call
      return p;
    }
    std::error_code ec;
    pos_ = FS::seek(f_, target, ec);
    check(ec, storage_op::seek, path_);
    setg(buffer_.data(), buffer_.data(), buffer_.data());
    return p;
  }

 private:
  std::size_t fill(char* out, std::size_t n) {
    std::error_code ec;
    const std::size_t k = FS::read(f_, out, n, ec);
    check(ec, storage_op::read, path_);
    pos_ += k;
    return k;
  }
  std::filesystem::path path_;
  std::vector<char> buffer_;
  typename FS::file f_ = FS::invalid;
  std::uint64_t pos_ = 0;  // the file offset: just past what the buffer holds
};

}  // namespace detail

/// @brief A file of FS opened for reading as a seekable `std::istream` whose storage failures throw
/// `storage_error` (the end of the file only sets eof, as for any stream).
template <FileSystem FS = posix_file_system>
class input_file {
 public:
  /// @brief Opens `path`; throws `storage_error` if it cannot be opened.
  explicit input_file(std::filesystem::path path) : buf_(std::move(path)), is_(&buf_) {
    is_.exceptions(std::ios::badbit);
  }
  [[nodiscard]] std::istream& stream() noexcept { return is_; }     ///< the stream
  [[nodiscard]] std::uint64_t size() const { return buf_.size(); }  ///< bytes in the file
  [[nodiscard]] const std::filesystem::path& path() const noexcept { return buf_.path(); }  ///< its path

 private:
  detail::file_reader<FS> buf_;
  std::istream is_;
};

/// @brief Reads a whole file; throws `storage_error` naming it and the reason if it cannot.
template <FileSystem FS = posix_file_system>
[[nodiscard]] std::string read_file(const std::filesystem::path& path) {
  std::error_code ec;
  const typename FS::file f = FS::open(path, open_mode::read, ec);
  detail::check(ec, storage_op::open, path);
  std::string out;
  for (;;) {
    const std::size_t at = out.size();
    out.resize(at + (std::size_t{1} << 16));
    const std::size_t k = FS::read(f, out.data() + at, std::size_t{1} << 16, ec);
    out.resize(at + k);
    if (ec || k == 0) break;
  }
  std::error_code closing;
  FS::close(f, closing);
  detail::check(ec, storage_op::read, path);
  return out;
}

/// @brief Replaces `path` durably and atomically by what `write(std::ostream&)` writes: into the
/// temporary `<path>.tmp`, flushed and fsynced, renamed over `path`, then the directory fsynced. A reader,
/// or a run resumed after a crash at any moment, sees the old file or the new one, never a mixture.
///
/// A failure throws `storage_error` (operation, file, reason). If it happens before the rename, `path` is
/// untouched and the temporary is removed (if even that fails, it stays; checkpoints ignore temporaries
/// and the next save removes them). If only the directory's fsync fails, `path` already holds the new
/// contents, which a power cut may still undo: the error's op() is `storage_op::fsync_directory`.
/// Returns the bytes written.
template <FileSystem FS = posix_file_system, class Writer>
requires std::invocable<Writer&, std::ostream&> std::uint64_t write_file_atomically(
    const std::filesystem::path& path, Writer&& write) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  std::uint64_t bytes = 0;
  const auto discard = [&] {
    std::error_code ignored;
    FS::remove(tmp, ignored);
  };
  {
    detail::file_writer<FS> buf(tmp, open_mode::truncate);
    try {
      std::ostream os(&buf);
      os.exceptions(std::ios::badbit);
      write(os);
      os.flush();
      bytes = buf.finish(true);
    } catch (...) {
      discard();
      throw;
    }
  }
  std::error_code ec;
  FS::rename(tmp, path, ec);
  if (ec) {
    discard();
    throw storage_error(storage_op::rename, tmp, ec, {}, path);
  }
  const auto dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  FS::sync_directory(dir, ec);
  if (ec)
    throw storage_error(storage_op::fsync_directory, dir, ec,
                        path.string() + " was replaced, but a power cut may still undo that");
  return bytes;
}

/// @brief `write_file_atomically` of a string.
template <FileSystem FS = posix_file_system>
std::uint64_t write_file_atomically(const std::filesystem::path& path, std::string_view bytes) {
  return write_file_atomically<FS>(
      path, [&](std::ostream& os) { os.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

/// @brief Appends `bytes` to `path` (created if missing), fsynced when `durable`; throws `storage_error`.
template <FileSystem FS = posix_file_system>
void append_file(const std::filesystem::path& path, std::string_view bytes, bool durable = false) {
  detail::file_writer<FS> buf(path, open_mode::append, std::size_t{1} << 12);
  std::ostream os(&buf);
  os.exceptions(std::ios::badbit);
  os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  buf.finish(durable);
}

/// @brief Creates the directory `dir` and its missing parents; throws `storage_error`.
template <FileSystem FS = posix_file_system>
void create_directories(const std::filesystem::path& dir) {
  std::error_code ec;
  FS::create_directories(dir, ec);
  detail::check(ec, storage_op::create_directories, dir);
}

/// @brief The names in the directory `dir`; throws `storage_error`.
template <FileSystem FS = posix_file_system>
[[nodiscard]] std::vector<std::string> list_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  auto names = FS::list(dir, ec);
  detail::check(ec, storage_op::list_directory, dir);
  return names;
}

/// @brief What a write of `needed` bytes into `dir` has to go on: the bytes free there.
struct space_check {
  std::filesystem::path dir;    ///< where the write goes
  std::uint64_t needed = 0;     ///< bytes it needs
  std::uint64_t available = 0;  ///< bytes free for it
  /// @brief True when the write fits.
  [[nodiscard]] bool enough() const noexcept { return available >= needed; }
  /// @brief "only A bytes are free in DIR, and the next save needs N" style warning text.
  [[nodiscard]] std::string warning(std::string_view what) const {
    return std::to_string(available) + " bytes are free in " + dir.string() + ", and " + std::string(what) +
           " needs " + std::to_string(needed);
  }
};

/// @brief Checks whether `needed` bytes fit in `dir`; throws `storage_error` if the system cannot say.
template <FileSystem FS = posix_file_system>
[[nodiscard]] space_check check_space(const std::filesystem::path& dir, std::uint64_t needed) {
  std::error_code ec;
  const std::uint64_t free = FS::available(dir, ec);
  detail::check(ec, storage_op::free_space, dir);
  return {dir, needed, free};
}

}  // namespace lans
