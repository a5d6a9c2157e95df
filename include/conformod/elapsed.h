#pragma once
/// \file elapsed.h
/// Wall-clock seconds since a steady_clock time point: the one clock of every timing conformod reports.

#include <chrono>

namespace conformod {

inline double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace detail {
using conformod::secondsSince;
}  // namespace detail

}  // namespace conformod
