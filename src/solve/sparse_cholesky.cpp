#include "conformod/solve/sparse_cholesky.h"

#include <Eigen/CholmodSupport>
#include <chrono>
#include <dlfcn.h>
#include <mutex>

#include "conformod/errors.h"

namespace conformod {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void configureSolverThreads() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Looked up at run time: the BLAS behind libblas.so.3 is chosen by Debian's alternatives system.
    using SetThreads = void (*)(int);
    if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(1);
    if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "omp_set_num_threads"))) f(1);
  });
}

struct SparseCholesky::Impl {
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
  bool analyzed = false;
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {
  configureSolverThreads();
  // AMD only: METIS/NESDIS orderings cost more than they save at these sizes.
  auto& c = impl_->llt.cholmod();
  c.nmethods = 1;
  c.method[0].ordering = CHOLMOD_AMD;
  c.postorder = 1;
}
SparseCholesky::~SparseCholesky() = default;
SparseCholesky::SparseCholesky(SparseCholesky&&) noexcept = default;
SparseCholesky& SparseCholesky::operator=(SparseCholesky&&) noexcept = default;

bool SparseCholesky::analyzed() const { return impl_->analyzed; }

void SparseCholesky::analyzePattern(const Eigen::SparseMatrix<double>& A) {
  const auto t0 = std::chrono::steady_clock::now();
  impl_->llt.analyzePattern(A);
  if (impl_->llt.info() != Eigen::Success) throw NumericalError("sparse Cholesky: symbolic analysis failed");
  impl_->analyzed = true;
  stats_.analyzeSeconds += secondsSince(t0);
  ++stats_.analyzeCount;
}

void SparseCholesky::factorize(const Eigen::SparseMatrix<double>& A) {
  if (!impl_->analyzed) analyzePattern(A);
  const auto t0 = std::chrono::steady_clock::now();
  impl_->llt.factorize(A);
  if (impl_->llt.info() != Eigen::Success)
    throw NumericalError("sparse Cholesky: matrix is not positive definite (degenerate or inverted triangles?)");
  stats_.factorSeconds += secondsSince(t0);
  ++stats_.factorCount;
}

Eigen::VectorXd SparseCholesky::solve(const Eigen::VectorXd& b) {
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::VectorXd x = impl_->llt.solve(b);
  if (impl_->llt.info() != Eigen::Success || !x.allFinite())
    throw NumericalError("sparse Cholesky: solve produced non-finite values");
  stats_.solveSeconds += secondsSince(t0);
  ++stats_.solveCount;
  return x;
}

Eigen::MatrixXd SparseCholesky::solve(const Eigen::MatrixXd& B) {
  const auto t0 = std::chrono::steady_clock::now();
  Eigen::MatrixXd X = impl_->llt.solve(B);
  if (impl_->llt.info() != Eigen::Success || !X.allFinite())
    throw NumericalError("sparse Cholesky: solve produced non-finite values");
  stats_.solveSeconds += secondsSince(t0);
  ++stats_.solveCount;
  return X;
}

}  // namespace conformod
