// A planner's options as one table: each row names a key once and gives its member, its rule and
// its help, and from_json, to_json, validate and the registry's list of allowed keys all read
// the same rows, so a key cannot be spelled two ways or be read but not written. Values are read
// strictly (50 and 50.0 are an integer, 2.5 and "50" are not) and every error is an InputError
// naming "options.<key>", the value and the rule, so `--opt KEY=VALUE` errors name what the user
// typed. The GA operator rows are written once for `ga` and `dpga` (operator_fields).
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "uavplan/core/error.hpp"
#include "uavplan/planners/ga_operators.hpp"
#include "uavplan/planners/planner.hpp"
#include "uavplan/planners/screening.hpp"

namespace uavplan {
struct GaOptions;
struct DpgaOptions;
}  // namespace uavplan

namespace uavplan::detail {

// The population the operator rows check tournament_size and elites against (ga_planner.cpp,
// dpga_planner.cpp).
int operator_population(const GaOptions& o);
int operator_population(const DpgaOptions& o);

// A member of a section held by O (O::operators): C++ has no member pointer through two levels.
template <class O, class S, class T>
struct Nested {
  S O::*section;
  T S::*member;
};

template <class O, class T>
T& field_ref(O& o, T O::*member) {
  return o.*member;
}
template <class O, class T>
const T& field_ref(const O& o, T O::*member) {
  return o.*member;
}
template <class O, class S, class T>
T& field_ref(O& o, const Nested<O, S, T>& n) {
  return (o.*n.section).*n.member;
}
template <class O, class S, class T>
const T& field_ref(const O& o, const Nested<O, S, T>& n) {
  return (o.*n.section).*n.member;
}

template <class O>
struct OptionField {
  // std::optional<int>: an integer or "auto" (unset: the planner derives it).
  using Member =
      std::variant<int O::*, double O::*, bool O::*, Screening O::*, std::optional<int> O::*,
                   Nested<O, GaOperatorOptions, int>, Nested<O, GaOperatorOptions, double>>;
  const char* name;
  Member member;
  bool (*ok)(const O&);  // the rule; null: every value of the type
  const char* rule;      // the rule in words, as errors and `planners` say it
  const char* help;
};

inline std::string option_field(const char* key) { return std::string("options.") + key; }

inline int read_int(const nlohmann::json& v, const char* key) {
  const double d = v.is_number() ? v.get<double>() : 0.5;
  if (!v.is_number() || std::floor(d) != d) {
    throw InputError(option_field(key), v.dump(), "must be an integer");
  }
  if (std::abs(d) > 1e9) throw InputError(option_field(key), v.dump(), "integer out of range");
  return static_cast<int>(d);
}

// Reads one value of a member's type from v (the value of `key`).
struct ReadValue {
  const nlohmann::json& v;
  const char* key;
  void operator()(int& out) const { out = read_int(v, key); }
  void operator()(double& out) const {
    if (!v.is_number()) throw InputError(option_field(key), v.dump(), "must be a number");
    out = v.get<double>();
  }
  void operator()(bool& out) const {
    if (!v.is_boolean()) throw InputError(option_field(key), v.dump(), "must be true or false");
    out = v.get<bool>();
  }
  void operator()(Screening& out) const {
    if (!v.is_string() || !from_string(v.get<std::string>(), &out)) {
      throw InputError(option_field(key), v.dump(), "must be one of " + screening_names());
    }
  }
  void operator()(std::optional<int>& out) const {
    if (v == "auto") {
      out.reset();
    } else {
      out = read_int(v, key);
    }
  }
};

inline nlohmann::json write_value(int v) { return v; }
inline nlohmann::json write_value(double v) { return v; }
inline nlohmann::json write_value(bool v) { return v; }
inline nlohmann::json write_value(Screening v) { return to_string(v); }
inline nlohmann::json write_value(const std::optional<int>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json("auto");
}

// The value as an error message shows it (numbers as format_number writes them).
inline std::string shown_value(const nlohmann::json& v) {
  if (v.is_number()) return format_number(v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

template <class O>
std::vector<OptionInfo> describe_fields(const std::vector<OptionField<O>>& fields);

// Unknown keys are refused first (reject_unknown_options), so a misspelt key is never ignored.
template <class O>
void read_fields(const std::vector<OptionField<O>>& fields, const nlohmann::json& j, O& o,
                 const char* planner) {
  reject_unknown_options(j, planner, describe_fields(fields));
  for (const OptionField<O>& f : fields) {
    if (!j.contains(f.name)) continue;
    std::visit(
        [&](const auto& member) {
          ReadValue{j.at(f.name), f.name}(field_ref(o, member));
        },
        f.member);
  }
}

template <class O>
nlohmann::json write_fields(const std::vector<OptionField<O>>& fields, const O& o) {
  nlohmann::json j = nlohmann::json::object();
  for (const OptionField<O>& f : fields) {
    j[f.name] =
        std::visit([&](const auto& member) { return write_value(field_ref(o, member)); }, f.member);
  }
  return j;
}

// Throws InputError("options.<key>", value, rule) for the first row whose rule fails.
template <class O>
void check_fields(const std::vector<OptionField<O>>& fields, const O& o) {
  for (const OptionField<O>& f : fields) {
    if (f.ok == nullptr || f.ok(o)) continue;
    const nlohmann::json v =
        std::visit([&](const auto& member) { return write_value(field_ref(o, member)); }, f.member);
    throw InputError(option_field(f.name), shown_value(v), f.rule);
  }
}

template <class O>
std::vector<OptionInfo> describe_fields(const std::vector<OptionField<O>>& fields) {
  const nlohmann::json defaults = write_fields(fields, O{});
  std::vector<OptionInfo> out;
  for (const OptionField<O>& f : fields) {
    out.push_back({f.name, defaults.at(f.name), f.rule == nullptr ? "" : f.rule, f.help});
  }
  return out;
}

// The GA operator rows, shared by `ga` and `dpga` (O holds GaOperatorOptions as `operators`). The
// population they act on is operator_population(o): the GA's M, or a DPGA stage's M1 when it is
// known before the lattice (given, or eq. 18), else the smallest size the lattice rule gives.
template <class O>
std::vector<OptionField<O>> operator_fields() {
  using G = GaOperatorOptions;
  return {
      {"crossover_probability", Nested<O, G, double>{&O::operators, &G::crossover_probability},
       [](const O& o) {
         return o.operators.crossover_probability >= 0.0 &&
                o.operators.crossover_probability <= 1.0;
       },
       "must be in [0, 1]", "p_c, probability that a child is a crossover of its two parents"},
      {"mutation_probability", Nested<O, G, double>{&O::operators, &G::mutation_probability},
       [](const O& o) {
         return o.operators.mutation_probability >= 0.0 && o.operators.mutation_probability <= 1.0;
       },
       "must be in [0, 1]", "p_m, probability that a child has one node moved"},
      {"tournament_size", Nested<O, G, int>{&O::operators, &G::tournament_size},
       [](const O& o) {
         return o.operators.tournament_size >= 1 &&
                o.operators.tournament_size <= operator_population(o);
       },
       "must be in [1, population] (the GA's or a DPGA stage's)",
       "individuals per selection tournament (selection pressure)"},
      {"elites", Nested<O, G, int>{&O::operators, &G::elites},
       [](const O& o) {
         return o.operators.elites >= 1 && o.operators.elites < operator_population(o);
       },
       "must be in [1, population - 1] (elitism keeps the best, Theorem 1)",
       "best individuals copied unchanged into the next generation"},
  };
}

}  // namespace uavplan::detail
