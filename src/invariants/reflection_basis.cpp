#include "conformod/invariants/reflection_basis.h"

#include <Eigen/LU>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "conformod/errors.h"
#include "conformod/invariants/cut_forms.h"
#include "conformod/invariants/siegel_reduction.h"

namespace conformod {
namespace {

using IntMatrix = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic>;

[[noreturn]] void bug(const std::string& what) {
  throw NumericalError("reflection-adapted basis: " + what + " (a bug)");
}

/// A unimodular U with U·M in row echelon form (Euclid down each column); returns the rank.
Eigen::Index rowEchelon(IntMatrix M, IntMatrix& U) {
  const Eigen::Index m = M.rows();
  U = IntMatrix::Identity(m, m);
  Eigen::Index rank = 0;
  for (Eigen::Index c = 0; c < M.cols() && rank < m; ++c) {
    for (;;) {
      Eigen::Index pivot = -1;
      for (Eigen::Index i = rank; i < m; ++i)
        if (M(i, c) != 0 && (pivot < 0 || std::llabs(M(i, c)) < std::llabs(M(pivot, c)))) pivot = i;
      if (pivot < 0) break;
      M.row(rank).swap(M.row(pivot));
      U.row(rank).swap(U.row(pivot));
      bool cleared = true;
      for (Eigen::Index i = rank + 1; i < m; ++i) {
        const std::int64_t q = M(i, c) / M(rank, c);
        M.row(i) -= q * M.row(rank);
        U.row(i) -= q * U.row(rank);
        cleared = cleared && M(i, c) == 0;
      }
      if (cleared) {
        ++rank;
        break;
      }
    }
  }
  if (m > 0 && U.cwiseAbs().maxCoeff() > (std::int64_t{1} << 40)) bug("integer growth in a basis change");
  return rank;
}

IntMatrix roundedIntegers(const Eigen::MatrixXd& m) {
  const IntMatrix r = m.array().round().cast<std::int64_t>().matrix();
  if (m.size() > 0 && (m - r.cast<double>()).cwiseAbs().maxCoeff() > 1e-6)
    bug("a period of an integer cocycle is not an integer");
  return r;
}

IntMatrix unimodularInverse(const IntMatrix& U) {
  const IntMatrix inverse = roundedIntegers(U.cast<double>().inverse());
  if (U * inverse != IntMatrix::Identity(U.rows(), U.rows())) bug("a basis change is not unimodular");
  return inverse;
}

/// A Z-basis (rows) of the invariant lattice {x : x R = x} whose first rows are `fixed` (canonical coordinates).
IntMatrix invariantBasis(const IntMatrix& R, const IntMatrix& fixed) {
  const Eigen::Index n = R.rows(), g = n / 2, k = fixed.rows();
  IntMatrix U;
  if (rowEchelon(R - IntMatrix::Identity(n, n), U) != g) bug("the invariant cycles do not have rank g");
  const IntMatrix K = U.bottomRows(g);  // U·(R − I) vanishes there: a basis of the left kernel
  if (k == 0) return K;
  // fixed = X·K (K has full rank: a real solve, checked exactly).
  const Eigen::MatrixXd Kd = K.cast<double>();
  const IntMatrix X =
      roundedIntegers(fixed.cast<double>() * Kd.transpose() * (Kd * Kd.transpose()).inverse());
  if (X * K != fixed) bug("a boundary loop is not fixed by the reflection");
  // W·Xᵀ is echelon: X = [T 0]·Y with Y = W⁻ᵀ, so [X; the last rows of Y] = diag(T, I)·Y, unimodular iff T is.
  IntMatrix W;
  if (rowEchelon(X.transpose(), W) != k) bug("the boundary loops are dependent");
  const IntMatrix Y = unimodularInverse(W.transpose());
  IntMatrix coefficients(g, g);
  coefficients.topRows(k) = X;
  coefficients.bottomRows(g - k) = Y.bottomRows(g - k);
  if (std::abs(std::abs(coefficients.cast<double>().determinant()) - 1) > 1e-6)
    bug("the boundary loops are not part of a basis of the invariant cycles");
  return coefficients * K;
}

/// b-cycles dual to the Lagrangian a-basis A (a_i · b_j = δ_ij, b_i · b_j = 0; x · y = x J yᵀ).
IntMatrix dualBasis(const IntMatrix& A, const IntMatrix& J) {
  const Eigen::Index g = A.rows();
  const IntMatrix M = A * J;
  IntMatrix V;
  if (rowEchelon(M.transpose(), V) != g) bug("the invariant cycles are not primitive");
  // V·Mᵀ = [E; 0], so B = E⁻¹·(the first g rows of V) has M·Bᵀ = I.
  const IntMatrix E = (V * M.transpose()).topRows(g);
  IntMatrix B = unimodularInverse(E) * V.topRows(g);
  // b_i += Σ_j K_ij a_j changes b_i · b_k by K_ik − K_ki: K = −(strict upper part of B J Bᵀ).
  const IntMatrix P = B * J * B.transpose();
  IntMatrix K = IntMatrix::Zero(g, g);
  for (Eigen::Index i = 0; i < g; ++i)
    for (Eigen::Index j = i + 1; j < g; ++j) K(i, j) = -P(i, j);
  B += K * A;
  return B;
}

/// Brings H mod 2 (symmetric, even diagonal) into blocks [[0, 1], [1, 0]] on the cycles k, k+1, k+2, ... and zeros
/// elsewhere by the congruences b_r += b_s (with a_s −= a_r, which keeps a · b = I) and swaps, never changing the
/// first k a-cycles (the boundary loops). H is only tracked mod 2 here.
void normaliseModTwo(IntMatrix& A, IntMatrix& B, IntMatrix H, Eigen::Index k) {
  const Eigen::Index g = A.rows();
  auto odd = [&](Eigen::Index i, Eigen::Index j) { return (H(i, j) & 1) != 0; };
  auto add = [&](Eigen::Index r, Eigen::Index s) {  // b_r += b_s: H ↦ V H Vᵀ with V = I + e_r e_sᵀ
    B.row(r) += B.row(s);
    A.row(s) -= A.row(r);
    H.row(r) += H.row(s);
    H.col(r) += H.col(s);
  };
  auto swap = [&](Eigen::Index r, Eigen::Index s) {
    B.row(r).swap(B.row(s));
    A.row(r).swap(A.row(s));
    H.row(r).swap(H.row(s));
    H.col(r).swap(H.col(s));
  };
  for (Eigen::Index p = k; p + 1 < g; p += 2) {
    Eigen::Index pi = -1, pj = -1;
    for (Eigen::Index i = p; i < g && pi < 0; ++i)
      for (Eigen::Index j = p; j < g; ++j)
        if (odd(i, j) && i != j) {
          pi = i, pj = j;
          break;
        }
    if (pi < 0) break;
    swap(p, pi);
    swap(p + 1, pj == p ? pi : pj);
    for (Eigen::Index r = 0; r < g; ++r) {
      if (r == p || r == p + 1) continue;
      if (odd(r, p)) add(r, p + 1);
      if (odd(r, p + 1)) add(r, p);
    }
  }
  for (Eigen::Index i = 0; i < g; ++i)
    for (Eigen::Index j = 0; j < g; ++j)
      if (odd(i, j) && !(i >= k && (i - k) / 2 == (j - k) / 2 && i != j && j >= k))
        bug("2 Re Omega mod 2 is not a sum of hyperbolic planes on the handle cycles");
}

/// Cycle periods of a form given on the edges (oriented as edgeHalfedge) along a closed vertex cycle.
Eigen::RowVectorXd cyclePeriods(const SurfaceMesh& conn, const Eigen::MatrixXd& form, const std::vector<int>& loop) {
  Eigen::RowVectorXd s = Eigen::RowVectorXd::Zero(form.cols());
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const int h = halfedgeBetween(conn, loop[i], loop[(i + 1) % loop.size()]);
    s += (conn.edgeHalfedge(conn.edge(h)) == h ? 1.0 : -1.0) * form.row(conn.edge(h));
  }
  return s;
}

}  // namespace

