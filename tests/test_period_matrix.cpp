// Period matrices (period_matrix.h): the integer symplectic basis, exact flat tori and Silhol's square-tiled
// genus-2 surfaces (energy spectra against the exact ones, convergence order, enclosures holding the exact value
// at every mesh size), the genus-1 agreement with the torus modulus, the algebra of the result (symmetry, positive
// Im Ω, det Q = 1, the Siegel transform's action on Q), and invariance under rigid motion, scale, renumbering
// and inversion.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <map>
#include <numeric>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/exact_moduli.h"
#include "conformod/invariants/period_matrix.h"
#include "conformod/invariants/reflection_basis.h"
#include "conformod/invariants/siegel_reduction.h"
#include "conformod/invariants/torus.h"
#include "conformod/mesh/closed_surface_generators.h"
#include "conformod/mesh/homology_basis.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/square_tiled_generators.h"
#include "conformod/mesh/torus_generators.h"
#include "support/surfaces.h"
#include "support/test_support.h"

using namespace conformod;
using Complex = std::complex<double>;

namespace {

PeriodMatrixResult intrinsicPeriods(const IntrinsicSurface& s) {
  return computePeriodMatrix(SurfaceMesh(s.F, s.nVertices), s.lengths);
}

PeriodMatrixResult embeddedPeriods(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, int order = 1) {
  const SurfaceMesh conn(F, static_cast<int>(V.rows()));
  PeriodMatrixOptions options;
  options.order = order;
  return computePeriodMatrix(conn, edgeLengths(conn, V), options);
}

std::vector<double> exactSpectrum(const Eigen::MatrixXcd& omega, int count = 8) {
  std::vector<double> s;
  for (const LatticeValue& v : smallestLatticeValues(energyForm(omega), count)) s.push_back(v.value);
  return s;
}

double maxRelativeSpectrumError(const PeriodMatrixResult& r, const std::vector<double>& exact) {
  double err = 0;
  for (std::size_t k = 0; k < exact.size(); ++k) err = std::max(err, std::abs(r.spectrum[k].energy - exact[k]) / exact[k]);
  return err;
}

TEST(SymplecticBasis, GramSchmidtMakesAnyUnimodularPairingStandard) {
  std::mt19937 rng(7);
  for (int g = 1; g <= 4; ++g) {
    // W = Tᵀ J T for a random unimodular T (a product of elementary integer column operations).
    Eigen::MatrixXi T = Eigen::MatrixXi::Identity(2 * g, 2 * g);
    for (int k = 0; k < 12 * g; ++k) {
      const int i = static_cast<int>(rng() % (2 * g)), j = static_cast<int>(rng() % (2 * g));
      if (i != j) T.col(i) += (static_cast<int>(rng() % 5) - 2) * T.col(j);
    }
    const Eigen::MatrixXi W = T.transpose() * standardSymplectic(g) * T;
    const Eigen::MatrixXi C = symplecticChange(W);
    EXPECT_EQ(C.transpose() * W * C, standardSymplectic(g)) << "genus " << g;
  }
  EXPECT_THROW(symplecticChange(2 * standardSymplectic(2)), NumericalError);  // not unimodular
  Eigen::MatrixXi degenerate = standardSymplectic(2);
  degenerate.row(3).setZero();
  degenerate.col(3).setZero();
  EXPECT_THROW(symplecticChange(degenerate), NumericalError);
}

TEST(ReflectionAdaptedBasis, PutsAnyReflectionIntoTheStandardFormWithTheFixedLoopsFirst) {
  // σ = P⁻¹ R₀ P for the standard R₀ = [[I, 0], [H₀, −I]] (genus 3, H₀ of rank 2 mod 2, a_3 a fixed loop) and a
  // random symplectic P: the adapted basis must bring back that form, with a_1 = the given loop and an H congruent
  // to H₀ mod 2 (rank 2, zero diagonal).
  std::mt19937 rng(11);
  const int g = 3;
  Eigen::MatrixXi R0 = Eigen::MatrixXi::Zero(2 * g, 2 * g);
  R0.topLeftCorner(g, g).setIdentity();
  R0.bottomRightCorner(g, g) = -Eigen::MatrixXi::Identity(g, g);
  R0.bottomLeftCorner(g, g) << 0, 1, 0, 1, 0, 0, 0, 0, 0;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::MatrixXi P = Eigen::MatrixXi::Identity(2 * g, 2 * g);
    for (int k = 0; k < 6; ++k) {  // [[I, S], [0, I]] and [[I, 0], [S, I]] with S symmetric, alternately
      Eigen::MatrixXi S = Eigen::MatrixXi::Zero(g, g);
      const int i = static_cast<int>(rng() % g), j = static_cast<int>(rng() % g), c = static_cast<int>(rng() % 5) - 2;
      S(i, j) += c;
      if (i != j) S(j, i) += c;
      Eigen::MatrixXi E = Eigen::MatrixXi::Identity(2 * g, 2 * g);
      (k % 2 ? E.topRightCorner(g, g) : E.bottomLeftCorner(g, g)) = S;
      P = E * P;
    }
    ASSERT_EQ(P * standardSymplectic(g) * P.transpose(), standardSymplectic(g));
    const Eigen::MatrixXi Pinv = P.cast<double>().inverse().array().round().cast<int>();
    const Eigen::MatrixXi R = Pinv * R0 * P;
    const Eigen::MatrixXi fixed = P.row(2);  // a_3 of the standard basis, in the canonical coordinates
    const ReflectionAdaptedBasis a = reflectionAdaptedBasis(R, fixed);
    EXPECT_EQ(a.change.row(0), fixed.row(0)) << trial;
    EXPECT_EQ(a.change * standardSymplectic(g) * a.change.transpose(), standardSymplectic(g));
    EXPECT_EQ(a.reflection.topLeftCorner(g, g), Eigen::MatrixXi::Identity(g, g));
    EXPECT_EQ(a.reflection.topRightCorner(g, g), Eigen::MatrixXi::Zero(g, g));
    EXPECT_EQ(a.reflection.bottomRightCorner(g, g), -Eigen::MatrixXi::Identity(g, g));
    const Eigen::MatrixXi& H = a.realPart2;
    EXPECT_EQ(H, H.transpose());
    EXPECT_TRUE((H.array() == 0 || H.array() == 1).all()) << H;
    EXPECT_EQ(H.diagonal(), Eigen::VectorXi::Zero(g)) << H;
    EXPECT_EQ(H.row(0), Eigen::RowVectorXi::Zero(g)) << H;  // the fixed loop: its dual b is anti-invariant
    EXPECT_EQ(H.sum(), 2) << H;                              // rank 2: one pair of handle cycles
  }
  const Eigen::MatrixXi identity = Eigen::MatrixXi::Identity(2 * g, 2 * g);
  EXPECT_THROW(reflectionAdaptedBasis(identity, Eigen::MatrixXi(0, 2 * g)), NumericalError);  // not reversing
  EXPECT_THROW(reflectionAdaptedBasis(2 * R0, Eigen::MatrixXi(0, 2 * g)), NumericalError);
}

