// Small helpers shared by the test files: a fresh temporary directory per test that is removed
// afterwards, writing a text file in one call, and a plan request with a seed and threads.
#pragma once

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>

#include "uavplan/planners/planner.hpp"

namespace uavplan_test {

// A directory that did not exist before, under the system temporary directory.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static std::atomic<int> counter{0};
    const auto base = std::filesystem::temp_directory_path();
    for (int attempt = 0; attempt < 1000; ++attempt) {
      const auto candidate = base / ("uavplan_test_" + tag + "_" + std::to_string(::getpid()) +
                                     "_" + std::to_string(counter++));
      std::error_code ec;
      if (std::filesystem::create_directory(candidate, ec) && !ec) {
        path_ = candidate;
        return;
      }
    }
    throw std::runtime_error("cannot create a temporary directory");
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << text;
}

inline uavplan::PlanRequest plan_request(std::uint64_t seed, int threads) {
  uavplan::PlanRequest r;
  r.seed = seed;
  r.threads = threads;
  return r;
}

}  // namespace uavplan_test
