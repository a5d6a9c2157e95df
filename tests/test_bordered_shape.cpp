// Bordered surfaces in the shape layer by their Schottky double with its reflection (docs/period-matrices.md
// "Canonical form" and "In the shape layer"): the canonical adapted form and the reflection spectrum with their
// exact values on flat cylinders, annuli of moduli L and π²/L (one double, not equivalent), a planar 3-loop domain
// against its Möbius image and against another domain (with the circle-domain verdict on the same pairs), a holed
// torus against its renumbering and its inversion, and the codec.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "conformod/invariants/module.h"
#include "conformod/invariants/reflection_basis.h"
#include "conformod/invariants/siegel_reduction.h"
#include "conformod/io/shape_json.h"
#include "conformod/mesh/generators.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/shape/shape_distance.h"
#include "conformod/shape/shape_index.h"
#include "conformod/shape/spectrum_distance.h"
#include "support/codec_paths.h"
#include "support/surfaces.h"
#include "support/test_support.h"

using namespace conformod;

namespace {

constexpr double kPi = std::numbers::pi;

ModuleReport doubled(const test::Surface& s) {
  ModuleRequest request;
  request.method = ModuleMethod::Double;
  return computeModule(s.mesh, *s.conn, request);
}

ComparisonOptions ofMesh(double tolerance = 0.05) {
  ComparisonOptions o;
  o.of = VerdictOf::Mesh;
  o.tolerance = tolerance;
  return o;
}

ComparisonOptions ofSmooth() {
  ComparisonOptions o;
  o.of = VerdictOf::Smooth;
  return o;
}

/// The prism over a regular n-gon of circumradius 1 and height H: intrinsically the flat cylinder of circumference
/// C = 2n sin(π/n) and height H, so its module is exactly L = 2πH/C.
struct FlatCylinder {
  test::Surface surface;
  double L;
};
FlatCylinder flatCylinder(double L, int n) {
  const double C = 2 * n * std::sin(kPi / n);
  return {test::makeSurface(cylinderMesh(1, L * C / (2 * kPi), n)), L};
}

TEST(BorderedShape, FlatCylindersHaveTheExactCanonicalFormAndReflectionSpectrum) {
  // The double of the flat cylinder of module L is the torus τ = iL/π in the adapted basis (a = the boundary loop,
  // b = the bridge and its mirror image): T = L/π exactly, and the reflection spectrum is k²·π/L, k = 1..8. The
  // energy spectrum of the double, {p²L/π + q²π/L}, is the same for L and π²/L.
  for (const double L : {2.0, kPi * kPi / 2}) {
    const FlatCylinder c = flatCylinder(L, 40);
    const ModuleReport r = doubled(c.surface);
    ASSERT_EQ(r.kind(), ModuleKind::PeriodMatrix);
    const PeriodMatrixModule& p = *r.periodMatrix();
    ASSERT_TRUE(p.adapted);
    const ReflectionAdaptedPeriods& a = *p.adapted;
    EXPECT_EQ(a.canonicalForm.realPart2(0, 0), 0);
    EXPECT_LE(a.canonicalIm.lo(0, 0), L / kPi) << L;
    EXPECT_GE(a.canonicalIm.hi(0, 0), L / kPi) << L;
    EXPECT_TRUE(a.canonicalRe.contains(Eigen::Matrix<double, 1, 1>::Zero()));
    EXPECT_NEAR(a.canonical(0, 0).imag(), a.omega(0, 0).imag(), 1e-12 * L);  // 1 by 1: nothing to reduce
    // The harmonic forms of a flat cylinder are constant on the grid: P1 is exact, the brackets are the padding.
    const double width = a.canonicalIm.hi(0, 0) - a.canonicalIm.lo(0, 0);
    EXPECT_LT(width, 1e-9 * L / kPi) << L;  // measured 1e-10
    ASSERT_EQ(a.spectrum.size(), 8u);
    for (std::size_t k = 0; k < a.spectrum.size(); ++k) {
      const double exact = double((k + 1) * (k + 1)) * kPi / L;
      EXPECT_TRUE(a.spectrum[k].bounds.contains(exact)) << L << " k " << k << ": " << a.spectrum[k].bounds.lo << " "
                                                        << a.spectrum[k].bounds.hi << " exact " << exact;
      EXPECT_LT(a.spectrum[k].bounds.width(), 1e-9 * exact) << k;
      // the periods are (0, ±k) in the adapted basis: energy of the unreduced vector equals the value
      const Eigen::VectorXd v = a.spectrum[k].periods.cast<double>();
      EXPECT_NEAR(v.dot(energyForm(p.omega) * v), a.spectrum[k].energy, 1e-10 * a.spectrum[k].energy);
    }
  }
}

/// A random unimodular integer matrix: a product of elementary moves and sign changes.
Eigen::MatrixXi randomUnimodular(int n, std::mt19937& rng) {
  Eigen::MatrixXi W = Eigen::MatrixXi::Identity(n, n);
  std::uniform_int_distribution<int> pick(0, n - 1), coefficient(-2, 2);
  for (int step = 0; step < 6; ++step) {
    const int i = pick(rng), j = pick(rng);
    if (i != j) W.row(i) += coefficient(rng) * W.row(j);
    if (step % 3 == 0) W.row(i) *= -1;
  }
  return W;
}

TEST(BorderedShape, CanonicalFormIsInvariantUnderEveryAdmissibleChangeOfAdaptedBasis) {
  // (T, H) and (W T Wᵀ, W H Wᵀ mod 2) are the same bordered surface for every W ∈ GL(g, Z) (docs/period-matrices.md
  // "Canonical form"): both reduce to the same T' and H', and the transform maps H/2 + iT onto H'/2 + iT'. Generic T
  // (no ties in Minkowski's conditions), g = 2 and 3, H zero (planar) or one handle.
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (const int g : {2, 3}) {
    for (int trial = 0; trial < 20; ++trial) {
      Eigen::MatrixXd A(g, g);
      for (Eigen::Index k = 0; k < A.size(); ++k) A(k) = normal(rng);
      const Eigen::MatrixXd T = A * A.transpose() + 0.3 * Eigen::MatrixXd::Identity(g, g);
      Eigen::MatrixXi H = Eigen::MatrixXi::Zero(g, g);
      if (trial % 2) H(g - 2, g - 1) = H(g - 1, g - 2) = 1;
      const Eigen::MatrixXi W = randomUnimodular(g, rng);
      const Eigen::MatrixXd T2 = W.cast<double>() * T * W.cast<double>().transpose();
      const Eigen::MatrixXi H2 = (W * H * W.transpose()).unaryExpr([](int x) { return ((x % 2) + 2) % 2; });
      const CanonicalReflectionForm a = canonicalReflectionForm(T, H), b = canonicalReflectionForm(T2, H2);
      const Eigen::MatrixXd Ta = a.change.cast<double>() * T * a.change.cast<double>().transpose();
      const Eigen::MatrixXd Tb = b.change.cast<double>() * T2 * b.change.cast<double>().transpose();
      EXPECT_LT((Ta - Tb).cwiseAbs().maxCoeff(), 1e-10 * Ta.norm()) << "g " << g << " trial " << trial << "\n" << Ta << "\n" << Tb;
      EXPECT_EQ(a.realPart2, b.realPart2) << "g " << g << " trial " << trial;
      Eigen::MatrixXcd omega = H.cast<std::complex<double>>() / 2.0 + std::complex<double>(0, 1) * T.cast<std::complex<double>>();
      const Eigen::MatrixXcd image = applySymplectic(a.transform, omega);
      EXPECT_LT((image.imag() - Ta).cwiseAbs().maxCoeff(), 1e-10 * Ta.norm());
      EXPECT_LT((image.real() - a.realPart2.cast<double>() / 2).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(BorderedShape, AnnuliOfModuliLAndPiSquaredOverLHaveOneDoubleButAreNotEquivalent) {
  const FlatCylinder a = flatCylinder(2.0, 40), b = flatCylinder(kPi * kPi / 2, 40);
  const ShapeDescriptor da = describe(doubled(a.surface)), db = describe(doubled(b.surface));
  ASSERT_EQ(da.classKey(), "genus0/2");
  ASSERT_EQ(da.reflectionSpectrum.size(), 8u);
  // The doubles are one torus: every energy's brackets overlap.
  for (std::size_t k = 0; k < da.invariants.size(); ++k)
    EXPECT_TRUE(da.invariantBounds[k].hi >= db.invariantBounds[k].lo && db.invariantBounds[k].hi >= da.invariantBounds[k].lo)
        << k;
  // The reflection spectra are π/2 and 2/π at k = 1: a rigorous "no".
  const ShapeComparison c = compareShapes(da, db, ofMesh());
  EXPECT_EQ(c.equivalent, Equivalence::No) << c.reason;
  EXPECT_TRUE(c.rigorous);
  EXPECT_NE(c.reason.find("energy 1 of the reflection spectra"), std::string::npos) << c.reason;
  EXPECT_GT(c.distanceBounds.lo, 0.0);
  // Without the reflection spectrum (a descriptor stored before it) the double alone cannot tell them apart.
  ShapeDescriptor old = db;
  old.reflectionSpectrum.clear();
  old.reflectionSpectrumBounds.clear();
  old.canonicalReflectionForm.resize(0, 0);
  const ShapeComparison blind = compareShapes(da, old, ofMesh(0.5));
  EXPECT_NE(blind.equivalent, Equivalence::No) << blind.reason;
  EXPECT_NE(blind.reason.find("reflection spectrum of the second surface is unknown"), std::string::npos) << blind.reason;
  // The same cylinder meshed twice (40 and 56 around): not refused.
  const FlatCylinder finer = flatCylinder(2.0, 56);
  const ShapeComparison same = compareShapes(da, describe(doubled(finer.surface)), ofMesh());
  EXPECT_EQ(same.equivalent, Equivalence::Yes) << same.reason;

  // The smooth verdict (the default): the reflection spectrum has its own sampling uncertainty, which covers the
  // distance to the smooth cylinder the prism samples (radius 1, height H: R_1 = π/H), and the verdict stays "no".
  ModuleRequest request;
  request.method = ModuleMethod::Double;
  const ShapeDescriptor sa = describeWithSampling(computeModule(a.surface.mesh, *a.surface.conn, request),
                                                  a.surface.mesh, *a.surface.conn);
  const ShapeDescriptor sb = describeWithSampling(computeModule(b.surface.mesh, *b.surface.conn, request),
                                                  b.surface.mesh, *b.surface.conn);
  for (const auto* s : {&sa, &sb}) {
    ASSERT_EQ(s->reflectionSamplingUncertainty.size(), 8u);
    const double height = (s == &sa ? a.L : b.L) * 2 * 40 * std::sin(kPi / 40) / (2 * kPi);
    const double smoothGap = std::abs(s->reflectionSpectrum[0] - kPi / height);
    EXPECT_GT(smoothGap, 1e-4 * s->reflectionSpectrum[0]);  // the prism is not the round cylinder
    EXPECT_GE(s->reflectionSamplingUncertainty[0], smoothGap) << "R_1 " << s->reflectionSpectrum[0];
  }
  const ShapeComparison smooth = compareShapes(sa, sb, ofSmooth());
  EXPECT_EQ(smooth.equivalent, Equivalence::No) << smooth.reason;
  EXPECT_FALSE(smooth.rigorous);
}

/// A 3-loop circle domain (boundary vertices on the circles) and its image under a disk automorphism.
GeneratedSurface threeLoopDomain(const Eigen::Vector2d& c1, double r1, const Eigen::Vector2d& c2, double r2) {
  return circleDomainMesh({c1, c2}, {r1, r2}, 0.05);
}
GeneratedSurface diskAutomorphismImage(GeneratedSurface g, std::complex<double> a) {
  for (Eigen::Index v = 0; v < g.V.rows(); ++v) {
    const std::complex<double> z(g.V(v, 0), g.V(v, 1)), w = (z - a) / (1.0 - std::conj(a) * z);
    g.V.row(v) << w.real(), w.imag(), 0;
  }
  return g;
}

TEST(BorderedShape, PlanarThreeLoopDomainAgainstItsMobiusImageAndAnotherDomainAgreesWithTheCircleDomainVerdict) {
  const GeneratedSurface base = threeLoopDomain({-0.4, 0.1}, 0.2, {0.35, -0.2}, 0.25);
  const GeneratedSurface image = diskAutomorphismImage(base, {0.25, -0.15});
  const GeneratedSurface other = threeLoopDomain({-0.3, -0.3}, 0.3, {0.4, 0.3}, 0.12);
  const test::Surface sb = test::makeSurface(base), si = test::makeSurface(image), so = test::makeSurface(other);
  const ShapeDescriptor db = describe(doubled(sb)), di = describe(doubled(si)), dother = describe(doubled(so));
  ASSERT_EQ(db.classKey(), "genus0/3");
  // A planar domain's adapted Ω is purely imaginary, and so is its canonical form (H' = 0).
  EXPECT_LT(db.canonicalReflectionForm.real().cwiseAbs().maxCoeff(), 1e-12);
  const ShapeComparison same = compareShapes(db, di, ofMesh());
  const ShapeComparison differ = compareShapes(db, dother, ofMesh());
  EXPECT_EQ(same.equivalent, Equivalence::Yes) << same.reason;
  EXPECT_EQ(differ.equivalent, Equivalence::No) << differ.reason;
  EXPECT_TRUE(differ.rigorous);
  // The canonical forms agree within their uncertainty for the Möbius pair (no ties here: T' is strictly reduced).
  EXPECT_LT((db.canonicalReflectionForm - di.canonicalReflectionForm).cwiseAbs().maxCoeff(),
            0.02 * db.canonicalReflectionForm.cwiseAbs().maxCoeff());
  // The circle-domain route (default method, matched metric, the front ends' smooth verdict) gives the same verdicts.
  const ShapeDescriptor cb = describeWithSampling(computeModule(sb.mesh, *sb.conn), sb.mesh, *sb.conn);
  const ShapeDescriptor ci = describeWithSampling(computeModule(si.mesh, *si.conn), si.mesh, *si.conn);
  const ShapeDescriptor co = describeWithSampling(computeModule(so.mesh, *so.conn), so.mesh, *so.conn);
  ASSERT_EQ(cb.kind, ModuleKind::CircleDomain);
  const ShapeComparison circleSame = compareShapes(cb, ci, ofSmooth()), circleDiffer = compareShapes(cb, co, ofSmooth());
  EXPECT_EQ(circleSame.equivalent, same.equivalent) << circleSame.reason;
  EXPECT_EQ(circleDiffer.equivalent, differ.equivalent) << circleDiffer.reason;
}

TEST(BorderedShape, HoledTorusAgainstItsRenumberingAndItsInversion) {
  const test::Surface s = test::holedTorus({0});
  const ShapeDescriptor d = describe(computeModule(s.mesh, *s.conn));
  ASSERT_EQ(d.classKey(), "genus1/1");
  ASSERT_EQ(d.reflectionSpectrum.size(), 8u);
  // H' mod 2 of a torus with a hole is one hyperbolic plane: Re of the canonical form is [[0, ½], [½, 0]].
  const Eigen::Matrix2d half = (Eigen::Matrix2d() << 0, 0.5, 0.5, 0).finished();
  EXPECT_LT((d.canonicalReflectionForm.real() - half).cwiseAbs().maxCoeff(), 1e-10);
  const test::Reindexed r = test::reindex(s.mesh.V, s.mesh.F);
  const test::Surface sr = test::makeSurface(r.V, r.F);
  const ShapeDescriptor e = describe(computeModule(sr.mesh, *sr.conn));
  for (std::size_t k = 0; k < d.reflectionSpectrum.size(); ++k)
    EXPECT_NEAR(e.reflectionSpectrum[k], d.reflectionSpectrum[k], 1e-10 * d.reflectionSpectrum[k]) << k;
  EXPECT_LT((e.canonicalReflectionForm - d.canonicalReflectionForm).cwiseAbs().maxCoeff(), 1e-9);
  const ShapeComparison c = compareShapes(d, e, ofMesh());
  EXPECT_EQ(c.equivalent, Equivalence::Yes) << c.reason;
  EXPECT_LT(c.distance, 1e-9);
  // An inversion in a sphere centred off the surface: another polyhedral surface, conformal to the same smooth one.
  Eigen::MatrixX3d W = s.mesh.V;
  const Eigen::RowVector3d centre(0.5, 0.3, 4.0);
  for (Eigen::Index v = 0; v < W.rows(); ++v) W.row(v) = (W.row(v) - centre) / (W.row(v) - centre).squaredNorm();
  const test::Surface si = test::makeSurface(W, s.mesh.F);
  const ShapeComparison inverted = compareShapes(d, describe(computeModule(si.mesh, *si.conn)), ofMesh());
  EXPECT_EQ(inverted.equivalent, Equivalence::Yes) << inverted.reason;
  EXPECT_GT(inverted.distance, 1e-6);
}

TEST(BorderedShape, RefineToNarrowsTheReflectionSpectrumBelowTheToleranceToo) {
  const test::Surface s = test::holedTorus({0});
  ModuleRequest request;
  request.refineTolerance = 0.01;
  const ModuleReport coarse = computeModule(s.mesh, *s.conn), refined = computeModule(s.mesh, *s.conn, request);
  const PeriodMatrixModule &c = *coarse.periodMatrix(), &r = *refined.periodMatrix();
  ASSERT_TRUE(c.adapted && r.adapted);
  auto widest = [](const std::vector<SpectrumValue>& values) {
    double w = 0;
    for (const SpectrumValue& v : values) w = std::max(w, v.bounds.width() / v.energy);
    return w;
  };
  EXPECT_GT(widest(c.adapted->spectrum), 0.01);  // so the tolerance asks for a refinement
  EXPECT_GE(r.refinementRounds, 1);
  EXPECT_LE(widest(r.adapted->spectrum), 0.01);
  EXPECT_LE(widest(r.spectrum), 0.01);
  // A refinement keeps the polyhedral surface: the refined brackets lie inside the coarse ones (nested P1 spaces).
  for (std::size_t k = 0; k < r.adapted->spectrum.size(); ++k) {
    EXPECT_GE(r.adapted->spectrum[k].bounds.lo, c.adapted->spectrum[k].bounds.lo * (1 - 1e-9)) << k;
    EXPECT_LE(r.adapted->spectrum[k].bounds.hi, c.adapted->spectrum[k].bounds.hi * (1 + 1e-9)) << k;
  }
}

TEST(BorderedShape, CodecAndIndexRowCarryTheReflectionSpectrum) {
  const FlatCylinder c = flatCylinder(2.0, 24);
  ShapeDescriptor d = describe(doubled(c.surface));
  d.samplingUncertainty.assign(d.invariants.size(), 1e-3);
  d.reflectionSamplingUncertainty.assign(d.reflectionSpectrum.size(), 2e-3);
  auto expectEqual = [&](const ShapeDescriptor& e, const char* what) {
    EXPECT_EQ(e.reflectionSpectrum, d.reflectionSpectrum) << what;
    ASSERT_EQ(e.reflectionSpectrumBounds.size(), d.reflectionSpectrumBounds.size()) << what;
    for (std::size_t k = 0; k < d.reflectionSpectrumBounds.size(); ++k) {
      EXPECT_EQ(e.reflectionSpectrumBounds[k].lo, d.reflectionSpectrumBounds[k].lo) << what;
      EXPECT_EQ(e.reflectionSpectrumBounds[k].hi, d.reflectionSpectrumBounds[k].hi) << what;
    }
    EXPECT_EQ(e.reflectionSamplingUncertainty, d.reflectionSamplingUncertainty) << what;
    EXPECT_EQ(e.canonicalReflectionForm, d.canonicalReflectionForm) << what;
  };
  const nlohmann::json j = io::toJson(d);
  EXPECT_EQ(j["reflection_spectrum"].size(), 8u);
  EXPECT_EQ(j["canonical_reflection_form"]["im"].size(), 1u);
  test::forEachCodecPath(d, expectEqual);
  // A row written before the field reads back without it; a bracket that misses its energy is refused.
  nlohmann::json old = j;
  for (const char* key : {"reflection_spectrum", "reflection_spectrum_bounds", "reflection_sampling_uncertainty",
                          "canonical_reflection_form"})
    old.erase(key);
  EXPECT_TRUE(io::descriptorFromJson(old).reflectionSpectrum.empty());
  nlohmann::json broken = j;
  broken["reflection_spectrum_bounds"][2] = {100.0, 101.0};
  EXPECT_THROW(io::descriptorFromJson(broken), InvalidRequestError);
}

TEST(BorderedShape, IndexQueryRanksAndJudgesByTheReflectionSpectrumToo) {
  // Annuli of moduli 2 and π²/2 (one double) and a finer mesh of the first, put into an index: the query by the
  // coarse one ranks its finer mesh first and the other annulus last, with the verdicts of compare.
  const std::string dir = test::scratchDir("bordered_index");
  ShapeIndex index(dir + "/i.db");
  std::vector<IndexEntry> entries;
  const std::vector<std::pair<std::string, std::pair<double, int>>> cylinders = {{"01", {kPi * kPi / 2, 40}},
                                                                                 {"02", {2.0, 56}}};
  for (const auto& [hash, c] : cylinders) {
    IndexEntry e;
    e.contentHash = "000000000000000000" + hash;
    e.path = "/cylinder" + hash + ".obj";
    e.request = "method=double";
    e.ok = true;
    e.descriptor = describe(doubled(flatCylinder(c.first, c.second).surface));
    entries.push_back(e);
  }
  index.put(entries);
  const ShapeDescriptor query = describe(doubled(flatCylinder(2.0, 40).surface));
  const std::vector<Neighbour> found = index.nearest(query, 2, ofMesh());
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].entry.path, "/cylinder02.obj");
  EXPECT_EQ(found[0].comparison.equivalent, Equivalence::Yes) << found[0].comparison.reason;
  EXPECT_EQ(found[1].entry.path, "/cylinder01.obj");
  EXPECT_EQ(found[1].comparison.equivalent, Equivalence::No) << found[1].comparison.reason;
  // The ranking distance is the verdict's: log(π²/4) on each of the 8 reflection energies, 0 on the energies.
  EXPECT_NEAR(found[1].distance, found[1].comparison.distance, 1e-12);
  EXPECT_NEAR(found[1].distance, std::sqrt(8.0) * std::log(kPi * kPi / 4), 1e-8);
  const DistanceMatrix m = index.matrix({});
  ASSERT_EQ(m.entries.size(), 2u);
  EXPECT_NEAR(m.distances[1], std::sqrt(8.0) * std::log(kPi * kPi / 4), 1e-8);  // index matrix: the same distance
  // k = 1: the scan decodes a row's reflection spectrum only when its energies do not already exclude it.
  const std::vector<Neighbour> nearest = index.nearest(query, 1, ofMesh());
  ASSERT_EQ(nearest.size(), 1u);
  EXPECT_EQ(nearest[0].entry.path, "/cylinder02.obj");
  EXPECT_LT(nearest[0].distance, 1e-8);
}

}  // namespace
