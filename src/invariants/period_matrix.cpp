#include "conformod/invariants/period_matrix.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <string>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/cut_forms.h"
#include "conformod/invariants/siegel_reduction.h"
#include "conformod/mesh/homology_basis.h"
#include "conformod/solve/harmonic.h"
#include "conformod/solve/lagrange_elements.h"

namespace conformod {
namespace {

/// Widening of the enclosures' ends for the rounding of the small dense computations that derive them.
constexpr double kPeriodBoxPad = 1e-11;

void requireClosedGenusAtLeastOne(const SurfaceMesh& conn) {
  if (conn.nComponents() != 1)
    throw TopologyError("a period matrix needs one connected surface; this mesh has " +
                        std::to_string(conn.nComponents()) + " components");
  if (!conn.boundaryLoops().empty())
    throw TopologyError("a period matrix needs a closed surface (use its Schottky double for a bordered one)");
  if (conn.eulerCharacteristic() >= 2)
    throw TopologyError("a closed genus-0 surface has no conformal modulus (it is conformally a sphere)");
}

/// Values of the canonical cocycles α_m = Σ_k C_km w_k on the interior halfedges (#H by 2g, integers).
Eigen::MatrixXd halfedgeCocycles(const SurfaceMesh& conn, const TreeCotreeBasis& basis, const Eigen::MatrixXd& C) {
  const Eigen::MatrixXd alpha = basis.cocycles * C;  // integers, exact
  Eigen::MatrixXd omega(conn.nInteriorHalfedges(), alpha.cols());
  for (int h = 0; h < conn.nInteriorHalfedges(); ++h)
    omega.row(h) = (conn.edgeHalfedge(conn.edge(h)) == h ? 1.0 : -1.0) * alpha.row(conn.edge(h));
  return omega;
}

/// The energy Gram matrix of the harmonic representatives, and the same sums of absolute values (the scale of
/// their rounding).
struct HarmonicGram {
  Eigen::MatrixXd energy, absolute;
};

/// P1: h_m = α_m + df_m on the edges, Q = Σ_e w_e h_m(e) h_n(e). One factorization serves all 2g problems.
HarmonicGram cotanGram(const SurfaceMesh& conn, const Eigen::VectorXd& l, const Eigen::MatrixXd& omega,
                       FactorizationStats& stats) {
  const Eigen::Index n = omega.cols();
  const Eigen::VectorXd halfW = halfedgeCotanWeights(conn, l);
  Eigen::MatrixXd rhs(conn.nVertices(), n);
  for (Eigen::Index m = 0; m < n; ++m) rhs.col(m) = closedFormRhs(conn, halfW, omega.col(m));
  HarmonicSolver solver(cotanLaplacian(conn, l));
  std::vector<char> pin(conn.nVertices(), 0);
  pin[0] = 1;  // potentials are defined up to a constant
  const Eigen::MatrixXd f = solver.solve(pin, Eigen::MatrixXd::Zero(conn.nVertices(), n), rhs);
  stats = solver.stats();
  Eigen::MatrixXd form(conn.nEdges(), n);
  for (int e = 0; e < conn.nEdges(); ++e) {
    const int h = conn.edgeHalfedge(e);
    form.row(e) = f.row(conn.tipVertex(h)) - f.row(conn.tailVertex(h)) + omega.row(h);
  }
  const Eigen::VectorXd w = cotanWeights(conn, l);
  return {form.transpose() * w.asDiagonal() * form, form.transpose() * w.cwiseAbs().asDiagonal() * form};
}

/// P2: h_m = a_m + ∇u_m with a_m the Whitney form of α_m (constant on each face: the gradient of the face's P1
/// function φ with φ_tip − φ_tail = α(h)) and u_m a P2 function. Tangential components agree across edges, so
/// these are closed L² forms with the canonical periods and their energies are upper bounds as for P1. For u ∈ P2,
/// ∫_T ∇u·∇φ = ∫_T ∇ũ·∇φ with ũ the P1 function of ∫_T ∇u = |T|∇ũ, ũ_b − ũ_a = (u_b − u_a + 4u_bc − 4u_ca)/3
/// (halfedge a→b, c opposite), so the cross term is Σ_h w_h α(h)(ũ_b − ũ_a) and
/// Q_mn = u_mᵀ K u_n + u_mᵀ c_n + c_mᵀ u_n + Σ_h w_h α_m(h) α_n(h), evaluated as it stands (no use of optimality).
HarmonicGram lagrangeP2Gram(const SurfaceMesh& conn, const Eigen::VectorXd& l, const Eigen::MatrixXd& omega,
                            FactorizationStats& stats) {
  const Eigen::Index n = omega.cols();
  const int dofs = lagrangeDofCount(conn, 2), nV = conn.nVertices();
  const Eigen::VectorXd halfW = halfedgeCotanWeights(conn, l);
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(dofs, n);
  Eigen::MatrixXd whitney = Eigen::MatrixXd::Zero(n, n), whitneyAbs = Eigen::MatrixXd::Zero(n, n);
  for (int h = 0; h < conn.nInteriorHalfedges(); ++h) {
    const Eigen::RowVectorXd wa = halfW[h] * omega.row(h);
    c.row(conn.tipVertex(h)) += wa / 3;
    c.row(conn.tailVertex(h)) -= wa / 3;
    c.row(nV + conn.edge(conn.next(h))) += 4 * wa / 3;
    c.row(nV + conn.edge(conn.prev(h))) -= 4 * wa / 3;
    whitney += omega.row(h).transpose() * wa;
    whitneyAbs += std::abs(halfW[h]) * omega.row(h).transpose() * omega.row(h);
  }
  const Eigen::SparseMatrix<double> K = lagrangeStiffness(conn, l, 2);
  HarmonicSolver solver(K);
  std::vector<char> pin(dofs, 0);
  pin[0] = 1;
  const Eigen::MatrixXd u = solver.solve(pin, Eigen::MatrixXd::Zero(dofs, n), c);
  stats = solver.stats();
  const Eigen::MatrixXd cross = u.transpose() * c;
  const Eigen::MatrixXd uAbs = u.cwiseAbs();
  const Eigen::SparseMatrix<double> KAbs = K.cwiseAbs();
  return {u.transpose() * (K * u) + cross + cross.transpose() + whitney,
          uAbs.transpose() * (KAbs * uAbs) + 2 * uAbs.transpose() * c.cwiseAbs() + whitneyAbs};
}

/// Primal and dual readings of an energy Gram matrix Q (ordering (p, q)).
struct GramReading {
  Eigen::MatrixXd Xp, Yp, Yd;
};

GramReading readGram(const Eigen::MatrixXd& Q) {
  const Eigen::Index g = Q.rows() / 2;
  const Eigen::MatrixXd Qaa = Q.topLeftCorner(g, g), Qab = Q.topRightCorner(g, g), Qba = Q.bottomLeftCorner(g, g),
                        Qbb = Q.bottomRightCorner(g, g);
  GramReading r;
  r.Yp = Qbb.inverse();
  r.Yp = (r.Yp + r.Yp.transpose()) / 2;
  r.Xp = -r.Yp * Qba;
  r.Yd = Qaa - Qab * r.Yp * Qba;
  r.Yd = (r.Yd + r.Yd.transpose()) / 2;
  return r;
}

/// Entrywise box of {Y : A ≤ Y ≤ B} (Loewner order): Y − A = Z with 0 ≤ Z ≤ D = B − A, so Z_ii ∈ [0, D_ii] and
/// Z_ij = ((e_i + e_j)ᵀZ(e_i + e_j) − (e_i − e_j)ᵀZ(e_i − e_j)) / 4, |Z_ij| ≤ √(D_ii D_jj).
MatrixBox loewnerIntervalBox(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const Eigen::MatrixXd D = B - A;
  const Eigen::Index g = A.rows();
  MatrixBox box{A, A};
  for (Eigen::Index i = 0; i < g; ++i)
    for (Eigen::Index j = 0; j < g; ++j) {
      if (i == j) {
        box.hi(i, i) += std::max(0.0, D(i, i));
        continue;
      }
      const double cs = std::sqrt(std::max(0.0, D(i, i) * D(j, j)));
      box.lo(i, j) -= std::min(cs, std::max(0.0, D(i, i) + D(j, j) - 2 * D(i, j)) / 4);
      box.hi(i, j) += std::min(cs, std::max(0.0, D(i, i) + D(j, j) + 2 * D(i, j)) / 4);
    }
  return box;
}

/// A^{1/2} for a symmetric positive definite A, and its inverse.
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> squareRoots(const Eigen::MatrixXd& A) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A);
  const Eigen::VectorXd s = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return {es.eigenvectors() * s.asDiagonal() * es.eigenvectors().transpose(),
          es.eigenvectors() * s.cwiseInverse().asDiagonal() * es.eigenvectors().transpose()};
}

