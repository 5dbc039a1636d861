// The memory limit and its messages; see core/budget.hpp for why every input-sized allocation
// goes through check_memory.
#include "uavplan/core/budget.hpp"

#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>

namespace uavplan {

std::uint64_t default_memory_limit_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return std::uint64_t{4} << 30;
  return static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) / 2;
}

std::string format_bytes(double bytes) {
  if (!std::isfinite(bytes)) return "inf B";
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024.0 && u < 6) {
    bytes /= 1024.0;
    ++u;
  }
  if (u == 6 && bytes >= 1024.0) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g EiB", bytes);
    return buf;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", bytes, units[u]);
  return buf;
}

void check_memory(const MemoryEstimate& estimate, std::uint64_t limit_bytes,
                  const std::string& what, const std::string& keys) {
  const std::uint64_t limit = resolve_memory_limit(limit_bytes);
  if (estimate.bytes <= static_cast<double>(limit)) return;
  // A non-finite estimate: some size (rows, levels, a population) overflowed a double.
  const std::string need = std::isfinite(estimate.bytes)
                               ? "needs about " + format_bytes(estimate.bytes)
                               : "needs more than can be counted (its sizes overflow a double)";
  throw MemoryLimitError(what, need,
                         "over the memory limit of " + format_bytes(static_cast<double>(limit)) +
                             " (--max-memory; default half of the physical memory); lower " + keys +
                             ", or raise --max-memory");
}

std::uint64_t parse_memory_size(const std::string& text, const std::string& field) {
  const char* rule =
      "expected a positive size in bytes, or with a suffix K, M, G or T (KiB, "
      "MiB, GiB, TiB), e.g. 4G";
  std::size_t i = 0;
  while (i < text.size() && (std::isdigit(static_cast<unsigned char>(text[i])) || text[i] == '.')) {
    ++i;
  }
  if (i == 0) throw InputError(field, text, rule);
  double value = 0.0;
  try {
    value = std::stod(text.substr(0, i));
  } catch (const std::exception&) {
    throw InputError(field, text, rule);
  }
  std::string suffix = text.substr(i);
  for (char& c : suffix) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  double scale = 1.0;
  if (suffix.empty() || suffix == "B") {
    scale = 1.0;
  } else if (suffix == "K" || suffix == "KB" || suffix == "KIB") {
    scale = 1024.0;
  } else if (suffix == "M" || suffix == "MB" || suffix == "MIB") {
    scale = 1024.0 * 1024.0;
  } else if (suffix == "G" || suffix == "GB" || suffix == "GIB") {
    scale = 1024.0 * 1024.0 * 1024.0;
  } else if (suffix == "T" || suffix == "TB" || suffix == "TIB") {
    scale = 1024.0 * 1024.0 * 1024.0 * 1024.0;
  } else {
    throw InputError(field, text, rule);
  }
  const double bytes = std::floor(value * scale);
  // 2^63 keeps the conversion exact and far above any machine's memory.
  if (!(bytes >= 1.0) || !(bytes <= 9.2e18)) throw InputError(field, text, rule);
  return static_cast<std::uint64_t>(bytes);
}

}  // namespace uavplan
