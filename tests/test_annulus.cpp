// Annulus module: surfaces of revolution (docs/math.md "Annulus"), the eccentric planar annulus, rigorous brackets,
// independence of the cut, invariance, and the map onto {r < |z| < 1}.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "conformod/invariants/annulus.h"
#include "conformod/invariants/exact_moduli.h"
#include "conformod/mesh/refinement.h"
#include "support/surfaces.h"

using namespace conformod;
using conformod::test::makeSurface;

namespace {

AnnulusResult annulusModule(const GeneratedSurface& g, const AnnulusOptions& opt = {}) {
  const auto s = makeSurface(g);
  return computeAnnulusModule(s.mesh, *s.conn, opt);
}

}  // namespace

TEST(Annulus, CylinderIsExactForItsPolyhedralSurface) {
  // The prism is developable: a flat cylinder of circumference n·2R·sin(π/n). f and g are linear there.
  const int n = 64;
  const double R = 1.0, H = 1.5;
  const auto r = annulusModule(cylinderMesh(R, H, n));
  const double circumference = n * 2 * R * std::sin(std::numbers::pi / n);
  const double exactPL = std::exp(-2 * std::numbers::pi * H / circumference);
  EXPECT_NEAR(r.module, exactPL, 1e-10);
  EXPECT_TRUE(r.bounds.contains(exactPL));
  EXPECT_NEAR(r.bounds.width(), 0.0, 1e-9);
  EXPECT_NEAR(r.module, cylinderModule(R, H), 2e-3 * cylinderModule(R, H));
}

TEST(Annulus, ConeFrustumAndCatenoidAt50KVertices) {
  struct Case {
    GeneratedSurface g;
    double exact;
  };
  const bool sanitized = std::getenv("CONFORMOD_SANITIZED") != nullptr;
  const int n1 = sanitized ? 240 : 480, n2 = sanitized ? 200 : 400;
  for (const Case& c : {Case{coneFrustumMesh(0.5, 1.0, 1.0, n1), 0.25}, Case{catenoidMesh(1.0, 1.0, n2), std::exp(-2.0)}}) {
    EXPECT_NEAR(c.g.exactModule, c.exact, 1e-14);
    if (!sanitized) EXPECT_GT(c.g.V.rows(), 45000);
    const auto r = annulusModule(c.g);
    // (The bracket is of the piecewise-linear surface, which is not the smooth one: checked on planar meshes.)
    EXPECT_NEAR(r.module, c.exact, (sanitized ? 4e-4 : 1e-4) * c.exact) << c.g.V.rows() << " vertices";
  }
}

TEST(Annulus, EccentricPlanarAnnulusMatchesClosedForm) {
  const double c = 0.35, rho = 0.3;
  const auto r = annulusModule(circlePolygonDomainMesh({{c, 0.0}}, {rho}, 0.02));
  const double exact = eccentricAnnulusModule(c, rho);
  EXPECT_NEAR(r.module, exact, 1e-3 * exact);
}

TEST(Annulus, ConvergesAtSecondOrderUnderRefinement) {
  // Smooth solution: the energy error and the bracket width are O(h²), a factor ~4 per subdivision.
  GeneratedSurface g = coneFrustumMesh(0.5, 1.0, 1.0, 24);
  std::vector<double> widths;
  Interval previous{0, 1};
  for (int level = 0; level < 3; ++level) {
    const auto r = annulusModule(g);
    // Subdivision nests the spaces: each bracket lies inside the previous one.
    EXPECT_GE(r.bounds.lo, previous.lo) << "level " << level;
    EXPECT_LE(r.bounds.hi, previous.hi) << "level " << level;
    previous = r.bounds;
    widths.push_back(r.bounds.width());
    subdivideMidpoint(g.V, g.F);
  }
  for (std::size_t i = 1; i < widths.size(); ++i) EXPECT_NEAR(std::log2(widths[i - 1] / widths[i]), 2.0, 0.3);
}

TEST(Annulus, IndependentOfTheCut) {
  // Two cuts differ by an exact form, so the discrete conjugate energy is the same up to rounding.
  const GeneratedSurface g = circlePolygonDomainMesh({{0.2, -0.25}}, {0.3}, 0.05);
  const auto s = makeSurface(g);
  const auto r0 = computeAnnulusModule(s.mesh, *s.conn);
  const int outer = r0.outerLoop;
  const auto& loop = s.conn->boundaryLoops()[outer];
  AnnulusOptions a, b;
  a.cutStartVertex = loop[0];
  b.cutStartVertex = loop[loop.size() / 2];
  const auto ra = computeAnnulusModule(s.mesh, *s.conn, a);
  const auto rb = computeAnnulusModule(s.mesh, *s.conn, b);
  EXPECT_NE(ra.cut, rb.cut);
  EXPECT_NEAR(ra.module, r0.module, 1e-10 * r0.module);
  EXPECT_NEAR(rb.module, r0.module, 1e-10 * r0.module);
  EXPECT_NEAR(ra.energyG, rb.energyG, 1e-10 * ra.energyG);
  // The maps agree too (up to a rotation of the annulus fixed by where g is pinned).
  for (int v = 0; v < s.mesh.V.rows(); v += 97)
    EXPECT_NEAR(ra.map.uv.row(v).norm(), rb.map.uv.row(v).norm(), 1e-9);
}

