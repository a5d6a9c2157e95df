// Quadrilateral module: exact answers of docs/math.md "Quadrilateral", rigorous brackets, convergence, invariance, reciprocity.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "conformod/errors.h"
#include "conformod/invariants/quadrilateral.h"
#include "conformod/invariants/exact_moduli.h"
#include "support/surfaces.h"

using namespace conformod;
using conformod::test::makeSurface;

namespace {

std::array<int, 4> internalCorners(const test::Surface& s, const std::vector<int>& marked) {
  return resolveCorners(s.mesh, *s.conn, {marked[0], marked[1], marked[2], marked[3]});
}

QuadrilateralResult quadModule(const GeneratedSurface& g, const std::vector<int>& corners) {
  const auto s = makeSurface(g);
  return computeQuadrilateralModule(s.mesh, *s.conn, internalCorners(s, corners));
}

std::vector<int> rotated(const std::vector<int>& c) { return {c[1], c[2], c[3], c[0]}; }

}  // namespace

TEST(Quadrilateral, RectangleIsExact) {
  // f1 and f2 are linear, so the discrete solution is exact and both bounds coincide with b/a.
  const GeneratedSurface g = rectangleMesh(2.0, 1.5, 24, 18);
  const auto r = quadModule(g, g.marked);
  EXPECT_NEAR(r.module, 0.75, 1e-12);
  EXPECT_NEAR(r.bounds.lo, 0.75, 1e-9);
  EXPECT_NEAR(r.bounds.hi, 0.75, 1e-9);
  EXPECT_TRUE(r.bounds.contains(0.75));
  // The map is the rectangle itself, scaled to width 1.
  for (Eigen::Index v = 0; v < g.V.rows(); ++v) {
    EXPECT_NEAR(r.map.uv(v, 0), g.V(v, 0) / 2.0, 1e-9);
    EXPECT_NEAR(r.map.uv(v, 1), g.V(v, 1) / 2.0, 1e-9);
  }
}

TEST(Quadrilateral, BentRectangleKeepsItsModule) {
  // Isometric bending: the piecewise-linear strip is flat with width nx chords, so h = b / (nx chord).
  const int nx = 60;
  const double a = 3.0, b = 1.2, R = 1.0;
  const GeneratedSurface g = bentRectangleMesh(a, b, R, nx, 24);
  const auto r = quadModule(g, g.marked);
  const double chordWidth = nx * 2 * R * std::sin(a / (2 * R * nx));
  EXPECT_NEAR(r.module, b / chordWidth, 1e-10);
  EXPECT_NEAR(r.module, b / a, 1e-3 * b / a);
}

TEST(Quadrilateral, DiskWithEquallySpacedPointsHasModuleOne) {
  const double pi = std::numbers::pi;
  const GeneratedSurface g = diskMesh({0, pi / 2, pi, 3 * pi / 2}, 0.04);
  ASSERT_GT(g.V.rows(), 4000);
  ASSERT_LT(g.V.rows(), 7000);
  const auto r = quadModule(g, g.marked);
  // The mesh is an inscribed polygon, not the disk: its module differs from 1 by O(max-edge²), so the bracket
  // (rigorous for the polygon) is not asserted to contain 1.
  EXPECT_NEAR(r.module, 1.0, 7.5e-4);  // measured 2.5e-4 (P2)
}

TEST(Quadrilateral, DiskEllipticFormula) {
  const std::vector<double> angles{0, 1, 2.5, 4};
  EXPECT_NEAR(quadrilateralModuleOfCircle(angles), 1.156355937353167, 1e-13);
  const GeneratedSurface g = diskMesh(angles, 0.04);
  const auto r = quadModule(g, g.marked);
  EXPECT_NEAR(r.module, 1.156355937353167, 5e-4 * 1.156355937353167);  // measured 1.5e-4
}

