// Finds and opens libuavplan_gdal.so the first time the library needs GDAL (a raster, a CRS, an
// OGR file), so that GDAL is never loaded by a program that does not use it. The candidate paths
// and their order are documented at gdal_backend() (terrain/detail/gdal_backend.hpp); the
// configured ones come from compile definitions set on this file alone (CMakeLists.txt), so that
// no other object depends on where the tree or the install prefix lives.
#include "terrain/detail/gdal_backend.hpp"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "uavplan/core/error.hpp"

#ifndef UAVPLAN_GDAL_MODULE_NAME
#define UAVPLAN_GDAL_MODULE_NAME "libuavplan_gdal.so"
#endif

namespace uavplan::detail {

namespace {

using Entry = const GdalBackend* (*)(int);

// Where to look, in order (see gdal_backend()). A set UAVPLAN_GDAL_MODULE is the only candidate:
// an override that silently fell back to another copy would hide which one was used.
std::vector<std::string> candidates() {
  if (const char* env = std::getenv("UAVPLAN_GDAL_MODULE"); env != nullptr && *env != '\0') {
    return {env};
  }
  std::vector<std::string> out;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    out.push_back((exe.parent_path() / UAVPLAN_GDAL_MODULE_NAME).string());
#ifdef UAVPLAN_GDAL_MODULE_FROM_BINDIR
    out.push_back(
        (exe.parent_path() / UAVPLAN_GDAL_MODULE_FROM_BINDIR / UAVPLAN_GDAL_MODULE_NAME).string());
#endif
  }
  // The binary this code is linked into, when it is not the executable: a shared object such as
  // the Python module, which installs the GDAL module beside itself. Relative to where it was
  // installed, so a moved prefix still finds its own copy.
  Dl_info self{};
  if (dladdr(reinterpret_cast<void*>(&candidates), &self) != 0 && self.dli_fname != nullptr) {
    const std::filesystem::path holder = std::filesystem::absolute(self.dli_fname, ec);
    if (!ec && holder != exe) {
      out.push_back((holder.parent_path() / UAVPLAN_GDAL_MODULE_NAME).string());
    }
  }
#ifdef UAVPLAN_GDAL_MODULE_BUILD_PATH
  out.emplace_back(UAVPLAN_GDAL_MODULE_BUILD_PATH);
#endif
#ifdef UAVPLAN_GDAL_MODULE_INSTALL_DIR
  out.push_back(std::string(UAVPLAN_GDAL_MODULE_INSTALL_DIR) + "/" + UAVPLAN_GDAL_MODULE_NAME);
#endif
  return out;
}

// The backend of the module at path, or null with the reason appended to tried.
const GdalBackend* open_module(const std::string& path, std::string& tried) {
  tried += "\n  " + path + ": ";
  if (!std::filesystem::exists(path)) {
    tried += "no such file";
    return nullptr;
  }
  // RTLD_LOCAL: GDAL's symbols stay out of the program's global scope (a host that links its
  // own GDAL keeps its own). Never closed: the objects it hands out live as long as the process.
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = dlerror();
    tried += why ? why : "dlopen failed";
    return nullptr;
  }
  const auto entry = reinterpret_cast<Entry>(dlsym(handle, kGdalModuleEntry));
  if (entry == nullptr) {
    tried += std::string("no entry ") + kGdalModuleEntry;
    return nullptr;
  }
  const GdalBackend* backend = entry(kGdalBackendAbi);
  if (backend == nullptr) {
    tried += "built for another version of the library (interface " +
             std::to_string(kGdalBackendAbi) + " expected)";
  }
  return backend;
}

struct Loaded {
  const GdalBackend* backend = nullptr;
  std::string error;
};

Loaded load() {
  Loaded out;
  std::string tried;
  for (const std::string& path : candidates()) {
    out.backend = open_module(path, tried);
    if (out.backend != nullptr) return out;
  }
  out.error = std::string("cannot load GDAL support (") + UAVPLAN_GDAL_MODULE_NAME +
              ", needed for rasters, coordinate systems and KML/GeoJSON); tried:" + tried +
              "\nset UAVPLAN_GDAL_MODULE to the module's path, or reinstall uavplan";
  return out;
}

}  // namespace

const GdalBackend& gdal_backend() {
  static const Loaded loaded = load();  // thread-safe, once (C++11 static initialisation)
  if (loaded.backend == nullptr) throw IoError(loaded.error);
  return *loaded.backend;
}

std::unique_ptr<GdalRaster> open_local_raster(const GdalBackend& gdal, const std::string& path,
                                              std::string& opened, bool pam, bool any_driver) {
  const bool virtual_path = path.rfind("/vsi", 0) == 0;
  opened = path;
  const bool zip =
      !virtual_path && path.size() > 4 && (path.ends_with(".zip") || path.ends_with(".ZIP"));
  if (zip) opened = "/vsizip/" + std::filesystem::absolute(path).string();
  // Verbose errors: a file no driver recognises says so, for the caller's message.
  // No PAM inside an archive: GDAL would try to write its .aux.xml into the zip.
  if (zip) pam = false;
  // A zip of one file: its member by name first. Probed as a bare archive, every driver reads
  // through it as a folder, re-inflating the member at each backward seek (a 2.9 MB HGT tile:
  // 4.7 s an open; by name 15 ms; docs/performance.md, "Real terrain").
  const std::vector<std::string> entries = zip ? gdal.read_dir(opened) : std::vector<std::string>{};
  if (entries.size() == 1) {
    const std::string member = opened + "/" + entries.front();
    if (std::unique_ptr<GdalRaster> ds = gdal.open_raster(member, true, pam, any_driver)) {
      opened = member;
      return ds;
    }
  }
  std::unique_ptr<GdalRaster> ds = gdal.open_raster(opened, true, pam, any_driver);
  if (!ds && entries.size() > 1) {
    // A zip with several members: open the first one GDAL reads as a raster. Verbose: a member
    // in a format that names other files (VRT) says why it is not read.
    for (const std::string& entry : entries) {
      const std::string member = opened + "/" + entry;
      ds = gdal.open_raster(member, true, pam, any_driver);
      if (ds) {
        opened = member;
        break;
      }
    }
  }
  return ds;
}

}  // namespace uavplan::detail
