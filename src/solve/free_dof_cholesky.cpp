#include "free_dof_cholesky.h"

#include <string>

#include "conformod/errors.h"
#include "conformod/solve/lagrange_elements.h"

namespace conformod::detail {
namespace {

CholeskyOptions thinAware() {
  CholeskyOptions o;
  o.simplicialWhenThin = true;
  return o;
}

}  // namespace

FreeDofCholesky::FreeDofCholesky(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                                 const std::vector<char>& isFixed)
    : mesh_(mesh), lengths_(lengths), order_(order), isFixed_(isFixed), cholesky_(thinAware()) {
  const int n = lagrangeDofCount(mesh, order);
  if (static_cast<int>(isFixed.size()) != n)
    throw InvalidRequestError("free-dof Cholesky: the fixed flags do not match the operator");
  std::vector<int> blockOf(n, -1);
  for (int d = 0; d < n; ++d)
    if (!isFixed[d]) blockOf[d] = static_cast<int>(freeDofs_.size()), freeDofs_.push_back(d);
  if (freeDofs_.empty()) return;
  block_ = lagrangeStiffnessBlock(mesh, lengths, order, blockOf, static_cast<int>(freeDofs_.size()), /*lowerOnly=*/true);
  cholesky_.analyzePattern(block_);
}

double FreeDofCholesky::matrixBytes(double nonZeros, double dofs, double allDofs, bool supernodal) {
  // The block (a value and a row index an entry, a column start a dof); CHOLMOD's permuted transpose while it
  // factorizes, and for supernodal factors its transpose back; the solve's right-hand side, CHOLMOD's solution and
  // work vectors (4 of the free dofs), and the load K·u and the flags over all dofs.
  const double copies = supernodal ? 3 : 2;
  return copies * (12.0 * nonZeros + 4.0 * dofs) + 32.0 * dofs + 9.0 * allDofs;
}

double FreeDofCholesky::memoryEstimate() const {
  if (freeDofs_.empty()) return 0;
  return matrixBytes(static_cast<double>(block_.nonZeros()), static_cast<double>(freeDofs_.size()),
                     static_cast<double>(isFixed_.size()), cholesky_.supernodalFactor()) +
         cholesky_.factorBytes();
}

Eigen::VectorXd FreeDofCholesky::solve(Eigen::VectorXd values, const Eigen::VectorXd& c) {
  const int n = static_cast<int>(isFixed_.size());
  if (values.size() != n || (c.size() != 0 && c.size() != n))
    throw InvalidRequestError("free-dof Cholesky: argument sizes do not match the operator");
  for (int d = 0; d < n; ++d)
    if (!isFixed_[d]) values[d] = 0;
  if (freeDofs_.empty()) return values;
  // Minimising uᵀKu + 2uᵀc with u = values at fixed dofs: K_ff u_f = −c_f − K_f,fixed·u_fixed.
  Eigen::VectorXd load;
  applyLagrangeStiffness(mesh_, lengths_, order_, values, load);
  const int m = static_cast<int>(freeDofs_.size());
  Eigen::VectorXd rhs(m);
  for (int k = 0; k < m; ++k) rhs[k] = -load[freeDofs_[k]] - (c.size() ? c[freeDofs_[k]] : 0.0);
  load = Eigen::VectorXd();
  cholesky_.factorize(block_);
  block_ = Eigen::SparseMatrix<double>();  // one solve per analysis: the block is not needed again
  const Eigen::VectorXd x = cholesky_.solve(rhs);
  for (int k = 0; k < m; ++k) values[freeDofs_[k]] = x[k];
  return values;
}

}  // namespace conformod::detail
