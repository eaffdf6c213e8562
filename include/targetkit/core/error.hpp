#pragma once
/// @file The exception hierarchy. The CLI maps each class to an exit code:
/// InputError -> 2, NumericalError -> 1 (not solved), everything else -> 3 (internal).
/// A solver that fails to converge does not throw: it returns a Result with status
/// `not_converged` or `infeasible` (exit code 1).
#include <stdexcept>
#include <string>

namespace targetkit {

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
};

/// A numerical method could not do what was asked (e.g. an integrator step-size underflow).
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace targetkit