TEST(SiegelReduction, GenusThreeImaginaryPartIsMinkowskiReduced) {
  // Minkowski's definition checked by brute force (independent of the {−1, 0, 1} criterion the reduction uses):
  // xᵀYx ≥ Y_kk for every x ∈ [−3, 3]³ with gcd(x_k, ..., x_3) = 1, on random period matrices with skewed
  // imaginary parts (a random unimodular change of a random reduced form).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::Matrix3d A;
    for (int i = 0; i < 9; ++i) A(i / 3, i % 3) = unit(rng);
    A += 2 * Eigen::Matrix3d::Identity();
    Eigen::Matrix3i U = Eigen::Matrix3i::Identity();
    for (int k = 0; k < 8; ++k) {
      const int i = static_cast<int>(rng() % 3), j = static_cast<int>(rng() % 3);
      if (i != j) U.col(i) += (static_cast<int>(rng() % 5) - 2) * U.col(j);
    }
    const Eigen::Matrix3d Y0 = U.cast<double>().transpose() * A.transpose() * A * U.cast<double>();
    Eigen::Matrix3d X0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j <= i; ++j) X0(i, j) = X0(j, i) = unit(rng) / 2;
    Eigen::MatrixXcd omega(3, 3);
    omega.real() = X0;
    omega.imag() = Y0;
    const SiegelReduction r = reduceSiegel(omega);
    const Eigen::Matrix3d Y = r.omega.imag();
    for (int code = 0; code < 343; ++code) {
      const Eigen::Vector3i x(code % 7 - 3, (code / 7) % 7 - 3, code / 49 - 3);
      for (int k = 0; k < 3; ++k) {
        int gcd = 0;
        for (int j = k; j < 3; ++j) gcd = std::gcd(gcd, x[j]);
        if (gcd != 1) continue;
        const Eigen::Vector3d xd = x.cast<double>();
        EXPECT_GE(xd.dot(Y * xd), Y(k, k) * (1 - 1e-10)) << "trial " << trial << " x " << x.transpose() << " k " << k;
      }
    }
    EXPECT_LT((r.omega.real().array().abs() - 0.5).maxCoeff(), 1e-9) << trial;
    EXPECT_GE(std::abs(r.omega(0, 0)), 1 - 1e-9) << trial;
    EXPECT_LT((applySymplectic(r.transform, omega) - r.omega).cwiseAbs().maxCoeff(), 1e-9) << trial;
  }
}

