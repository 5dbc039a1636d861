// Trajectory CSV. Written at max_digits10 so that a planned trajectory read back is the same
// doubles and `uavplan eval` judges exactly what the planner produced. Read tolerantly of what
// editors and spreadsheets add (spaces, CRLF, a UTF-8 byte-order mark, blank lines) but strictly
// of content: a wrong header, column count or number is an error naming the line.
#include "uavplan/io/trajectory_csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "uavplan/core/error.hpp"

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

// Why a field is not a number, or "" when it is one. A literal that underflows a double (1e-400)
// is its nearest double (0 or a subnormal), as the JSON reader takes it; one that overflows
// (1e999) is refused as out of range, not called "not finite".
std::string parse_number(std::string_view text, double& out) {
  // from_chars rejects a leading '+', which hand-written files do contain.
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return "is empty; expected a number";
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  if (ptr != text.data() + text.size()) return "is not a number";
  if (ec == std::errc::result_out_of_range) {
    // from_chars leaves out unset; strtod gives the rounded value (0 or +-HUGE_VAL).
    const std::string copy(text);
    out = std::strtod(copy.c_str(), nullptr);
    if (std::isfinite(out)) return "";
    return "is out of range: its magnitude exceeds the largest double (1.8e308)";
  }
  if (ec != std::errc()) return "is not a number";
  return std::isfinite(out) ? "" : "is not a finite number";
}

}  // namespace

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
