#include "conformod/solve/sparse_cholesky.h"

#include <Eigen/CholmodSupport>
#include <chrono>
#include <string>

#include "conformod/errors.h"
#include "solver_tuning_internal.h"
#include "../elapsed.h"

// The process-level tuning (inline OpenMP regions, serial BLAS, huge-page hints) is solver_tuning.cpp's; here the
// scopes mark where this class is inside CHOLMOD.

namespace conformod {
namespace {

using detail::InlineOpenMPScope;
using detail::SerialBlasScope;

using detail::secondsSince;

/// Eigen's CHOLMOD wrapper with its factor readable (Eigen keeps it protected): after the symbolic analysis it
/// holds the factor's sizes, before any numeric storage is allocated.
struct ReadableLLT : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> {
  const cholmod_factor* factor() const { return m_cholmodFactor; }
};

}  // namespace

struct SparseCholesky::Impl {
  ReadableLLT llt;
  bool analyzed = false;
  bool factorized = false;
};

SparseCholesky::SparseCholesky() : SparseCholesky(CholeskyOptions{}) {}

SparseCholesky::SparseCholesky(const CholeskyOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  configureSolverThreads();
  auto& c = impl_->llt.cholmod();
  switch (options_.ordering) {
    case FillOrdering::Amd:
      c.nmethods = 1;
      c.method[0].ordering = CHOLMOD_AMD;
      break;
    case FillOrdering::Metis:
      c.nmethods = 1;
      c.method[0].ordering = CHOLMOD_METIS;
      break;
    case FillOrdering::CholmodDefault:
      break;
  }
  c.postorder = 1;
  if (!options_.supernodal) c.supernodal = CHOLMOD_SIMPLICIAL;
  else if (options_.simplicialWhenThin) c.supernodal = CHOLMOD_AUTO, c.final_asis = 0, c.final_ll = 1;
  c.print = 0;  // CHOLMOD would printf "not positive definite" warnings; errors come back as exceptions
}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

bool SparseCholesky::analyzed() const { return impl_->analyzed; }

double SparseCholesky::factorBytes() const {
  const cholmod_factor* L = impl_->analyzed ? impl_->llt.factor() : nullptr;
  if (!L) throw InvalidRequestError("sparse Cholesky: factorBytes called before the symbolic analysis");
  if (L->is_super)  // values, supernode row indices, and per-supernode and per-column integers
    return 8.0 * static_cast<double>(L->xsize) + 4.0 * static_cast<double>(L->ssize) +
           16.0 * static_cast<double>(L->nsuper) + 12.0 * static_cast<double>(L->n);
  return 12.0 * impl_->llt.cholmod().lnz + 24.0 * static_cast<double>(L->n);  // simplicial: a value and a row each
}

bool SparseCholesky::supernodalFactor() const {
  const cholmod_factor* L = impl_->analyzed ? impl_->llt.factor() : nullptr;
  if (!L) throw InvalidRequestError("sparse Cholesky: supernodalFactor called before the symbolic analysis");
  return L->is_super != 0;
}

void SparseCholesky::requireFactorized(Eigen::Index rows) const {
  if (!impl_->factorized) throw InvalidRequestError("sparse Cholesky: solve called without a successful factorization");
  if (rows != impl_->llt.rows())
    throw InvalidRequestError("sparse Cholesky: right-hand side has " + std::to_string(rows) + " rows, matrix has " +
                              std::to_string(impl_->llt.rows()));
}

void SparseCholesky::analyzePattern(const Eigen::SparseMatrix<double>& A) {
  const auto t0 = std::chrono::steady_clock::now();
  {
    InlineOpenMPScope scope(options_.inlineOpenMP, stats_);
    impl_->llt.analyzePattern(A);
  }
  if (impl_->llt.info() != Eigen::Success) throw NumericalError("sparse Cholesky: symbolic analysis failed");
  impl_->analyzed = true;
  stats_.analyzeSeconds += secondsSince(t0);
  ++stats_.analyzeCount;
}

void SparseCholesky::factorize(const Eigen::SparseMatrix<double>& A) {
  if (!impl_->analyzed) analyzePattern(A);
  const auto t0 = std::chrono::steady_clock::now();
  {
    InlineOpenMPScope scope(options_.inlineOpenMP, stats_);
    SerialBlasScope blas(options_.serialBlas);
    impl_->llt.factorize(A);
  }
  impl_->factorized = impl_->llt.info() == Eigen::Success;
  if (!impl_->factorized)
    throw NumericalError("sparse Cholesky: matrix is not positive definite (degenerate or inverted triangles?)");
  stats_.factorSeconds += secondsSince(t0);
  ++stats_.factorCount;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) {
  requireFactorized(b.size());
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::VectorXd x;
  {
    InlineOpenMPScope scope(options_.inlineOpenMP, stats_);
    SerialBlasScope blas(options_.serialBlas);
    x = impl_->llt.solve(b);
  }
  if (impl_->llt.info() != Eigen::Success || !x.allFinite())
    throw NumericalError("sparse Cholesky: solve produced non-finite values");
  stats_.solveSeconds += secondsSince(t0);
  ++stats_.solveCount;
  return x;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& B) {
  requireFactorized(B.rows());
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::MatrixXd X;
  {
    InlineOpenMPScope scope(options_.inlineOpenMP, stats_);
    SerialBlasScope blas(options_.serialBlas);
    X = impl_->llt.solve(B);
  }
  if (impl_->llt.info() != Eigen::Success || !X.allFinite())
    throw NumericalError("sparse Cholesky: solve produced non-finite values");
  stats_.solveSeconds += secondsSince(t0);
  ++stats_.solveCount;
  return X;
}

}  // namespace conformod
