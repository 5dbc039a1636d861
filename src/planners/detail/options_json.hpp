// Reading planner options from JSON: each getter takes the value of one key when present, keeps
// the default otherwise, and throws InputError naming the option ("options.<key>") when the value
// has the wrong type, so the command line's --opt KEY=VALUE errors name the key the user typed.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "uavplan/core/error.hpp"

namespace uavplan::detail {

inline void read_option(const nlohmann::json& j, const char* key, int& out) {
  if (!j.contains(key)) return;
  const nlohmann::json& v = j.at(key);
  const std::string field = std::string("options.") + key;
  // 50 and 50.0 are both accepted; 2.5 and "50" are not.
  const double d = v.is_number() ? v.get<double>() : 0.5;
  if (!v.is_number() || std::floor(d) != d) throw InputError(field, v.dump(), "must be an integer");
  if (std::abs(d) > 1e9) throw InputError(field, v.dump(), "integer out of range");
  out = static_cast<int>(d);
}

inline void read_option(const nlohmann::json& j, const char* key, double& out) {
  if (!j.contains(key)) return;
  const nlohmann::json& v = j.at(key);
  if (!v.is_number()) throw InputError(std::string("options.") + key, v.dump(), "must be a number");
  out = v.get<double>();
}

inline void read_option(const nlohmann::json& j, const char* key, bool& out) {
  if (!j.contains(key)) return;
  const nlohmann::json& v = j.at(key);
  if (!v.is_boolean()) {
    throw InputError(std::string("options.") + key, v.dump(), "must be true or false");
  }
  out = v.get<bool>();
}

inline void read_option(const nlohmann::json& j, const char* key, std::string& out) {
  if (!j.contains(key)) return;
  const nlohmann::json& v = j.at(key);
  if (!v.is_string()) throw InputError(std::string("options.") + key, v.dump(), "must be a string");
  out = v.get<std::string>();
}

}  // namespace uavplan::detail
