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

/// Values on every edge (oriented as edgeHalfedge) of the harmonic representatives of the canonical cocycles
/// α_m = Σ_k C_km w_k: #E by 2g. One factorization of the cotan Laplacian serves all 2g problems.
Eigen::MatrixXd canonicalHarmonicForms(const SurfaceMesh& conn, const Eigen::VectorXd& l, const TreeCotreeBasis& basis,
                                       const Eigen::MatrixXd& C, FactorizationStats& stats) {
  const Eigen::Index n = C.cols();
  const Eigen::MatrixXd alpha = basis.cocycles * C;  // integers, exact
  const Eigen::VectorXd halfW = halfedgeCotanWeights(conn, l);
  Eigen::MatrixXd rhs(conn.nVertices(), n);
  Eigen::VectorXd omega(conn.nInteriorHalfedges());
  for (Eigen::Index m = 0; m < n; ++m) {
    for (int h = 0; h < conn.nInteriorHalfedges(); ++h)
      omega[h] = (conn.edgeHalfedge(conn.edge(h)) == h ? 1.0 : -1.0) * alpha(conn.edge(h), m);
    rhs.col(m) = closedFormRhs(conn, halfW, omega);
  }
  HarmonicSolver solver(cotanLaplacian(conn, l));
  std::vector<char> pin(conn.nVertices(), 0);
  pin[0] = 1;  // potentials are defined up to a constant
  const Eigen::MatrixXd f = solver.solve(pin, Eigen::MatrixXd::Zero(conn.nVertices(), n), rhs);
  stats = solver.stats();
  Eigen::MatrixXd form(conn.nEdges(), n);
  for (int e = 0; e < conn.nEdges(); ++e) {
    const int h = conn.edgeHalfedge(e);
    form.row(e) = f.row(conn.tipVertex(h)) - f.row(conn.tailVertex(h)) + alpha.row(e);
  }
  return form;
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

}  // namespace

bool MatrixBox::contains(const Eigen::MatrixXd& m, double slack) const {
  return (m.array() >= lo.array() - slack).all() && (m.array() <= hi.array() + slack).all();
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
  if (lengths.size() != conn.nEdges()) throw InvalidRequestError("period matrix: one length per edge is needed");
  PeriodMatrixResult res;
  const TreeCotreeBasis basis = treeCotreeBasis(conn, lengths);
  const Eigen::MatrixXi C = symplecticChange(basis.wedge);
  const int g = static_cast<int>(C.rows() / 2);
  res.genus = g;
  res.vertices = conn.nVertices();
  res.loops = basis.loops;
  res.cycles = C.cast<double>().inverse().array().round().cast<int>();
  const Eigen::MatrixXd form = canonicalHarmonicForms(conn, lengths, basis, C.cast<double>(), res.solver);
  const Eigen::VectorXd w = cotanWeights(conn, lengths);
  const Eigen::MatrixXd Qh = form.transpose() * w.asDiagonal() * form;
  const Eigen::MatrixXd Qabs = form.transpose() * w.cwiseAbs().asDiagonal() * form;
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
  return res;
}

}  // namespace conformod
