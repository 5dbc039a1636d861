// Checks and bounded reads of input files (see include/uavplan/core/input_file.hpp).
#include "uavplan/core/input_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "uavplan/core/error.hpp"

namespace uavplan {

namespace {

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

void require_regular_file(const std::string& path, const std::string& field) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    throw InputError(field, printable(path),
                     err == ENOENT ? "file does not exist"
                                   : std::string("cannot access file: ") + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    throw InputError(field, printable(path),
                     std::string("is ") + kind_of(st.st_mode) + ", expected a regular file");
  }
}

std::size_t regular_file_size(const std::string& path, const std::string& field) {
  require_regular_file(path, field);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(field, printable(path), "cannot access file");
  }
  return static_cast<std::size_t>(st.st_size);
}

std::string read_file_capped(const std::string& path, const std::string& field,
                             std::size_t max_bytes) {
  const std::size_t size = regular_file_size(path, field);
  if (size > max_bytes) {
    throw InputError(field, printable(path),
                     "file is " + std::to_string(size) + " bytes, more than the " +
                         std::to_string(max_bytes) + " bytes accepted");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(field, printable(path), "cannot open file (missing or unreadable)");
  std::string text;
  text.reserve(size);
  // The file may have grown since stat: read at most max_bytes + 1 to notice it.
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) {
      throw InputError(field, printable(path),
                       "file grew past the " + std::to_string(max_bytes) + " bytes accepted");
    }
  }
  if (in.bad()) throw InputError(field, printable(path), "error while reading file");
  return text;
}

LineRead read_line_capped(std::istream& in, std::string& line, std::size_t max_bytes) {
  line.clear();
  std::streambuf* sb = in.rdbuf();
  if (sb == nullptr) return LineRead::end;
  bool any = false;
  while (true) {
    const int c = sb->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return any ? LineRead::ok : LineRead::end;
    }
    any = true;
    if (c == '\n') return LineRead::ok;
    if (line.size() >= max_bytes) return LineRead::too_long;
    line.push_back(static_cast<char>(c));
  }
}

}  // namespace uavplan