/// The geometric mean A # B = A^{1/2} (A^{-1/2} B A^{-1/2})^{1/2} A^{1/2}, symmetrised.
Eigen::MatrixXd geometricMean(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  const auto [root, invRoot] = squareRoots(A);
  const Eigen::MatrixXd inner = invRoot * B * invRoot;
  const Eigen::MatrixXd G = root * squareRoots((inner + inner.transpose()) / 2).first * root;
  return (G + G.transpose()) / 2;
}

/// Ω of a symplectic energy form G (X = −G_bb⁻¹ G_ba, Y = G_bb⁻¹), made exactly symmetric.
Eigen::MatrixXcd omegaOfForm(const Eigen::MatrixXd& G) {
  const GramReading r = readGram(G);
  Eigen::MatrixXcd omega(r.Xp.rows(), r.Xp.cols());
  omega.real() = r.Xp;
  omega.imag() = r.Yp;
  const Eigen::MatrixXcd t = omega.transpose();
  return (omega + t) / 2.0;
}

void padPeriodBox(MatrixBox& box) {
  const double scale = 1 + std::max(box.lo.cwiseAbs().maxCoeff(), box.hi.cwiseAbs().maxCoeff());
  // mutant period-box-unpadded [^BracketRounding\.]: "box.lo.array() -= kPeriodBoxPad * scale;" -> "box.lo.array() -= 0.0;"
  box.lo.array() -= kPeriodBoxPad * scale;
  box.hi.array() += kPeriodBoxPad * scale;
}

