#pragma once
/// @file The exception hierarchy. The CLI maps each class to an exit code:
/// InputError -> 2, NumericalError -> 1 (not solved), everything else -> 3 (internal).
/// A solver that fails to converge does not throw: it returns a Result with status
/// `not_converged` or `infeasible` (exit code 1).
#include <stdexcept>
#include <string>
#include <utility>

namespace targetkit {

/// A number as messages write it: up to 15 significant digits in the shorter of fixed and
/// scientific notation ("0.1", "200", "1e-12", "764121600.5", "nan", "inf").
std::string message_number(double v);

/// Base of every exception Targetkit throws.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input: a value out of range, a missing or unknown key, a NaN, an impossible request.
/// Messages name the parameter, what was expected and what was received.
class InputError : public Error {
 public:
  using Error::Error;
  /// Bad input at a place in a scenario: its file, line (0 when unknown, e.g. a --set value)
  /// and dotted key path; `message` is the whole text (what() is the same as without them).
  InputError(const std::string& message, std::string file, int line, std::string key)
      : Error(message), file_(std::move(file)), key_(std::move(key)), line_(line) {}
  [[nodiscard]] const std::string& file() const { return file_; }  ///< empty when unknown
  [[nodiscard]] int line() const { return line_; }                 ///< 0 when unknown
  [[nodiscard]] const std::string& key() const { return key_; }    ///< empty when unknown

 private:
  std::string file_;
  std::string key_;
  int line_ = 0;
};

/// A numerical method could not do what was asked (e.g. an integrator step-size underflow).
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace targetkit
