// Input files checked before they are opened: a reader that expects a regular file must never
// block on a FIFO, read a device forever (/dev/zero) or descend into a directory, and no line
// or file may grow without bound in memory. Every reader (scenario, result, trajectory CSV,
// rasters) goes through these, so the rules are one set.
#pragma once

#include <cstddef>
#include <istream>
#include <string>

namespace uavplan {

// Longest line a text reader accepts (CSV rows are tens of bytes; 64 KiB is generous).
constexpr std::size_t kMaxLineBytes = 64 * 1024;
// Largest JSON file (scenario, result) read into memory.
constexpr std::size_t kMaxJsonFileBytes = 256u * 1024 * 1024;

// InputError(field, printable path, rule) unless path names an existing regular file (a
// symbolic link to one is fine). Checked with stat, so a FIFO is refused without being opened
// (opening one blocks until a writer appears).
void require_regular_file(const std::string& path, const std::string& field);

// Size of a regular file in bytes (after require_regular_file).
std::size_t regular_file_size(const std::string& path, const std::string& field);

// Reads a whole regular file; InputError when it is larger than max_bytes.
std::string read_file_capped(const std::string& path, const std::string& field,
                             std::size_t max_bytes = kMaxJsonFileBytes);

enum class LineRead { ok, end, too_long };
// std::getline with a cap: reads up to '\n' (dropped) into line. too_long when the line has
// more than max_bytes bytes; the stream is then left mid-line (the caller reports and stops).
LineRead read_line_capped(std::istream& in, std::string& line,
                          std::size_t max_bytes = kMaxLineBytes);

}  // namespace uavplan
