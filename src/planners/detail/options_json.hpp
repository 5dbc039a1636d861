// Reading planner options from JSON: each getter takes the value of one key when present, keeps
// the default otherwise, and throws InputError naming the option ("options.<key>") when the value
// has the wrong type, so the command line's --opt KEY=VALUE errors name the key the user typed.
#pragma once

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "uavplan/core/error.hpp"

namespace uavplan::detail {

inline void read_option(const nlohmann::json& j, const char* key, int& out) {
  if (!j.contains(key)) return;
  const nlohmann::json& v = j.at(key);
  if (v.is_number_integer() || (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>() &&
                                std::abs(v.get<double>()) < 1e9)) {
    out = v.is_number_integer() ? static_cast<int>(v.get<long long>())
                                : static_cast<int>(v.get<double>());
    if (v.is_number_integer() && (v.get<long long>() > 1000000000LL || v.get<long long>() < -1000000000LL)) {
      throw InputError(std::string("options.") + key, v.dump(), "integer out of range");
    }
    return;
  }
  throw InputError(std::string("options.") + key, v.dump(), "must be an integer");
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
