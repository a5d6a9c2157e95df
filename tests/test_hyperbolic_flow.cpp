// Hyperbolic metric with geodesic boundary (docs/math.md "Hyperbolic lengths"): the Clausen function
// against known constants and its duplication formula, the flow's gradient and Hessian against finite
// differences, the exact pillowcase pair of pants (boundary lengths (2a, 2b, 2c) at every mesh size),
// Gauss–Bonnet and geodesic boundary at the solution, and refusal of fewer than three loops.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <tuple>

#include "conformod/errors.h"
#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/triangle_mesh.h"
#include "support/hyperbolic_surfaces.h"
#include "support/test_support.h"

using namespace conformod;

namespace {

TEST(Clausen, KnownValues) {
  const double catalan = 0.915965594177219015054603514932;
  const double clPi3 = 1.014941606409653625021202554275;  // the maximum of Cl₂
  EXPECT_NEAR(clausen2(M_PI / 2), catalan, 2e-16);
  EXPECT_NEAR(clausen2(M_PI / 3), clPi3, 2e-16);
  EXPECT_NEAR(clausen2(2 * M_PI / 3), 2.0 / 3.0 * clPi3, 2e-16);
  EXPECT_NEAR(clausen2(5 * M_PI / 3), -clPi3, 4e-16);  // odd and 2π-periodic
  EXPECT_NEAR(clausen2(M_PI), 0, 4e-16);
  EXPECT_EQ(clausen2(0), 0);
  EXPECT_NEAR(lobachevsky(M_PI / 4), catalan / 2, 2e-16);
  EXPECT_NEAR(lobachevsky(M_PI / 6), clPi3 / 2, 2e-16);
}

TEST(Clausen, DuplicationFormula) {
  // Cl₂(2θ) = 2 Cl₂(θ) − 2 Cl₂(π − θ): ties the series at different arguments together.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.01, M_PI - 0.01);
  for (int k = 0; k < 200; ++k) {
    const double t = angle(rng);
    EXPECT_NEAR(clausen2(2 * t), 2 * clausen2(t) - 2 * clausen2(M_PI - t), 2e-15) << t;
  }
}

TEST(HyperbolicTriangle, AnglesMatchTheHyperbolicLawOfCosines) {
  const double a = 0.7, b = 1.1, c = 1.4;
  const Eigen::Vector3d alpha = hyperbolicTriangleAngles(a, b, c);
  // cosh a = cosh b cosh c − sinh b sinh c cos α_a.
  EXPECT_NEAR(std::cos(alpha[0]), (std::cosh(b) * std::cosh(c) - std::cosh(a)) / (std::sinh(b) * std::sinh(c)), 1e-14);
  EXPECT_NEAR(std::cos(alpha[1]), (std::cosh(a) * std::cosh(c) - std::cosh(b)) / (std::sinh(a) * std::sinh(c)), 1e-14);
  EXPECT_NEAR(std::cos(alpha[2]), (std::cosh(a) * std::cosh(b) - std::cosh(c)) / (std::sinh(a) * std::sinh(b)), 1e-14);
  bool degenerate = false;
  const Eigen::Vector3d ext = hyperbolicTriangleAngles(1.0, 3.0, 1.5, &degenerate);
  EXPECT_TRUE(degenerate);
  EXPECT_EQ(ext, Eigen::Vector3d(0, M_PI, 0));
}

/// A small 3-loop planar surface with a generic, non-solution u.
struct EnergyCase {
  SurfaceMesh conn;
  Eigen::VectorXd lengths;
  Eigen::VectorXd u;
};

EnergyCase energyCase() {
  const GeneratedSurface s = circlePolygonDomainMesh({{0.4, 0.1}, {-0.35, -0.2}}, {0.2, 0.15}, 0.2);
  SurfaceMesh conn(s.F, static_cast<int>(s.V.rows()));
  Eigen::VectorXd lengths = edgeLengths(conn, s.V);
  Eigen::VectorXd u(s.V.rows());
  for (int v = 0; v < u.size(); ++v) u[v] = 1.2 + 0.3 * std::sin(3 * s.V(v, 0) + 2 * s.V(v, 1));
  return {std::move(conn), std::move(lengths), std::move(u)};
}

TEST(HyperbolicEnergy, GradientAndHessianMatchFiniteDifferences) {
  const EnergyCase c = energyCase();
  const IntrinsicTriangulation tri(c.conn, c.lengths);
  const HyperbolicEnergy e0 = hyperbolicEnergy(tri, c.u);
  ASSERT_EQ(e0.degenerateTriangles, 0);
  const double h = 1e-4;
  double maxGradError = 0, maxHessError = 0, gradScale = 0, hessScale = 0;
  const Eigen::MatrixXd H = Eigen::MatrixXd(e0.hessian);
  for (int v = 0; v < c.u.size(); v += 7) {
    Eigen::VectorXd up = c.u, um = c.u;
    up[v] += h;
    um[v] -= h;
    const HyperbolicEnergy ep = hyperbolicEnergy(tri, up), em = hyperbolicEnergy(tri, um);
    maxGradError = std::max(maxGradError, std::abs((ep.energy - em.energy) / (2 * h) - e0.gradient[v]));
    gradScale = std::max(gradScale, std::abs(e0.gradient[v]));
    const Eigen::VectorXd column = (ep.gradient - em.gradient) / (2 * h);
    maxHessError = std::max(maxHessError, (column - H.col(v)).cwiseAbs().maxCoeff());
    hessScale = std::max(hessScale, H.col(v).cwiseAbs().maxCoeff());
  }
  EXPECT_GT(gradScale, 0.1);
  EXPECT_GT(hessScale, 0.1);
  // Central differences: O(h²) truncation ≈ 1e-10 relative, O(ε/h) rounding of E ≈ 1e-9.
  EXPECT_LT(maxGradError, 1e-7 * gradScale);
  EXPECT_LT(maxHessError, 1e-7 * hessScale);
  // Positive definite: no gauge.
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(H).eigenvalues();
  EXPECT_GT(eig.minCoeff(), 0);
}

TEST(HyperbolicFlow, PillowcaseBoundaryLengthsAreExactAtEveryMeshSize) {
  {
    for (int m : {2, 4, 8, 16, 32}) {
      const PillowcasePants p = pillowcasePants(0.5, 1.0, 1.5, m);
      const HyperbolicMetricResult r = hyperbolicMetric(p.conn, p.lengths);
      ASSERT_EQ(r.loopLengths.size(), 3u);
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(r.loopLengths[p.loopOfSide[k]], p.exactLengths[k], 1e-9) << "m " << m << " side " << k;
      EXPECT_NEAR(r.area, 2 * M_PI, 1e-9);
      EXPECT_LT(r.maxGeodesicCurvature, 1e-10);
      EXPECT_LE(r.stats.newtonSteps, 12) << "m " << m;
      EXPECT_EQ(r.stats.degenerateTriangles, 0);
    }
  }
}

TEST(HyperbolicFlow, PillowcaseSymmetricSeams) {
  const PillowcasePants p = pillowcasePants(1.0, 1.0, 1.0, 6);
  EXPECT_NEAR(p.seamLength, 1.704912832, 1e-9);  // the construction itself (docs/math.md "Hyperbolic lengths")
  const HyperbolicMetricResult r = hyperbolicMetric(p.conn, p.lengths);
  for (double L : r.loopLengths) EXPECT_NEAR(L, 2.0, 1e-9);
}

TEST(HyperbolicFlow, RefusesFewerThanThreeLoops) {
  const GeneratedSurface s = circlePolygonDomainMesh({{0.2, 0.1}}, {0.3}, 0.2);
  const SurfaceMesh conn(s.F, static_cast<int>(s.V.rows()));
  EXPECT_THROW(hyperbolicMetric(conn, edgeLengths(conn, s.V)), TopologyError);
  EXPECT_NEAR(annulusCoreGeodesicLength(0.1), 8.57262946, 1e-8);
  EXPECT_NEAR(annulusCoreGeodesicLength(0.5), 28.4776587, 1e-7);
}

TEST(HyperbolicFlow, NonConvergenceIsANumericalError) {
  const EnergyCase c = energyCase();
  HyperbolicFlowOptions opt;
  opt.maxNewtonSteps = 1;
  EXPECT_THROW(hyperbolicMetric(c.conn, c.lengths, opt), NumericalError);
}

/// The hyperbolic metric of a sample scan, checked converged: angle error at rounding level and area
/// −2πχ = 2π(n − 2) for n loops (Gauss–Bonnet, genus 0).
HyperbolicMetricResult convergedMetricOfScan(const std::string& file) {
  const TriangleMesh mesh = loadTriangleMesh(test::meshPath(file));
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  HyperbolicMetricResult r = hyperbolicMetric(conn, edgeLengths(conn, mesh.V));
  EXPECT_LE(r.stats.finalAngleError, 1e-11) << file;
  EXPECT_NEAR(r.area, 2 * M_PI * (static_cast<double>(r.loopLengths.size()) - 2), 1e-8) << file;
  return r;
}

// The bunny scan's near-degenerate triangles make its rounded Hessian indefinite at 10 of its 14 Newton steps; each
// such step used to fail unshifted and factor at the first Levenberg shift (25 factorizations). The ladder now starts
// at the last shift that factored: one failure per solve, and the same boundary lengths to their tolerance.
TEST(HyperbolicFlow, LevenbergShiftIsNotRediscoveredAtEveryStep) {
  REQUIRE_MESH_DIR();
  const HyperbolicMetricResult r = convergedMetricOfScan("multi5_stanford_bunny_scan_gpp.off");
  EXPECT_GE(r.stats.hessianShifts, 1);  // the case this guards: an indefinite rounded Hessian
  EXPECT_LE(r.stats.factorizations, r.stats.newtonSteps + 2) << r.stats.hessianShifts << " shifts";
}

// An ear (a boundary vertex with one face) whose face is in the convex extension at the solution leaves E flat in
// its u below a threshold, and its two boundary edges' lengths would depend on where Newton stops (the beetle has
// two such ears on its outer loop). The flow puts each on the edge of that region: the face collapsed onto its
// third side, so a start that differs only there gives the same loop lengths.
TEST(HyperbolicFlow, FlatEarsLeaveTheLoopLengthsIndependentOfTheStart) {
  REQUIRE_MESH_DIR();
  const TriangleMesh mesh = loadTriangleMesh(test::meshPath("multi11_beetle_bff.obj"));
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  const Eigen::VectorXd lengths = edgeLengths(conn, mesh.V);
  const HyperbolicMetricResult r = hyperbolicMetric(conn, lengths);
  std::vector<int> faces(conn.nVertices(), 0);
  for (int h = 0; h < 3 * conn.nFaces(); ++h) ++faces[conn.tailVertex(h)];
  HyperbolicFlowOptions moved;
  moved.initialU = r.u;
  int flatEars = 0;
  for (int f = 0; f < conn.nFaces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int ear = conn.tailVertex(3 * f + k);
      const double opposite = r.lengths[conn.edge(3 * f + (k + 1) % 3)];
      const double sides = r.lengths[conn.edge(3 * f + k)] + r.lengths[conn.edge(3 * f + (k + 2) % 3)];
      if (faces[ear] != 1 || sides > opposite * (1 + 1e-12)) continue;
      ++flatEars;
      EXPECT_NEAR(sides, opposite, 1e-14 * opposite) << "ear " << ear << " is not on the edge of its flat region";
      moved.initialU[ear] -= 2;  // deeper into the flat region: E and its gradient do not change
    }
  EXPECT_EQ(flatEars, 2);
  const HyperbolicMetricResult again = hyperbolicMetric(conn, lengths, moved);
  EXPECT_EQ(again.stats.newtonSteps, 0);
  for (std::size_t li = 0; li < r.loopLengths.size(); ++li)
    EXPECT_NEAR(again.loopLengths[li], r.loopLengths[li], 1e-13 * r.loopLengths[li]) << "loop " << li;
}

// After a few Newton steps the lion's angle error sits at the corners of a near-degenerate triangle that crosses in
// and out of the convex extension; full steps cycled there for 5 more steps (11 in all). The local correction solves
// those vertices with the others fixed: the same metric (Gauss–Bonnet, geodesic boundary) in at most 7 steps.
TEST(HyperbolicFlow, ErrorAtAFewVerticesIsCorrectedLocally) {
  REQUIRE_MESH_DIR();
  const HyperbolicMetricResult r = convergedMetricOfScan("multi6_chinese_lion_choi.obj");
  EXPECT_LT(r.maxGeodesicCurvature, 1e-11);
  EXPECT_GE(r.stats.localCorrections, 1);
  EXPECT_LE(r.stats.newtonSteps, 7);
}

}  // namespace
