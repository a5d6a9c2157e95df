// Intrinsic triangulations with Ptolemy flips and the discrete Yamabe flow to circle-domain metrics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include <Eigen/Geometry>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/geometry/intrinsic_triangulation.h"
#include "conformod/geometry/yamabe_flow.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/topology.h"

using namespace conformod;

namespace {

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }

/// Every interior halfedge's twin runs the other way along the same edge; edgeHalfedge is consistent.
void expectConsistent(const IntrinsicTriangulation& t) {
  for (int h = 0; h < t.nHalfedges(); ++h) {
    const int o = t.twin(h);
    if (o < 0) continue;
    ASSERT_EQ(t.twin(o), h);
    EXPECT_EQ(t.edge(o), t.edge(h));
    EXPECT_EQ(t.tailVertex(o), t.tipVertex(h));
    EXPECT_EQ(t.tipVertex(o), t.tailVertex(h));
  }
  for (int e = 0; e < t.nEdges(); ++e) EXPECT_EQ(t.edge(t.edgeHalfedge(e)), e);
}

double delaunaySlack(const IntrinsicTriangulation& t, int e, const Eigen::VectorXd& u) {
  const int h = t.edgeHalfedge(e), o = t.twin(h);
  auto len = [&](int x) { return t.length(t.edge(x), u); };
  const double l = len(h), a = len(IntrinsicTriangulation::next(h)), b = len(IntrinsicTriangulation::prev(h)),
               c = len(IntrinsicTriangulation::next(o)), d = len(IntrinsicTriangulation::prev(o));
  return (a * a + b * b - l * l) / (a * b) + (c * c + d * d - l * l) / (c * d);
}

/// 1-to-3 centroid split of every face: long slivers and obtuse angles, same piecewise-linear surface.
void centroidSplit(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F) {
  const int nV = static_cast<int>(V.rows()), nF = static_cast<int>(F.rows());
  V.conservativeResize(nV + nF, 3);
  Eigen::MatrixX3i G(3 * nF, 3);
  for (int f = 0; f < nF; ++f) {
    const int c = nV + f;
    V.row(c) = (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))) / 3;
    for (int k = 0; k < 3; ++k) G.row(3 * f + k) << F(f, k), F(f, (k + 1) % 3), c;
  }
  F = G;
}

Eigen::MatrixX3d liftToSphere(const Eigen::MatrixX3d& V, double scale) {
  Eigen::MatrixX3d S(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) {
    const double x = scale * V(i, 0), y = scale * V(i, 1), q = x * x + y * y;
    S.row(i) << 2 * x / (1 + q), 2 * y / (1 + q), (q - 1) / (1 + q);
  }
  return S;
}

const std::vector<Eigen::Vector2d> kCenters = {{0.3, 0.1}, {-0.4, 0.2}, {0.0, -0.5}};
const std::vector<double> kRadii = {0.2, 0.15, 0.25};

}  // namespace

TEST(IntrinsicTriangulation, PtolemyFlipOfACocircularQuadIsEuclidean) {
  // Unit square split along (0,0)-(1,1); flipping gives the other diagonal, exactly √2 (cocircular points).
  Eigen::MatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
  Eigen::MatrixX3i F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  const SurfaceMesh mesh(F, 4);
  IntrinsicTriangulation t(mesh, edgeLengths(mesh, V));
  int diagonal = -1;
  for (int e = 0; e < t.nEdges(); ++e)
    if (!t.isBoundaryEdge(e)) diagonal = e;
  ASSERT_GE(diagonal, 0);
  EXPECT_TRUE(t.flip(diagonal));
  EXPECT_NEAR(t.referenceLength(diagonal), std::sqrt(2.0), 1e-15);
  const int h = t.edgeHalfedge(diagonal);
  EXPECT_EQ(std::min(t.tailVertex(h), t.tipVertex(h)), 1);
  EXPECT_EQ(std::max(t.tailVertex(h), t.tipVertex(h)), 3);
  expectConsistent(t);
  // Faces stay counter-clockwise: positive signed area in the plane.
  const Eigen::MatrixX3i G = t.faces();
  for (int f = 0; f < 2; ++f) {
    const Eigen::Vector3d a = V.row(G(f, 0)), b = V.row(G(f, 1)), c = V.row(G(f, 2));
    EXPECT_GT((b - a).cross(c - a).z(), 0);
  }
  // Boundary edges do not flip.
  for (int e = 0; e < t.nEdges(); ++e)
    if (t.isBoundaryEdge(e)) EXPECT_FALSE(t.flip(e));
}

