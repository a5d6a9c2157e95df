#pragma once
/// \file solver_tuning.h
/// One process-wide switch for the sparse solver's process-level tuning (docs/performance.md "Solver tuning"). While it is on,
/// a SparseCholesky inside CHOLMOD
/// - runs CHOLMOD's OpenMP regions inline on the calling thread, when the GOMP_parallel interposer
///   (target conformod::solver_tuning) is linked into the program: libgomp's entry point is then this library's;
/// - holds OpenBLAS at one thread (a process-wide setting, restored when the last solver leaves CHOLMOD);
/// and SuiteSparse's allocation hooks ask for transparent huge pages on blocks of 4 MiB or more. The library's
/// only threads are tied to it as well: energy enclosures of large meshes sum on up to 4 threads, and a circle
/// domain's error estimate runs its subdivision and fine hyperbolic solve on one second thread (same numbers).
/// The results are bit-identical either way (tests/test_solver_tuning.cpp); only the time differs.
///
/// Off in the library and the Python module unless a program turns it on; the `conformod` executable turns it on.
/// The environment variable CONFORMOD_SOLVER_TUNING=0 (or 1) sets the starting value and overrides a program's
/// default (applySolverTuningDefault); setSolverTuning itself always takes effect.

namespace conformod {

/// Whether the tuning is on now. Thread-safe.
bool solverTuningEnabled();

/// Turns the tuning on or off for the whole process (also installs or removes the allocation hooks). Call it
/// while no solve runs on another thread; solvers already inside CHOLMOD finish with the setting they started with.
void setSolverTuning(bool enabled);

/// A program's default: CONFORMOD_SOLVER_TUNING when it is set (0: off, anything else: on), else `enabled`.
/// The CLI calls applySolverTuningDefault(true) at start-up.
void applySolverTuningDefault(bool enabled);

/// Threads the library may use for work it can split (at most `wanted`): 1 while the tuning is off, else up to the
/// machine's hardware threads. Energy enclosures of large meshes and a circle domain's side-by-side stages ask here.
int solverTuningThreads(int wanted);

/// True when the GOMP_parallel interposer (conformod::solver_tuning) is linked into this process, i.e. when the
/// tuning can inline CHOLMOD's OpenMP regions. FactorizationStats::inlinedOpenMPRegions shows whether it did.
bool solverTuningInlinesOpenMP();

}  // namespace conformod
