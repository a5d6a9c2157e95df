// Circle-domain invariants of multiply connected surfaces (docs/math.md "Circle domains"): exact
// circle domains reproduced, invariance under conformal maps / lifts / rigid motion / scaling / re-indexing,
// agreement with the linear annulus method for n = 2, real scans, and refusal of unsupported topology.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>
#include <random>

#include <Eigen/Geometry>

#include "conformod/errors.h"
#include "conformod/invariants/annulus.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/topology.h"
#include "support/test_support.h"
#include "../cli/exit_codes.h"

using namespace conformod;

namespace {

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }

/// One flow per case: the error estimate (a second flow) has its own test, test_circle_domain_estimate.cpp.
CircleDomainOptions oneSolve() {
  CircleDomainOptions o;
  o.errorEstimate = false;
  return o;
}

struct Domain {
  std::vector<Eigen::Vector2d> centers;
  std::vector<double> radii;
};

// Distinct concentric radii, so the labelling rule is unambiguous.
const std::vector<Domain> kDomains = {
    {{{0.35, 0.1}}, {0.25}},
    {{{0.3, 0.1}, {-0.4, 0.2}, {0.0, -0.5}}, {0.2, 0.15, 0.25}},
    {{{0.35, 0.35}, {-0.4, 0.3}, {-0.2, -0.45}, {0.45, -0.3}}, {0.2, 0.16, 0.22, 0.12}},
    {{{0.0, 0.0}, {0.55, 0.3}, {-0.55, 0.3}, {0.0, -0.6}, {0.45, -0.45}}, {0.22, 0.14, 0.12, 0.18, 0.09}},
};

/// Edge length giving about `nVertices` vertices on the unit disk.
double edgeFor(int nVertices) { return std::sqrt(M_PI / (0.6 * nVertices)); }

std::vector<Circle> circles(const Domain& d) {
  std::vector<Circle> c;
  for (std::size_t k = 0; k < d.radii.size(); ++k) c.push_back({{d.centers[k].x(), d.centers[k].y()}, d.radii[k]});
  return c;
}

/// Without the hyperbolic lengths' error estimate (tested in test_hyperbolic_labelling): a second solve on 4x the mesh.
CircleDomainOptions noEstimate() {
  CircleDomainOptions o;
  o.errorEstimate = false;
  return o;
}

CircleDomainResult solve(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const CircleDomainOptions& o = noEstimate()) {
  const TriangleMesh mesh = triangleMeshFromArrays(V, F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  return computeCircleDomain(mesh, conn, o);
}

void expectSameInvariants(const std::vector<double>& a, const std::vector<double>& b, double tol) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(a[k], b[k], tol) << "invariant " << k;
}

/// Checks every documented property of a result on an n-loop surface.
void expectWellFormed(const CircleDomainResult& r, int nLoops, bool ruleLabelling = true) {
  ASSERT_EQ(static_cast<int>(r.circles.size()), nLoops);
  EXPECT_EQ(r.circles[0].role, "outer");
  EXPECT_EQ(r.circles[1].role, "concentric");
  if (nLoops >= 3) EXPECT_EQ(r.circles[2].role, "axis");
  for (int k = 3; k < nLoops; ++k) EXPECT_EQ(r.circles[k].role, "free");
  EXPECT_EQ(r.invariants.size(), nLoops == 2 ? 1u : static_cast<std::size_t>(3 * nLoops - 6));
  EXPECT_LT(r.flow.finalCurvatureError, 1e-9);
  EXPECT_LT(r.flow.maxGaussBonnetError, 1e-8);  // Gauss–Bonnet at every accepted step
  EXPECT_GE(r.flow.newtonSteps, 1);
  EXPECT_EQ(static_cast<int>(r.flow.stepSeconds.size()), r.flow.newtonSteps);
  EXPECT_NEAR(r.circles[1].center.norm(), 0, 1e-12);
  if (nLoops >= 3) {
    EXPECT_NEAR(r.circles[2].center.x(), 0, 1e-12);
    EXPECT_GT(r.circles[2].center.y(), 0);
  }
  for (const auto& c : r.circles) {
    EXPECT_LT(c.roundness, 1e-8) << "loop " << c.loop;  // inscribed-polygon targets: concyclic to rounding
    EXPECT_LE(c.center.norm() + c.radius, 1 + 1e-9);
  }
  // n >= 3: roles by decreasing hyperbolic length, up to ties (lengths within their uncertainties).
  for (int k = 1; ruleLabelling && nLoops >= 3 && k < nLoops; ++k) {
    const auto &a = r.circles[k - 1], &b = r.circles[k];
    const double tol = kLabellingTieTolerance * a.hyperbolicLength;
    EXPECT_GE(a.hyperbolicLength + tol, b.hyperbolicLength) << "position " << k;
  }
  EXPECT_EQ(r.map.uv.rows(), r.map.V.rows());
  EXPECT_LE(r.map.uv.rowwise().norm().maxCoeff(), 1 + 1e-9);
}