TEST(IntrinsicTriangulation, PtolemyFlipIsAnInvolutionAndCommutesWithScaling) {
  Eigen::MatrixX3d V(4, 3);
  V << 0, 0, 0, 2, 0.1, 0, 1.5, 1.2, 0, -0.3, 0.8, 0;
  Eigen::MatrixX3i F(2, 3);
  F << 0, 1, 2, 0, 2, 3;
  const SurfaceMesh mesh(F, 4);
  IntrinsicTriangulation t(mesh, edgeLengths(mesh, V));
  int e = 0;
  while (t.isBoundaryEdge(e)) ++e;
  const double before = t.referenceLength(e);
  const Eigen::VectorXd u = (Eigen::VectorXd(4) << 0.3, -0.7, 1.1, 0.2).finished();
  t.flip(e);
  const double scaledAfterFlip = t.length(e, u);
  t.flip(e);
  EXPECT_NEAR(t.referenceLength(e), before, 1e-14);
  // Flip of the scaled lengths equals scaling of the flipped length.
  IntrinsicTriangulation s(mesh, edgeLengths(mesh, V));
  Eigen::VectorXd scaled(s.nEdges());
  for (int k = 0; k < s.nEdges(); ++k) scaled[k] = s.length(k, u);
  IntrinsicTriangulation r(mesh, scaled);
  r.flip(e);
  EXPECT_NEAR(r.referenceLength(e), scaledAfterFlip, 1e-14);
}

TEST(IntrinsicTriangulation, MakeDelaunayOnASliverMesh) {
  const GeneratedSurface g = circlePolygonDomainMesh(kCenters, kRadii, 0.1);
  Eigen::MatrixX3d V = g.V;
  Eigen::MatrixX3i F = g.F;
  centroidSplit(V, F);
  centroidSplit(V, F);
  const SurfaceMesh mesh(F, static_cast<int>(V.rows()));
  IntrinsicTriangulation t(mesh, edgeLengths(mesh, V));
  const Eigen::VectorXd u0 = Eigen::VectorXd::Zero(V.rows());
  // A strongly varying conformal factor as well.
  Eigen::VectorXd u1(V.rows());
  for (int i = 0; i < V.rows(); ++i) u1[i] = 2 * V(i, 0) - std::sin(3 * V(i, 1));
  std::vector<double> boundaryBefore;
  for (int e = 0; e < t.nEdges(); ++e)
    if (t.isBoundaryEdge(e)) boundaryBefore.push_back(t.referenceLength(e));
  // Isometric flips first: the metric is unchanged, so the triangle inequality holds everywhere.
  EXPECT_GT(t.makeDelaunayIsometric(), 0);
  expectConsistent(t);
  for (int f = 0; f < t.nFaces(); ++f) {
    double l[3];
    for (int k = 0; k < 3; ++k) l[k] = t.referenceLength(t.edge(3 * f + k));
    std::sort(l, l + 3);
    EXPECT_LT(l[2], l[0] + l[1]);
  }
  for (int e = 0; e < t.nEdges(); ++e)
    if (!t.isBoundaryEdge(e)) EXPECT_GE(delaunaySlack(t, e, u0), -1e-9);
  for (const Eigen::VectorXd& u : {u1}) {
    const int flips = t.makeDelaunay(u);
    EXPECT_GT(flips, 0);
    expectConsistent(t);
    for (int e = 0; e < t.nEdges(); ++e)
      if (!t.isBoundaryEdge(e)) EXPECT_GE(delaunaySlack(t, e, u), -1e-9);
    // Every triangle away from the boundary satisfies the triangle inequality after the flips (GSC 2021);
    // boundary edges never flip, so triangles on them may degenerate (handled by the convex extension).
    for (int f = 0; f < t.nFaces(); ++f) {
      if (t.twin(3 * f) < 0 || t.twin(3 * f + 1) < 0 || t.twin(3 * f + 2) < 0) continue;
      double l[3];
      for (int k = 0; k < 3; ++k) l[k] = t.length(t.edge(3 * f + k), u);
      std::sort(l, l + 3);
      EXPECT_LT(l[2], l[0] + l[1]);
    }
    EXPECT_EQ(t.makeDelaunay(u), 0);
  }
  std::vector<double> boundaryAfter;
  for (int e = 0; e < t.nEdges(); ++e)
    if (t.isBoundaryEdge(e)) boundaryAfter.push_back(t.referenceLength(e));
  EXPECT_EQ(boundaryBefore, boundaryAfter);
}

