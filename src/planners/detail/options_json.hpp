// Reading planner options from JSON: each getter takes the value of one key when present, keeps
// the default otherwise, and throws InputError naming the option ("options.<key>") when the value
// has the wrong type, so the command line's --opt KEY=VALUE errors name the key the user typed.
// Also the one rule check of every validate(), and the GA operator options that `ga` and `dpga`
// share (same keys, rules and JSON), read, checked and written in one place.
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

inline void check_option(bool ok, const char* key, const std::string& value, const char* rule) {
  if (!ok) throw InputError(std::string("options.") + key, value, rule);
}
inline void check_option(bool ok, const char* key, double value, const char* rule) {
  if (!ok) throw InputError(std::string("options.") + key, format_number(value), rule);
}

// Options: any struct with crossover_probability, mutation_probability, tournament_size and
// elites (GaOptions, DpgaOptions).
template <class Options>
void read_operator_options(const nlohmann::json& j, Options& o) {
  read_option(j, "crossover_probability", o.crossover_probability);
  read_option(j, "mutation_probability", o.mutation_probability);
  read_option(j, "tournament_size", o.tournament_size);
  read_option(j, "elites", o.elites);
}

// population: the size of the population the operators work on (the GA's, or a DPGA stage's).
template <class Options>
void check_operator_options(const Options& o, int population) {
  check_option(o.crossover_probability >= 0.0 && o.crossover_probability <= 1.0,
               "crossover_probability", o.crossover_probability, "must be in [0, 1]");
  check_option(o.mutation_probability >= 0.0 && o.mutation_probability <= 1.0,
               "mutation_probability", o.mutation_probability, "must be in [0, 1]");
  check_option(o.tournament_size >= 1 && o.tournament_size <= population, "tournament_size",
               o.tournament_size, "must be in [1, population] (the GA's or a DPGA stage's)");
  check_option(o.elites >= 1 && o.elites < population, "elites", o.elites,
               "must be in [1, population - 1] (elitism keeps the best, Theorem 1)");
}

template <class Options>
void write_operator_options(const Options& o, nlohmann::json& j) {
  j["crossover_probability"] = o.crossover_probability;
  j["mutation_probability"] = o.mutation_probability;
  j["tournament_size"] = o.tournament_size;
  j["elites"] = o.elites;
}

}  // namespace uavplan::detail
