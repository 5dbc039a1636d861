// The CSV line grammar shared by the trajectory reader (trajectory_csv.cpp) and the mission
// reader (io/mission_import.cpp): fields split at commas and trimmed, numbers parsed with
// from_chars (locale-independent, whole field, finite), so that both read a file the same way.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

namespace uavplan::detail {

inline std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r\n\f\v");
  if (first == s.npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n\f\v");
  return s.substr(first, last - first + 1);
}

inline std::vector<std::string_view> split_fields(std::string_view line) {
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
inline std::string parse_number(std::string_view text, double& out) {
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

}  // namespace uavplan::detail