TEST(PeriodMatrix, FlatTorusIsExact) {
  // Exactly flat: the harmonic forms are linear, so the energies are the smooth minima and Ω = τ₀ to rounding.
  for (const Complex tau0 : {Complex(0.3, 1.2), Complex(-0.45, 0.95), Complex(2.3, 0.4)}) {
    const PeriodMatrixResult r = intrinsicPeriods(flatTorusMesh(tau0, 9, 7));
    ASSERT_EQ(r.genus, 1);
    const Complex expected = reduceModulus(tau0, false);
    EXPECT_NEAR(std::abs(r.reduced(0, 0) - expected), 0.0, 1e-12) << tau0;
    EXPECT_TRUE(r.reducedRe.contains(Eigen::MatrixXd::Constant(1, 1, expected.real())));
    EXPECT_TRUE(r.reducedIm.contains(Eigen::MatrixXd::Constant(1, 1, expected.imag())));
    EXPECT_LT(r.reducedIm.hi(0, 0) - r.reducedIm.lo(0, 0), 1e-8);  // the rounding margin (measured 7e-9)
    EXPECT_NEAR(applySymplectic(r.transform, r.omega)(0, 0).real(), r.reduced(0, 0).real(), 1e-12);
  }
}

TEST(PeriodMatrix, GenusOneAgreesWithTheTorusModulusAndItsBox) {
  for (const int twist : {0, 3}) {
    const GeneratedSurface g = torusOfRevolutionMesh(2, 1, 24, 12, twist);
    const auto s = test::makeSurface(g);
    const TorusResult t = computeTorusModule(s.mesh, *s.conn);
    const PeriodMatrixResult r = computePeriodMatrix(*s.conn, edgeLengths(*s.conn, s.mesh.V));
    const Complex z = r.reduced(0, 0);
    // The same Gram matrix and estimator (Q_h # Q* is the √det normalisation for g = 1): the same τ.
    EXPECT_LT(std::abs(z - t.tauOriented), 1e-12) << twist;
    EXPECT_TRUE(t.reOriented.contains(z.real()) && t.im.contains(z.imag())) << twist;
    EXPECT_TRUE(r.reducedRe.contains(Eigen::MatrixXd::Constant(1, 1, t.tauOriented.real())));
    EXPECT_TRUE(r.reducedIm.contains(Eigen::MatrixXd::Constant(1, 1, t.tauOriented.imag())));
    // Both report the exact feasible set of the same Gram matrix (a disk): the same box, up to the rounding
    // margins (taken in different bases: measured 1.9e-10).
    EXPECT_NEAR(r.reducedRe.lo(0, 0), t.reOriented.lo, 5e-10);
    EXPECT_NEAR(r.reducedRe.hi(0, 0), t.reOriented.hi, 5e-10);
    EXPECT_NEAR(r.reducedIm.lo(0, 0), t.im.lo, 5e-10);
    EXPECT_NEAR(r.reducedIm.hi(0, 0), t.im.hi, 5e-10);
    EXPECT_NEAR(t.reOriented.width(), t.im.width(), 1e-10);  // a disk: as wide as high
  }
}

/// The spectrum of the entrywise average of the primal and dual readings of the Gram matrix (the estimate of
/// Bobenko–Mercat–Schmies), for comparison with the geometric mean that computePeriodMatrix uses.
std::vector<double> averagedReadingSpectrum(const Eigen::MatrixXd& Q) {
  const Eigen::Index g = Q.rows() / 2;
  const Eigen::MatrixXd Yp = Q.bottomRightCorner(g, g).inverse(), Xp = -Yp * Q.bottomLeftCorner(g, g);
  const Eigen::MatrixXd Yd = Q.topLeftCorner(g, g) - Q.topRightCorner(g, g) * Yp * Q.bottomLeftCorner(g, g);
  Eigen::MatrixXcd omega(g, g);
  omega.real() = (Xp + Xp.transpose()) / 2;
  omega.imag() = (Yp + Yd + Yp.transpose() + Yd.transpose()) / 4;
  return exactSpectrum(omega);
}