/// The form Q(Ω) of the estimate, and the spectrum bracketed by the order statistics of the bounds.
std::vector<SpectrumValue> energySpectrum(const Eigen::MatrixXd& Q, const Eigen::MatrixXd& lower,
                                          const Eigen::MatrixXd& upper, int count) {
  const std::vector<LatticeValue> mid = smallestLatticeValues(Q, count), lo = smallestLatticeValues(lower, count),
                                  hi = smallestLatticeValues(upper, count);
  std::vector<SpectrumValue> s;
  for (std::size_t k = 0; k < mid.size() && k < lo.size() && k < hi.size(); ++k)
    s.push_back({mid[k].value, {lo[k].value * (1 - kPeriodBoxPad), hi[k].value * (1 + kPeriodBoxPad)}, mid[k].vector});
  return s;
}

/// The values of T⁻¹ = Q(Ω)_bb in the adapted coordinates N (adapted periods v ↦ unreduced N v), bracketed by the
/// b-blocks of Nᵀ Q* N and Nᵀ Q_h N (restriction keeps the Loewner order); periods as unreduced (0, q).
std::vector<SpectrumValue> reflectionSpectrum(const PeriodMatrixResult& res, const Eigen::MatrixXd& N, int count) {
  const Eigen::Index g = res.genus;
  auto bBlock = [&](const Eigen::MatrixXd& Q) {
    const Eigen::MatrixXd B = (N.transpose() * Q * N).bottomRightCorner(g, g);
    return Eigen::MatrixXd((B + B.transpose()) / 2);
  };
  std::vector<SpectrumValue> s = energySpectrum(bBlock(energyForm(res.omega)), bBlock(res.gramLower), bBlock(res.gram), count);
  for (SpectrumValue& v : s) {
    Eigen::VectorXd adapted = Eigen::VectorXd::Zero(2 * g);
    adapted.tail(g) = v.periods.cast<double>();
    v.periods = (N * adapted).array().round().cast<int>();
  }
  return s;
}

