#include "thread_pool.h"

#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace conformod::detail {

void forEachInParallel(std::size_t count, int jobs, const std::atomic<bool>* cancel,
                       const std::function<void(std::size_t)>& work) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex errorLock;
  std::exception_ptr firstError;
  auto worker = [&] {
    for (;;) {
      if (stop.load() || (cancel && cancel->load())) return;
      const std::size_t slot = next.fetch_add(1);
      if (slot >= count) return;
      try {
        work(slot);
      } catch (...) {
        std::lock_guard<std::mutex> g(errorLock);
        if (!firstError) firstError = std::current_exception();
        stop = true;
        return;
      }
    }
  };
  if (jobs <= 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
  }
  if (firstError) std::rethrow_exception(firstError);
}

}  // namespace conformod::detail
