// The process-level tuning of the sparse solver behind one switch (solver_tuning.h, docs/performance.md "Solver tuning").
// The OpenMP part is the interposer in interposer/gomp_parallel.cpp (its why is there); the other two:
//
// Why BLAS runs on the calling thread during factorize/solve.
// CHOLMOD's BLAS calls on mesh-sized supernodes are small: OpenBLAS's second thread gained nothing on an idle
// machine, while on a busy one the caller spins waiting for a descheduled worker (365² grid: 2.4 s against 0.1 s
// per factorization at load 14). OpenBLAS has only a process-wide thread count, so it is set to 1 while any
// tuned SparseCholesky is inside CHOLMOD and restored when the last one leaves.
//
// Why large SuiteSparse blocks get a huge-page hint.
// On the VM the first touch of fresh anonymous memory costs ~13 µs per 4 KiB page: the first factorization of
// the 365² grid (64 MB, 16K page faults) took 290 ms against 80 ms for refactoring. SuiteSparse allocates
// through the hooks in SuiteSparse_config; while they are the C library's malloc/calloc, tuning replaces them by
// ones that give blocks of 4 MiB and more madvise(MADV_HUGEPAGE) (THP "madvise" mode is Debian's default): the
// same memory, released by the same free(), faulted 2 MiB at a time (first factorization 120 ms).

#include "conformod/solve/solver_tuning.h"

#include <SuiteSparse_config.h>
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <dlfcn.h>
#include <mutex>
#include <sys/mman.h>
#include <thread>

#include "conformod/solve/sparse_cholesky.h"
#include "solver_tuning_internal.h"

namespace conformod {
namespace {

std::atomic<int> tuningState{-1};  // -1: not yet read from the environment, 0 off, 1 on
std::atomic<bool> interposerLinked{false};
std::mutex hooksMutex;

/// CONFORMOD_SOLVER_TUNING: -1 unset or empty, 0 for "0", 1 otherwise.
int environmentChoice() {
  const char* value = std::getenv("CONFORMOD_SOLVER_TUNING");
  if (!value || !*value) return -1;
  return std::strcmp(value, "0") == 0 ? 0 : 1;
}

constexpr std::uintptr_t kHugePage = std::uintptr_t(2) << 20;

void* withHugePageHint(void* p, std::size_t bytes) {
  if (p && bytes >= 2 * kHugePage) {
    const auto begin = (reinterpret_cast<std::uintptr_t>(p) + kHugePage - 1) & ~(kHugePage - 1);
    const auto end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHugePage - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // a hint: errors ignored
  }
  return p;
}
void* mallocHuge(std::size_t bytes) { return withHugePageHint(std::malloc(bytes), bytes); }
void* callocHuge(std::size_t count, std::size_t size) {
  void* p = std::calloc(count, size);
  return p ? withHugePageHint(p, count * size) : nullptr;  // calloc succeeded, so count * size did not overflow
}

/// Installs the huge-page hooks (only over the C library's own functions, never over a user's) or removes them.
void setAllocationHooks(bool hugePages) {
  std::lock_guard<std::mutex> lock(hooksMutex);
  auto& c = SuiteSparse_config;
  if (hugePages && c.malloc_func == &std::malloc && c.calloc_func == &std::calloc) {
    c.malloc_func = &mallocHuge;
    c.calloc_func = &callocHuge;
  } else if (!hugePages && c.malloc_func == &mallocHuge && c.calloc_func == &callocHuge) {
    c.malloc_func = &std::malloc;
    c.calloc_func = &std::calloc;
  }
}

thread_local int inlineDepth = 0;
thread_local long long inlinedRegions = 0;

using OmpIntFn = int (*)();
using SetThreadsFn = void (*)(int);

/// OpenBLAS's thread-count entry points in libcholmod's BLAS (null when it is another BLAS).
struct BlasThreads {
  OmpIntFn get = nullptr;
  SetThreadsFn set = nullptr;
};

const BlasThreads& blasThreads() {
  static const BlasThreads blas = [] {
    BlasThreads b;
    // RTLD_NEXT: the objects loaded after this one (libcholmod's OpenBLAS), also inside a module loaded RTLD_LOCAL.
    b.get = reinterpret_cast<OmpIntFn>(dlsym(RTLD_NEXT, "openblas_get_num_threads"));
    b.set = reinterpret_cast<SetThreadsFn>(dlsym(RTLD_NEXT, "openblas_set_num_threads"));
    if (!b.get || !b.set) b = BlasThreads{};
    return b;
  }();
  return blas;
}

std::mutex blasMutex;
int blasUsers = 0;
int savedBlasThreads = 0;

}  // namespace

bool solverTuningEnabled() {
  int state = tuningState.load();
  if (state < 0) {
    const int fromEnvironment = environmentChoice() == 1 ? 1 : 0;
    tuningState.compare_exchange_strong(state, fromEnvironment);
    state = tuningState.load();
  }
  return state == 1;
}

void setSolverTuning(bool enabled) {
  tuningState.store(enabled ? 1 : 0);
  setAllocationHooks(enabled);
}

void applySolverTuningDefault(bool enabled) {
  const int fromEnvironment = environmentChoice();
  setSolverTuning(fromEnvironment < 0 ? enabled : fromEnvironment == 1);
}

bool solverTuningInlinesOpenMP() { return interposerLinked.load(); }

int solverTuningThreads(int wanted) {
  if (!solverTuningEnabled()) return 1;
  const int hardware = static_cast<int>(std::max(std::thread::hardware_concurrency(), 1u));
  return std::max(1, std::min(wanted, hardware));
}

void configureSolverThreads() {
  if (solverTuningEnabled()) setAllocationHooks(true);
}

namespace detail {

void registerOpenMPInterposer() { interposerLinked.store(true); }

bool inlineThisOpenMPRegion() {
  if (inlineDepth == 0) return false;
  ++inlinedRegions;
  return true;
}

InlineOpenMPScope::InlineOpenMPScope(bool enabled, FactorizationStats& stats)
    : enabled_(enabled && solverTuningEnabled()), stats_(stats) {
  if (enabled_) ++inlineDepth, regionsBefore_ = inlinedRegions;
}
InlineOpenMPScope::~InlineOpenMPScope() {
  if (enabled_) --inlineDepth, stats_.inlinedOpenMPRegions += inlinedRegions - regionsBefore_;
}

SerialBlasScope::SerialBlasScope(bool enabled) : enabled_(enabled && solverTuningEnabled() && blasThreads().set) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(blasMutex);
  if (blasUsers++ == 0) {
    savedBlasThreads = blasThreads().get();
    if (savedBlasThreads > 1) blasThreads().set(1);
  }
}
SerialBlasScope::~SerialBlasScope() {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(blasMutex);
  if (--blasUsers == 0 && savedBlasThreads > 1) blasThreads().set(savedBlasThreads);
}

}  // namespace detail
}  // namespace conformod
