#include "conformod/solve/harmonic.h"

#include "conformod/errors.h"

namespace conformod {

HarmonicSolver::HarmonicSolver(Eigen::SparseMatrix<double> L) : L_(std::move(L)), reduced_(L_) {
  L_.makeCompressed();
  reduced_.makeCompressed();
}

Eigen::VectorXd HarmonicSolver::solve(const std::vector<char>& isFixed, const Eigen::VectorXd& values,
                                      const Eigen::VectorXd& c) {
  return solve(isFixed, Eigen::MatrixXd(values), c.size() ? Eigen::MatrixXd(c) : Eigen::MatrixXd()).col(0);
}

Eigen::MatrixXd HarmonicSolver::solve(const std::vector<char>& isFixed, const Eigen::MatrixXd& values,
                                      const Eigen::MatrixXd& c) {
  const Eigen::Index n = L_.rows(), k = values.cols();
  if (static_cast<Eigen::Index>(isFixed.size()) != n || values.rows() != n ||
      (c.size() != 0 && (c.rows() != n || c.cols() != k)))
    throw InvalidRequestError("harmonic solve: argument sizes do not match the operator");

  Eigen::MatrixXd rhs = c.size() ? Eigen::MatrixXd(-c) : Eigen::MatrixXd::Zero(n, k);
  // Same pattern as L, values overwritten in place so the symbolic analysis stays valid.
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(L_, j), jt(reduced_, j); it; ++it, ++jt) {
      const Eigen::Index i = it.row();
      if (isFixed[i] || isFixed[j]) {
        jt.valueRef() = (i == j) ? 1.0 : 0.0;
        if (isFixed[j] && !isFixed[i]) rhs.row(i) -= it.value() * values.row(j);
      } else {
        jt.valueRef() = it.value();
      }
    }
  }
  for (Eigen::Index v = 0; v < n; ++v)
    if (isFixed[v]) rhs.row(v) = values.row(v);

  if (!cholesky_.analyzed()) cholesky_.analyzePattern(reduced_);
  cholesky_.factorize(reduced_);
  Eigen::MatrixXd u = cholesky_.solve(rhs);
  for (Eigen::Index v = 0; v < n; ++v)
    if (isFixed[v]) u.row(v) = values.row(v);
  return u;
}

double HarmonicSolver::analyzedFactorBytes() {
  if (!cholesky_.analyzed()) cholesky_.analyzePattern(reduced_);
  return cholesky_.factorBytes();
}

double dirichletEnergy(const Eigen::SparseMatrix<double>& L, const Eigen::VectorXd& u) { return u.dot(L * u); }

}  // namespace conformod
