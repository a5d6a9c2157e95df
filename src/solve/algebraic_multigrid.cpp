#include "conformod/solve/algebraic_multigrid.h"

#include <Eigen/SparseCholesky>
#include <cmath>

#include "conformod/errors.h"

namespace conformod {
namespace {

using SpMat = Eigen::SparseMatrix<double>;

/// Aggregates of the strength graph (the standard three passes of Vaněk et al., section 4): whole strong
/// neighbourhoods first, then leftover unknowns join a neighbouring aggregate, the rest form new ones.
/// Unknowns without strong neighbours get -1 (no coarse unknown: the smoother handles them).
std::vector<int> aggregate(const SpMat& A, double theta, int& count) {
  const int n = static_cast<int>(A.rows());
  Eigen::VectorXd d = A.diagonal().cwiseAbs();
  std::vector<int> strongBegin(n + 1, 0), strong;
  strong.reserve(A.nonZeros());
  for (int i = 0; i < n; ++i) {
    for (SpMat::InnerIterator it(A, i); it; ++it) {
      const int j = static_cast<int>(it.row());
      if (j != i && std::abs(it.value()) >= theta * std::sqrt(d[i] * d[j])) strong.push_back(j);
    }
    strongBegin[i + 1] = static_cast<int>(strong.size());
  }
  constexpr int kFree = -1, kIsolated = -2;
  std::vector<int> agg(n, kFree);
  count = 0;
  for (int i = 0; i < n; ++i) {  // pass 1: unknowns whose strong neighbourhood is still free
    if (agg[i] != kFree) continue;
    if (strongBegin[i] == strongBegin[i + 1]) {
      agg[i] = kIsolated;
      continue;
    }
    bool allFree = true;
    for (int k = strongBegin[i]; k < strongBegin[i + 1] && allFree; ++k) allFree = agg[strong[k]] == kFree;
    if (!allFree) continue;
    agg[i] = count;
    for (int k = strongBegin[i]; k < strongBegin[i + 1]; ++k) agg[strong[k]] = count;
    ++count;
  }
  const std::vector<int> first = agg;
  for (int i = 0; i < n; ++i) {  // pass 2: join the aggregate of the strongest neighbour aggregated in pass 1
    if (agg[i] != kFree) continue;
    double best = -1;
    for (SpMat::InnerIterator it(A, i); it; ++it) {
      const int j = static_cast<int>(it.row());
      if (j != i && first[j] >= 0 && std::abs(it.value()) >= theta * std::sqrt(d[i] * d[j]) &&
          std::abs(it.value()) > best) {
        best = std::abs(it.value());
        agg[i] = first[j];
      }
    }
  }
  for (int i = 0; i < n; ++i) {  // pass 3: what is left forms aggregates with its free strong neighbours
    if (agg[i] != kFree) continue;
    agg[i] = count;
    for (int k = strongBegin[i]; k < strongBegin[i + 1]; ++k)
      if (agg[strong[k]] == kFree) agg[strong[k]] = count;
    ++count;
  }
  for (int& a : agg)
    if (a == kIsolated) a = -1;
  return agg;
}

/// Largest eigenvalue of D⁻¹A (power iteration; an estimate slightly below the truth).
double spectralRadiusOfJacobi(const SpMat& A, const Eigen::VectorXd& invDiag) {
  Eigen::VectorXd x(A.rows());
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = 1.0 + 0.5 * std::sin(1.7 * static_cast<double>(i));
  double rho = 1;
  for (int k = 0; k < 15; ++k) {
    Eigen::VectorXd y = invDiag.asDiagonal() * (A * x);
    const double norm = y.norm(), xNorm = x.norm();
    if (!(norm > 0)) break;
    rho = norm / xNorm;
    x = y / norm;
  }
  return rho;
}

/// One Gauss–Seidel sweep on A x = b (forward or backward); A symmetric, so column i is row i.
void gaussSeidel(const SpMat& A, const Eigen::VectorXd& invDiag, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                 bool forward) {
  const int n = static_cast<int>(A.rows());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* value = A.valuePtr();
  for (int s = 0; s < n; ++s) {
    const int i = forward ? s : n - 1 - s;
    double sum = b[i];
    for (int k = outer[i]; k < outer[i + 1]; ++k)
      if (inner[k] != i) sum -= value[k] * x[inner[k]];
    x[i] = sum * invDiag[i];
  }
}

}  // namespace

struct SmoothedAggregationMultigrid::Impl {
  struct Level {
    SpMat A, P;  // restriction: Pᵀ (not stored)
    Eigen::VectorXd invDiag;
  };
  std::vector<Level> levels;
  Eigen::SimplicialLLT<SpMat> coarse;