/// M ∈ Sp(2g, Z) acting on Ω as the change of cycles P (new cycle m = Σ_l P_ml old cycle l): the new a- and
/// b-periods of φ are P_aa + P_ab Ω and P_ba + P_bb Ω, so M = [[P_bb, P_ba], [P_ab, P_aa]].
Eigen::MatrixXi symplecticOfCycleChange(const Eigen::MatrixXi& P) {
  const Eigen::Index g = P.rows() / 2;
  Eigen::MatrixXi M(2 * g, 2 * g);
  M << P.bottomRightCorner(g, g), P.bottomLeftCorner(g, g), P.topRightCorner(g, g), P.topLeftCorner(g, g);
  return M;
}

ReflectionAdaptedPeriods adaptedPeriods(const SurfaceMesh& conn, const TreeCotreeBasis& basis, const Eigen::MatrixXi& C,
                                        const MeshReflection& reflection, const PeriodMatrixResult& res) {
  Eigen::MatrixXi fixed;
  const Eigen::MatrixXi R = reflectionOnCanonicalBasis(conn, basis, C, reflection, fixed);
  ReflectionAdaptedPeriods a;
  a.basis = reflectionAdaptedBasis(R, fixed);
  a.transform = symplecticOfCycleChange(a.basis.change);
  a.omega = applySymplectic(a.transform, res.omega);
  const Eigen::MatrixXd N = periodChange(a.transform).cast<double>();
  std::tie(a.re, a.im) = periodMatrixEnclosure(N.transpose() * res.gram * N);
  a.canonicalForm = canonicalReflectionForm(a.omega.imag(), a.basis.realPart2);
  a.canonicalTransform = a.canonicalForm.transform * a.transform;
  a.canonical = applySymplectic(a.canonicalTransform, res.omega);
  const Eigen::MatrixXd Nc = periodChange(a.canonicalTransform).cast<double>();
  std::tie(a.canonicalRe, a.canonicalIm) = periodMatrixEnclosure(Nc.transpose() * res.gram * Nc);
  a.spectrum = reflectionSpectrum(res, N, static_cast<int>(res.spectrum.size()));
  return a;
}

}  // namespace

bool MatrixBox::contains(const Eigen::MatrixXd& m, double slack) const {
  return (m.array() >= lo.array() - slack).all() && (m.array() <= hi.array() + slack).all();
}

std::vector<double> reflectionSpectrumEnergies(const PeriodMatrixResult& r) {
  std::vector<double> e;
  if (r.adapted)
    for (const SpectrumValue& v : r.adapted->spectrum) e.push_back(v.energy);
  return e;
}

double spectrumRelativeWidth(const PeriodMatrixResult& r) {
  double width = 0;
  for (const SpectrumValue& v : r.spectrum) width = std::max(width, v.bounds.width() / v.energy);
  if (r.adapted)
    for (const SpectrumValue& v : r.adapted->spectrum) width = std::max(width, v.bounds.width() / v.energy);
  return width;
}