Eigen::MatrixXi reflectionOnCanonicalBasis(const SurfaceMesh& conn, const TreeCotreeBasis& basis,
                                           const Eigen::MatrixXi& C, const MeshReflection& reflection,
                                           Eigen::MatrixXi& fixedCoordinates) {
  if (reflection.vertexImage.size() != static_cast<std::size_t>(conn.nVertices()))
    bug("the reflection is not given on every vertex");
  const Eigen::MatrixXd alpha = basis.cocycles * C.cast<double>();  // periods e_m on the canonical cycles
  const Eigen::Index n = C.rows();
  Eigen::MatrixXd images(n, n);  // row j: canonical coordinates of σ(γ_j)
  for (Eigen::Index j = 0; j < n; ++j) {
    std::vector<int> mirrored;
    for (int v : basis.loops[static_cast<std::size_t>(j)]) mirrored.push_back(reflection.vertexImage[v]);
    images.row(j) = cyclePeriods(conn, alpha, mirrored);
  }
  const IntMatrix cycles = unimodularInverse(C.cast<std::int64_t>());  // rows: canonical cycles in the loops γ
  const IntMatrix R = cycles * roundedIntegers(images);
  const std::size_t loops = reflection.fixedLoops.size();
  Eigen::MatrixXd fixed(loops > 0 ? static_cast<Eigen::Index>(loops - 1) : 0, n);
  for (Eigen::Index k = 0; k < fixed.rows(); ++k)
    fixed.row(k) = cyclePeriods(conn, alpha, reflection.fixedLoops[static_cast<std::size_t>(k)]);
  fixedCoordinates = roundedIntegers(fixed).cast<int>();
  return R.cast<int>();
}

