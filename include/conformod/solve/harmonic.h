#pragma once
/// \file harmonic.h
/// Harmonic (Dirichlet / mixed Dirichlet–Neumann) problems for the cotan Laplacian.
/// All problems of one HarmonicSolver share the sparsity pattern of L, so the symbolic analysis is done
/// once and every further problem (other Dirichlet sets included) costs one numeric factorization.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "conformod/solve/sparse_cholesky.h"

namespace conformod {

class HarmonicSolver {
 public:
  /// \param L #V by #V symmetric positive semi-definite operator (e.g. cotanLaplacian), both triangles stored.
  explicit HarmonicSolver(Eigen::SparseMatrix<double> L);

  /// Minimizes uᵀ L u + 2 uᵀ c over u with u_v = values[v] wherever isFixed[v] (natural Neumann elsewhere),
  /// i.e. solves (L u)_v = -c_v at free vertices. `c` may be empty (zero).
  /// \param isFixed #V flags; at least one vertex per component must be fixed.
  /// \param values #V values (read only at fixed vertices).
  /// \return #V solution.
  /// \throw NumericalError if the reduced matrix is not positive definite.
  Eigen::VectorXd solve(const std::vector<char>& isFixed, const Eigen::VectorXd& values,
                        const Eigen::VectorXd& c = Eigen::VectorXd());
  /// The same problem for k right-hand sides at once, with one factorization: column j of the #V by k result
  /// uses column j of `values` and of `c` (#V by k each; `c` may be empty).
  Eigen::MatrixXd solve(const std::vector<char>& isFixed, const Eigen::MatrixXd& values,
                        const Eigen::MatrixXd& c);

  /// Runs the symbolic analysis of L's pattern (once; the solves reuse it) and returns the bytes its numeric
  /// factor will take (SparseCholesky::factorBytes).
  double analyzedFactorBytes();

  const Eigen::SparseMatrix<double>& laplacian() const { return L_; }
  /// Hands the operator over (the solver cannot solve afterwards).
  Eigen::SparseMatrix<double> releaseLaplacian() { return std::move(L_); }
  const FactorizationStats& stats() const { return cholesky_.stats(); }

 private:
  Eigen::SparseMatrix<double> L_;
  Eigen::SparseMatrix<double> reduced_;  // L with fixed rows/columns replaced by identity, same pattern
  SparseCholesky cholesky_;
};

/// Dirichlet energy uᵀ L u = ∫ |∇u|² dA of the P1 function u.
double dirichletEnergy(const Eigen::SparseMatrix<double>& L, const Eigen::VectorXd& u);

}  // namespace conformod
