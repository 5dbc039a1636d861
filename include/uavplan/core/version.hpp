// The library's version (the CMake project version), as `uavplan --version`, the result files
// ("uavplan_version") and the experiment reports print it. In core so that printing it needs
// no file-format header.
#pragma once

namespace uavplan {

const char* uavplan_version();

}  // namespace uavplan
