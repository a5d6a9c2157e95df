// The checked symmetric indefinite solve of solve/symmetric_indefinite.h: L D Lᵀ without pivoting, redone with a
// pivoting LU when the backward error shows a near-zero pivot.

#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <vector>

#include "conformod/errors.h"
#include "conformod/solve/symmetric_indefinite.h"

using namespace conformod;

namespace {

/// n copies of the 2 by 2 block [[eps, 1], [1, eps]] (indefinite: eigenvalues eps ± 1) on the diagonal, coupled to
/// the next block by a small symmetric entry so that the ordering cannot split the blocks apart.
Eigen::SparseMatrix<double> blockMatrix(int n, double eps, double coupling) {
  std::vector<Eigen::Triplet<double>> t;
  for (int b = 0; b < n; ++b) {
    const int i = 2 * b;
    t.emplace_back(i, i, eps);
    t.emplace_back(i + 1, i + 1, eps);
    t.emplace_back(i, i + 1, 1.0);
    t.emplace_back(i + 1, i, 1.0);
    if (b + 1 < n) {
      t.emplace_back(i + 1, i + 2, coupling);
      t.emplace_back(i + 2, i + 1, coupling);
    }
  }
  Eigen::SparseMatrix<double> A(2 * n, 2 * n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

}  // namespace

TEST(SymmetricIndefiniteSolver, TinyPivotsFallBackToPivotingAndStayAccurate) {
  // Without pivoting the first pivot of each block is eps and the second eps − 1/eps: element growth 1/eps, so the
  // L D Lᵀ solution has a relative error ~ u/eps ≈ 1e-3 here. The pivoting LU solves it to rounding.
  const int n = 50;
  const Eigen::SparseMatrix<double> A = blockMatrix(n, 1e-13, 1e-3);
  Eigen::VectorXd xTrue(2 * n);
  for (int i = 0; i < 2 * n; ++i) xTrue[i] = 1.0 + 0.01 * i;
  const Eigen::MatrixXd b = A * xTrue;
  SymmetricIndefiniteSolver solver;
  solver.analyzePattern(A);
  solver.factorize(A);
  const Eigen::MatrixXd x = solver.solve(b);
  EXPECT_EQ(solver.pivotingFallbacks(), 1);
  EXPECT_LT((x.col(0) - xTrue).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(solver.lastBackwardError(), 1e-15);
}

TEST(SymmetricIndefiniteSolver, WellConditionedIndefiniteMatrixUsesLdlt) {
  const int n = 50;
  const Eigen::SparseMatrix<double> A = blockMatrix(n, 0.5, 0.1);  // eigenvalues near 1.5 and −0.5
  Eigen::VectorXd xTrue = Eigen::VectorXd::LinSpaced(2 * n, -1.0, 2.0);
  SymmetricIndefiniteSolver solver;
  solver.factorize(A);
  const Eigen::MatrixXd x = solver.solve(A * xTrue);
  EXPECT_EQ(solver.pivotingFallbacks(), 0);
  EXPECT_LT((x.col(0) - xTrue).cwiseAbs().maxCoeff(), 1e-13);
}

TEST(SymmetricIndefiniteSolver, SingularMatrixThrows) {
  Eigen::SparseMatrix<double> A = blockMatrix(3, 1.0, 0.0);  // blocks [[1, 1], [1, 1]]: singular
  SymmetricIndefiniteSolver solver;
  solver.factorize(A);
  EXPECT_THROW(solver.solve(Eigen::MatrixXd::Ones(6, 1)), NumericalError);
}
