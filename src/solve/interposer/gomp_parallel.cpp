// The GOMP_parallel interposer (target conformod::solver_tuning): only programs that link this object file take
// over libgomp's entry point for `#pragma omp parallel`; the library itself defines no OpenMP symbol.
//
// Why CHOLMOD's OpenMP regions run inline.
// Debian's CHOLMOD 3.0.14 wraps each supernode step (clear, scatter map, copy A, assemble each descendant's
// update) in `#pragma omp parallel for num_threads(4) if (size > 64..1024)`. Thread counts cannot fix that:
// the num_threads clause overrides omp_set_num_threads / OMP_NUM_THREADS, and a region that runs on one
// thread (`if` false, OMP_THREAD_LIMIT=1) still costs a libgomp team set-up and a futex syscall. A 365² grid
// (133K unknowns, 18K supernodes) opens 147K regions per factorization: ~1.2 µs each on the 2-core VM, ~40 µs
// for a 4-thread one; stock factorization 450 ms against 105 ms inline (bench/RESULTS.md).
// So while a tuned SparseCholesky is inside CHOLMOD on this thread, GOMP_parallel below runs the region body
// directly: a team of one, which is exact because CHOLMOD's outlined bodies only call omp_get_num_threads and
// omp_get_thread_num. Everything else (the user's OpenMP code, CHOLMOD called by others, or from inside a
// user's parallel region) goes to libgomp unchanged. If libcholmod bound GOMP_parallel elsewhere, the stats
// show inlinedOpenMPRegions == 0 and the solver is merely slower.

#include <dlfcn.h>

#include "../solver_tuning_internal.h"

namespace {

using GompParallelFn = void (*)(void (*)(void*), void*, unsigned, unsigned);
using OmpIntFn = int (*)();

/// libgomp's own entry points (null when absent).
struct OpenMPRuntime {
  GompParallelFn parallel = nullptr;
  OmpIntFn numThreads = nullptr;
};

const OpenMPRuntime& openMPRuntime() {
  static const OpenMPRuntime runtime = [] {
    OpenMPRuntime r;
    // RTLD_NEXT searches the objects loaded after this one (libcholmod's libgomp), also when this object lives in
    // a module loaded with RTLD_LOCAL, where RTLD_DEFAULT would not find it.
    r.parallel = reinterpret_cast<GompParallelFn>(dlvsym(RTLD_NEXT, "GOMP_parallel", "GOMP_4.0"));
    if (!r.parallel) r.parallel = reinterpret_cast<GompParallelFn>(dlsym(RTLD_NEXT, "GOMP_parallel"));
    r.numThreads = reinterpret_cast<OmpIntFn>(dlsym(RTLD_NEXT, "omp_get_num_threads"));
    return r;
  }();
  return runtime;
}

const bool registered = (conformod::detail::registerOpenMPInterposer(), true);

}  // namespace

/// libgomp's entry point for `#pragma omp parallel` (GCC >= 4.9 ABI), interposed; see the comment at the top.
extern "C" __attribute__((visibility("default"))) void GOMP_parallel(void (*fn)(void*), void* data,
                                                                     unsigned numThreads, unsigned flags) {
  const OpenMPRuntime& omp = openMPRuntime();
  const bool outsideTeam = !omp.numThreads || omp.numThreads() == 1;
  if (!omp.parallel || (outsideTeam && conformod::detail::inlineThisOpenMPRegion())) {
    fn(data);
    return;
  }
  omp.parallel(fn, data, numThreads, flags);
}
