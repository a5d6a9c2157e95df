#include "conformod/solve/sparse_cholesky.h"

#include <Eigen/CholmodSupport>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <dlfcn.h>
#include <mutex>
#include <string>
#include <sys/mman.h>

#include "conformod/errors.h"

// Why CHOLMOD's OpenMP regions run inline.
// Debian's CHOLMOD 3.0.14 wraps each supernode step (clear, scatter map, copy A, assemble each descendant's
// update) in `#pragma omp parallel for num_threads(4) if (size > 64..1024)`. Thread counts cannot fix that:
// the num_threads clause overrides omp_set_num_threads / OMP_NUM_THREADS, and a region that runs on one
// thread (`if` false, OMP_THREAD_LIMIT=1) still costs a libgomp team set-up and a futex syscall. A 365² grid
// (133K unknowns, 18K supernodes) opens 147K regions per factorization: ~1.2 µs each on the 2-core VM, ~40 µs
// for a 4-thread one; stock factorization 450 ms against 105 ms inline (bench/RESULTS.md).
// So while a SparseCholesky is inside CHOLMOD on this thread, GOMP_parallel below runs the region body
// directly: a team of one, which is exact because CHOLMOD's outlined bodies only call omp_get_num_threads and
// omp_get_thread_num. Everything else (the user's OpenMP code, CHOLMOD called by others, or from inside a
// user's parallel region) goes to libgomp unchanged. If libcholmod bound GOMP_parallel elsewhere, the stats
// show inlinedOpenMPRegions == 0 and the solver is merely slower.
//
// Why BLAS runs on the calling thread during factorize/solve.
// CHOLMOD's BLAS calls on mesh-sized supernodes are small: OpenBLAS's second thread gained nothing on an idle
// machine, while on a busy one the caller spins waiting for a descheduled worker (365² grid: 2.4 s against 0.1 s
// per factorization at load 14). OpenBLAS has only a process-wide thread count, so it is set to 1 while any
// SparseCholesky is inside CHOLMOD and restored when the last one leaves.
//
// Why large SuiteSparse blocks get a huge-page hint.
// On the VM the first touch of fresh anonymous memory costs ~13 µs per 4 KiB page: the first factorization of
// the 365² grid (64 MB, 16K page faults) took 290 ms against 80 ms for refactoring. SuiteSparse allocates
// through the hooks in SuiteSparse_config; while they are still the C library's malloc/calloc, blocks of
// 4 MiB and more get madvise(MADV_HUGEPAGE) (THP "madvise" mode is Debian's default): the same memory, released
// by the same free(), faulted 2 MiB at a time (first factorization 120 ms).

namespace conformod {
namespace {

using GompParallelFn = void (*)(void (*)(void*), void*, unsigned, unsigned);
using OmpIntFn = int (*)();

using SetThreadsFn = void (*)(int);

/// Entry points of the OpenMP runtime and BLAS that libcholmod was linked with (null when absent).
struct SolverRuntime {
  GompParallelFn parallel = nullptr;
  OmpIntFn numThreads = nullptr;
  OmpIntFn blasGetThreads = nullptr;
  SetThreadsFn blasSetThreads = nullptr;
};

const SolverRuntime& solverRuntime() {
  static const SolverRuntime runtime = [] {
    SolverRuntime r;
    // RTLD_NEXT searches the objects loaded after this one (libcholmod's libgomp and OpenBLAS), also when
    // conformod lives in a module loaded with RTLD_LOCAL, where RTLD_DEFAULT finds neither.
    r.parallel = reinterpret_cast<GompParallelFn>(dlvsym(RTLD_NEXT, "GOMP_parallel", "GOMP_4.0"));
    if (!r.parallel) r.parallel = reinterpret_cast<GompParallelFn>(dlsym(RTLD_NEXT, "GOMP_parallel"));
    r.numThreads = reinterpret_cast<OmpIntFn>(dlsym(RTLD_NEXT, "omp_get_num_threads"));
    r.blasGetThreads = reinterpret_cast<OmpIntFn>(dlsym(RTLD_NEXT, "openblas_get_num_threads"));
    r.blasSetThreads = reinterpret_cast<SetThreadsFn>(dlsym(RTLD_NEXT, "openblas_set_num_threads"));
    if (!r.blasGetThreads || !r.blasSetThreads) r.blasGetThreads = nullptr, r.blasSetThreads = nullptr;
    return r;
  }();
  return runtime;
}

thread_local int inlineDepth = 0;
thread_local long long inlinedRegions = 0;

/// Marks the calling thread as inside CHOLMOD for the lifetime of the scope; counts the regions inlined.
class InlineOpenMPScope {
 public:
  InlineOpenMPScope(bool enabled, FactorizationStats& stats) : enabled_(enabled), stats_(stats) {
    if (enabled_) ++inlineDepth, regionsBefore_ = inlinedRegions;
  }
  ~InlineOpenMPScope() {
    if (enabled_) --inlineDepth, stats_.inlinedOpenMPRegions += inlinedRegions - regionsBefore_;
  }
  InlineOpenMPScope(const InlineOpenMPScope&) = delete;
  InlineOpenMPScope& operator=(const InlineOpenMPScope&) = delete;

