// The version string. Only this file is compiled with UAVPLAN_VERSION (CMakeLists.txt), so a
// version change rebuilds one object; the fallback keeps a build without it still labelled.
#include "uavplan/core/version.hpp"

namespace uavplan {

#ifdef UAVPLAN_VERSION
const char* uavplan_version() { return UAVPLAN_VERSION; }
#else
const char* uavplan_version() { return "0.1.0"; }
#endif

}  // namespace uavplan
