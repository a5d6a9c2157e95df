#pragma once
// The shape index's worker threads (internal to conformod::shape).

#include <atomic>
#include <cstddef>
#include <functional>

namespace conformod::detail {

/// Calls work(0), work(1), ... work(count - 1) on `jobs` threads (the calling one if jobs <= 1), each index once,
/// until all are done or `cancel` is set (no new index starts). The first exception stops the others from starting
/// new work and is rethrown here once every thread has finished.
void forEachInParallel(std::size_t count, int jobs, const std::atomic<bool>* cancel,
                       const std::function<void(std::size_t)>& work);

}  // namespace conformod::detail
