#pragma once
/// \file sparse_cholesky.h
/// Sparse Cholesky factorization of symmetric positive-definite matrices with CHOLMOD (supernodal),
/// separating the symbolic analysis (done once per sparsity pattern) from the numeric factorization.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <memory>

namespace conformod {

/// Time spent and work done by a SparseCholesky, for result diagnostics and benchmarks.
struct FactorizationStats {
  double analyzeSeconds = 0;
  double factorSeconds = 0;
  double solveSeconds = 0;
  int analyzeCount = 0;
  int factorCount = 0;
  int solveCount = 0;
  /// CHOLMOD OpenMP regions run on the calling thread (CholeskyOptions::inlineOpenMP). 0 after a supernodal
  /// factorization means the fast path is not active: tuning off, or the interposer not linked (solver_tuning.h).
  long long inlinedOpenMPRegions = 0;
  /// Iterative solves (iterative_harmonic.h): count, conjugate-gradient iterations in all, the largest estimated
  /// relative energy excess of a returned function over its discrete minimum, and the deepest multigrid hierarchy.
  int cgSolves = 0;
  int cgIterations = 0;
  double cgRelativeEnergyExcess = 0;
  int multigridLevels = 0;
  /// LinearSolver::Auto (iterative_harmonic.h): the direct solver's memory as estimated before choosing, in bytes
  /// (0: not estimated).
  double directMemoryEstimate = 0;
  /// Stiffness matrices or blocks of them assembled from the faces (LagrangeHarmonicSolver, IterativeHarmonicSolver).
  int assemblies = 0;

  FactorizationStats& operator+=(const FactorizationStats& o) {
    analyzeSeconds += o.analyzeSeconds;
    factorSeconds += o.factorSeconds;
    solveSeconds += o.solveSeconds;
    analyzeCount += o.analyzeCount;
    factorCount += o.factorCount;
    solveCount += o.solveCount;
    inlinedOpenMPRegions += o.inlinedOpenMPRegions;
    cgSolves += o.cgSolves;
    cgIterations += o.cgIterations;
    cgRelativeEnergyExcess = std::max(cgRelativeEnergyExcess, o.cgRelativeEnergyExcess);
    multigridLevels = std::max(multigridLevels, o.multigridLevels);
    directMemoryEstimate = std::max(directMemoryEstimate, o.directMemoryEstimate);
    assemblies += o.assemblies;
    return *this;
  }
};

/// Fill-reducing ordering of the symbolic analysis.
enum class FillOrdering {
  Amd,            ///< approximate minimum degree: the fastest analysis; on meshes ~10% more fill than METIS
  Metis,          ///< nested dissection (METIS): less fill, but ~10x the analysis time at 100K+ vertices
  CholmodDefault, ///< CHOLMOD's choice: AMD, then also METIS when AMD's fill looks poor
};

struct CholeskyOptions {
  FillOrdering ordering = FillOrdering::Amd;
  bool supernodal = true;   ///< false: CHOLMOD's simplicial factorization (no BLAS, no OpenMP); slower here
  /// With `supernodal`: CHOLMOD chooses by the analysis, simplicial (LLᵀ) when the factorization's flops per factor
  /// nonzero are below its switch (40), i.e. when the supernodes would be thin, as around a hub vertex, whose row
  /// joins every supernode: a fan's relaxed supernodes hold 3x the simplicial factor's entries (bench/RESULTS.md).
  bool simplicialWhenThin = false;
  /// While the process-wide solver tuning is on (solver_tuning.h; off in the library unless a program turns it on):
  /// run CHOLMOD's OpenMP regions inline on the calling thread (about 3x faster factorization on small machines;
  /// needs the conformod::solver_tuning interposer linked in). false: libgomp as stock whatever the switch says.
  bool inlineOpenMP = true;
  /// While the tuning is on: OpenBLAS on the calling thread during factorize/solve. Its thread count is
  /// process-wide, so it is 1 while any such SparseCholesky is inside CHOLMOD and is restored afterwards.
  bool serialBlas = true;
};

/// Applies the allocation part of the solver tuning (solver_tuning.h) when it is on: if SuiteSparse's hooks
/// (SuiteSparse_config) are still the C library's malloc/calloc, they are replaced by ones that also ask for
/// transparent huge pages on blocks of 4 MiB or more (same memory, released by the same free). Idempotent and
/// thread-safe; called by every SparseCholesky and by the flows, which use CHOLMOD directly.
void configureSolverThreads();

class SparseCholesky {
 public:
  SparseCholesky();
  explicit SparseCholesky(const CholeskyOptions& options);
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  /// Symbolic analysis (fill-reducing ordering, supernodes) of the pattern of A (#n by #n, symmetric;
  /// both triangles stored, explicit zeros count as structural entries).
  void analyzePattern(const Eigen::SparseMatrix<double>& A);
  /// Numeric factorization; A must have the analysed pattern. Analyses first if nothing was analysed.
  /// \throw NumericalError if A is not positive definite.
  void factorize(const Eigen::SparseMatrix<double>& A);
  /// Solves A x = b with the last factorization (b: #n, or #n by k).
  /// \throw InvalidRequestError without a successful factorization or if b has the wrong size;
  /// \throw NumericalError on non-finite results.
  Eigen::VectorXd solve(const Eigen::VectorXd& b);
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B);

  bool analyzed() const;
  /// Bytes the numeric factor will take, from the symbolic analysis (exact for the supernodal factor: its
  /// values and integer parts). \throw InvalidRequestError before analyzePattern.
  double factorBytes() const;
  /// Whether the analysed factor is supernodal (else simplicial). \throw InvalidRequestError before analyzePattern.
  bool supernodalFactor() const;
  const FactorizationStats& stats() const { return stats_; }
  const CholeskyOptions& options() const { return options_; }

 private:
  void requireFactorized(Eigen::Index rows) const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
  FactorizationStats stats_;
  CholeskyOptions options_;
};

}  // namespace conformod
