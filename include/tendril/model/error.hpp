#pragma once
// The error channel for bad user input (STYLE.md: "two error channels").

#include <stdexcept>
#include <string>

namespace tendril {

/// Bad user input: a file, a field, a flag or a value. The message names what is wrong
/// and where, e.g. "robots/x.yaml:12: stages[1].length: must be positive (got -0.05)".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace tendril
