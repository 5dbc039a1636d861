// The CSV line grammar shared by the trajectory reader (trajectory_csv.cpp) and the mission
// reader (geo/mission_import.cpp): fields split at commas and trimmed, numbers parsed with
// from_chars (locale-independent, whole field, finite), so that both read a file the same way.
#pragma once

#include <charconv>
#include <cmath>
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

inline bool parse_number(std::string_view text, double& out) {
  // from_chars rejects a leading '+', which hand-written files do contain.
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(out);
}

}  // namespace uavplan::detail