struct SilholCase {
  const char* name;
  double widthOrder;    ///< measured order of the enclosure width of the smallest energy (m = 6 -> 12 -> 24)
  double averageOrder;  ///< measured order of the averaged reading's relative error
};

TEST(PeriodMatrix, SilholSquareTiledSurfacesAreExactAndTheirEnclosuresHoldTheExactSpectrum) {
  // The energy spectrum is basis-free, so it compares with the exact Ω (given up to Sp(4, Z)) directly. On these
  // surfaces (covers of the square torus) the geometric mean Q_h # Q* is the exact form on every mesh (measured
  // error 5e-15), while the rigorous brackets shrink slowly: cone points of angle 6π (L3) give width ~ h^0.68,
  // the 4π cones of S4 and S6 h^1.0 and h^1.33. The entrywise average of the primal and dual readings converges
  // at h^1.33, h^2 and h^2.65.
  for (const SilholCase c : {SilholCase{"L3", 0.68, 1.33}, SilholCase{"S4", 1.0, 1.99}, SilholCase{"S6", 1.32, 2.65}}) {
    const std::vector<double> exact = exactSpectrum(exactSilholPeriodMatrix(c.name));
    std::vector<double> widths, averageErrors;
    for (int m : {3, 6, 12, 24}) {
      const SquareTiledSurface s = squareTiledSurfaceMesh(silholSurface(c.name), m);
      const PeriodMatrixResult r = intrinsicPeriods(s);
      ASSERT_EQ(r.genus, 2);
      EXPECT_LT(maxRelativeSpectrumError(r, exact), 1e-13) << c.name << " m=" << m;
      for (std::size_t k = 0; k < exact.size(); ++k)
        EXPECT_TRUE(r.spectrum[k].bounds.contains(exact[k]))
            << c.name << " m=" << m << " energy " << k << ": " << exact[k] << " outside [" << r.spectrum[k].bounds.lo
            << ", " << r.spectrum[k].bounds.hi << "]";
      widths.push_back(r.spectrum[0].bounds.width() / exact[0]);
      const std::vector<double> average = averagedReadingSpectrum(r.gram);
      double err = 0;
      for (std::size_t k = 0; k < exact.size(); ++k) err = std::max(err, std::abs(average[k] - exact[k]) / exact[k]);
      averageErrors.push_back(err);
    }
    EXPECT_NEAR(std::log2(widths[2] / widths[3]), c.widthOrder, 0.05) << c.name;
    EXPECT_NEAR(std::log2(widths[1] / widths[2]), c.widthOrder, 0.1) << c.name;
    EXPECT_NEAR(std::log2(averageErrors[2] / averageErrors[3]), c.averageOrder, 0.1) << c.name;
  }
}

TEST(PeriodMatrix, P2EnclosuresHoldSilholsExactSpectrumAndShrinkFasterThanP1) {
  // Whitney forms plus P2 potentials are closed L² forms with the canonical periods, so their energies bound the
  // smooth ones from above as P1's do: the brackets must hold the exact spectrum at every mesh size. Cone points
  // cap the order (the forms behave like r^(2π/θ − 1) at a cone of angle θ) at about P1's, but P2 is narrower on
  // every mesh: measured orders m = 6 -> 12 -> 24 (P1: 0.68, 1.0, 1.32) and the ratio of P2 to P1 widths at m = 12.
  struct Case {
    const char* name;
    double order, ratio;
  };
  for (const Case c : {Case{"L3", 0.67, 0.46}, Case{"S4", 1.0, 0.30}, Case{"S6", 1.34, 0.18}}) {
    const std::vector<double> exact = exactSpectrum(exactSilholPeriodMatrix(c.name));
    std::vector<double> widths;
    double ratio = 0;
    for (int m : {3, 6, 12, 24}) {
      const SquareTiledSurface s = squareTiledSurfaceMesh(silholSurface(c.name), m);
      PeriodMatrixOptions options;
      options.order = 2;
      const PeriodMatrixResult r = computePeriodMatrix(SurfaceMesh(s.F, s.nVertices), s.lengths, options);
      EXPECT_EQ(r.order, 2);
      for (std::size_t k = 0; k < exact.size(); ++k)
        EXPECT_TRUE(r.spectrum[k].bounds.contains(exact[k]))
            << c.name << " m=" << m << " energy " << k << ": " << exact[k] << " outside [" << r.spectrum[k].bounds.lo
            << ", " << r.spectrum[k].bounds.hi << "]";
      widths.push_back(r.spectrum[0].bounds.width() / exact[0]);
      EXPECT_LT(maxRelativeSpectrumError(r, exact), 1e-12) << c.name << " m=" << m;  // as for P1 (measured 2e-13)
      if (m == 12) ratio = widths.back() / (intrinsicPeriods(s).spectrum[0].bounds.width() / exact[0]);
    }
    EXPECT_NEAR(std::log2(widths[1] / widths[2]), c.order, 0.05) << c.name;
    EXPECT_NEAR(std::log2(widths[2] / widths[3]), c.order, 0.05) << c.name;
    EXPECT_NEAR(ratio, c.ratio, 0.02) << c.name;
  }
}

