#include "conformod/solve/algebraic_multigrid.h"

#include <Eigen/SparseCholesky>
#include <algorithm>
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

using RowMat = Eigen::SparseMatrix<double, Eigen::RowMajor>;

/// Rows of P meeting more aggregates than this keep P0's row (not smoothed). A hub vertex of degree d would
/// otherwise give P a row of ~d/3 entries and the Galerkin product a dense d/3 × d/3 block (quadratic set-up time
/// and memory: a fan of 20,001 triangles around one vertex took minutes, one of 1M triangles 23 GB). With every row
/// of P bounded, PᵀAP costs at most kMaxSmoothedRow² operations per nonzero of A, whatever the degrees. Vertices of
/// ordinary meshes (degree ≤ 20 or so) stay below it, so their prolongators are unchanged.
constexpr std::size_t kMaxSmoothedRow = 32;

/// The smoothed prolongator P = (I − ω D⁻¹A) P0, P0 the constants per aggregate, written straight into its
/// compressed rows in two passes over A (pattern, then values): row i of A·P0 sums A's row i (its column, A
/// symmetric) per aggregate. No sparse-matrix products and no second orientation, so P is the only storage
/// (Eigen's products held several matrix-sized temporaries at once: the peak of a whole million-vertex run).
/// Rows meeting more than kMaxSmoothedRow aggregates are P0's (1 at the unknown's aggregate, if any).
RowMat smoothedProlongator(const SpMat& A, const Eigen::VectorXd& invDiag, const std::vector<int>& agg, int count,
                           double omega, int& unsmoothedRows) {
  const int n = static_cast<int>(A.rows());
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* value = A.valuePtr();
  std::vector<int> stamp(count, -1), touched;  // stamp[a] == i: aggregate a already met in row i
  auto rowAggregates = [&](int i) {  // the aggregates of i and its neighbours, ascending; false: P0's row instead
    touched.clear();
    if (agg[i] >= 0) stamp[agg[i]] = i, touched.push_back(agg[i]);
    for (int k = outer[i]; k < outer[i + 1]; ++k) {
      const int a = agg[inner[k]];
      if (a >= 0 && stamp[a] != i) stamp[a] = i, touched.push_back(a);
    }
    if (touched.size() > kMaxSmoothedRow) {
      touched.assign(agg[i] >= 0 ? 1 : 0, agg[i]);
      return false;
    }
    std::sort(touched.begin(), touched.end());
    return true;
  };
  RowMat P(n, count);
  int* pOuter = P.outerIndexPtr();
  pOuter[0] = 0;
  for (int i = 0; i < n; ++i) {
    rowAggregates(i);
    pOuter[i + 1] = pOuter[i] + static_cast<int>(touched.size());
  }
  P.resizeNonZeros(pOuter[n]);
  std::fill(stamp.begin(), stamp.end(), -1);
  std::vector<double> sum(count, 0.0);
  for (int i = 0; i < n; ++i) {
    const bool smoothed = rowAggregates(i);
    int slot = pOuter[i];
    if (!smoothed) {
      ++unsmoothedRows;
      for (int a : touched) P.innerIndexPtr()[slot] = a, P.valuePtr()[slot++] = 1.0;
      continue;
    }
    for (int k = outer[i]; k < outer[i + 1]; ++k)
      if (agg[inner[k]] >= 0) sum[agg[inner[k]]] += value[k];
    for (int a : touched) {
      P.innerIndexPtr()[slot] = a;
      P.valuePtr()[slot++] = (a == agg[i] ? 1.0 : 0.0) - omega * (invDiag[i] * sum[a]);
      sum[a] = 0;
    }
  }
  return P;
}

