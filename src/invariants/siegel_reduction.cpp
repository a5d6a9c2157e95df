#include "conformod/invariants/siegel_reduction.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "conformod/errors.h"

namespace conformod {
namespace {

using Complex = std::complex<double>;

void requireSiegel(const Eigen::MatrixXcd& omega) {
  const Eigen::Index g = omega.rows();
  if (g == 0 || omega.cols() != g || !omega.allFinite() ||
      (omega - omega.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1 + omega.cwiseAbs().maxCoeff()))
    throw NumericalError("a period matrix must be finite, square and symmetric");
  if (Eigen::LLT<Eigen::MatrixXd>(omega.imag()).info() != Eigen::Success)
    throw NumericalError("a period matrix needs a positive definite imaginary part");
}

/// Integer U (columns: an LLL-reduced basis of the lattice with Gram matrix Y, δ = 0.99).
Eigen::MatrixXi lllReduce(const Eigen::MatrixXd& Y) {
  const Eigen::Index n = Y.rows();
  Eigen::MatrixXi U = Eigen::MatrixXi::Identity(n, n);
  auto gramSchmidt = [&](Eigen::MatrixXd& mu, Eigen::VectorXd& norm2) {
    const Eigen::MatrixXd G = U.cast<double>().transpose() * Y * U.cast<double>();
    mu = Eigen::MatrixXd::Zero(n, n);
    norm2 = Eigen::VectorXd::Zero(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < i; ++j) {
        double s = G(i, j);
        for (Eigen::Index k = 0; k < j; ++k) s -= mu(j, k) * mu(i, k) * norm2[k];
        mu(i, j) = s / norm2[j];
      }
      double s = G(i, i);
      for (Eigen::Index k = 0; k < i; ++k) s -= mu(i, k) * mu(i, k) * norm2[k];
      norm2[i] = s;
    }
  };
  Eigen::MatrixXd mu;
  Eigen::VectorXd norm2;
  Eigen::Index k = 1;
  for (int iter = 0; k < n; ++iter) {
    if (iter > 100000) throw NumericalError("LLL reduction of Im Omega did not terminate");
    gramSchmidt(mu, norm2);
    for (Eigen::Index j = k - 1; j >= 0; --j) {
      const double q = std::round(mu(k, j));
      if (q == 0) continue;
      U.col(k) -= static_cast<int>(q) * U.col(j);
      gramSchmidt(mu, norm2);
    }
    if (norm2[k] >= (0.99 - mu(k, k - 1) * mu(k, k - 1)) * norm2[k - 1]) {
      ++k;
    } else {
      U.col(k).swap(U.col(k - 1));
      k = std::max<Eigen::Index>(k - 1, 1);
    }
  }
  return U;
}

/// |det| of an integer matrix (fraction-free Bareiss elimination, exact in 64 bits for the small entries here).
long long absDeterminant(Eigen::Matrix<long long, Eigen::Dynamic, Eigen::Dynamic> a) {
  const Eigen::Index k = a.rows();
  long long previous = 1;
  for (Eigen::Index c = 0; c < k; ++c) {
    Eigen::Index pivot = c;
    while (pivot < k && a(pivot, c) == 0) ++pivot;
    if (pivot == k) return 0;
    a.row(c).swap(a.row(pivot));
    for (Eigen::Index r = c + 1; r < k; ++r) {
      for (Eigen::Index j = c + 1; j < k; ++j) a(r, j) = (a(r, j) * a(c, c) - a(r, c) * a(c, j)) / previous;
      a(r, c) = 0;
    }
    previous = a(c, c);
  }
  return std::llabs(a(k - 1, k - 1));
}

/// Whether the columns of B (n by k) extend to a basis of Zⁿ: the gcd of their k by k minors is 1.
bool extendsToBasis(const Eigen::MatrixXi& B) {
  const Eigen::Index n = B.rows(), k = B.cols();
  std::vector<Eigen::Index> rows(static_cast<std::size_t>(k));
  std::iota(rows.begin(), rows.end(), 0);
  long long g = 0;
  for (;;) {
    Eigen::Matrix<long long, Eigen::Dynamic, Eigen::Dynamic> minor(k, k);
    for (Eigen::Index i = 0; i < k; ++i) minor.row(i) = B.row(rows[i]).cast<long long>();
    g = std::gcd(g, absDeterminant(minor));
    if (g == 1) return true;
    Eigen::Index i = k - 1;  // next k-subset of the rows, in lexicographic order
    while (i >= 0 && rows[i] == n - k + i) --i;
    if (i < 0) return false;
    ++rows[i];
    for (Eigen::Index j = i + 1; j < k; ++j) rows[j] = rows[j - 1] + 1;
  }
}

/// Whether Y is Minkowski-reduced, by the definition: for every k, xᵀYx ≥ Y_kk for every x with
/// gcd(x_k, ..., x_n) = 1 (the x that extend e_1..e_{k−1} to a basis). The x below max Y_kk are enumerated in the
/// basis L (an LLL-reduced one: few points there). To a relative 1e-12.
bool isMinkowskiReduced(const Eigen::MatrixXd& Y, const Eigen::MatrixXi& L) {
  const Eigen::Index n = Y.rows();
  const Eigen::MatrixXd Yl = L.cast<double>().transpose() * Y * L.cast<double>();
  for (const LatticeValue& w : latticeVectorsBelow(Yl, Y.diagonal().maxCoeff() * (1 - 1e-12))) {
    const Eigen::VectorXi x = L * w.vector;
    for (Eigen::Index k = 0; k < n; ++k) {
      int g = 0;
      for (Eigen::Index j = k; j < n; ++j) g = std::gcd(g, x[j]);
      if (g == 1 && w.value < Y(k, k) * (1 - 1e-12)) return false;
    }
  }
  return true;
}

/// Columns b_1..b_n chosen greedily among the short vectors of the Gram matrix Yl in order of increasing length,
/// each kept when b_1..b_k still extend to a basis of Zⁿ: a Minkowski-reduced basis (b_k is a shortest vector with
/// that property).
Eigen::MatrixXi greedyMinkowskiBasis(const Eigen::MatrixXd& Yl) {
  const Eigen::Index n = Yl.rows();
  for (double bound = Yl.diagonal().maxCoeff() * (1 + 1e-9); bound < 1e6 * Yl.diagonal().maxCoeff(); bound *= 2) {
    std::vector<LatticeValue> candidates = latticeVectorsBelow(Yl, bound);
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const LatticeValue& a, const LatticeValue& b) { return a.value < b.value; });
    Eigen::MatrixXi basis(n, 0);
    for (const LatticeValue& v : candidates) {
      Eigen::MatrixXi next(n, basis.cols() + 1);
      next << basis, v.vector;
      if (extendsToBasis(next)) basis = next;
      if (basis.cols() == n) return basis;
    }
  }
  throw NumericalError("Minkowski reduction of Im Omega found no basis among the short vectors");
}

