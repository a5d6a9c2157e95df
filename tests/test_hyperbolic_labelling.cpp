// The conformally invariant labelling of circle domains by hyperbolic boundary lengths (circle_domain.h):
// exact invariance of the lengths under Möbius maps of the plane (including z ↦ 1/(z − p), which makes a hole
// the outer boundary and reorders the 3D lengths) and inversions of space, the same labelling and invariants,
// the mesh vs its own circle-domain image, a 3-fold symmetric domain (a tie the invariants cannot break), the
// Richardson estimate against the true error, and the real scans under rigid motion, rescaling and renumbering.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdlib>
#include <map>
#include <numeric>
#include <random>

#include <Eigen/Geometry>

#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/error_estimate.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/topology.h"
#include "conformod/errors.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/shape/shape_distance.h"
#include "support/test_support.h"

using namespace conformod;

namespace {

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }
double edgeFor(int nVertices) { return std::sqrt(M_PI / (0.6 * nVertices)); }

const std::vector<Eigen::Vector2d> kCenters = {{0.35, 0.35}, {-0.4, 0.3}, {-0.2, -0.45}, {0.45, -0.3}};
const std::vector<double> kRadii = {0.2, 0.16, 0.22, 0.12};

CircleDomainResult solve(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, bool estimate = false) {
  const TriangleMesh mesh = triangleMeshFromArrays(V, F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  CircleDomainOptions o;
  o.errorEstimate = estimate;
  return computeCircleDomain(mesh, conn, o);
}

/// Applies a map of the plane to the vertices (z = 0 stays z = 0).
template <class Map>
Eigen::MatrixX3d mapPlane(const Eigen::MatrixX3d& V, Map f) {
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i) {
    const std::complex<double> w = f(std::complex<double>(V(i, 0), V(i, 1)));
    W.row(i) << w.real(), w.imag(), 0;
  }
  return W;
}

/// Hyperbolic length per loop, keyed by the loop's smallest vertex id (vertex ids are kept by every map here).
std::map<int, double> lengthsByLoop(const CircleDomainResult& r) {
  std::map<int, double> m;
  for (const auto& c : r.circles) m[c.minVertex] = c.hyperbolicLength;
  return m;
}
std::vector<int> rolesByLoop(const CircleDomainResult& r) {
  std::vector<int> roles;
  for (const auto& c : r.circles) roles.push_back(c.minVertex);
  return roles;
}

void expectSameLengths(const CircleDomainResult& a, const CircleDomainResult& b, double tol) {
  const auto la = lengthsByLoop(a), lb = lengthsByLoop(b);
  ASSERT_EQ(la.size(), lb.size());
  for (const auto& [loop, L] : la) EXPECT_NEAR(L, lb.at(loop), tol) << "loop " << loop;
}

void expectSameInvariants(const std::vector<double>& a, const std::vector<double>& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], tol) << "invariant " << k;
}

TEST(HyperbolicLabelling, MobiusImagesHaveTheSameLengthsLabellingAndInvariants) {
  const GeneratedSurface s = circlePolygonDomainMesh(kCenters, kRadii, edgeFor(sanitized() ? 1500 : 4000));
  const CircleDomainResult ref = solve(s.V, s.F);
  // Disk automorphism z ↦ (z − a)/(1 − āz).
  const std::complex<double> a(0.3, -0.25);
  const CircleDomainResult disk = solve(mapPlane(s.V, [&](auto z) { return (z - a) / (1.0 - std::conj(a) * z); }), s.F);
  // z ↦ 1/(z − p), p the centre of hole 0: hole 0 becomes the outer boundary, the unit circle an inner one.
  const std::complex<double> p(kCenters[0].x(), kCenters[0].y());
  const CircleDomainResult inv = solve(mapPlane(s.V, [&](auto z) { return 1.0 / (z - p); }), s.F);
  ASSERT_NE(inv.circles.size(), 0u);
  // The map changes which loop is longest in 3D (the old unit circle is now short).
  double longest3d = 0;
  int longestLoop = -1;
  for (const auto& c : inv.circles)
    if (c.length > longest3d) longest3d = c.length, longestLoop = c.minVertex;
  double longestRef = 0;
  int longestRefLoop = -1;
  for (const auto& c : ref.circles)
    if (c.length > longestRef) longestRef = c.length, longestRefLoop = c.minVertex;
  EXPECT_NE(longestLoop, longestRefLoop);
  // Measured: 2e-11 (the flow's precision); the lengths are exact invariants of the discrete metric.
  expectSameLengths(ref, disk, 1e-9);
  expectSameLengths(ref, inv, 1e-9);
  EXPECT_EQ(rolesByLoop(disk), rolesByLoop(ref));
  EXPECT_EQ(rolesByLoop(inv), rolesByLoop(ref));
  // Same labelling, so the same invariants (measured 2e-13: this Delaunay mesh stays Delaunay under the maps, so
  // the Euclidean flow sees the same discrete conformal class too).
  expectSameInvariants(disk.invariants, ref.invariants, 1e-9);
  expectSameInvariants(inv.invariants, ref.invariants, 1e-9);
}

