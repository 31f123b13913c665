#pragma once
/// \file
/// The one error type of FastFrenet: bad input is reported by throwing InvalidInput with a message that names the
/// offending input and value. Nothing is clamped or dropped silently.

#include <stdexcept>
#include <string>

namespace fastfrenet {

class InvalidInput : public std::invalid_argument {
 public:
  explicit InvalidInput(const std::string& what) : std::invalid_argument(what) {}
};

/// Throws InvalidInput("<name> must be finite, got <value>") unless value is finite.
void require_finite(double value, const char* name);

}  // namespace fastfrenet
