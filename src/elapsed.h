// Library-internal: wall-clock seconds since a steady_clock time point (the timings the results report).
#pragma once

#include <chrono>

namespace conformod::detail {

inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace conformod::detail