std::pair<MatrixBox, MatrixBox> periodMatrixEnclosure(const Eigen::MatrixXd& upper) {
  const Eigen::Index g = upper.rows() / 2;
  const GramReading r = readGram(upper);
  MatrixBox im = loewnerIntervalBox(r.Yp, r.Yd);
  MatrixBox re{r.Xp, r.Xp};
  if (g == 1) {
    // The feasible set {τ : Q(τ) ≤ Q_h} is the disk with diameter [X_p + iY_p, X_p + iY_d].
    const double radius = std::max(0.0, r.Yd(0, 0) - r.Yp(0, 0)) / 2;
    re.lo(0, 0) -= radius;
    re.hi(0, 0) += radius;
  } else {
    // Column j of X lies within √(κ_i r_j (1 + λ)) of column j of X_p in coordinate i (docs/period-matrices.md),
    // and X is symmetric, so X_ij also lies near X_p,ji.
    const Eigen::MatrixXd SInv = r.Yd.inverse();
    const Eigen::VectorXd kappa = (r.Yp - r.Yp * SInv * r.Yp).diagonal().cwiseMax(0.0);
    const Eigen::VectorXd radius2 = (r.Yd - r.Yp).diagonal().cwiseMax(0.0);
    const double lambda = Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>(r.Yd, r.Yp).eigenvalues().maxCoeff();
    for (Eigen::Index i = 0; i < g; ++i)
      for (Eigen::Index j = 0; j < g; ++j) {
        const double dj = std::sqrt(kappa[i] * radius2[j] * (1 + lambda)),
                     di = std::sqrt(kappa[j] * radius2[i] * (1 + lambda));
        re.lo(i, j) = std::max(r.Xp(i, j) - dj, r.Xp(j, i) - di);
        re.hi(i, j) = std::min(r.Xp(i, j) + dj, r.Xp(j, i) + di);
      }
  }
  padPeriodBox(re);
  padPeriodBox(im);
  return {re, im};
}

PeriodMatrixResult computePeriodMatrix(const SurfaceMesh& conn, const Eigen::VectorXd& lengths,
                                       const PeriodMatrixOptions& options) {
  requireClosedGenusAtLeastOne(conn);
  if (options.order != 1 && options.order != 2) throw InvalidRequestError("period matrix: order 1 or 2 is needed");
  if (lengths.size() != conn.nEdges()) throw InvalidRequestError("period matrix: one length per edge is needed");
  PeriodMatrixResult res;
  const TreeCotreeBasis basis = treeCotreeBasis(conn, lengths);
  const Eigen::MatrixXi C = symplecticChange(basis.wedge);
  const int g = static_cast<int>(C.rows() / 2);
  res.genus = g;
  res.vertices = conn.nVertices();
  res.loops = basis.loops;
  res.cycles = C.cast<double>().inverse().array().round().cast<int>();
  const Eigen::MatrixXd omega = halfedgeCocycles(conn, basis, C.cast<double>());
  const auto [Qh, Qabs] = options.order == 2 ? lagrangeP2Gram(conn, lengths, omega, res.solver)
                                             : cotanGram(conn, lengths, omega, res.solver);
  res.order = options.order;
  if (!Qh.allFinite() || Eigen::LLT<Eigen::MatrixXd>(Qh).info() != Eigen::Success)
    throw NumericalError("period matrix: the harmonic energies are not positive definite");
  res.gram = (Qh + Qh.transpose()) / 2 +
             kEnergyRoundingMargin * Qabs.trace() * Eigen::MatrixXd::Identity(2 * g, 2 * g);
  const Eigen::MatrixXd J = standardSymplectic(g).cast<double>();
  res.gramLower = J.transpose() * res.gram.inverse() * J;
  res.gramLower = (res.gramLower + res.gramLower.transpose()) / 2;

  const Eigen::MatrixXd Qsym = (Qh + Qh.transpose()) / 2;
  const GramReading r = readGram(Qsym);
  res.asymmetry = (r.Xp - r.Xp.transpose()).cwiseAbs().maxCoeff();
  Eigen::MatrixXd dual = J.transpose() * Qsym.inverse() * J;
  res.omega = omegaOfForm(geometricMean(Qsym, (dual + dual.transpose()) / 2));
  std::tie(res.re, res.im) = periodMatrixEnclosure(res.gram);
  const SiegelReduction red = reduceSiegel(res.omega);
  res.reduced = red.omega;
  res.transform = red.transform;
  const Eigen::MatrixXd N = periodChange(red.transform).cast<double>();
  std::tie(res.reducedRe, res.reducedIm) = periodMatrixEnclosure(N.transpose() * res.gram * N);
  res.spectrum = energySpectrum(energyForm(res.omega), res.gramLower, res.gram, options.spectrumSize);
  if (options.reflection) res.adapted = adaptedPeriods(conn, basis, C, *options.reflection, res);
  return res;
}

}  // namespace conformod
