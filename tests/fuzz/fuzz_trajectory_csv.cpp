// Fuzz target: the trajectory CSV reader of `uavplan eval`. Any input must end in nodes with
// finite coordinates or an InputError with a printable message of bounded length.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "uavplan/core/error.hpp"
#include "uavplan/io/trajectory_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    for (const uavplan::Vec3& p : uavplan::read_trajectory_csv(in, "fuzz.csv")) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) std::abort();
    }
  } catch (const uavplan::InputError& e) {
    const std::string what = e.what();
    if (what.size() > 1000) std::abort();  // messages echo at most a cut, escaped excerpt
    for (char c : what) {
      if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) {
        std::abort();
      }
    }
  }
  return 0;
}