TEST(Annulus, InvariantUnderRigidMotionScalingAndReindexing) {
  const GeneratedSurface g = catenoidMesh(1.0, 0.8, 48);
  const double r = annulusModule(g).module;
  GeneratedSurface moved = g;
  moved.V = test::rigidMotion(g.V, 0.013);
  EXPECT_NEAR(annulusModule(moved).module, r, 1e-9 * r);
  const auto re = test::reindex(g.V, g.F);
  GeneratedSurface shuffled = g;
  shuffled.V = re.V;
  shuffled.F = re.F;
  EXPECT_NEAR(annulusModule(shuffled).module, r, 1e-9 * r);
}

TEST(Annulus, MapIsOntoTheRoundAnnulusAndOrientationPreserving) {
  const GeneratedSurface g = circlePolygonDomainMesh({{0.3, 0.1}}, {0.25}, 0.05);
  const auto s = makeSurface(g);
  const auto r = computeAnnulusModule(s.mesh, *s.conn);
  const Eigen::VectorXd radius = r.map.uv.rowwise().norm();
  EXPECT_GE(radius.minCoeff(), r.module - 1e-12);
  EXPECT_LE(radius.maxCoeff(), 1 + 1e-12);
  // Away from the cut, image triangles keep the (counter-clockwise) orientation.
  int positive = 0, negative = 0;
  for (Eigen::Index f = 0; f < s.mesh.F.rows(); ++f) {
    const Eigen::Vector2d a = r.map.uv.row(s.mesh.F(f, 0)), b = r.map.uv.row(s.mesh.F(f, 1)), c = r.map.uv.row(s.mesh.F(f, 2));
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    (area > 0 ? positive : negative)++;
  }
  EXPECT_EQ(negative, 0);
  EXPECT_GT(positive, 0);
  // The planar domain is already conformal to the annulus by a Möbius map: compare with the closed form.
  EXPECT_NEAR(r.module, eccentricAnnulusModule(std::hypot(0.3, 0.1), 0.25), 3e-3);
}

TEST(Annulus, RefineToReachesTolerance) {
  const GeneratedSurface g = coneFrustumMesh(0.5, 1.0, 1.0, 16);
  AnnulusOptions opt;
  opt.refineTolerance = 1e-4;
  const auto coarse = annulusModule(g);
  const auto r = annulusModule(g, opt);
  EXPECT_FALSE(r.refinementLimited);
  EXPECT_GT(r.refinementRounds, 0);
  EXPECT_LE(r.bounds.width() / r.module, 1e-4);
  // Refinement keeps the polyhedral surface, so the new bracket lies inside the coarse one; the
  // 16-gon cross-sections differ from circles by ~π²/(6·16²) in circumference, hence the loose match.
  EXPECT_TRUE(coarse.bounds.contains(r.bounds.lo) && coarse.bounds.contains(r.bounds.hi));
  EXPECT_NEAR(r.module, 0.25, 4e-3);
}

TEST(Annulus, InversionThatMakesTheInnerLoopLongerKeepsTheModuleAndSwapsTheMap) {
  // z -> 1/(z - c) with c the hole's centre maps the eccentric annulus onto a conformally equivalent one in which
  // the old inner circle (now radius 1/rho) is the longer loop. The round annulus has the automorphism z -> r/z
  // that swaps its boundaries, so r is the same and the new map is r / (old map) up to a rotation.
  const double c = 0.35, rho = 0.3;
  const GeneratedSurface g = circlePolygonDomainMesh({{c, 0.0}}, {rho}, 0.04);
  GeneratedSurface inverted = g;
  for (int v = 0; v < g.V.rows(); ++v) {
    const std::complex<double> w = 1.0 / (std::complex<double>(g.V(v, 0), g.V(v, 1)) - c);
    inverted.V(v, 0) = w.real();
    inverted.V(v, 1) = w.imag();
  }
  const auto before = annulusModule(g);
  const auto after = annulusModule(inverted);
  EXPECT_NE(before.outerLoop, after.outerLoop);  // the 3D-longer loop changed
  // Both differ from the smooth r by their polygons' chord error (measured at 4.6K vertices: -1.3e-3 and +1.9e-4
  // relative, 1.1e-3 in the map's radii), which the tolerances allow twice over.
  const double exact = eccentricAnnulusModule(c, rho);
  EXPECT_NEAR(before.module, exact, 2.5e-3 * exact);
  EXPECT_NEAR(after.module, exact, 4e-4 * exact);
  double worst = 0;
  for (int v = 0; v < g.V.rows(); ++v)
    worst = std::max(worst, std::abs(after.map.uv.row(v).norm() * before.map.uv.row(v).norm() - before.module));
  EXPECT_LT(worst, 2.2e-3) << "|new map| * |old map| = r at every vertex";
}