/// The exact invariants of domain d in the labelling the computation chose (loops matched to the domain's circles
/// by the mean of their vertices; the unit circle is the loop with mean nearest to... the largest radius).
std::vector<double> exactInvariantsInLabelling(const Domain& d, const CircleDomainResult& r, const Eigen::MatrixX3d& V,
                                               const SurfaceMesh& conn) {
  auto holeOf = [&](int li) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    double rmax = 0;
    for (int v : conn.boundaryLoops()[li]) {
      mean += V.row(v).head<2>().transpose();
      rmax = std::max(rmax, V.row(v).head<2>().norm());
    }
    mean /= static_cast<double>(conn.boundaryLoops()[li].size());
    if (rmax > 1 - 1e-9) return -1;  // the unit circle
    int best = 0;
    for (std::size_t k = 1; k < d.centers.size(); ++k)
      if ((d.centers[k] - mean).norm() < (d.centers[best] - mean).norm()) best = static_cast<int>(k);
    return best;
  };
  std::vector<Circle> inner = circles(d);
  std::vector<int> label(inner.size());  // inner index -> hole (-1: the old unit circle)
  std::iota(label.begin(), label.end(), 0);
  const int outerHole = holeOf(r.circles[0].loop);
  if (outerHole >= 0) {
    inner = withInnerCircleAsOuter(inner, outerHole);
    label[outerHole] = -1;
  }
  std::vector<int> order;
  for (std::size_t k = 1; k < r.circles.size(); ++k)
    order.push_back(static_cast<int>(std::find(label.begin(), label.end(), holeOf(r.circles[k].loop)) - label.begin()));
  return normalizeCircleDomainInOrder(inner, order).invariants;
}

Eigen::MatrixX3d liftToSphere(const Eigen::MatrixX3d& V, double scale) {
  // Inverse stereographic projection from the north pole: conformal.
  Eigen::MatrixX3d S(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) {
    const double x = scale * V(i, 0), y = scale * V(i, 1), q = x * x + y * y;
    S.row(i) << 2 * x / (1 + q), 2 * y / (1 + q), (q - 1) / (1 + q);
  }
  return S;
}

}  // namespace

TEST(CircleDomain, PlanarCircleDomainsAreReproduced) {
  // Generated unit disks minus 1..5 disks: after normalization the output is the input (docs/math.md "Circle domains"), to the
  // discretization error of the inscribed polygons, O(h²).
  const int n = sanitized() ? 3000 : 20000;
  for (const Domain& d : kDomains) {
    const GeneratedSurface s = circlePolygonDomainMesh(d.centers, d.radii, edgeFor(n));
    const CircleDomainResult r = solve(s.V, s.F);
    SCOPED_TRACE(d.radii.size());
    expectWellFormed(r, static_cast<int>(d.radii.size()) + 1);
    const SurfaceMesh conn(s.F, static_cast<int>(s.V.rows()));
    const std::vector<double> exact = d.radii.size() == 1 ? normalizeCircleDomain(circles(d)).invariants
                                                          : exactInvariantsInLabelling(d, r, s.V, conn);
    expectSameInvariants(r.invariants, exact, sanitized() ? 5e-3 : 1e-3);
  }
}

TEST(CircleDomain, UnivalentImageAndSphericalLiftHaveTheSameInvariants) {
  const int n = sanitized() ? 3000 : 15000;
  for (std::size_t k : {std::size_t(1), std::size_t(2)}) {
    const Domain& d = kDomains[k];
    const GeneratedSurface s = circlePolygonDomainMesh(d.centers, d.radii, edgeFor(n));
    const std::vector<double> exact = normalizeCircleDomain(circles(d)).invariants;
    // z ↦ z + εz², univalent on the unit disk for |ε| <= 1/2.
    Eigen::MatrixX3d W = s.V;
    const double eps = 0.35;
    for (int i = 0; i < W.rows(); ++i) {
      const Complex z(s.V(i, 0), s.V(i, 1)), w = z + eps * z * z;
      W.row(i) << w.real(), w.imag(), 0;
    }
    const CircleDomainResult image = solve(W, s.F);
    expectWellFormed(image, static_cast<int>(d.radii.size()) + 1);
    expectSameInvariants(image.invariants, exact, sanitized() ? 1e-2 : 2e-3);
    // The same image lifted onto the unit sphere.
    const CircleDomainResult lifted = solve(liftToSphere(W, 0.8), s.F);
    expectWellFormed(lifted, static_cast<int>(d.radii.size()) + 1);
    expectSameInvariants(lifted.invariants, exact, sanitized() ? 1e-2 : 2e-3);
  }
}

