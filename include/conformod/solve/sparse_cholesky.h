#pragma once
/// \file sparse_cholesky.h
/// Sparse Cholesky factorization of symmetric positive-definite matrices with CHOLMOD (supernodal),
/// separating the symbolic analysis (done once per sparsity pattern) from the numeric factorization.

#include <Eigen/Core>
#include <Eigen/SparseCore>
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
};

/// Puts CHOLMOD's BLAS (OpenBLAS) and OpenMP on the calling thread: on small machines their thread
/// start-up costs more than it saves for the matrix sizes met here. Idempotent; called by SparseCholesky.
void configureSolverThreads();

class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  /// Symbolic analysis (fill-reducing ordering, supernodes) of the pattern of A (#n by #n, symmetric;
  /// both triangles stored, explicit zeros count as structural entries).
  void analyzePattern(const Eigen::SparseMatrix<double>& A);
  /// Numeric factorization; A must have the analysed pattern. Analyses first if nothing was analysed.
  /// \throw NumericalError if A is not positive definite.
  void factorize(const Eigen::SparseMatrix<double>& A);
  /// Solves A x = b with the last factorization. \throw NumericalError on non-finite results.
  Eigen::VectorXd solve(const Eigen::VectorXd& b);
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B);

  bool analyzed() const;
  const FactorizationStats& stats() const { return stats_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  FactorizationStats stats_;
};

}  // namespace conformod