TEST(HyperbolicLabelling, HyperbolicMetricIsLabellingFreeAndReadsOldLabellings) {
  const GeneratedSurface s = circlePolygonDomainMesh(kCenters, kRadii, edgeFor(1500));
  const TopologyInfo topo = analyzeTopology(triangleMeshFromArrays(s.V, s.F), SurfaceMesh(s.F, static_cast<int>(s.V.rows())));
  const std::complex<double> p(kCenters[1].x(), kCenters[1].y());
  const ShapeDescriptor a = describe(solve(s.V, s.F, true), topo);
  const ShapeDescriptor b = describe(solve(mapPlane(s.V, [&](auto z) { return 1.0 / (z - p); }), s.F, true), topo);
  ComparisonOptions o;
  o.metric = DistanceMetric::Hyperbolic;
  const ShapeComparison same = compareShapes(a, b, o);
  EXPECT_LT(same.distance, 1e-9);
  EXPECT_EQ(same.equivalent, Equivalence::Yes) << same.reason;
  // Another domain (one hole moved): different sorted lengths, and the verdict says so.
  std::vector<Eigen::Vector2d> moved = kCenters;
  moved[2] = {-0.05, -0.1};
  const GeneratedSurface t = circlePolygonDomainMesh(moved, kRadii, edgeFor(1500));
  const ShapeDescriptor c = describe(solve(t.V, t.F, true), topo);
  const ShapeComparison other = compareShapes(a, c, o);
  EXPECT_GT(other.distance, 0.1);
  EXPECT_EQ(other.equivalent, Equivalence::No) << other.reason;
  // The lengths travel in the labelling JSON; a labelling written before them reads back without lengths.
  ShapeDescriptor back = a;
  labellingFromJson(labellingToJson(a), back);
  EXPECT_EQ(back.sortedHyperbolicLengths(), a.sortedHyperbolicLengths());
  labellingFromJson(R"({"loops":[{"min_vertex":0,"vertices":10,"length":6.2,"role":"outer","roundness":0}]})", back);
  EXPECT_TRUE(back.sortedHyperbolicLengths().empty());
  EXPECT_THROW(compareShapes(a, back, o), InvalidRequestError);
}

TEST(HyperbolicLabelling, InversionOfSpaceKeepsLengthsAndLabelling) {
  const GeneratedSurface s = circlePolygonDomainMesh(kCenters, kRadii, edgeFor(sanitized() ? 1500 : 4000));
  const CircleDomainResult ref = solve(s.V, s.F);
  // Inversion in the sphere of radius 0.8 around (0.1, 0.2, 0.6), which misses the plane: a curved surface.
  const Eigen::RowVector3d c(0.1, 0.2, 0.6);
  Eigen::MatrixX3d W(s.V.rows(), 3);
  for (int i = 0; i < s.V.rows(); ++i) {
    const Eigen::RowVector3d d = s.V.row(i) - c;
    W.row(i) = c + 0.64 * d / d.squaredNorm();
  }
  const CircleDomainResult inv = solve(W, s.F);
  expectSameLengths(ref, inv, 1e-9);
  EXPECT_EQ(rolesByLoop(inv), rolesByLoop(ref));
  expectSameInvariants(inv.invariants, ref.invariants, 1e-9);  // measured 2.5e-13
}

