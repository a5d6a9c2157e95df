// P1/P2 Lagrange elements and the rigorous energy enclosures: exactness on polynomials, enclosures against an
// independent quad-precision recomputation, brackets against exact values, nesting, convergence of the width.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>

#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/annulus.h"
#include "conformod/invariants/quadrilateral.h"
#include "conformod/mesh/refinement.h"
#include "conformod/solve/lagrange_elements.h"
#include "support/surfaces.h"

using namespace conformod;
using conformod::test::makeSurface;

namespace {

using Quad = __float128;

Quad sqrtQuad(Quad a) {  // two Newton steps from the long-double root: full quad precision
  if (a <= 0) return 0;
  Quad x = std::sqrt(static_cast<long double>(a));
  for (int i = 0; i < 2; ++i) x = (x + a / x) / 2;
  return x;
}

/// ∫|∇u|² of the P1/P2 function u computed in __float128, independently of lagrange_elements.cpp: gradients of the
/// nodal basis in the triangle's plane (3D coordinates), edge-midpoint quadrature.
Quad quadPrecisionEnergy(const SurfaceMesh& conn, const Eigen::MatrixX3d& V, int order, const Eigen::VectorXd& u) {
  Quad total = 0;
  for (int f = 0; f < conn.nFaces(); ++f) {
    Quad x[3][3];
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) x[k][d] = V(conn.faces()(f, k), d);
    Quad e1[3], e2[3];
    for (int d = 0; d < 3; ++d) e1[d] = x[1][d] - x[0][d], e2[d] = x[2][d] - x[0][d];
    // Gram matrix of the edges; ∇λ1, ∇λ2 in the edge basis are the rows of its inverse.
    Quad g11 = 0, g12 = 0, g22 = 0;
    for (int d = 0; d < 3; ++d) g11 += e1[d] * e1[d], g12 += e1[d] * e2[d], g22 += e2[d] * e2[d];
    const Quad det = g11 * g22 - g12 * g12;
    if (det <= 0) continue;
    const Quad area = sqrtQuad(det) / 2;
    // Inner products of the barycentric gradients: ∇λ_i·∇λ_j, i, j in {1, 2}: inverse Gram; λ0 = 1 − λ1 − λ2.
    Quad G[3][3];
    G[1][1] = g22 / det, G[2][2] = g11 / det, G[1][2] = G[2][1] = -g12 / det;
    G[0][1] = G[1][0] = -(G[1][1] + G[1][2]);
    G[0][2] = G[2][0] = -(G[2][1] + G[2][2]);
    G[0][0] = -(G[0][1] + G[0][2]);
    int dofs[6];
    faceDofs(conn, order, f, dofs);
    for (int k = 0; k < 3; ++k) {
      Quad lambda[3] = {0, 0, 0};
      lambda[k] = lambda[(k + 1) % 3] = 0.5;
      Quad c[3];  // ∂u/∂λ_a at the point
      for (int a = 0; a < 3; ++a) {
        if (order == 1) {
          c[a] = u[dofs[a]];
        } else {
          const int next = (a + 1) % 3, prev = (a + 2) % 3;
          c[a] = Quad(u[dofs[a]]) * (4 * lambda[a] - 1) + 4 * Quad(u[dofs[3 + a]]) * lambda[next] +
                 4 * Quad(u[dofs[3 + prev]]) * lambda[prev];
        }
      }
      Quad sq = 0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) sq += c[a] * c[b] * G[a][b];
      total += sq * area / 3;
    }
  }
  return total;
}

double toDouble(Quad x) { return static_cast<double>(x); }

/// Random values at every dof, so nothing cancels by construction.
Eigen::VectorXd randomFunction(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-1, 1);
  Eigen::VectorXd u(n);
  for (int i = 0; i < n; ++i) u[i] = uniform(rng);
  return u;
}

std::array<int, 4> internalCorners(const test::Surface& s, const std::vector<int>& marked) {
  return resolveCorners(s.mesh, *s.conn, {marked[0], marked[1], marked[2], marked[3]});
}