TEST(Quadrilateral, PolygonalQuadrilateralsBracketSchwarzChristoffelValues) {
  struct Case {
    Eigen::Vector2d A, B;
    double h;
  };
  // The domain is exactly the polygon, so the bracket must contain the exact value.
  for (const Case& c : {Case{{7, 5}, {-1, 2}, 1.17336589158553}, Case{{8, 3}, {-1, 1}, 0.71853428024898}}) {
    const GeneratedSurface g = polygonQuadrilateralMesh(c.A, c.B, 0.085);
    ASSERT_GT(g.V.rows(), 2000);
    ASSERT_LT(g.V.rows(), 8000);
    const auto r = quadModule(g, g.marked);
    EXPECT_TRUE(r.bounds.contains(c.h)) << r.bounds.lo << " " << c.h << " " << r.bounds.hi;
    EXPECT_NEAR(r.module, c.h, 3e-4 * c.h) << g.V.rows() << " vertices";  // measured 2.9e-5, 1.2e-4
  }
}

TEST(Quadrilateral, SphericalCapMatchesDiskFormula) {
  // Stereographic projection is conformal and keeps the rim angles.
  const std::vector<double> angles{0, 1, 2.5, 4};
  const GeneratedSurface g = sphericalCapMesh(angles, 0.0, 0.03);
  const auto r = quadModule(g, g.marked);
  EXPECT_NEAR(r.module, 1.156355937353167, 1e-4 * 1.156355937353167);  // measured 3.4e-5
}

TEST(Quadrilateral, QuarterTurnedLabellingBracketsTheReciprocal) {
  // h(p2,p3,p4,p1) = 1/h(p1..p4): on the Schwarz–Christoffel polygons both labellings' brackets must contain the
  // published value or its reciprocal (each bracket comes from its own two solves).
  const GeneratedSurface g = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.2);
  const auto r1 = quadModule(g, g.marked);
  const auto r2 = quadModule(g, rotated(g.marked));
  EXPECT_TRUE(r1.bounds.contains(1.17336589158553)) << r1.bounds.lo << " " << r1.bounds.hi;
  EXPECT_TRUE(r2.bounds.contains(1 / 1.17336589158553)) << r2.bounds.lo << " " << r2.bounds.hi;
}

TEST(Quadrilateral, ReversedCornerOrderGivesSameModule) {
  const GeneratedSurface g = diskMesh({0, 1, 2.5, 4}, 0.05);
  const auto r1 = quadModule(g, g.marked);
  // p2 p1 p4 p3 walks the loop the other way with the same sides γ1, γ3 (the mirror image): same h.
  const auto r2 = quadModule(g, {g.marked[1], g.marked[0], g.marked[3], g.marked[2]});
  EXPECT_NEAR(r2.module, r1.module, 1e-12 * r1.module);
  // Flipping the surface's orientation does not change h.
  GeneratedSurface flipped = g;
  flipped.F.col(1).swap(flipped.F.col(2));
  const auto r3 = quadModule(flipped, g.marked);
  EXPECT_NEAR(r3.module, r1.module, 1e-12 * r1.module);
}

TEST(Quadrilateral, InvariantUnderRigidMotionScalingAndReindexing) {
  const GeneratedSurface g = sphericalCapMesh({0, 1.3, 2.2, 4.4}, 0.3, 0.06);
  const double h = quadModule(g, g.marked).module;

  GeneratedSurface moved = g;
  moved.V = test::rigidMotion(g.V, 37.5);
  EXPECT_NEAR(quadModule(moved, g.marked).module, h, 1e-9 * h);

  const test::Reindexed re = test::reindex(g.V, g.F);
  GeneratedSurface shuffled = g;
  shuffled.V = re.V;
  shuffled.F = re.F;
  std::vector<int> c;
  for (int v : g.marked) c.push_back(re.newId[v]);
  EXPECT_NEAR(quadModule(shuffled, c).module, h, 1e-9 * h);
}

// The convergence order of the bracket width (P1 and P2, against the corner-angle prediction) and the nesting
// of brackets under subdivision are tested in test_lagrange_elements.cpp.

