// Raster source checks (see include/uavplan/terrain/raster_source.hpp).
#include "uavplan/terrain/raster_source.hpp"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

#include "terrain/detail/gdal_backend.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/input_file.hpp"

namespace uavplan {

namespace {

constexpr const char* kField = "terrain.path";
constexpr const char* kOptIn = "; a scenario that means it sets \"terrain.allow_remote\": true";

bool is_regular(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// An ESRI ASCII grid ("ncols N", "nrows M", ... then the cells) whose header declares more
// cells than its body can hold: every cell takes at least two bytes (a digit and a separator),
// so N * M cells need at least 2 N M - 1 bytes. Refused before GDAL allocates N * M doubles.
void check_esri_ascii_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[4096];
  in.read(head, sizeof head);
  const std::string text(head, static_cast<std::size_t>(in.gcount()));
  std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return;
  const std::string start = lower(std::string_view(text).substr(first, 5));
  if (start != "ncols" && start != "nrows") return;
  std::istringstream header(lower(text.substr(first)));
  double ncols = -1, nrows = -1;
  std::string key;
  for (int i = 0; i < 8 && header >> key; ++i) {
    double v = 0;
    if (!(header >> v)) break;
    if (key == "ncols") ncols = v;
    if (key == "nrows") nrows = v;
  }
  if (!(ncols > 0) || !(nrows > 0)) return;  // GDAL gives the reason for a broken header
  const double cells = ncols * nrows;
  const double size = static_cast<double>(regular_file_size(path, kField));
  if (2.0 * cells - 1.0 > size) {
    throw InputError(kField, printable(path),
                     "ESRI ASCII header declares " + format_number(ncols) + " x " +
                         format_number(nrows) + " = " + format_number(cells) +
                         " cells, but the file has only " + format_number(size) +
                         " bytes (each cell needs at least 2); truncated or wrong header");
  }
}

// /proc, /sys and /dev hold process memory, kernel state and devices, some of them posing as
// regular files (/proc/self/mem): never terrain, whatever the link that leads there.
void refuse_system_file(const std::string& local, const std::string& path) {
  std::error_code ec;
  const std::string real = std::filesystem::weakly_canonical(local, ec).string();
  for (const char* dir : {"/proc/", "/sys/", "/dev/"}) {
    if ((ec ? local : real).starts_with(dir)) {
      throw InputError(kField, printable(path),
                       std::string("is under ") + dir +
                           ": process memory, kernel state or a "
                           "device, not a raster file");
    }
  }
}

// A zip whose directory disagrees with its contents is refused before GDAL reads it (see
// GdalBackend::zip_inconsistency: GDAL would scan it a byte at a time).
void check_zip(const std::string& archive, const std::string& path) {
  const std::string why = detail::gdal_backend().zip_inconsistency(archive);
  if (why.empty()) return;
  throw InputError(kField, printable(path),
                   "is a zip archive whose directory does not match its contents (libzip: " + why +
                       "); re-create the archive, or give the raster unzipped");
}

bool is_zip_name(const std::string& path) {
  return path.size() > 4 && (path.ends_with(".zip") || path.ends_with(".ZIP"));
}

// The archive inside a /vsizip/, /vsigzip/ or /vsitar/ path: the longest leading part that is
// a local regular file ("{...}" braces allowed, as GDAL does).
void check_archive(std::string inner, const std::string& path, bool allow_remote, bool zip) {
  if (inner.rfind("/vsi", 0) == 0) {
    check_raster_source(inner, allow_remote);
    return;
  }
  if (!inner.empty() && inner.front() == '{') {
    const auto close = inner.find('}');
    if (close == std::string::npos) {
      throw InputError(kField, printable(path), "unbalanced { in the archive path");
    }
    inner = inner.substr(1, close - 1);
  }
  std::filesystem::path p;
  for (const auto& part : std::filesystem::path(inner)) {
    p /= part;
    if (is_regular(p.string())) {
      refuse_system_file(p.string(), path);
      if (zip) check_zip(p.string(), path);
      return;
    }
  }
  throw InputError(kField, printable(path), "no local archive file found in the path");
}

}  // namespace

void check_raster_source(const std::string& path, bool allow_remote) {
  if (allow_remote) return;  // the scenario asked for GDAL's full reach
  if (path.rfind("/vsi", 0) == 0) {
    const auto slash = path.find('/', 4);
    const std::string prefix = path.substr(0, slash == std::string::npos ? path.size() : slash + 1);
    if (prefix == "/vsizip/" || prefix == "/vsigzip/" || prefix == "/vsitar/") {
      check_archive(path.substr(prefix.size()), path, allow_remote, prefix == "/vsizip/");
      return;
    }
    throw InputError(kField, printable(path),
                     "GDAL virtual file system " + printable(prefix) +
                         " is not a local file (network, memory or stdin); only local files and "
                         "/vsizip/, /vsigzip/, /vsitar/ of local files are opened" +
                         kOptIn);
  }
  // URLs and driver connection strings ("PG:...", "WMS:http...") that are not a local file.
  const auto colon = path.find(':');
  if (colon != std::string::npos && colon > 0 && !std::filesystem::exists(path)) {
    bool scheme = true;
    for (std::size_t i = 0; i < colon; ++i) {
      const auto c = static_cast<unsigned char>(path[i]);
      scheme = scheme && (std::isalnum(c) || c == '_' || c == '+' || c == '-' || c == '.');
    }
    if (scheme) {
      throw InputError(
          kField, printable(path),
          "looks like a URL or a GDAL connection string, not a local file" + std::string(kOptIn));
    }
  }
  refuse_system_file(path, path);
  require_regular_file(path, kField);
  if (is_zip_name(path)) check_zip(path, path);
  check_esri_ascii_size(path);
}

}  // namespace uavplan