QuadrilateralResult quadModule(const GeneratedSurface& g, int order, double refineTo = 0, int maxVertices = 3'000'000) {
  const auto s = makeSurface(g);
  QuadrilateralOptions opt;
  opt.order = order;
  opt.refineTolerance = refineTo;
  opt.maxVertices = maxVertices;
  return computeQuadrilateralModule(s.mesh, *s.conn, internalCorners(s, g.marked), opt);
}

constexpr double kSC1 = 1.17336589158553;  // A = 7+5i, B = −1+2i (docs/math.md "Quadrilateral")
constexpr double kSC2 = 0.71853428024898;  // A = 8+3i, B = −1+i

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }

}  // namespace

TEST(LagrangeElements, P2EnergyOfAQuadraticIsItsExactDirichletIntegral) {
  // u = x² − 3xy + 2y² + x on a curved, non-uniform planar mesh; P2 reproduces it, so uᵀKu and the enclosure must
  // equal ∫|∇u|², here computed per triangle from coordinates in quad precision.
  const GeneratedSurface g = diskMesh({0, 1, 2.5, 4}, 0.2);
  const auto s = makeSurface(g);
  const SurfaceMesh& m = *s.conn;
  const int n = lagrangeDofCount(m, 2);
  Eigen::VectorXd u(n);
  auto p = [](double x, double y) { return x * x - 3 * x * y + 2 * y * y + x; };
  for (int v = 0; v < m.nVertices(); ++v) u[v] = p(g.V(v, 0), g.V(v, 1));
  for (int e = 0; e < m.nEdges(); ++e) {
    const int h = m.edgeHalfedge(e);
    const Eigen::RowVector3d mid = 0.5 * (g.V.row(m.tailVertex(h)) + g.V.row(m.tipVertex(h)));
    u[m.nVertices() + e] = p(mid.x(), mid.y());
  }
  // Exact: ∇u = (2x − 3y + 1, −3x + 4y); |∇u|² is quadratic, so the edge-midpoint rule is exact.
  Quad exact = 0;
  for (int f = 0; f < m.nFaces(); ++f) {
    const Eigen::Vector3d a = g.V.row(m.faces()(f, 0)), b = g.V.row(m.faces()(f, 1)), c = g.V.row(m.faces()(f, 2));
    const Quad area = Quad(0.5) * ((Quad(b.x()) - a.x()) * (Quad(c.y()) - a.y()) - (Quad(c.x()) - a.x()) * (Quad(b.y()) - a.y()));
    for (const auto& [P, Q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      const Quad x = (Quad(P.x()) + Q.x()) / 2, y = (Quad(P.y()) + Q.y()) / 2;
      const Quad gx = 2 * x - 3 * y + 1, gy = -3 * x + 4 * y;
      exact += (gx * gx + gy * gy) * area / 3;
    }
  }
  const Eigen::SparseMatrix<double> K = lagrangeStiffness(m, edgeLengths(m, g.V), 2);
  EXPECT_NEAR(u.dot(K * u), toDouble(exact), 1e-12 * toDouble(exact));
  const Interval e = dirichletEnergyEnclosure(m, g.V, 2, u);
  // The enclosure is of the P2 interpolant on the exact triangles (measured width 1.4e-12 relative).
  EXPECT_LE(Quad(e.lo), exact);
  EXPECT_GE(Quad(e.hi), exact);
  EXPECT_LT(e.width(), 5e-12 * toDouble(exact));
  // The P1 interpolant of a quadratic is not exact: its energy must differ at the mesh-size level.
  Eigen::VectorXd u1 = u.head(m.nVertices());
  EXPECT_GT(std::abs(dirichletEnergyEnclosure(m, g.V, 1, u1).lo - toDouble(exact)), 1e-4 * toDouble(exact));
}

TEST(LagrangeElements, EnclosureContainsTheQuadPrecisionEnergy) {
  // Random functions (no cancellation structure) on a curved 3D mesh: the enclosure must contain the __float128
  // value and be narrow.
  const GeneratedSurface g = sphericalCapMesh({0, 1.3, 2.2, 4.4}, 0.3, 0.08);
  const auto s = makeSurface(g);
  for (int order : {1, 2}) {
    const Eigen::VectorXd u = randomFunction(lagrangeDofCount(*s.conn, order), 7u + order);
    const Interval e = dirichletEnergyEnclosure(*s.conn, g.V, order, u);
    const Quad ref = quadPrecisionEnergy(*s.conn, g.V, order, u);
    EXPECT_LE(Quad(e.lo), ref) << "order " << order;
    EXPECT_GE(Quad(e.hi), ref) << "order " << order;
    EXPECT_LT(e.width(), 1e-12 * toDouble(ref)) << "order " << order;
    // The floating-point quadratic form agrees too, to its own (unbounded) rounding.
    const Eigen::SparseMatrix<double> K = lagrangeStiffness(*s.conn, edgeLengths(*s.conn, g.V), order);
    EXPECT_NEAR(u.dot(K * u), toDouble(ref), 1e-11 * toDouble(ref));
  }
}

TEST(LagrangeElements, LongThinStripBracketContainsItsExactModule) {
  // Rectangle 1 × 142: h = 142 exactly, f1 and f2 are linear, so the discrete minimisers are exact and every
  // rounding error decides whether 142 is inside. uᵀLu with a 1e-11 margin failed here (issue #10).
  const GeneratedSurface g = rectangleMesh(1.0, 142.0, 6, 1000);
  const auto s = makeSurface(g);
  for (int order : {1, 2}) {
    const auto r = quadModule(g, order);
    EXPECT_TRUE(r.bounds.contains(142.0)) << "order " << order << ": " << r.bounds.lo - 142 << " " << r.bounds.hi - 142;
    EXPECT_LT(r.bounds.width() / 142.0, 1e-11) << "order " << order;
  }
  // Energy of the computed f1 against quad precision (P1, the case).
  const auto r = quadModule(g, 1);
  const Quad ref = quadPrecisionEnergy(*s.conn, g.V, 1, r.f1);
  EXPECT_LE(Quad(r.energyF1Bounds.lo), ref);
  EXPECT_GE(Quad(r.energyF1Bounds.hi), ref);
}

TEST(LagrangeElements, SchwarzChristoffelBracketsP2InsideP1) {
  // Planar polygons: the bracket must contain the published module for both orders; P1 ⊂ P2 on one mesh, so the
  // P2 energies are smaller and its bracket lies inside the P1 bracket.
  for (const auto& [A, B, h] : {std::tuple{Eigen::Vector2d(7, 5), Eigen::Vector2d(-1, 2), kSC1},
                                std::tuple{Eigen::Vector2d(8, 3), Eigen::Vector2d(-1, 1), kSC2}}) {
    const GeneratedSurface g = polygonQuadrilateralMesh(A, B, 0.3);
    const auto p1 = quadModule(g, 1), p2 = quadModule(g, 2);
    EXPECT_TRUE(p1.bounds.contains(h)) << p1.bounds.lo << " " << p1.bounds.hi;
    EXPECT_TRUE(p2.bounds.contains(h)) << p2.bounds.lo << " " << p2.bounds.hi;
    EXPECT_GT(p2.bounds.lo, p1.bounds.lo);
    EXPECT_LT(p2.bounds.hi, p1.bounds.hi);
  }
}

TEST(LagrangeElements, BracketsNestAndWidthConvergesAtTheCornerLimitedOrder) {
  // Midpoint subdivision nests the spaces, so each bracket lies inside the previous one. With uniform meshes the
  // corner singularities limit both orders: at a corner of interior angle α where Dirichlet meets Neumann data the
  // solution behaves like r^(π/2α), so the energy error (and the width) is O(size^(π/α)) for the largest α.
  const Eigen::Vector2d corners[4] = {{0, 0}, {1, 0}, {7, 5}, {-1, 2}};
  double largestAngle = 0;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d in = corners[(k + 3) % 4] - corners[k], out = corners[(k + 1) % 4] - corners[k];
    const double angle = std::atan2(out.x() * in.y() - out.y() * in.x(), in.dot(out));  // from out to in
    largestAngle = std::max(largestAngle, angle < 0 ? angle + 2 * std::numbers::pi : angle);
  }
  const double predicted = std::numbers::pi / largestAngle;  // 1.284 (the corner at 1, 140.2°)
  GeneratedSurface g = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.5);
  const int levels = sanitized() ? 3 : 4;
  for (int order : {1, 2}) {
    GeneratedSurface m = g;
    std::vector<double> widths;
    Interval previous{-INFINITY, INFINITY};
    for (int level = 0; level < levels; ++level) {
      const auto r = quadModule(m, order);
      EXPECT_TRUE(r.bounds.contains(kSC1)) << "order " << order << " level " << level;
      EXPECT_GE(r.bounds.lo, previous.lo) << "order " << order << " level " << level;
      EXPECT_LE(r.bounds.hi, previous.hi) << "order " << order << " level " << level;
      previous = r.bounds;
      widths.push_back(r.bounds.width() / r.module);
      subdivideMidpoint(m.V, m.F);
    }
    const double measured = std::log2(widths[widths.size() - 2] / widths.back());
    EXPECT_NEAR(measured, predicted, 0.12) << "order " << order;  // measured 1.37 (P1), 1.32 (P2)
  }
}