TEST(Quadrilateral, RefineToReachesToleranceWithoutChangingTheSurface) {
  const GeneratedSurface g = polygonQuadrilateralMesh({8, 3}, {-1, 1}, 0.4);
  const auto s = makeSurface(g);
  QuadrilateralOptions opt;
  opt.refineTolerance = 2e-3;
  const auto r = computeQuadrilateralModule(s.mesh, *s.conn, internalCorners(s, g.marked), opt);
  EXPECT_FALSE(r.refinementLimited);
  EXPECT_GT(r.map.V.rows(), g.V.rows());
  EXPECT_LE(r.bounds.width() / r.module, 2e-3);
  EXPECT_TRUE(r.bounds.contains(0.71853428024898)) << r.bounds.lo << " " << r.bounds.hi;
  // Old vertices keep their ids and positions; every new vertex lies inside the polygon (z = 0).
  EXPECT_TRUE(r.map.V.topRows(g.V.rows()).isApprox(g.V));
  EXPECT_LT(r.map.V.col(2).cwiseAbs().maxCoeff(), 1e-15);
  // Surface area is unchanged by refinement.
  auto area = [](const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
    double a = 0;
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      a += 0.5 * (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0))).norm();
    return a;
  };
  EXPECT_NEAR(area(r.map.V, r.map.F), area(g.V, g.F), 1e-10);
}

TEST(Quadrilateral, RefineToStopsAtVertexLimit) {
  const GeneratedSurface g = diskMesh({0, 1, 2.5, 4}, 0.1);
  const auto s = makeSurface(g);
  QuadrilateralOptions opt;
  opt.refineTolerance = 1e-6;
  opt.maxVertices = 3000;
  const auto r = computeQuadrilateralModule(s.mesh, *s.conn, internalCorners(s, g.marked), opt);
  EXPECT_TRUE(r.refinementLimited);
  EXPECT_LE(r.map.V.rows(), 3000);
}

TEST(Quadrilateral, MapSendsCornersToRectangleCorners) {
  const GeneratedSurface g = diskMesh({0, 1, 2.5, 4}, 0.08);
  const auto r = quadModule(g, g.marked);
  const double h = r.module;
  const Eigen::Vector2d expected[4] = {{0, 0}, {1, 0}, {1, h}, {0, h}};
  for (int k = 0; k < 4; ++k) EXPECT_LT((r.map.uv.row(g.marked[k]).transpose() - expected[k]).norm(), 1e-12);
  EXPECT_GE(r.map.uv.minCoeff(), -1e-12);
  EXPECT_LE(r.map.uv.col(0).maxCoeff(), 1 + 1e-12);
  EXPECT_LE(r.map.uv.col(1).maxCoeff(), h + 1e-12);
}

TEST(Quadrilateral, CornerValidation) {
  const GeneratedSurface g = rectangleMesh(1, 1, 4, 4);
  const auto s = makeSurface(g);
  const auto& c = g.marked;
  EXPECT_THROW(resolveCorners(s.mesh, *s.conn, {c[0], c[1], c[2], 12}), InvalidRequestError);     // interior vertex
  EXPECT_THROW(resolveCorners(s.mesh, *s.conn, {c[0], c[1], c[2], c[2]}), InvalidRequestError);   // repeated
  EXPECT_THROW(resolveCorners(s.mesh, *s.conn, {c[0], c[2], c[1], c[3]}), InvalidRequestError);   // not cyclic
  EXPECT_THROW(resolveCorners(s.mesh, *s.conn, {c[0], c[1], c[2], 1000}), InvalidRequestError);   // out of range
  EXPECT_NO_THROW(resolveCorners(s.mesh, *s.conn, {c[3], c[2], c[1], c[0]}));                     // reversed is fine
}

TEST(Quadrilateral, AutoCornersAreAtEqualArcLength) {
  const GeneratedSurface g = rectangleMesh(1, 1, 8, 8);
  const auto s = makeSurface(g);
  const auto c = autoCorners(s.mesh, *s.conn);
  // Vertex 0 is the smallest boundary id; the square's corners are at quarter perimeters.
  std::array<int, 4> expected{g.marked[0], g.marked[1], g.marked[2], g.marked[3]};
  EXPECT_EQ(c, expected);
  const auto r = computeQuadrilateralModule(s.mesh, *s.conn, c);
  EXPECT_NEAR(r.module, 1.0, 1e-12);
}