TEST(HyperbolicLabelling, MeshAndItsCircleDomainImageHaveTheSameLengths) {
  // Without intrinsic flips the Euclidean flow is a vertex scaling of the input triangulation, and its image is
  // laid out on the input faces: the same discrete conformal class.
  const GeneratedSurface s = circlePolygonDomainMesh(kCenters, kRadii, edgeFor(2000));
  const TriangleMesh mesh = triangleMeshFromArrays(s.V, s.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  CircleDomainOptions o;
  o.errorEstimate = false;
  o.keepDelaunay = false;
  const CircleDomainResult r = computeCircleDomain(mesh, conn, o);
  Eigen::MatrixX3d U = Eigen::MatrixX3d::Zero(r.map.uv.rows(), 3);
  U.leftCols(2) = r.map.uv;
  const CircleDomainResult image = solve(U, s.F);
  expectSameLengths(r, image, 1e-9);
  EXPECT_EQ(rolesByLoop(image), rolesByLoop(r));
  expectSameInvariants(image.invariants, r.invariants, 1e-9);
}

TEST(HyperbolicLabelling, ThreeFoldSymmetricDomainIsATieWithADeterministicChoice) {
  // Three equal holes at 120°: the inner lengths are equal, every labelling gives the same invariants up to the
  // rotation — a tie the invariants cannot break. The result must say so and not depend on the vertex numbering.
  std::vector<Eigen::Vector2d> centers;
  for (int k = 0; k < 3; ++k) centers.emplace_back(0.5 * std::cos(2 * M_PI * k / 3 + 0.3), 0.5 * std::sin(2 * M_PI * k / 3 + 0.3));
  const GeneratedSurface s = circlePolygonDomainMesh(centers, {0.15, 0.15, 0.15}, edgeFor(sanitized() ? 1500 : 3000));
  const CircleDomainResult r = solve(s.V, s.F, true);
  ASSERT_EQ(r.circles.size(), 4u);
  for (int k = 2; k < 4; ++k)
    EXPECT_NEAR(r.circles[k].hyperbolicLength, r.circles[1].hyperbolicLength,
                r.circles[k].hyperbolicLengthUncertainty + r.circles[1].hyperbolicLengthUncertainty);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.front().find("not determined by the conformal class"), std::string::npos) << r.warnings.front();
  // Renumbered input: the same invariants (the lexicographically smallest vector) within the discretisation.
  std::mt19937 rng(3);
  std::vector<int> perm(s.V.rows());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  Eigen::MatrixX3d P(s.V.rows(), 3);
  for (int i = 0; i < s.V.rows(); ++i) P.row(perm[i]) = s.V.row(i);
  Eigen::MatrixX3i G = s.F;
  for (int f = 0; f < G.rows(); ++f)
    for (int k = 0; k < 3; ++k) G(f, k) = perm[s.F(f, k)];
  const CircleDomainResult re = solve(P, G, true);
  EXPECT_FALSE(re.warnings.empty());
  expectSameInvariants(re.invariants, r.invariants, 1e-9);
}

TEST(HyperbolicLabelling, RichardsonEstimateCoversTheTrueError) {
  // Lengths on the mesh (h), its subdivision (h/2) and the next (h/4); the "true" value is the Richardson
  // extrapolation of the two finer ones (order 1.75, measured). The estimate of the coarse error must cover it, by
  // at most 10x (measured: 1.09–1.12x).
  const GeneratedSurface s = circlePolygonDomainMesh(kCenters, kRadii, edgeFor(sanitized() ? 600 : 1200));
  Eigen::MatrixX3d V = s.V;
  Eigen::MatrixX3i F = s.F;
  std::vector<std::vector<double>> L;
  std::vector<int> firstVertex;
  for (int level = 0; level < 3; ++level) {
    const SurfaceMesh conn(F, static_cast<int>(V.rows()));
    if (level == 0)
      for (const auto& loop : conn.boundaryLoops()) firstVertex.push_back(loop.front());
    const HyperbolicMetricResult r = hyperbolicMetric(conn, edgeLengths(conn, V));
    std::vector<double> byLoop;
    for (int v : firstVertex) byLoop.push_back(r.loopLengths[conn.boundaryLoopOf(v)]);
    L.push_back(byLoop);
    subdivideMidpoint(V, F);
  }
  for (std::size_t k = 0; k < firstVertex.size(); ++k) {
    const double truth = richardson(L[1][k], L[2][k], 1.75).extrapolated;
    const double estimate = richardson(L[0][k], L[1][k], 1.5).coarseError;
    const double error = std::abs(L[0][k] - truth);
    EXPECT_LE(error, estimate) << "loop " << k;
    EXPECT_LE(estimate, 10 * error) << "loop " << k;
  }
}

