// Atomic replacement of output files (see include/uavplan/io/atomic_file.hpp).
//
// Test hook: UAVPLAN_FAULT_WRITE_LIMIT_BYTES=N makes every atomic write fail with ENOSPC once
// N bytes of a file have been written, as a full file system does. The tests use it to show
// that a failed write leaves the previous file intact; it needs neither root nor a small mount.
#include "uavplan/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>

#include "uavplan/core/error.hpp"

namespace uavplan {

namespace fs = std::filesystem;

namespace {

std::size_t fault_write_limit() {
  const char* v = std::getenv("UAVPLAN_FAULT_WRITE_LIMIT_BYTES");
  if (v == nullptr || *v == '\0') return std::numeric_limits<std::size_t>::max();
  char* end = nullptr;
  const unsigned long long n = std::strtoull(v, &end, 10);
  return end != nullptr && *end == '\0' ? static_cast<std::size_t>(n)
                                        : std::numeric_limits<std::size_t>::max();
}

[[noreturn]] void io_fail(const std::string& path, const std::string& what, int err) {
  throw IoError(printable(path, 200) + ": " + what + ": " + std::strerror(err) +
                " (the previous file, if any, is unchanged)");
}

// A name in the target's directory that no other writer uses: the target's name behind a dot
// (hidden), the process id and a counter, and the target's extension last.
std::string temp_name_for(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  const fs::path p(path);
  const std::string ext = p.extension().string();
  const std::string stem = p.filename().string();
  const std::string name = "." + stem + ".tmp-" + std::to_string(::getpid()) + "-" +
                           std::to_string(counter.fetch_add(1)) + ext;
  return (p.parent_path() / name).string();
}

void fsync_path(const std::string& path, const std::string& target) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) io_fail(target, "cannot reopen the temporary file", errno);
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    io_fail(target, "fsync failed", err);
  }
  ::close(fd);
}

// Makes the rename itself durable; a failure here loses nothing already in place.
void fsync_parent(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  const int fd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

void rename_into_place(const std::string& temp, const std::string& path) {
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    io_fail(path, "cannot rename the temporary file into place", err);
  }
  fsync_parent(path);
}

}  // namespace

void write_file_atomic(const std::string& path, std::string_view content) {
  const std::string temp = temp_name_for(path);
  // 0666 minus the umask, as an ordinary file created by the user would get.
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) io_fail(path, "cannot create a temporary file beside it", errno);
  const std::size_t limit = fault_write_limit();
  std::size_t done = 0;
  auto fail = [&](const char* what, int err) {
    ::close(fd);
    ::unlink(temp.c_str());
    io_fail(path, what, err);
  };
  while (done < content.size()) {
    if (done >= limit) fail("write failed", ENOSPC);
    const std::size_t chunk = std::min({content.size() - done, limit - done, std::size_t{1} << 20});
    const ssize_t n = ::write(fd, content.data() + done, chunk);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed", errno);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("fsync failed", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    io_fail(path, "close failed", err);
  }
  rename_into_place(temp, path);
}

void write_file_atomic_via(const std::string& path,
                           const std::function<void(const std::string& temp_path)>& write) {
  const std::string temp = temp_name_for(path);
  try {
    write(temp);
    std::error_code ec;
    if (!fs::is_regular_file(temp, ec)) {
      throw IoError(printable(path, 200) + ": the writer produced no file");
    }
    const auto size = fs::file_size(temp, ec);
    if (!ec && size > fault_write_limit()) {
      throw IoError(printable(path, 200) + ": write failed: " + std::strerror(ENOSPC) +
                    " (the previous file, if any, is unchanged)");
    }
    fsync_path(temp, path);
  } catch (...) {
    ::unlink(temp.c_str());
    throw;
  }
  rename_into_place(temp, path);
}

void check_output_file(const std::string& path, const std::string& field) {
  if (path.empty()) throw InputError(field, "", "must name a file");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) {
      throw InputError(field, printable(path), "is a directory, expected a file name");
    }
    if (!S_ISREG(st.st_mode)) {
      throw InputError(field, printable(path), "is a special file, expected a regular file");
    }
  }
  const fs::path parent = fs::path(path).parent_path();
  const std::string dir = parent.empty() ? "." : parent.string();
  struct stat dst {};
  if (::stat(dir.c_str(), &dst) != 0 || !S_ISDIR(dst.st_mode)) {
    throw InputError(field, printable(path), "directory " + printable(dir) + " does not exist");
  }
  // The file is replaced by a rename, so it is the directory that must be writable.
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw InputError(field, printable(path),
                     "directory " + printable(dir) + " is not writable: " + std::strerror(errno));
  }
}

void check_output_dir(const std::string& dir, const std::string& field) {
  if (dir.empty()) throw InputError(field, "", "must name a directory");
  std::error_code ec;
  fs::create_directories(dir, ec);
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    throw InputError(field, printable(dir),
                     "cannot create the directory" + (ec ? ": " + ec.message() : std::string()));
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw InputError(field, printable(dir),
                     std::string("directory is not writable: ") + std::strerror(errno));
  }
}

}  // namespace uavplan
