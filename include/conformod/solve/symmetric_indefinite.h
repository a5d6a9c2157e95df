#pragma once
/// \file symmetric_indefinite.h
/// Sparse symmetric *indefinite* solves (the exact stage of the circle-domain flow, geometry/yamabe_flow.h).
/// CHOLMOD's simplicial L D Lᵀ is fast and reuses its symbolic analysis, but it does not pivot: a near-zero pivot
/// gives a large element growth and an inaccurate solve without any error. Every solve is therefore checked by its
/// normwise backward error η = max_k ‖A x_k − b_k‖∞ / (‖A‖∞ ‖x_k‖∞ + ‖b_k‖∞) (Rigal–Gaches), which a backward-stable
/// solve keeps at a small multiple of the unit roundoff; when η exceeds `backwardErrorTolerance` (or a pivot is
/// exactly zero) the factorization is redone with partial pivoting (Eigen's SparseLU), which handles near-singular
/// pivots, and the solve repeated.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>

namespace conformod {

struct IndefiniteSolverOptions {
  /// L D Lᵀ solves whose normwise backward error exceeds this are redone with pivoting.
  double backwardErrorTolerance = 1e-10;
};

class SymmetricIndefiniteSolver {
 public:
  explicit SymmetricIndefiniteSolver(const IndefiniteSolverOptions& options = {});
  ~SymmetricIndefiniteSolver();
  SymmetricIndefiniteSolver(SymmetricIndefiniteSolver&&) noexcept;
  SymmetricIndefiniteSolver& operator=(SymmetricIndefiniteSolver&&) noexcept;

  /// Symbolic analysis of the pattern of A (#n by #n, symmetric, both triangles stored).
  void analyzePattern(const Eigen::SparseMatrix<double>& A);
  /// Numeric L D Lᵀ factorization; A must have the analysed pattern (analyses first if nothing was). A is kept
  /// (copied) for the backward-error check and a possible pivoting refactorization.
  void factorize(const Eigen::SparseMatrix<double>& A);
  /// Solves A X = B (#n by k) with the last factorization, falling back to pivoting LU as described above.
  /// \throw NumericalError if A is singular also for the pivoting factorization, or the result is not finite.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& B);

  bool analyzed() const;
  /// Factorizations redone with pivoting since construction.
  int pivotingFallbacks() const { return fallbacks_; }
  /// Normwise backward error of the last solve (after any fallback).
  double lastBackwardError() const { return lastBackwardError_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  IndefiniteSolverOptions options_;
  int fallbacks_ = 0;
  double lastBackwardError_ = 0;
};

}  // namespace conformod