ReflectionAdaptedBasis reflectionAdaptedBasis(const Eigen::MatrixXi& reflectionMatrix,
                                              const Eigen::MatrixXi& fixedCoordinates) {
  const Eigen::Index n = reflectionMatrix.rows(), g = n / 2;
  const IntMatrix R = reflectionMatrix.cast<std::int64_t>(), I = IntMatrix::Identity(n, n);
  const IntMatrix J = standardSymplectic(static_cast<int>(g)).cast<std::int64_t>();
  if (reflectionMatrix.cols() != n || R * R != I || R * J * R.transpose() != -J)
    bug("the reflection is not an orientation-reversing involution of the homology");
  IntMatrix A = invariantBasis(R, fixedCoordinates.cast<std::int64_t>());
  IntMatrix B = dualBasis(A, J);
  // σ(b_i) + b_i is invariant: Σ_j H_ij a_j with H_ij = (σ(b_i) + b_i) · b_j; b += S·a (S symmetric) adds 2S to H.
  auto twiceRealPart = [&] {
    const IntMatrix H = (B * R + B) * J * B.transpose();
    if (H != H.transpose() || (B * R + B) != H * A) bug("the reflection does not act as [[I, 0], [H, -I]]");
    return H;
  };
  normaliseModTwo(A, B, twiceRealPart(), fixedCoordinates.rows());
  IntMatrix H = twiceRealPart();
  IntMatrix S(g, g);
  for (Eigen::Index i = 0; i < g; ++i)
    for (Eigen::Index j = 0; j < g; ++j) S(i, j) = -(H(i, j) - ((H(i, j) % 2) + 2) % 2) / 2;
  B += S * A;
  H += 2 * S;
  ReflectionAdaptedBasis r;
  IntMatrix P(n, n);
  P.topRows(g) = A;
  P.bottomRows(g) = B;
  const IntMatrix action = P * R * unimodularInverse(P);
  IntMatrix expected = IntMatrix::Zero(n, n);
  expected.topLeftCorner(g, g).setIdentity();
  expected.bottomLeftCorner(g, g) = H;
  expected.bottomRightCorner(g, g) = -IntMatrix::Identity(g, g);
  if (P * J * P.transpose() != J || action != expected) bug("the adapted basis is not symplectic");
  r.change = P.cast<int>();
  r.reflection = action.cast<int>();
  r.realPart2 = H.cast<int>();
  r.boundaryCycles = static_cast<int>(fixedCoordinates.rows());
  return r;
}

CanonicalReflectionForm canonicalReflectionForm(const Eigen::MatrixXd& T, const Eigen::MatrixXi& H) {
  const Eigen::Index g = T.rows();
  const Eigen::MatrixXd Ts = (T + T.transpose()) / 2;
  // Minkowski's reduction of T is the Siegel reduction of i·c·T once c·T takes no value below 1 on Z^ĝ \ {0}: the
  // quasi-inversion then never applies and Re stays 0, so the transform is [[V, 0], [0, V⁻ᵀ]].
  const double first = smallestLatticeValues(Ts, 1).front().value;
  const SiegelReduction red = reduceSiegel(std::complex<double>(0, 4 / first) * Ts.cast<std::complex<double>>());
  if (!red.transform.topRightCorner(g, g).isZero() || !red.transform.bottomLeftCorner(g, g).isZero())
    bug("the reduction of T left GL(g, Z)");
  IntMatrix V = red.transform.topLeftCorner(g, g).cast<std::int64_t>();
  Eigen::MatrixXd reduced = V.cast<double>() * Ts * V.cast<double>().transpose();
  for (Eigen::Index i = 1; i < g; ++i)
    if (reduced(i - 1, i) < 0) {
      V.row(i) *= -1;
      reduced.row(i) *= -1;
      reduced.col(i) *= -1;
    }
  const IntMatrix VH = V * H.cast<std::int64_t>() * V.transpose();
  IntMatrix H2 = VH.unaryExpr([](std::int64_t x) { return ((x % 2) + 2) % 2; });
  const IntMatrix S = (H2 - VH) / 2;
  const IntMatrix Vit = unimodularInverse(V).transpose();
  IntMatrix M = IntMatrix::Zero(2 * g, 2 * g);
  M.topLeftCorner(g, g) = V;
  M.topRightCorner(g, g) = S * Vit;
  M.bottomRightCorner(g, g) = Vit;
  const IntMatrix J = standardSymplectic(static_cast<int>(g)).cast<std::int64_t>();
  if (M.transpose() * J * M != J || H2 != H2.transpose()) bug("the canonical change of an adapted basis is not symplectic");
  return {V.cast<int>(), H2.cast<int>(), M.cast<int>()};
}

}  // namespace conformod