/// Integer U whose columns are a Minkowski-reduced basis for the Gram matrix Y (greedyMinkowskiBasis in an
/// LLL-reduced basis, so that few vectors are enumerated); I if Y is reduced already.
Eigen::MatrixXi minkowskiReduce(const Eigen::MatrixXd& Y) {
  const Eigen::Index n = Y.rows();
  const Eigen::MatrixXi L = lllReduce(Y);
  const Eigen::MatrixXi U = L * greedyMinkowskiBasis(L.cast<double>().transpose() * Y * L.cast<double>());
  const Eigen::VectorXd reducedDiagonal = (U.cast<double>().transpose() * Y * U.cast<double>()).diagonal();
  if ((Y.diagonal().array() <= reducedDiagonal.array() * (1 + 1e-12)).all() && isMinkowskiReduced(Y, L))
    return Eigen::MatrixXi::Identity(n, n);
  return U;
}

Eigen::MatrixXi symplecticBlocks(const Eigen::MatrixXi& A, const Eigen::MatrixXi& B, const Eigen::MatrixXi& C,
                       const Eigen::MatrixXi& D) {
  const Eigen::Index g = A.rows();
  Eigen::MatrixXi M(2 * g, 2 * g);
  M << A, B, C, D;
  return M;
}

}  // namespace

Eigen::MatrixXd energyForm(const Eigen::MatrixXcd& omega) {
  const Eigen::MatrixXd X = omega.real(), Y = omega.imag(), Yinv = Y.inverse();
  const Eigen::Index g = X.rows();
  Eigen::MatrixXd Q(2 * g, 2 * g);
  Q << X * Yinv * X + Y, -X * Yinv, -Yinv * X, Yinv;
  return (Q + Q.transpose()) / 2;
}

Eigen::MatrixXcd applySymplectic(const Eigen::MatrixXi& M, const Eigen::MatrixXcd& omega) {
  const Eigen::Index g = omega.rows();
  const Eigen::MatrixXcd Mc = M.cast<double>().cast<Complex>();
  const Eigen::MatrixXcd num = Mc.topLeftCorner(g, g) * omega + Mc.topRightCorner(g, g);
  const Eigen::MatrixXcd den = Mc.bottomLeftCorner(g, g) * omega + Mc.bottomRightCorner(g, g);
  const Eigen::MatrixXcd r = num * den.inverse();
  return (r + r.transpose()) / 2.0;
}

Eigen::MatrixXi periodChange(const Eigen::MatrixXi& M) {
  const Eigen::Index g = M.rows() / 2;
  return symplecticBlocks(M.topLeftCorner(g, g).transpose(), -M.bottomLeftCorner(g, g).transpose(),
                -M.topRightCorner(g, g).transpose(), M.bottomRightCorner(g, g).transpose());
}

