#include "fastfrenet/kernels/errors.hpp"

#include <cmath>
#include <sstream>

namespace fastfrenet {

void require_finite(double value, const char* name) {
  if (!std::isfinite(value)) {
    std::ostringstream os;
    os << name << " must be finite, got " << value;
    throw InvalidInput(os.str());
  }
}

}  // namespace fastfrenet
