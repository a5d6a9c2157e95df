// Geometry-internal: the number format of the flows' progress lines and error messages.
#pragma once

#include <cstdio>
#include <string>

namespace conformod::detail {

/// x with three significant digits ("%.3g": 0.00227, 6.99e-13).
inline std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

}  // namespace conformod::detail
