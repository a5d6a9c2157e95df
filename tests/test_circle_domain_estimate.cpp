// The circle-domain error estimate (circle_domain_estimate.h) against the error it claims to estimate, on exact
// domains (MATH.md "Circle domains": input circle domains, univalent images, spherical lifts, inversions), over
// three mesh sizes; the convergence order of the invariants under midpoint subdivision; and the map written on the
// intrinsic faces (no inverted triangle).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/invariants/error_estimate.h"
#include "conformod/mesh/generators.h"
#include "support/test_support.h"

using namespace conformod;

namespace {

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }

struct Domain {
  std::vector<Eigen::Vector2d> centers;
  std::vector<double> radii;
};
const std::vector<Domain> kDomains = {
    {{{0.3, 0.1}, {-0.4, 0.2}}, {0.2, 0.15}},
    {{{0.3, 0.1}, {-0.4, 0.2}, {0.0, -0.5}}, {0.2, 0.15, 0.25}},
};

double edgeFor(int nVertices) { return std::sqrt(M_PI / (0.6 * nVertices)); }

Eigen::MatrixX3d univalentImage(const Eigen::MatrixX3d& V) {  // z ↦ z + εz², univalent on the disk for |ε| <= 1/2
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i) {
    const Complex z(V(i, 0), V(i, 1)), w = z + 0.35 * z * z;
    W.row(i) << w.real(), w.imag(), 0;
  }
  return W;
}
Eigen::MatrixX3d liftToSphere(const Eigen::MatrixX3d& V, double scale) {  // inverse stereographic projection
  Eigen::MatrixX3d S(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) {
    const double x = scale * V(i, 0), y = scale * V(i, 1), q = x * x + y * y;
    S.row(i) << 2 * x / (1 + q), 2 * y / (1 + q), (q - 1) / (1 + q);
  }
  return S;
}
Eigen::MatrixX3d invert(const Eigen::MatrixX3d& V, const Eigen::RowVector3d& c, double R) {  // sphere missing V
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i) {
    const Eigen::RowVector3d d = V.row(i) - c;
    W.row(i) = c + R * R * d / d.squaredNorm();
  }
  return W;
}

/// The exact domains of the test: a planar circle domain and conformal images of it.
std::vector<std::pair<const char*, Eigen::MatrixX3d>> exactDomains(const Eigen::MatrixX3d& V) {
  std::vector<std::pair<const char*, Eigen::MatrixX3d>> out = {
      {"univalent image", univalentImage(V)},
      {"lifted univalent image", liftToSphere(univalentImage(V), 0.8)},
  };
  if (!sanitized()) {
    out.emplace_back("planar", V);
    out.emplace_back("inverted lift", invert(liftToSphere(V, 0.9), {0.3, 0.2, 1.6}, 1.3));
  }
  return out;
}

/// A run and its two midpoint subdivisions, the loops keeping their roles.
struct Levels {
  CircleDomainResult coarse;
  std::vector<double> x0, x1, x2;  ///< invariants on the mesh, its subdivision and the subdivision of that
};

