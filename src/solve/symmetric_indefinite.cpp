#include "conformod/solve/symmetric_indefinite.h"

#include <Eigen/CholmodSupport>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "conformod/errors.h"

namespace conformod {

struct SymmetricIndefiniteSolver::Impl {
  Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
  bool analyzed = false;
  bool ldltOk = false;
  Eigen::SparseMatrix<double> A;
  double normA = 0;  ///< ‖A‖∞
};

SymmetricIndefiniteSolver::SymmetricIndefiniteSolver(const IndefiniteSolverOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  impl_->ldlt.cholmod().print = 0;  // library code stays silent; failures surface as exceptions
}
SymmetricIndefiniteSolver::~SymmetricIndefiniteSolver() = default;
SymmetricIndefiniteSolver::SymmetricIndefiniteSolver(SymmetricIndefiniteSolver&&) noexcept = default;
SymmetricIndefiniteSolver& SymmetricIndefiniteSolver::operator=(SymmetricIndefiniteSolver&&) noexcept = default;

bool SymmetricIndefiniteSolver::analyzed() const { return impl_->analyzed; }

void SymmetricIndefiniteSolver::analyzePattern(const Eigen::SparseMatrix<double>& A) {
  impl_->ldlt.analyzePattern(A);
  impl_->analyzed = true;
}

void SymmetricIndefiniteSolver::factorize(const Eigen::SparseMatrix<double>& A) {
  if (!impl_->analyzed) analyzePattern(A);
  impl_->A = A;
  impl_->normA = 0;
  for (int j = 0; j < A.outerSize(); ++j) {  // symmetric: column sums are row sums
    double s = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it) s += std::abs(it.value());
    impl_->normA = std::max(impl_->normA, s);
  }
  impl_->ldlt.factorize(A);
  impl_->ldltOk = impl_->ldlt.info() == Eigen::Success;  // an exactly zero pivot
}

namespace {

double backwardError(const Eigen::SparseMatrix<double>& A, double normA, const Eigen::MatrixXd& X,
                     const Eigen::MatrixXd& B) {
  if (!X.allFinite()) return std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd R = A * X - B;
  double eta = 0;
  for (Eigen::Index k = 0; k < B.cols(); ++k) {
    const double denom = normA * X.col(k).lpNorm<Eigen::Infinity>() + B.col(k).lpNorm<Eigen::Infinity>();
    const double r = R.col(k).lpNorm<Eigen::Infinity>();
    if (r > 0) eta = std::max(eta, denom > 0 ? r / denom : std::numeric_limits<double>::infinity());
  }
  return eta;
}

}  // namespace

Eigen::MatrixXd SymmetricIndefiniteSolver::solve(const Eigen::MatrixXd& B) {
  if (impl_->A.rows() != B.rows()) throw InvalidRequestError("indefinite solve: no factorization of this size");
  Eigen::MatrixXd X;
  if (impl_->ldltOk) {
    X = impl_->ldlt.solve(B);
    lastBackwardError_ = backwardError(impl_->A, impl_->normA, X, B);
    if (lastBackwardError_ <= options_.backwardErrorTolerance) return X;
  }
  // A (near-)zero pivot: factor again with partial pivoting.
  ++fallbacks_;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
  impl_->A.makeCompressed();
  lu.compute(impl_->A);
  if (lu.info() != Eigen::Success)
    throw NumericalError("indefinite solve: the matrix is singular (pivoting LU failed: " + lu.lastErrorMessage() + ")");
  X = lu.solve(B);
  lastBackwardError_ = backwardError(impl_->A, impl_->normA, X, B);
  if (!X.allFinite()) throw NumericalError("indefinite solve: the solution is not finite");
  return X;
}

}  // namespace conformod