TEST(CircleDomain, InvariantUnderRigidMotionScalingAndReindexing) {
  const Domain& d = kDomains[2];
  const GeneratedSurface s = circlePolygonDomainMesh(d.centers, d.radii, edgeFor(sanitized() ? 1500 : 5000));
  const Eigen::MatrixX3d V = liftToSphere(s.V, 0.9);
  const CircleDomainResult ref = solve(V, s.F);
  expectWellFormed(ref, 5);
  // Rigid motion + scaling.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::MatrixX3d M = (7.25 * V * R.transpose()).rowwise() + Eigen::RowVector3d(3, -1, 10);
  expectSameInvariants(solve(M, s.F).invariants, ref.invariants, 1e-8);
  // Re-indexing: permuted vertices, shuffled faces, rotated corners. This also changes the pinned gauge
  // vertices, the flip order and the layout's spanning tree (the analogue of a cut-path choice).
  std::mt19937 rng(42);
  std::vector<int> perm(V.rows());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  Eigen::MatrixX3d P(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) P.row(perm[i]) = V.row(i);
  std::vector<int> faceOrder(s.F.rows());
  std::iota(faceOrder.begin(), faceOrder.end(), 0);
  std::shuffle(faceOrder.begin(), faceOrder.end(), rng);
  Eigen::MatrixX3i G(s.F.rows(), 3);
  for (int f = 0; f < s.F.rows(); ++f) {
    const int src = faceOrder[f], rot = f % 3;
    for (int k = 0; k < 3; ++k) G(f, k) = perm[s.F(src, (k + rot) % 3)];
  }
  const CircleDomainResult re = solve(P, G);
  expectSameInvariants(re.invariants, ref.invariants, 1e-8);
  // Same roles for the same loops (loops named by their smallest input id, which re-indexing changes:
  // compare by 3D length instead).
  for (std::size_t k = 0; k < ref.circles.size(); ++k) EXPECT_NEAR(re.circles[k].length, ref.circles[k].length, 1e-9);
}

TEST(CircleDomain, AnnulusAgreesWithTheLinearMethod) {
  // n = 2: the flow's r1 equals the harmonic-function annulus module and the exact eccentric-annulus value.
  const Domain& d = kDomains[0];
  const GeneratedSurface s = circlePolygonDomainMesh(d.centers, d.radii, edgeFor(sanitized() ? 3000 : 12000));
  const TriangleMesh mesh = triangleMeshFromArrays(s.V, s.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  const CircleDomainResult flow = computeCircleDomain(mesh, conn, oneSolve());
  expectWellFormed(flow, 2);
  const AnnulusResult linear = computeAnnulusModule(mesh, conn);
  const double exact = concentricRadius(circles(d)[0]);
  EXPECT_NEAR(flow.module, exact, 1e-3);
  EXPECT_NEAR(linear.module, exact, 2e-3);
  EXPECT_NEAR(flow.module, linear.module, 2e-3);
}

TEST(CircleDomain, LoopChoiceOptions) {
  const Domain& d = kDomains[2];
  const GeneratedSurface s = circlePolygonDomainMesh(d.centers, d.radii, edgeFor(3000));
  const TriangleMesh mesh = triangleMeshFromArrays(s.V, s.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  const CircleDomainResult ref = computeCircleDomain(mesh, conn, noEstimate());
  // Default outer loop: the largest hyperbolic length.
  for (const auto& c : ref.circles) EXPECT_LE(c.hyperbolicLength, ref.circles[0].hyperbolicLength);
  // Overriding concentric and axis circles: the last free circle becomes concentric, the concentric one axis.
  CircleDomainOptions o = noEstimate();
  const auto& loops = conn.boundaryLoops();
  o.concentricVertex = loops[ref.circles.back().loop][0];
  o.axisVertex = loops[ref.circles[1].loop][0];
  const CircleDomainResult over = computeCircleDomain(mesh, conn, o);
  EXPECT_EQ(over.circles[1].loop, ref.circles.back().loop);
  EXPECT_EQ(over.circles[2].loop, ref.circles[1].loop);
  EXPECT_NEAR(over.invariants[0], ref.circles.back().concentricRadius, 1e-9);
  // Choosing an inner loop as the outer one gives another (valid) circle domain.
  CircleDomainOptions outer = noEstimate();
  outer.outerVertex = loops[ref.circles[2].loop][0];
  const CircleDomainResult swapped = computeCircleDomain(mesh, conn, outer);
  EXPECT_EQ(swapped.circles[0].loop, ref.circles[2].loop);
  expectWellFormed(swapped, 5, false);
  // Bad requests.
  int interior = 0;
  while (conn.isBoundaryVertex(interior)) ++interior;
  CircleDomainOptions bad = oneSolve();
  bad.outerVertex = interior;
  EXPECT_THROW(computeCircleDomain(mesh, conn, bad), InvalidRequestError);
  // The rule's outer loop requested as concentric: the rule then takes the next loop as the outer one.
  CircleDomainOptions concentricOuter = noEstimate();
  concentricOuter.concentricVertex = loops[ref.circles[0].loop][0];
  const CircleDomainResult co = computeCircleDomain(mesh, conn, concentricOuter);
  EXPECT_EQ(co.circles[1].loop, ref.circles[0].loop);
  EXPECT_EQ(co.circles[0].loop, ref.circles[1].loop);
  bad = {};
  bad.outerVertex = bad.concentricVertex = loops[ref.circles[1].loop][0];
  EXPECT_THROW(computeCircleDomain(mesh, conn, bad), InvalidRequestError);
  bad = oneSolve();
  bad.concentricVertex = bad.axisVertex = loops[ref.circles[1].loop][0];
  EXPECT_THROW(computeCircleDomain(mesh, conn, bad), InvalidRequestError);
}

TEST(CircleDomain, RefusesUnsupportedTopology) {
  // A disk.
  const GeneratedSurface disk = diskMesh({0, 1, 2, 3}, 0.2);
  EXPECT_THROW(solve(disk.V, disk.F), TopologyError);
  // A torus with three holes: n = 3 but genus 1.
  const int nu = 24, nv = 12;
  Eigen::MatrixX3d V(nu * nv, 3);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2 * M_PI * i / nu, b = 2 * M_PI * j / nv;
      V.row(i * nv + j) << (2 + std::cos(b)) * std::cos(a), (2 + std::cos(b)) * std::sin(a), std::sin(b);
    }
  std::vector<Eigen::Vector3i> faces;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      if ((i == 0 || i == 8 || i == 16) && j == 3) continue;  // three quads removed: three holes
      const int a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                e = i * nv + (j + 1) % nv;
      faces.emplace_back(a, b, c);
      faces.emplace_back(a, c, e);
    }
  Eigen::MatrixX3i F(faces.size(), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) F.row(f) = faces[f].transpose();
  try {
    solve(V, F);
    FAIL() << "genus-1 surface accepted";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("genus 1"), std::string::npos) << e.what();
  }
}