Levels solveLevels(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  const TriangleMesh mesh = triangleMeshFromArrays(V, F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  Levels l;
  l.coarse = computeCircleDomain(mesh, conn);  // with the estimate (the default)
  EXPECT_EQ(l.coarse.estimate.fineVertices, mesh.V.rows() + conn.nEdges());  // one new vertex per edge
  l.x0 = l.coarse.invariants;
  TriangleMesh fine = mesh;
  for (std::vector<double>* x : {&l.x1, &l.x2}) {
    fine = subdivideTriangleMesh(fine);
    const SurfaceMesh fineConn(fine.F, static_cast<int>(fine.V.rows()), &fine.inputVertex);
    *x = invariantsInOrderOf(computeCircleDomain(fine, fineConn, optionsWithRolesOf(l.coarse, conn, {})), l.coarse);
  }
  return l;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(CircleDomainEstimate, CoversTheTrueErrorOnExactDomainsWithoutOverstatingIt) {
  // The estimate is of the error relative to the piecewise-linear surface (the surface midpoint subdivision keeps,
  // and the one the rigorous brackets of the 1-D kinds refer to). Its true value on each exact-domain mesh is the
  // limit of two further subdivisions, extrapolated independently of the pair the estimate uses (levels 1 and 2).
  // Claim (issue #9): true error <= estimate for >= 95 % of the invariants, and estimate <= 10 × true error.
  // Measured here: true/estimate has median 0.67 and lies in [0.15, 1.30] (108 invariants; 2 not covered).
  const std::vector<int> sizes = {150, 300, 600};  // under ASan: the same sizes, two of the four kinds
  int total = 0, covered = 0, overstated = 0;
  std::vector<double> orders, ratios;
  for (const Domain& d : kDomains)
    for (int n : sizes) {
      const GeneratedSurface s = circleDomainMesh(d.centers, d.radii, edgeFor(n));
      for (const auto& [name, V] : exactDomains(s.V)) {
        SCOPED_TRACE(std::string(name) + ", " + std::to_string(d.radii.size()) + " holes, n = " + std::to_string(n));
        const Levels l = solveLevels(V, s.F);
        const CircleDomainResult& r = l.coarse;
        ASSERT_TRUE(r.estimate.computed);
        ASSERT_EQ(r.uncertainty.size(), r.invariants.size());
        // The per-circle figures are the same estimate: r1 is the concentric radius, c2 and r2 the axis circle's.
        EXPECT_DOUBLE_EQ(r.circles[1].radiusUncertainty, r.uncertainty[0]);
        if (r.circles.size() > 2) {
          EXPECT_DOUBLE_EQ(r.circles[2].centerUncertainty.y(), r.uncertainty[1]);
          EXPECT_DOUBLE_EQ(r.circles[2].radiusUncertainty, r.uncertainty[2]);
        }
        EXPECT_EQ(r.circles[0].radiusUncertainty, 0);  // the unit circle is fixed by the normalisation
        for (std::size_t i = 0; i < r.invariants.size(); ++i) {
          const double reference = richardson(l.x1[i], l.x2[i], kCircleDomainErrorOrder).extrapolated;
          const double trueError = std::fabs(l.x0[i] - reference);
          ++total;
          ratios.push_back(trueError / r.uncertainty[i]);
          if (trueError <= r.uncertainty[i]) ++covered;
          else std::printf("  not covered (%s, n = %d): invariant %zu, true error %.3g > estimate %.3g\n", name, n, i,
                           trueError, r.uncertainty[i]);
          if (r.uncertainty[i] > 10 * trueError) {
            ++overstated;
            ADD_FAILURE() << "invariant " << i << ": estimate " << r.uncertainty[i] << " > 10 × true error " << trueError;
          }
          orders.push_back(std::log2(std::fabs((l.x0[i] - l.x1[i]) / (l.x1[i] - l.x2[i]))));
        }
      }
    }
  RecordProperty("coverage", std::to_string(covered) + "/" + std::to_string(total));
  std::printf("  true error / estimate: min %.3f, median %.3f, max %.3f over %d invariants; median order %.3f\n",
              *std::min_element(ratios.begin(), ratios.end()), median(ratios),
              *std::max_element(ratios.begin(), ratios.end()), total, median(orders));
  EXPECT_GE(covered, 0.95 * total);
  EXPECT_EQ(overstated, 0);
  // Convergence order under midpoint subdivision (measured median 1.92 over 360 invariants of 3 domains, 5 kinds).
  const double p = median(orders);
  RecordProperty("median_order", std::to_string(p));
  EXPECT_GT(p, 1.75);
  EXPECT_LT(p, 2.15);
}

TEST(CircleDomainEstimate, SkippedOnRequest) {
  const Domain& d = kDomains[1];
  const GeneratedSurface s = circleDomainMesh(d.centers, d.radii, edgeFor(300));
  const TriangleMesh mesh = triangleMeshFromArrays(univalentImage(s.V), s.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  CircleDomainOptions o;
  o.errorEstimate = false;
  const CircleDomainResult r = computeCircleDomain(mesh, conn, o);
  EXPECT_FALSE(r.estimate.computed);
  ASSERT_EQ(r.uncertainty.size(), r.invariants.size());
  for (double u : r.uncertainty) EXPECT_TRUE(std::isnan(u));
  for (const auto& c : r.circles) EXPECT_TRUE(std::isnan(c.radiusUncertainty));
  // The same run with the estimate: same invariants (the estimate never changes the reported value).
  const CircleDomainResult withEstimate = computeCircleDomain(mesh, conn);
  ASSERT_EQ(withEstimate.invariants.size(), r.invariants.size());
  for (std::size_t i = 0; i < r.invariants.size(); ++i) EXPECT_EQ(withEstimate.invariants[i], r.invariants[i]);
}

TEST(CircleDomainMap, TheMapIsAnEmbeddingOnItsIntrinsicFaces) {
  // On a real scan the flow's intrinsic Delaunay triangulation differs from the input one, and the laid-out
  // positions can invert input faces; the map is written on the intrinsic faces, which tile the circle domain.
  REQUIRE_MESH_DIR();
  const TriangleMesh mesh = loadTriangleMesh(test::meshPath("multi4_face_mask_eyes_mouth_choi.obj"));
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  CircleDomainOptions o;
  o.errorEstimate = false;
  const CircleDomainResult r = computeCircleDomain(mesh, conn, o);
  ASSERT_EQ(r.map.F.rows(), mesh.F.rows());  // flips keep the face count
  EXPECT_EQ(r.map.uv.rows(), mesh.V.rows());
  EXPECT_EQ(r.mapFlippedTriangles, 0);
  EXPECT_EQ(r.flippedInputTriangles, countFlippedTriangles(r.map.uv, mesh.F));
  RecordProperty("flipped_input_triangles", r.flippedInputTriangles);
  // Positive orientation everywhere on a triangulation of the domain bounded by the laid-out loops (simple curves)
  // makes the map an embedding; degenerate (zero-area) images are not allowed either.
  int nonPositive = 0;
  for (Eigen::Index f = 0; f < r.map.F.rows(); ++f) {
    const Eigen::RowVector2d a = r.map.uv.row(r.map.F(f, 0)), b = r.map.uv.row(r.map.F(f, 1)),
                             c = r.map.uv.row(r.map.F(f, 2));
    if (!((b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x()) > 0)) ++nonPositive;
  }
  EXPECT_EQ(nonPositive, 0);
}