/// A surface with its period-matrix result, for the algebra and invariance tests.
struct Pretzel {
  GeneratedSurface mesh;
  PeriodMatrixResult periods;
};
const Pretzel& pretzel(int genus) {
  static std::map<int, Pretzel> cache;
  auto it = cache.find(genus);
  if (it == cache.end()) {
    GeneratedSurface m = pretzelMesh(genus, 0.12);
    PeriodMatrixResult r = embeddedPeriods(m.V, m.F);
    it = cache.emplace(genus, Pretzel{std::move(m), std::move(r)}).first;
  }
  return it->second;
}

TEST(PeriodMatrix, IsSymmetricWithPositiveImaginaryPartAndSymplecticForms) {
  for (int genus : {2, 3}) {
    const PeriodMatrixResult& r = pretzel(genus).periods;
    ASSERT_EQ(r.genus, genus);
    EXPECT_EQ((r.omega - r.omega.transpose()).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(r.omega.imag()).eigenvalues().minCoeff(), 0.1);
    const Eigen::MatrixXd Q = energyForm(r.omega);
    EXPECT_NEAR(Q.determinant(), 1.0, 1e-10);
    const Eigen::MatrixXd J = standardSymplectic(genus).cast<double>();
    EXPECT_LT((Q * J * Q - J).cwiseAbs().maxCoeff(), 1e-10);
    // The P1 Gram matrix is not symplectic, and its determinant exceeds 1 by about the bracket width.
    EXPECT_GT(r.gram.determinant(), 1.0);
    // Siegel: M ∈ Sp(2g, Z), M·Ω reduced, and Q(M·Ω) = Nᵀ Q(Ω) N.
    const Eigen::MatrixXi Jint = standardSymplectic(genus);
    EXPECT_EQ(r.transform.transpose() * Jint * r.transform, Jint);
    EXPECT_LT((applySymplectic(r.transform, r.omega) - r.reduced).cwiseAbs().maxCoeff(), 1e-12);
    const Eigen::MatrixXd N = periodChange(r.transform).cast<double>();
    EXPECT_LT((energyForm(r.reduced) - N.transpose() * Q * N).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LE(r.reduced.real().cwiseAbs().maxCoeff(), 0.5 + 1e-12);
    EXPECT_GE(std::abs(r.reduced(0, 0)), 1 - 1e-12);
    // The canonical cycles: the loops' combinations of the basis (unimodular).
    EXPECT_NEAR(std::abs(r.cycles.cast<double>().determinant()), 1.0, 1e-12);
    for (const SpectrumValue& v : r.spectrum) EXPECT_TRUE(v.bounds.contains(v.energy));
    EXPECT_TRUE(r.im.contains(r.omega.imag()));
    EXPECT_TRUE(r.re.contains(r.omega.real()));
  }
}

Eigen::MatrixX3d rigidMotion(const Eigen::MatrixX3d& V, double scale) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  return ((V * R.transpose() * scale).rowwise() + Eigen::RowVector3d(5, -2, 1)).eval();
}

void expectSameSpectrum(const PeriodMatrixResult& a, const PeriodMatrixResult& b, double tol, const std::string& what) {
  ASSERT_EQ(a.spectrum.size(), b.spectrum.size());
  for (std::size_t k = 0; k < a.spectrum.size(); ++k)
    EXPECT_NEAR(a.spectrum[k].energy, b.spectrum[k].energy, tol * a.spectrum[k].energy) << what << " energy " << k;
}