SiegelReduction reduceSiegel(const Eigen::MatrixXcd& omega0) {
  requireSiegel(omega0);
  const Eigen::Index g = omega0.rows();
  const Eigen::MatrixXi I = Eigen::MatrixXi::Identity(g, g), Z = Eigen::MatrixXi::Zero(g, g);
  SiegelReduction r{omega0, Eigen::MatrixXi::Identity(2 * g, 2 * g), 0};
  auto apply = [&](const Eigen::MatrixXi& step) {
    r.transform = step * r.transform;
    r.omega = applySymplectic(r.transform, omega0);
  };
  for (int iter = 0;; ++iter) {
    if (iter > 1000) throw NumericalError("Siegel reduction of the period matrix did not terminate");
    // mutant minkowski-only-to-genus-3 [^MinkowskiReduction\.]: "g <= kMinkowskiMaxGenus" -> "g <= 3"
    const bool minkowski = g >= 3 && g <= kMinkowskiMaxGenus;
    const Eigen::MatrixXi U = minkowski ? minkowskiReduce(r.omega.imag()) : lllReduce(r.omega.imag());
    if (U != I) {
      const Eigen::MatrixXi Uinv = U.cast<double>().inverse().array().round().cast<int>();
      if (U * Uinv != I) throw NumericalError("LLL reduction produced a non-unimodular basis change");
      apply(symplecticBlocks(U.transpose(), Z, Z, Uinv));
    }
    Eigen::MatrixXi B(g, g);
    for (Eigen::Index i = 0; i < g; ++i)
      for (Eigen::Index j = 0; j < g; ++j) B(i, j) = -static_cast<int>(std::floor(r.omega(i, j).real() + 0.5));
    B = (B + B.transpose()) / 2;  // r.omega is symmetric, so B is; this only guards the rounding
    if (B != Z) apply(symplecticBlocks(I, B, Z, I));
    if (std::norm(r.omega(0, 0)) >= 1 - 1e-12) break;
    Eigen::MatrixXi A = I, C = Z, Bs = Z;
    A(0, 0) = 0;
    Bs(0, 0) = -1;
    C(0, 0) = 1;
    apply(symplecticBlocks(A, Bs, C, A));
    ++r.steps;
  }
  return r;
}

std::vector<LatticeValue> latticeVectorsBelow(const Eigen::MatrixXd& Q, double bound) {
  const Eigen::Index n = Q.rows();
  Eigen::LLT<Eigen::MatrixXd> llt(Q);
  if (llt.info() != Eigen::Success || !Q.allFinite()) throw NumericalError("energy form is not positive definite");
  const Eigen::MatrixXd R = llt.matrixU();
  std::vector<LatticeValue> found;
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  // Fincke–Pohst: vᵀQv = Σ_i (Σ_{j≥i} R_ij v_j)², coordinates chosen from the last to the first.
  std::function<void(Eigen::Index, double)> descend = [&](Eigen::Index i, double budget) {
    if (i < 0) {
      const Eigen::Index first = [&] { Eigen::Index k = 0; while (k < n && v[k] == 0) ++k; return k; }();
      if (first < n && v[first] > 0) found.push_back({v.dot(Q * v), v.cast<int>()});
      if (found.size() > 2'000'000) throw NumericalError("energy spectrum: too many lattice points to enumerate");
      return;
    }
    double shift = 0;
    for (Eigen::Index j = i + 1; j < n; ++j) shift += R(i, j) * v[j];
    const double centre = -shift / R(i, i), half = std::sqrt(std::max(0.0, budget)) / R(i, i);
    for (double x = std::ceil(centre - half); x <= std::floor(centre + half); ++x) {
      v[i] = x;
      const double t = R(i, i) * x + shift;
      descend(i - 1, budget - t * t);
    }
    v[i] = 0;
  };
  descend(n - 1, bound);
  return found;
}

std::vector<LatticeValue> smallestLatticeValues(const Eigen::MatrixXd& Q, int count) {
  const Eigen::Index n = Q.rows();
  // A bound on the count-th value: the count-th smallest over short candidate vectors.
  std::vector<double> candidates;
  const int range = n == 1 ? std::max(count, 1) : n <= 2 ? 2 : n <= 8 ? 1 : 0;  // Z¹ has one pair per multiple
  if (range > 0) {
    Eigen::VectorXi v = Eigen::VectorXi::Constant(n, -range);
    for (;;) {
      if (!v.isZero()) candidates.push_back(v.cast<double>().dot(Q * v.cast<double>()));
      Eigen::Index i = 0;
      while (i < n && v[i] == range) v[i++] = -range;
      if (i == n) break;
      ++v[i];
    }
  } else {
    for (Eigen::Index i = 0; i < n; ++i) {
      candidates.push_back(Q(i, i));
      for (Eigen::Index j = 0; j < i; ++j) {
        candidates.push_back(Q(i, i) + Q(j, j) + 2 * Q(i, j));
        candidates.push_back(Q(i, i) + Q(j, j) - 2 * Q(i, j));
      }
    }
  }
  std::sort(candidates.begin(), candidates.end());
  // candidates hold v and −v: the count-th distinct pair is at index 2·count − 1
  const double bound = candidates[std::min<std::size_t>(candidates.size() - 1, 2 * count - 1)] * (1 + 1e-9);
  std::vector<LatticeValue> found = latticeVectorsBelow(Q, bound);
  std::sort(found.begin(), found.end(), [](const LatticeValue& a, const LatticeValue& b) { return a.value < b.value; });
  if (static_cast<int>(found.size()) > count) found.resize(static_cast<std::size_t>(count));
  return found;
}

}  // namespace conformod