TEST(LagrangeElements, AdaptiveP2ReachesTightTolerancesOnSchwarzChristoffel) {
  // Adaptive refinement at the corners restores the P2 rate: 1e-6 relative width within a few thousand vertices,
  // the bracket still containing the published value; uniform P1 would need millions (issue #10).
  const GeneratedSurface g = polygonQuadrilateralMesh({8, 3}, {-1, 1}, 0.4);
  const double tol = sanitized() ? 1e-5 : 1e-6;
  const auto r = quadModule(g, 2, tol);
  EXPECT_FALSE(r.refinementLimited);
  EXPECT_LE(r.bounds.width() / r.module, tol);
  EXPECT_TRUE(r.bounds.contains(kSC2)) << r.bounds.lo - kSC2 << " " << r.bounds.hi - kSC2;
  EXPECT_LT(r.map.V.rows(), 20000);
  // The first solve is on the mesh graded a priori towards the corners (γ = π/(2α) < 2 at all four corners of
  // this polygon but the right-angled one); the predicted grading reaches 1e-6 in two Dörfler rounds (measured 2).
  // The last history entry is the reported bracket.
  ASSERT_EQ(static_cast<int>(r.refinementHistory.size()), r.refinementRounds + 1);
  EXPECT_GT(r.refinementHistory.front().vertices, g.V.rows());
  EXPECT_LE(r.refinementRounds, sanitized() ? 2 : 3);
  EXPECT_GT(*std::max_element(r.cornerGradingLevels.begin(), r.cornerGradingLevels.end()), 0);
  EXPECT_NEAR(r.refinementHistory.back().relativeWidth, r.bounds.width() / r.module, 1e-3 * tol);
  // The indicator tracks the gap: Σ defect ≈ 2 E(f2)·(relative width)/2 within a factor of 2 at the end.
  const double gap = r.bounds.width();
  EXPECT_GT(r.refinementHistory.back().indicator, 0.5 * gap);
  EXPECT_LT(r.refinementHistory.back().indicator, 2.0 * gap);
  // The surface is unchanged: old vertices in place, all new ones on the plane z = 0.
  EXPECT_TRUE(r.map.V.topRows(g.V.rows()).isApprox(g.V));
  EXPECT_EQ(r.map.V.col(2).cwiseAbs().maxCoeff(), 0.0);
}

