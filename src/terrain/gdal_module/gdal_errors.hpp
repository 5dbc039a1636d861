// GDAL's own messages, captured for the duration of one sequence of GDAL calls, so that an
// InputError can say why GDAL refused a file ("TIFFReadEncodedStrip: Read error ...") instead of
// an empty reason. The handler is pushed on the calling thread's stack (CPLPushErrorHandlerEx)
// and popped on destruction, so a host program's own handler (CPLSetErrorHandler) is never
// replaced and other threads are not affected. GDAL registration lives here too, the one place
// every GDAL user of the module calls first. Part of libuavplan_gdal.so only: the library sees it
// as a GdalErrorScope (terrain/detail/gdal_backend.hpp).
#pragma once

#include <cpl_error.h>
#include <gdal.h>

#include <mutex>
#include <string>
#include <vector>

#include "terrain/detail/gdal_backend.hpp"

namespace uavplan::detail {

inline void register_gdal_drivers_once() {
  static std::once_flag flag;
  std::call_once(flag, [] { GDALAllRegister(); });
}

class GdalErrorCapture final : public GdalErrorScope {
 public:
  GdalErrorCapture() {
    register_gdal_drivers_once();
    CPLErrorReset();
    CPLPushErrorHandlerEx(&GdalErrorCapture::handle, this);
  }
  ~GdalErrorCapture() override { CPLPopErrorHandler(); }
  GdalErrorCapture(const GdalErrorCapture&) = delete;
  GdalErrorCapture& operator=(const GdalErrorCapture&) = delete;

  bool any() const override { return !failures_.empty() || !warnings_.empty(); }
  std::string reason() const override {
    const std::vector<std::string>& list = failures_.empty() ? warnings_ : failures_;
    if (list.empty()) return "GDAL gave no reason";
    std::string out;
    for (const std::string& m : list) out += (out.empty() ? "" : "; ") + m;
    return out;
  }

 private:
  static void CPL_STDCALL handle(CPLErr level, CPLErrorNum /*number*/, const char* message) {
    auto* self = static_cast<GdalErrorCapture*>(CPLGetErrorHandlerUserData());
    if (self == nullptr || message == nullptr || level == CE_Debug) return;
    std::vector<std::string>& list =
        level == CE_Failure || level == CE_Fatal ? self->failures_ : self->warnings_;
    // GDAL repeats itself (one message per strip or retry); keep each text once, and a few.
    for (const std::string& m : list) {
      if (m == message) return;
    }
    if (list.size() < 8) list.emplace_back(message);
  }

  std::vector<std::string> failures_;
  std::vector<std::string> warnings_;
};

}  // namespace uavplan::detail
