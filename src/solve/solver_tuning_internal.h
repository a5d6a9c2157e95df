#pragma once
// Between the solver (solver_tuning.cpp, sparse_cholesky.cpp) and the GOMP_parallel interposer
// (interposer/gomp_parallel.cpp, linked only into programs that opt in).

namespace conformod {
struct FactorizationStats;
}

namespace conformod::detail {

/// The interposer announces itself once, at load time.
void registerOpenMPInterposer();

/// For the interposer: true while the calling thread is inside a tuned SparseCholesky call, i.e. the region may run
/// inline; counts the region.
bool inlineThisOpenMPRegion();

/// Marks the calling thread as inside CHOLMOD for the scope's lifetime when `enabled` and the tuning is on; adds
/// the regions inlined meanwhile to stats.inlinedOpenMPRegions.
class InlineOpenMPScope {
 public:
  InlineOpenMPScope(bool enabled, FactorizationStats& stats);
  ~InlineOpenMPScope();
  InlineOpenMPScope(const InlineOpenMPScope&) = delete;
  InlineOpenMPScope& operator=(const InlineOpenMPScope&) = delete;

 private:
  bool enabled_;
  FactorizationStats& stats_;
  long long regionsBefore_ = 0;
};

/// OpenBLAS on one thread while at least one scope (`enabled`, tuning on) is alive in the process; the previous
/// setting is restored when the last one ends.
class SerialBlasScope {
 public:
  explicit SerialBlasScope(bool enabled);
  ~SerialBlasScope();
  SerialBlasScope(const SerialBlasScope&) = delete;
  SerialBlasScope& operator=(const SerialBlasScope&) = delete;

 private:
  bool enabled_;
};

}  // namespace conformod::detail
