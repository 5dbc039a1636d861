// Errors that reach the user. InputError is bad input (file, option, scenario): it names the
// field, the offending value and the rule, and the command line maps it to exit code 2.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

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

// An output could not be written (disk full, I/O error, rename refused) after the input was
// accepted: neither bad input nor a bug. The command line maps it to its own exit code (5); the
// file it was writing is left as it was before (io/atomic_file.hpp).
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Text from a file or a file name made safe to echo in a message: bytes outside printable
// ASCII become \xNN, and text longer than max_chars is cut with "... (N bytes)", so that a
// 10 MB line or raw binary never reaches the terminal.
std::string printable(std::string_view text, std::size_t max_chars = 80);

// Formats a double the way error messages and tables print it (shortest round-trip form).
std::string format_number(double v);

// Fixed-point with `digits` decimals for tables and reports; "-" for NaN and infinities.
std::string format_fixed(double v, int digits);

}  // namespace uavplan