/// Pᵀ A P (A symmetric, P by rows), exactly symmetric: each entry (I, J), I ≤ J, is summed once and mirrored.
/// Coarse column I: the fine rows i where P has column I (the aggregate's unknowns and their neighbours, by the
/// stencil of P), their neighbours j in A, and the coarse columns of P's row j.
SpMat galerkinProduct(const SpMat& A, const RowMat& P, const std::vector<int>& agg) {
  const int n = static_cast<int>(A.rows()), count = static_cast<int>(P.cols());
  const int *aOuter = A.outerIndexPtr(), *aInner = A.innerIndexPtr();
  const double* aValue = A.valuePtr();
  const int *pOuter = P.outerIndexPtr(), *pInner = P.innerIndexPtr();
  const double* pValue = P.valuePtr();
  std::vector<int> memberBegin(count + 1, 0), member(n);  // the unknowns of each aggregate
  for (int a : agg)
    if (a >= 0) ++memberBegin[a + 1];
  for (int a = 0; a < count; ++a) memberBegin[a + 1] += memberBegin[a];
  {
    std::vector<int> fill(memberBegin.begin(), memberBegin.end() - 1);
    for (int i = 0; i < n; ++i)
      if (agg[i] >= 0) member[fill[agg[i]]++] = i;
  }
  std::vector<double> acc(count, 0.0);
  std::vector<int> seen(count, -1), rowSeen(n, -1), touched, upperBegin(count + 1, 0), upperRow;
  std::vector<double> upperValue;
  for (int I = 0; I < count; ++I) {
    touched.clear();
    auto addRow = [&](int i) {  // fine row i, if P has column I there (and it was not visited for I yet)
      if (rowSeen[i] == I) return;
      rowSeen[i] = I;
      double pi = 0;
      for (int k = pOuter[i]; k < pOuter[i + 1]; ++k)
        if (pInner[k] == I) pi = pValue[k];
      if (pi == 0) return;
      for (int m = aOuter[i]; m < aOuter[i + 1]; ++m) {
        const int j = aInner[m];
        const double v = pi * aValue[m];
        for (int r = pOuter[j]; r < pOuter[j + 1]; ++r) {
          const int J = pInner[r];
          if (J < I) continue;
          if (seen[J] != I) seen[J] = I, touched.push_back(J);
          acc[J] += v * pValue[r];
        }
      }
    };
    for (int k = memberBegin[I]; k < memberBegin[I + 1]; ++k) {
      const int u = member[k];
      addRow(u);
      for (int m = aOuter[u]; m < aOuter[u + 1]; ++m) addRow(aInner[m]);
    }
    std::sort(touched.begin(), touched.end());
    for (int J : touched) {
      if (acc[J] != 0) upperRow.push_back(J), upperValue.push_back(acc[J]);
      acc[J] = 0;
    }
    upperBegin[I + 1] = static_cast<int>(upperRow.size());
  }
  // Mirror: column J holds (I, J) for I < J from the upper part, then its own entries (J' ≥ J) in order.
  SpMat C(count, count);
  int* outer = C.outerIndexPtr();
  std::fill(outer, outer + count + 1, 0);
  for (int I = 0; I < count; ++I)
    for (int k = upperBegin[I]; k < upperBegin[I + 1]; ++k) {
      ++outer[I + 1];
      if (upperRow[k] != I) ++outer[upperRow[k] + 1];
    }
  for (int c = 0; c < count; ++c) outer[c + 1] += outer[c];
  C.resizeNonZeros(outer[count]);
  std::vector<int> fill(outer, outer + count);
  for (int I = 0; I < count; ++I)  // I ascending: the mirrored rows I < J arrive in order before J's own
    for (int k = upperBegin[I]; k < upperBegin[I + 1]; ++k) {
      const int J = upperRow[k];
      if (J != I) {
        C.innerIndexPtr()[fill[J]] = I;
        C.valuePtr()[fill[J]++] = upperValue[k];
      }
      C.innerIndexPtr()[fill[I]] = J;
      C.valuePtr()[fill[I]++] = upperValue[k];
    }
  return C;
}

}  // namespace

struct SmoothedAggregationMultigrid::Impl {
  struct Level {
    SpMat A;
    RowMat P;  // by rows; restriction: Pᵀ (not stored)
    Eigen::VectorXd invDiag;
  };
  std::vector<Level> levels;
  Eigen::SimplicialLLT<SpMat> coarse;
  int unsmoothedRows = 0;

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
    const double omega = 4.0 / (3.0 * spectralRadiusOfJacobi(L.A, L.invDiag));
    RowMat P = smoothedProlongator(L.A, L.invDiag, agg, count, omega, impl_->unsmoothedRows);
    SpMat coarseA = galerkinProduct(L.A, P, agg);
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
int SmoothedAggregationMultigrid::unsmoothedRows() const { return impl_->unsmoothedRows; }
std::size_t SmoothedAggregationMultigrid::storedNonZeros() const {
  std::size_t total = 0;
  for (const Impl::Level& L : impl_->levels) total += static_cast<std::size_t>(L.A.nonZeros() + L.P.nonZeros());
  return total;
}

}  // namespace conformod