TEST(PeriodMatrix, SpectrumIsInvariantUnderRigidMotionScaleAndRenumbering) {
  const Pretzel& p = pretzel(2);
  expectSameSpectrum(p.periods, embeddedPeriods(rigidMotion(p.mesh.V, 1e3), p.mesh.F), 1e-10, "rigid motion x1e3");
  expectSameSpectrum(p.periods, embeddedPeriods(rigidMotion(p.mesh.V, 1e-3), p.mesh.F), 1e-10, "rigid motion x1e-3");
  // Renumbering changes the trees, hence the basis and Ω, but not the spectrum.
  std::vector<int> perm(static_cast<std::size_t>(p.mesh.V.rows()));
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  Eigen::MatrixX3d V(p.mesh.V.rows(), 3);
  for (Eigen::Index v = 0; v < V.rows(); ++v) V.row(perm[v]) = p.mesh.V.row(v);
  Eigen::MatrixX3i F(p.mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) F(F.rows() - 1 - f, k) = perm[p.mesh.F(f, (k + f) % 3)];
  const PeriodMatrixResult renumbered = embeddedPeriods(V, F);
  expectSameSpectrum(p.periods, renumbered, 1e-10, "renumbered");
  EXPECT_GT((renumbered.omega - p.periods.omega).cwiseAbs().maxCoeff(), 1e-3) << "the basis should have changed";
  // P2 too (its edge nodes follow the edges, which the renumbering reorders); its brackets nest in P1's.
  const PeriodMatrixResult p2 = embeddedPeriods(p.mesh.V, p.mesh.F, 2);
  expectSameSpectrum(p2, embeddedPeriods(V, F, 2), 1e-10, "P2 renumbered");
  expectSameSpectrum(p2, embeddedPeriods(rigidMotion(p.mesh.V, 1e3), p.mesh.F, 2), 1e-10, "P2 rigid motion x1e3");
  for (std::size_t k = 0; k < p2.spectrum.size(); ++k) {
    EXPECT_GE(p2.spectrum[k].bounds.lo, p.periods.spectrum[k].bounds.lo * (1 - 1e-12)) << k;
    EXPECT_LE(p2.spectrum[k].bounds.hi, p.periods.spectrum[k].bounds.hi * (1 + 1e-12)) << k;
  }
}

TEST(PeriodMatrix, SpectrumIsInvariantUnderInversionWithinTheEnclosures) {
  const Pretzel& p = pretzel(2);
  const Eigen::RowVector3d centre(0.3, 0.2, 2.0);  // outside the surface
  Eigen::MatrixX3d V = p.mesh.V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const Eigen::RowVector3d d = V.row(v) - centre;
    V.row(v) = d / d.squaredNorm();
  }
  const PeriodMatrixResult inverted = embeddedPeriods(V, p.mesh.F);
  for (std::size_t k = 0; k < p.periods.spectrum.size(); ++k) {
    const Interval a = p.periods.spectrum[k].bounds, b = inverted.spectrum[k].bounds;
    EXPECT_LE(std::max(a.lo, b.lo), std::min(a.hi, b.hi)) << "energy " << k << ": the brackets are disjoint";
  }
}

TEST(PeriodMatrix, MidpointSubdivisionNestsTheSpectrumBrackets) {
  // The same polyhedral surface with a larger P1 space: Q_h decreases and Q* increases, so every bracket of the
  // spectrum shrinks into the coarse one.
  const Pretzel& p = pretzel(2);
  Eigen::MatrixX3d V = p.mesh.V;
  Eigen::MatrixX3i F = p.mesh.F;
  subdivideMidpoint(V, F);
  const PeriodMatrixResult fine = embeddedPeriods(V, F);
  for (std::size_t k = 0; k < fine.spectrum.size(); ++k) {
    const Interval coarse = p.periods.spectrum[k].bounds, sub = fine.spectrum[k].bounds;
    EXPECT_GE(sub.lo, coarse.lo) << k;
    EXPECT_LE(sub.hi, coarse.hi) << k;
    EXPECT_LT(sub.width(), 0.32 * coarse.width()) << k;  // measured 0.284-0.290: about h^1.8
  }
}

TEST(PeriodMatrix, RefusesSpheresAndBorderedSurfaces) {
  const GeneratedSurface disk = rectangleMesh(1, 1, 4, 4);
  const SurfaceMesh conn(disk.F, static_cast<int>(disk.V.rows()));
  EXPECT_THROW(computePeriodMatrix(conn, edgeLengths(conn, disk.V)), TopologyError);
}

}  // namespace