TEST(LagrangeElements, AnnulusP2BracketInsideP1AndRefinementNests) {
  // An eccentric planar annulus: P2 brackets inside P1 brackets on the same mesh; the refined bracket inside the
  // coarse one; both contain the closed form up to the polygonal approximation of the circles (checked as nesting
  // only: the polygon's module is not known in closed form).
  const GeneratedSurface g = circlePolygonDomainMesh({{0.3, 0.1}}, {0.25}, 0.08);
  const auto s = makeSurface(g);
  AnnulusOptions o1, o2;
  o1.order = 1;
  o2.order = 2;
  const auto a1 = computeAnnulusModule(s.mesh, *s.conn, o1);
  const auto a2 = computeAnnulusModule(s.mesh, *s.conn, o2);
  EXPECT_GT(a2.bounds.lo, a1.bounds.lo);
  EXPECT_LT(a2.bounds.hi, a1.bounds.hi);
  EXPECT_LT(a2.bounds.width(), 0.25 * a1.bounds.width());
  o2.refineTolerance = 1e-5;
  const auto a3 = computeAnnulusModule(s.mesh, *s.conn, o2);
  EXPECT_LE(a3.bounds.width() / a3.module, 1e-5);
  EXPECT_GE(a3.bounds.lo, a2.bounds.lo);
  EXPECT_LE(a3.bounds.hi, a2.bounds.hi);
  // Energy of the computed g (with its cut shifts) against quad precision is covered by the enclosure test; here
  // the conjugate pair must satisfy E(f)·E(g) ≈ 1 (Cauchy–Riemann), to the bracket's accuracy.
  EXPECT_NEAR(a3.energyF * a3.energyG, 1.0, 1e-4);
}

