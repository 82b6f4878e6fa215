// Error kinds with distinct process exit codes (see README "Exit codes").
#pragma once
#include <stdexcept>
#include <string>

namespace celldry {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInputError = 2;      // bad configuration or command line
inline constexpr int kExitNumericalFailure = 3;  // NaN, leak, inverted wall, no steady state
inline constexpr int kExitIoError = 4;         // cannot write results

/// Refused input: bad key, type, value or file. The message names key, value and what is allowed.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A simulation that broke down numerically; `criterion` names which health check failed.
struct NumericalFailure : std::runtime_error {
  std::string criterion;
  NumericalFailure(std::string crit, const std::string& msg)
      : std::runtime_error(msg), criterion(std::move(crit)) {}
};

struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace celldry