TEST(HyperbolicLabelling, RealScansAreStableUnderRigidMotionScalingAndRenumbering) {
  REQUIRE_MESH_DIR();
  // One scan here (test time); test_circle_domain's RealScansConverge runs all of them through the same labelling.
  const std::vector<const char*> files = {"multi4_face_mask_eyes_mouth_choi.obj"};
  for (const char* file : files) {
    SCOPED_TRACE(file);
    const TriangleMesh mesh = loadTriangleMesh(test::meshPath(file));
    const CircleDomainResult ref = solve(mesh.V, mesh.F);
    EXPECT_LT(ref.hyperbolicFlow.finalAngleError, 1e-10);
    EXPECT_NEAR(ref.hyperbolicArea, 2 * M_PI * (static_cast<double>(ref.circles.size()) - 2), 1e-8);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(1.1, Eigen::Vector3d(3, -1, 2).normalized()).toRotationMatrix();
    const Eigen::MatrixX3d M = (1e3 * mesh.V * R.transpose()).rowwise() + Eigen::RowVector3d(-5, 2, 40);
    const CircleDomainResult moved = solve(M, mesh.F);
    expectSameLengths(ref, moved, 1e-9);
    EXPECT_EQ(rolesByLoop(moved), rolesByLoop(ref));
    expectSameInvariants(moved.invariants, ref.invariants, 1e-8);
    // Renumbering: compare roles by 3D loop length (the names change).
    std::mt19937 rng(11);
    std::vector<int> perm(mesh.V.rows());
    std::iota(perm.begin(), perm.end(), 0);
    std::shuffle(perm.begin(), perm.end(), rng);
    Eigen::MatrixX3d P(mesh.V.rows(), 3);
    for (int i = 0; i < mesh.V.rows(); ++i) P.row(perm[i]) = mesh.V.row(i);
    Eigen::MatrixX3i G = mesh.F;
    for (int f = 0; f < G.rows(); ++f)
      for (int k = 0; k < 3; ++k) G(f, k) = perm[mesh.F(f, k)];
    const CircleDomainResult re = solve(P, G);
    for (std::size_t k = 0; k < ref.circles.size(); ++k) {
      EXPECT_NEAR(re.circles[k].length, ref.circles[k].length, 1e-9);
      EXPECT_NEAR(re.circles[k].hyperbolicLength, ref.circles[k].hyperbolicLength, 1e-9);
    }
    expectSameInvariants(re.invariants, ref.invariants, 1e-8);
  }
}

// The beetle (11 loops) has a mirror pair of tied loops (712, 814) whose two labellings agree in their first
// invariants to ~1e-12, so an exact lexicographic comparison lets rounding choose: main's build of session 8 chose
// the mirror labelling (every later invariant of the other sign or order) after a rotation by 2.5 and scaling by 17.
// Entries equal to 1e-8 count as equal, and the choice must not move under rigid motions and scaling.
TEST(HyperbolicLabelling, MirrorTieOfTheBeetleIsDecidedAboveRounding) {
  REQUIRE_MESH_DIR();
  const TriangleMesh mesh = loadTriangleMesh(test::meshPath("multi11_beetle_bff.obj"));
  const CircleDomainResult ref = solve(mesh.V, mesh.F);
  for (const auto& [angle, scale] : {std::pair{2.5, 17.0}, std::pair{1.1, 1e3}}) {
    SCOPED_TRACE(angle);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::MatrixX3d M = (scale * mesh.V * R.transpose()).rowwise() + Eigen::RowVector3d(5, -2, 40);
    const CircleDomainResult moved = solve(M, mesh.F);
    EXPECT_EQ(rolesByLoop(moved), rolesByLoop(ref));
    expectSameInvariants(moved.invariants, ref.invariants, 1e-8);
  }
}

}  // namespace