TEST(LagrangeElements, RefinedFacesKnowTheirExactPlaceOnTheInputSurface) {
  // Red–green refinement records each face's input face and dyadic barycentric corners: they reproduce the
  // (rounded) refined vertex positions, and the enclosure evaluated from them (measured 1.1e-12 relative) overlaps the one from the rounded
  // positions (the two surfaces differ by ulps).
  const GeneratedSurface g = sphericalCapMesh({0, 1.3, 2.2, 4.4}, 0.3, 0.15);
  Eigen::MatrixX3d V = g.V;
  Eigen::MatrixX3i F = g.F;
  FaceOrigin origin = FaceOrigin::identity(static_cast<int>(F.rows()));
  std::mt19937 rng(3);
  for (int round = 0; round < 4; ++round) {
    std::vector<char> marked(F.rows());
    for (auto& m : marked) m = (rng() % 3) == 0;
    refineRedGreen(V, F, marked, &origin);
  }
  ASSERT_EQ(origin.face.size(), static_cast<std::size_t>(F.rows()));
  double worst = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      Eigen::RowVector3d x = Eigen::RowVector3d::Zero();
      for (int j = 0; j < 3; ++j) x += origin.bary[f][3 * k + j] * g.V.row(g.F(origin.face[f], j));
      worst = std::max(worst, (x - V.row(F(f, k))).norm());
    }
  EXPECT_LT(worst, 1e-15);
  const SurfaceMesh m(F, static_cast<int>(V.rows()));
  const Eigen::VectorXd u = randomFunction(lagrangeDofCount(m, 2), 11);
  const ExactSurface exact{&g.V, &g.F, &origin};
  const Interval onInput = dirichletEnergyEnclosure(m, V, 2, u, nullptr, &exact);
  const Interval onRounded = dirichletEnergyEnclosure(m, V, 2, u);
  EXPECT_LE(std::max(onInput.lo, onRounded.lo), std::min(onInput.hi, onRounded.hi));
  EXPECT_LT(onInput.width(), 3e-12 * onInput.hi) << onInput.lo << " " << onInput.hi << " " << onRounded.lo << " " << onRounded.hi;
}