TEST(YamabeFlow, GaussBonnetQuadraticConvergenceAndConcyclicLoops) {
  const GeneratedSurface g = circlePolygonDomainMesh(kCenters, kRadii, sanitized() ? 0.08 : 0.04);
  const Eigen::MatrixX3d V = liftToSphere(g.V, 1.0);
  const SurfaceMesh mesh(g.F, static_cast<int>(V.rows()));
  const CircleFlowResult r = circleDomainFlow(mesh, edgeLengths(mesh, V), 0);
  const FlowStats& s = r.stats;
  EXPECT_LT(s.finalCurvatureError, 1e-10);
  EXPECT_LT(s.maxGaussBonnetError, 1e-9);
  ASSERT_GE(s.curvatureErrors.size(), 3u);
  EXPECT_EQ(s.curvatureErrors.size(), static_cast<std::size_t>(s.newtonSteps) + 1);
  // Stage A's steps are damped on its convex energy (a wrong energy or gradient would make that test fail and the
  // flow stall); no L D Lᵀ solve of stage B needed the pivoting fallback on this mesh.
  EXPECT_GT(s.energyArmijoSteps, 0);
  EXPECT_EQ(s.pivotingFallbacks, 0);
  // Newton's quadratic convergence at the end: the last step squares the error (up to a constant).
  const double last = s.curvatureErrors.back(), before = s.curvatureErrors[s.curvatureErrors.size() - 2];
  EXPECT_LT(last, std::max(1e-13, 100 * before * before));
  // The layout is an embedding of the intrinsic triangulation with the flow's lengths.
  const Eigen::MatrixX2d P = layoutFlatMetric(r.triangulation, r.lengths);
  const Eigen::MatrixX3i F = r.triangulation.faces();
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector2d a = P.row(F(f, 0)), b = P.row(F(f, 1)), c = P.row(F(f, 2));
    EXPECT_GT((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x(), 0) << "face " << f;
  }
  for (int e = 0; e < r.triangulation.nEdges(); ++e) {
    const int h = r.triangulation.edgeHalfedge(e);
    const double d = (P.row(r.triangulation.tailVertex(h)) - P.row(r.triangulation.tipVertex(h))).norm();
    EXPECT_NEAR(d, r.lengths[e], 1e-9 * r.lengths[e] + 1e-12);
  }
  // Every loop's vertices are concyclic (inscribed-polygon targets).
  for (const auto& loop : mesh.boundaryLoops()) {
    const Eigen::Vector2d p0 = P.row(loop[0]), p1 = P.row(loop[loop.size() / 3]), p2 = P.row(loop[2 * loop.size() / 3]);
    // Circumcentre of three loop vertices.
    const double ax = p0.x(), ay = p0.y(), bx = p1.x(), by = p1.y(), cx = p2.x(), cy = p2.y();
    const double d = 2 * (ax * (by - cy) + bx * (cy - ay) + cx * (ay - by));
    const Eigen::Vector2d center(((ax * ax + ay * ay) * (by - cy) + (bx * bx + by * by) * (cy - ay) + (cx * cx + cy * cy) * (ay - by)) / d,
                                 ((ax * ax + ay * ay) * (cx - bx) + (bx * bx + by * by) * (ax - cx) + (cx * cx + cy * cy) * (bx - ax)) / d);
    const double R = (p0 - center).norm();
    for (int v : loop) EXPECT_NEAR((P.row(v).transpose() - center).norm(), R, 1e-8 * R);
  }
}