 private:
  bool enabled_;
  FactorizationStats& stats_;
  long long regionsBefore_ = 0;
};

/// OpenBLAS on one thread while at least one scope is alive in the process; the user's setting is restored when
/// the last one ends.
class SerialBlasScope {
 public:
  explicit SerialBlasScope(bool enabled) : enabled_(enabled && solverRuntime().blasSetThreads) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex());
    if (users()++ == 0) {
      saved() = solverRuntime().blasGetThreads();
      if (saved() > 1) solverRuntime().blasSetThreads(1);
    }
  }
  ~SerialBlasScope() {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex());
    if (--users() == 0 && saved() > 1) solverRuntime().blasSetThreads(saved());
  }
  SerialBlasScope(const SerialBlasScope&) = delete;
  SerialBlasScope& operator=(const SerialBlasScope&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& users() {
    static int n = 0;
    return n;
  }
  static int& saved() {
    static int n = 0;
    return n;
  }
  bool enabled_;
};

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

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace
}  // namespace conformod

/// libgomp's entry point for `#pragma omp parallel` (GCC >= 4.9 ABI), interposed; see the comment at the top.
extern "C" __attribute__((visibility("default"))) void GOMP_parallel(void (*fn)(void*), void* data,
                                                                     unsigned numThreads, unsigned flags) {
  using namespace conformod;
  const SolverRuntime& omp = solverRuntime();
  const bool outsideTeam = !omp.numThreads || omp.numThreads() == 1;
  if ((inlineDepth > 0 && outsideTeam) || !omp.parallel) {
    ++inlinedRegions;
    fn(data);
    return;
  }
  omp.parallel(fn, data, numThreads, flags);
}

namespace conformod {

void configureSolverThreads() {
  static std::once_flag once;
  std::call_once(once, [] {
    (void)solverRuntime();
    if (SuiteSparse_config.malloc_func == &std::malloc && SuiteSparse_config.calloc_func == &std::calloc) {
      SuiteSparse_config.malloc_func = &mallocHuge;
      SuiteSparse_config.calloc_func = &callocHuge;
    }
  });
}

struct SparseCholesky::Impl {
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
  bool analyzed = false;
  bool factorized = false;
};

SparseCholesky::SparseCholesky() : SparseCholesky(CholeskyOptions{}) {}

SparseCholesky::SparseCholesky(const CholeskyOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  configureSolverThreads();
  auto& c = impl_->llt.cholmod();
  switch (options_.ordering) {
    case FillOrdering::Amd:
      c.nmethods = 1;
      c.method[0].ordering = CHOLMOD_AMD;
      break;
    case FillOrdering::Metis:
      c.nmethods = 1;
      c.method[0].ordering = CHOLMOD_METIS;
      break;
    case FillOrdering::CholmodDefault:
      break;
  }
  c.postorder = 1;
  if (!options_.supernodal) c.supernodal = CHOLMOD_SIMPLICIAL;
  c.print = 0;  // CHOLMOD would printf "not positive definite" warnings; errors come back as exceptions

}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

bool SparseCholesky::analyzed() const { return impl_->analyzed; }

void SparseCholesky::requireFactorized(Eigen::Index rows) const {
  if (!impl_->factorized) throw InvalidRequestError("sparse Cholesky: solve called without a successful factorization");
  if (rows != impl_->llt.rows())
    throw InvalidRequestError("sparse Cholesky: right-hand side has " + std::to_string(rows) + " rows, matrix has " +
                              std::to_string(impl_->llt.rows()));
}

void SparseCholesky::analyzePattern(const Eigen::SparseMatrix<double>& A) {
  const auto t0 = std::chrono::steady_clock::now();
  {
    InlineOpenMPScope scope(options_.inlineOpenMP, stats_);
    impl_->llt.analyzePattern(A);
  }
  if (impl_->llt.info() != Eigen::Success) throw NumericalError("sparse Cholesky: symbolic analysis failed");
  impl_->analyzed = true;
  stats_.analyzeSeconds += secondsSince(t0);
  ++stats_.analyzeCount;
}

void SparseCholesky::factorize(const Eigen::SparseMatrix<double>& A) {
  if (!impl_->analyzed) analyzePattern(A);
  const auto t0 = std::chrono::steady_clock::now();
  {
    InlineOpenMPScope scope(options_.inlineOpenMP, stats_);
    SerialBlasScope blas(options_.serialBlas);
    impl_->llt.factorize(A);
  }
  impl_->factorized = impl_->llt.info() == Eigen::Success;
  if (!impl_->factorized)
    throw NumericalError("sparse Cholesky: matrix is not positive definite (degenerate or inverted triangles?)");
  stats_.factorSeconds += secondsSince(t0);
  ++stats_.factorCount;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) {
  requireFactorized(b.size());
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::VectorXd x;
  {
    InlineOpenMPScope scope(options_.inlineOpenMP, stats_);
    SerialBlasScope blas(options_.serialBlas);
    x = impl_->llt.solve(b);
  }
  if (impl_->llt.info() != Eigen::Success || !x.allFinite())
    throw NumericalError("sparse Cholesky: solve produced non-finite values");
  stats_.solveSeconds += secondsSince(t0);
  ++stats_.solveCount;
  return x;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& B) {
  requireFactorized(B.rows());
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::MatrixXd X;
  {
    InlineOpenMPScope scope(options_.inlineOpenMP, stats_);
    SerialBlasScope blas(options_.serialBlas);
    X = impl_->llt.solve(B);
  }
  if (impl_->llt.info() != Eigen::Success || !X.allFinite())
    throw NumericalError("sparse Cholesky: solve produced non-finite values");
  stats_.solveSeconds += secondsSince(t0);
  ++stats_.solveCount;
  return X;
}

}  // namespace conformod
