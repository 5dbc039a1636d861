// Trajectory CSV. Written at max_digits10 so that a planned trajectory read back is the same
// doubles and `uavplan eval` judges exactly what the planner produced. Read tolerantly of what
// editors and spreadsheets add (spaces, CRLF, a UTF-8 byte-order mark, blank lines) but strictly
// of content: a wrong header, column count or number is an error naming the line.
#include "uavplan/io/trajectory_csv.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "io/detail/csv_fields.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/input_file.hpp"
#include "uavplan/io/atomic_file.hpp"

namespace uavplan {
using detail::parse_number;
using detail::split_fields;
using detail::trim;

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
      if (const std::string why = parse_number(fields[c], v[c]); !why.empty()) {
        throw InputError(
            path, where,
            std::string("column ") + "xyz"[c] + ": \"" + printable(fields[c], 40) + "\" " + why);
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
