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

/// Whether Y (3 by 3) is Minkowski-reduced: xᵀYx ≥ Y_kk whenever gcd(x_k, ..., x_3) = 1; for n ≤ 4 the vectors
/// x ∈ {−1, 0, 1}ⁿ suffice, where the condition is xᵀYx ≥ max_{k ≤ m} Y_kk with x_m the last nonzero entry. To a
/// relative 1e-12.
bool isMinkowskiReduced3(const Eigen::MatrixXd& Y) {
  for (int code = 0; code < 27; ++code) {
    const Eigen::Vector3d x(code % 3 - 1, (code / 3) % 3 - 1, code / 9 - 1);
    if (x.isZero()) continue;
    const int m = x[2] != 0 ? 2 : x[1] != 0 ? 1 : 0;
    if (x.dot(Y * x) < Y.diagonal().head(m + 1).maxCoeff() * (1 - 1e-12)) return false;
  }
  return true;
}

/// Integer U whose columns are a Minkowski-reduced basis for the Gram matrix Y (3 by 3): b_k is a shortest vector
/// with b_1..b_k extendable to a basis of Z³ (for n ≤ 4 these attain the successive minima); I if Y is reduced.
Eigen::MatrixXi minkowskiReduce3(const Eigen::MatrixXd& Y) {
  if (isMinkowskiReduced3(Y)) return Eigen::MatrixXi::Identity(3, 3);
  for (int count = 16; count <= 4096; count *= 4) {
    std::vector<Eigen::Vector3i> basis;
    for (const LatticeValue& v : smallestLatticeValues(Y, count)) {
      const Eigen::Vector3i x = v.vector;
      if (basis.empty()) {
        basis.push_back(x);  // a shortest vector is primitive
      } else if (basis.size() == 1) {
        const Eigen::Vector3i minors = basis[0].cross(x);  // {b_1, x} extends to a basis iff their gcd is 1
        if (std::gcd(std::gcd(minors[0], minors[1]), minors[2]) == 1) basis.push_back(x);
      } else if (std::abs(basis[0].cross(basis[1]).dot(x)) == 1) {
        Eigen::MatrixXi U(3, 3);
        U << basis[0], basis[1], x;
        return U;
      }
    }
  }
  throw NumericalError("Minkowski reduction of Im Omega found no basis among the short vectors");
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
    const Eigen::MatrixXi U = g == 3 ? minkowskiReduce3(r.omega.imag()) : lllReduce(r.omega.imag());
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

std::vector<LatticeValue> smallestLatticeValues(const Eigen::MatrixXd& Q, int count) {
  const Eigen::Index n = Q.rows();
  Eigen::LLT<Eigen::MatrixXd> llt(Q);
  if (llt.info() != Eigen::Success || !Q.allFinite()) throw NumericalError("energy form is not positive definite");
  const Eigen::MatrixXd R = llt.matrixU();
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
  std::sort(found.begin(), found.end(), [](const LatticeValue& a, const LatticeValue& b) { return a.value < b.value; });
  if (static_cast<int>(found.size()) > count) found.resize(static_cast<std::size_t>(count));
  return found;
}

}  // namespace conformod
