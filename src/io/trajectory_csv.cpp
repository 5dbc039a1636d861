// Trajectory CSV. Written at max_digits10 so that a planned trajectory read back is the same
// doubles and `uavplan eval` judges exactly what the planner produced. Read tolerantly of what
// editors and spreadsheets add (spaces, CRLF, a UTF-8 byte-order mark, blank lines) but strictly
// of content: a wrong header, column count or number is an error naming the line.
#include "uavplan/io/trajectory_csv.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "io/detail/csv_fields.hpp"
#include "uavplan/core/error.hpp"

namespace uavplan {
using detail::parse_number;
using detail::split_fields;
using detail::trim;

void write_trajectory_csv(const std::string& path, const Trajectory& nodes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path, "", "cannot open file for writing");
  out.precision(std::numeric_limits<double>::max_digits10);
  out << "x,y,z\n";
  for (const Vec3& p : nodes) out << p.x << ',' << p.y << ',' << p.z << '\n';
  out.close();
  if (!out) throw InputError(path, "", "error while writing file");
}

Trajectory read_trajectory_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot open file (missing or unreadable)");
  Trajectory nodes;
  bool have_header = false;
  std::string raw;
  for (long line_no = 1; std::getline(in, raw); ++line_no) {
    std::string_view line = raw;
    if (line_no == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (trim(line).empty()) continue;
    const std::string where = "line " + std::to_string(line_no) + ": " + std::string(line);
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
            std::string("column ") + "xyz"[c] + ": \"" + std::string(fields[c]) + "\" " + why);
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
