#pragma once
// One harmonic problem of lagrange_elements.h by Cholesky on its free dofs alone (LagrangeHarmonicSolver's
// direct path when the whole stiffness matrix and its reduced copy would not fit; iterative_harmonic.h).

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "conformod/mesh/surface_mesh.h"
#include "conformod/solve/sparse_cholesky.h"

namespace conformod::detail {

/// The block of K on the free dofs, lower triangle only, assembled from the faces for this problem, and its symbolic
/// analysis (AMD; simplicial or supernodal as CHOLMOD's flop count says). The fixed dofs' values enter the
/// right-hand side through K applied face by face, so no mesh-sized matrix but the block, CHOLMOD's permuted copy of
/// it and the factor is ever held, and nothing of it outlives the solve.
class FreeDofCholesky {
 public:
  /// Assembles and analyses. \param isFixed #dofs flags (lagrangeDofCount).
  FreeDofCholesky(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order, const std::vector<char>& isFixed);
  /// Bytes the solve will hold at its peak besides its arguments: the block, CHOLMOD's permuted copies of it while
  /// it factorizes, the factor (exact, from the analysis) and the solve's vectors.
  double memoryEstimate() const;
  /// HarmonicSolver::solve's problem (values: #dofs, read at fixed dofs; c: #dofs or empty), its storage reused for
  /// the result. \throw NumericalError if the block is not positive definite.
  Eigen::VectorXd solve(Eigen::VectorXd values, const Eigen::VectorXd& c);
  const FactorizationStats& stats() const { return cholesky_.stats(); }

  /// The per-problem bytes besides the factor, for nonZeros stored entries of the lower block and `dofs` unknowns
  /// of a problem on `allDofs` dofs.
  static double matrixBytes(double nonZeros, double dofs, double allDofs, bool supernodal);

 private:
  const SurfaceMesh& mesh_;
  const Eigen::VectorXd& lengths_;
  int order_;
  std::vector<char> isFixed_;
  std::vector<int> freeDofs_;  // block row → dof
  Eigen::SparseMatrix<double> block_;
  SparseCholesky cholesky_;
};

}  // namespace conformod::detail