  void cycle(std::size_t l, const Eigen::VectorXd& b, Eigen::VectorXd& x) const {
    const Level& L = levels[l];
    if (l + 1 == levels.size()) {
      x = coarse.solve(b);
      return;
    }
    x.setZero(b.size());
    gaussSeidel(L.A, L.invDiag, b, x, true);
    const Eigen::VectorXd coarseB = L.P.transpose() * (b - L.A * x);
    Eigen::VectorXd coarseX;
    cycle(l + 1, coarseB, coarseX);
    x += L.P * coarseX;
    gaussSeidel(L.A, L.invDiag, b, x, false);
  }
};

SmoothedAggregationMultigrid::SmoothedAggregationMultigrid(SpMat A, const MultigridOptions& options)
    : impl_(std::make_unique<Impl>()) {
  A.makeCompressed();
  impl_->levels.reserve(options.maxLevels);  // no reallocation: moved levels would be copies for a while
  impl_->levels.push_back({std::move(A), {}, {}});
  for (;;) {
    Impl::Level& L = impl_->levels.back();
    const Eigen::VectorXd diag = L.A.diagonal();
    if (!(diag.minCoeff() > 0)) throw NumericalError("multigrid: the matrix has a non-positive diagonal entry");
    L.invDiag = diag.cwiseInverse();
    const int n = static_cast<int>(L.A.rows());
    if (n <= options.coarsestSize || static_cast<int>(impl_->levels.size()) >= options.maxLevels) break;
    int count = 0;
    const std::vector<int> agg = aggregate(L.A, options.strengthThreshold, count);
    if (count == 0 || count > n * 0.8) break;  // no real coarsening: solve directly here
    // Tentative prolongator (constants per aggregate), smoothed by one damped Jacobi step: P = (I − ω D⁻¹A) P0.
    SpMat P0(n, count);  // compressed columns written directly (inserting would move the storage per overflow)
    {
      std::vector<int> size(count, 0);
      for (int a : agg)
        if (a >= 0) ++size[a];
      int* outer = P0.outerIndexPtr();
      outer[0] = 0;
      for (int a = 0; a < count; ++a) outer[a + 1] = outer[a] + size[a];
      P0.resizeNonZeros(outer[count]);
      std::vector<int> fill(outer, outer + count);
      for (int i = 0; i < n; ++i)
        if (agg[i] >= 0) {
          P0.innerIndexPtr()[fill[agg[i]]] = i;
          P0.valuePtr()[fill[agg[i]]++] = 1.0;
        }
    }
    const double omega = 4.0 / (3.0 * spectralRadiusOfJacobi(L.A, L.invDiag));
    SpMat P = L.A * P0;
    P = L.invDiag.asDiagonal() * P;
    P = P0 - omega * P;
    P0.resize(0, 0);
    P.prune(0.0);
    P.makeCompressed();
    SpMat coarseA = SpMat(P.transpose()) * SpMat(L.A * P);
    coarseA.makeCompressed();
    L.P = std::move(P);
    impl_->levels.push_back({std::move(coarseA), {}, {}});
  }
  impl_->coarse.compute(impl_->levels.back().A);
  if (impl_->coarse.info() != Eigen::Success)
    throw NumericalError("multigrid: the coarsest level is not positive definite");
}

SmoothedAggregationMultigrid::~SmoothedAggregationMultigrid() = default;
SmoothedAggregationMultigrid::SmoothedAggregationMultigrid(SmoothedAggregationMultigrid&&) noexcept = default;
SmoothedAggregationMultigrid& SmoothedAggregationMultigrid::operator=(SmoothedAggregationMultigrid&&) noexcept = default;

void SmoothedAggregationMultigrid::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const { impl_->cycle(0, r, z); }
const SpMat& SmoothedAggregationMultigrid::matrix() const { return impl_->levels.front().A; }
int SmoothedAggregationMultigrid::levels() const { return static_cast<int>(impl_->levels.size()); }

}  // namespace conformod