TEST(YamabeFlow, IntrinsicDelaunayRescuesASliverTriangulation) {
  // Three times centroid-split mesh (long slivers, many angles near 180°) lifted to the sphere: the conformal
  // factor varies by a factor ~2 across slivers spanning the whole original triangle, which plain vertex
  // scaling cannot follow (it converges to a wrong metric or fails); the intrinsic Delaunay flow (isometric
  // flips of the input, then Ptolemy flips) reproduces the circle domain.
  const GeneratedSurface g = circlePolygonDomainMesh(kCenters, kRadii, 0.1);
  Eigen::MatrixX3d V = g.V;
  Eigen::MatrixX3i F = g.F;
  for (int k = 0; k < 3; ++k) centroidSplit(V, F);
  V = liftToSphere(V, 1.0);
  const TriangleMesh mesh = triangleMeshFromArrays(V, F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  std::vector<Circle> exactCircles;
  for (std::size_t k = 0; k < kRadii.size(); ++k) exactCircles.push_back({{kCenters[k].x(), kCenters[k].y()}, kRadii[k]});
  const std::vector<double> exact = normalizeCircleDomain(exactCircles).invariants;

  CircleDomainOptions oneSolve;  // the error estimate's second flow is tested in test_circle_domain_estimate.cpp
  oneSolve.errorEstimate = false;
  const CircleDomainResult good = computeCircleDomain(mesh, conn, oneSolve);
  EXPECT_GT(good.flow.flips, 0);
  EXPECT_LT(good.flow.finalCurvatureError, 1e-10);
  ASSERT_EQ(good.invariants.size(), exact.size());
  for (std::size_t k = 0; k < exact.size(); ++k) EXPECT_NEAR(good.invariants[k], exact[k], 5e-3) << k;

  // Plain vertex scaling with the loop roles of the run above (no second hyperbolic labelling: the roles are known,
  // and only the Euclidean flow is on trial here).
  CircleDomainOptions plain = optionsWithRolesOf(good, conn, oneSolve);
  plain.keepDelaunay = false;
  bool failed = false;
  try {
    const CircleDomainResult bad = computeCircleDomain(mesh, conn, plain);
    double worst = 0;
    for (std::size_t k = 0; k < exact.size(); ++k) worst = std::max(worst, std::abs(bad.invariants[k] - exact[k]));
    for (const auto& c : bad.circles) worst = std::max(worst, c.roundness);
    failed = worst > 1e-2;
  } catch (const Error&) {
    failed = true;
  }
  EXPECT_TRUE(failed) << "plain vertex scaling unexpectedly handled the sliver mesh";
}

TEST(YamabeFlow, RejectsBadInput) {
  const GeneratedSurface disk = diskMesh({0, 1, 2, 3}, 0.3);
  const SurfaceMesh mesh(disk.F, static_cast<int>(disk.V.rows()));
  EXPECT_THROW(circleDomainFlow(mesh, edgeLengths(mesh, disk.V), 0), TopologyError);
  const GeneratedSurface g = circlePolygonDomainMesh(kCenters, kRadii, 0.2);
  const SurfaceMesh m2(g.F, static_cast<int>(g.V.rows()));
  EXPECT_THROW(circleDomainFlow(m2, edgeLengths(m2, g.V), 9), InvalidRequestError);
  Eigen::VectorXd l = edgeLengths(m2, g.V);
  l[0] = -1;
  EXPECT_THROW(circleDomainFlow(m2, l, 0), InvalidInputError);
}
