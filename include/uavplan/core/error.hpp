// Errors that reach the user. InputError is bad input (file, option, scenario): it names the
// field, the offending value and the rule, and the command line maps it to exit code 2.
#pragma once

#include <stdexcept>
#include <string>

namespace uavplan {

class InputError : public std::runtime_error {
 public:
  InputError(std::string field, std::string value, std::string rule)
      : std::runtime_error(field + ": " + (value.empty() ? "" : value + ": ") + rule),
        field_(std::move(field)),
        value_(std::move(value)),
        rule_(std::move(rule)) {}
  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& rule() const { return rule_; }

 private:
  std::string field_;
  std::string value_;
  std::string rule_;
};

// Formats a double the way error messages and tables print it (shortest round-trip form).
std::string format_number(double v);

// Fixed-point with `digits` decimals for tables and reports; "-" for NaN and infinities.
std::string format_fixed(double v, int digits);

}  // namespace uavplan
