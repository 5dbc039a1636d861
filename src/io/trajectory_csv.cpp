// Trajectory CSV. Written at max_digits10 so that a planned trajectory read back is the same
// doubles and `uavplan eval` judges exactly what the planner produced. Read tolerantly of what
// editors and spreadsheets add (spaces, CRLF, a UTF-8 byte-order mark, blank lines) but strictly
// of content: a wrong header, column count or number is an error naming the line.
#include "uavplan/io/trajectory_csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <vector>

#include "uavplan/core/error.hpp"
#include "uavplan/core/input_file.hpp"
#include "uavplan/io/atomic_file.hpp"

namespace uavplan {
namespace {

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n\f\v");
  if (first == s.npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n\f\v");
  return s.substr(first, last - first + 1);
}

std::vector<std::string_view> split_fields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  while (true) {
    const auto comma = line.find(',', begin);
    fields.push_back(trim(line.substr(begin, comma == line.npos ? line.npos : comma - begin)));
    if (comma == line.npos) break;
    begin = comma + 1;
  }
  return fields;
}

bool parse_number(std::string_view text, double& out) {
  // from_chars rejects a leading '+', which hand-written files do contain.
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(out);
}

}  // namespace

void write_trajectory_csv(const std::string& path, const Trajectory& nodes) {
  check_output_file(path, "output file");
  std::ostringstream out;
  out.precision(std::numeric_limits<double>::max_digits10);
  out << "x,y,z\n";
  for (const Vec3& p : nodes) out << p.x << ',' << p.y << ',' << p.z << '\n';
  write_file_atomic(path, out.str());
}

Trajectory read_trajectory_csv(const std::string& path) {
  // stat first: a FIFO would block the open, a device (/dev/zero) would never end.
  require_regular_file(path, "trajectory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(printable(path), "", "cannot open file (missing or unreadable)");
  return read_trajectory_csv(in, printable(path));
}

Trajectory read_trajectory_csv(std::istream& in, const std::string& path) {
  Trajectory nodes;
  bool have_header = false;
  std::string raw;
  for (long line_no = 1;; ++line_no) {
    const LineRead got = read_line_capped(in, raw);
    if (got == LineRead::end) break;
    if (got == LineRead::too_long) {
      throw InputError(
          path, "line " + std::to_string(line_no),
          "longer than " + std::to_string(kMaxLineBytes) + " bytes; not a trajectory CSV");
    }
    std::string_view line = raw;
    if (line_no == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (trim(line).empty()) continue;
    // Echoed escaped and cut: the line may be binary or megabytes long.
    const std::string where = "line " + std::to_string(line_no) + ": " + printable(line);
    const auto fields = split_fields(line);
    if (!have_header) {
      if (fields.size() != 3 || fields[0] != "x" || fields[1] != "y" || fields[2] != "z") {
        throw InputError(path, where, "expected the header \"x,y,z\"");
      }
      have_header = true;
      continue;
    }
    if (fields.size() != 3) {
      throw InputError(path, where,
                       "expected 3 columns (x,y,z), got " + std::to_string(fields.size()));
    }
    double v[3];
    for (int c = 0; c < 3; ++c) {
      if (!parse_number(fields[c], v[c])) {
        throw InputError(path, where,
                         std::string("column ") + "xyz"[c] + ": \"" + printable(fields[c], 40) +
                             "\" is not a finite number");
      }
    }
    nodes.push_back({v[0], v[1], v[2]});
  }
  if (in.bad()) throw InputError(path, "", "error while reading file");
  if (!have_header) throw InputError(path, "", "empty file; expected the header \"x,y,z\"");
  if (nodes.empty()) throw InputError(path, "", "no nodes after the header");
  return nodes;
}

}  // namespace uavplan