TEST(CircleDomain, NonConvergenceIsANumericalError) {
  const Domain& d = kDomains[1];
  const GeneratedSurface s = circlePolygonDomainMesh(d.centers, d.radii, edgeFor(2000));
  CircleDomainOptions o = noEstimate();
  o.maxNewtonSteps = 1;
  o.curvatureTolerance = 1e-14;
  try {
    solve(liftToSphere(s.V, 1.0), s.F, o);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_EQ(cli::exitCode(e.kind()), 5);  // the CLI's code for it
    EXPECT_NE(std::string(e.what()).find("curvature error"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("stage"), std::string::npos) << e.what();  // which stage stopped
    EXPECT_LE(std::string(e.what()).size(), 200u) << e.what();
  }
}

TEST(CircleDomain, RealScansConverge) {
  REQUIRE_MESH_DIR();
  struct Case {
    const char* file;
    int loops;
  };
  std::vector<Case> cases = {{"multi4_face_mask_eyes_mouth_choi.obj", 4}};
  if (!sanitized()) {
    cases.push_back({"multi4_face_alex_eyes_mouth_choi.obj", 4});
    cases.push_back({"multi6_chinese_lion_choi.obj", 6});
    cases.push_back({"multi5_stanford_bunny_scan_gpp.off", 5});
    cases.push_back({"multi11_beetle_bff.obj", 11});
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file);
    const TriangleMesh mesh = loadTriangleMesh(test::meshPath(c.file));
    const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
    const CircleDomainResult r = computeCircleDomain(mesh, conn, noEstimate());
    expectWellFormed(r, c.loops);
    // The line search's growing step bound: 6-10 Newton steps on these scans (18 on the bunny with a fixed bound).
    EXPECT_LE(r.flow.newtonSteps, 10);
    // One factorization per Newton step: stage B's sparse part, indefinite on the lion, is factored by Cholesky with
    // part of the outer loop's rank-one term moved into it (a failed Cholesky, then L D Lᵀ, before).
    EXPECT_EQ(r.flow.factorizations, r.flow.newtonSteps);
    EXPECT_EQ(r.flow.pivotingFallbacks, 0);
    for (const auto& circle : r.circles) RecordProperty(std::string(c.file) + ":" + std::to_string(circle.minVertex),
                                                        std::to_string(circle.roundness));
  }
}
