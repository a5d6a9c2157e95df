// The circle-domain error estimate (circle_domain_estimate.h) against the error it claims to estimate, the error
// relative to the smooth domain, on exact domains (MATH.md "Circle domains": input circle domains, Möbius images,
// univalent images, spherical lifts, isometric rolls onto a cylinder, inversions) over three mesh sizes, with the
// observed convergence order; and the map written on the intrinsic faces (no inverted triangle).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/invariants/mobius.h"
#include "conformod/mesh/generators.h"
#include "support/surfaces.h"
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

GeneratedSurface inscribedMesh(const Domain& d, int nVertices) {
  return test::circleDomainMeshOnCircles(d.centers, d.radii, edgeFor(nVertices));
}

Complex univalentMap(Complex z) { return z + 0.35 * z * z; }  // univalent on the disk for |ε| <= 1/2, not Möbius

Eigen::MatrixX3d planarImage(const Eigen::MatrixX3d& V, Complex (*f)(Complex)) {
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i) {
    const Complex w = f(Complex(V(i, 0), V(i, 1)));
    W.row(i) << w.real(), w.imag(), 0;
  }
  return W;
}
Eigen::MatrixX3d univalentImage(const Eigen::MatrixX3d& V) { return planarImage(V, univalentMap); }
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
Eigen::MatrixX3d rollOntoCylinder(const Eigen::MatrixX3d& V, double radius) {  // an isometry: x wraps around the axis
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i) W.row(i) << radius * std::sin(V(i, 0) / radius), V(i, 1), radius * std::cos(V(i, 0) / radius);
  return W;
}

/// The exact domains of the test: a planar circle domain (vertices on the circles) and conformal images of it. The
/// Möbius class (planar, disk automorphism, z ↦ 1/(z − p) with p in hole 1, stereographic lift, inversion of the
/// lift) is solved exactly by the discrete flow, which is Möbius invariant; the univalent image z + 0.35 z² and
/// what is made of it (lifted, rolled onto a cylinder, inverted) are not.
std::vector<std::pair<const char*, Eigen::MatrixX3d>> exactDomains(const Eigen::MatrixX3d& V, const Domain& d) {
  const Complex p = Complex(d.centers[0].x(), d.centers[0].y()) + 0.3 * d.radii[0];
  std::vector<std::pair<const char*, Eigen::MatrixX3d>> out = {
      {"univalent image", univalentImage(V)},
      {"lifted univalent image", liftToSphere(univalentImage(V), 0.8)},
      {"univalent image on a cylinder", rollOntoCylinder(univalentImage(V), 0.9)},
  };
  if (!sanitized()) {
    out.emplace_back("inverted univalent image on a cylinder",
                     invert(rollOntoCylinder(univalentImage(V), 0.9), {0.4, 2.2, 0.1}, 1.5));
    out.emplace_back("planar", V);
    out.emplace_back("disk automorphism", planarImage(V, [](Complex z) {
                       const Complex a(0.25, -0.3);
                       return (z - a) / (1.0 - std::conj(a) * z);
                     }));
    out.emplace_back("1/(z - p), p in hole 1", V);
    for (int i = 0; i < V.rows(); ++i) {
      const Complex w = 1.0 / (Complex(V(i, 0), V(i, 1)) - p);
      out.back().second.row(i) << w.real(), w.imag(), 0;
    }
    out.emplace_back("inverted lift", invert(liftToSphere(V, 0.9), {0.3, 0.2, 1.6}, 1.3));
  }
  return out;
}

/// The exact invariants of the smooth domain for the loop roles of `r` (computed on a conformal image of the
/// circle domain `d` meshed as `s`): each loop is named by the circle its generated vertices lie on, and the exact
/// circles are normalized in the same order (mobius.h), with a hole made the outer circle where r's outer loop is one.
std::vector<double> exactInvariants(const CircleDomainResult& r, const TriangleMesh& mesh, const SurfaceMesh& conn,
                                    const GeneratedSurface& s, const Domain& d) {
  auto originalCircle = [&](const CircleDomainCircle& c) {  // -1: the unit circle, k: hole k
    const Eigen::Vector2d z = s.V.row(mesh.inputVertex[conn.boundaryLoops()[c.loop].front()]).head<2>().transpose();
    for (std::size_t k = 0; k < d.centers.size(); ++k)
      if (std::fabs((z - d.centers[k]).norm() - d.radii[k]) < 1e-9) return static_cast<int>(k);
    return -1;
  };
  std::vector<Circle> inner;
  for (std::size_t k = 0; k < d.centers.size(); ++k) inner.push_back({Complex(d.centers[k].x(), d.centers[k].y()), d.radii[k]});
  const int outer = originalCircle(r.circles[0]);
  if (outer >= 0) inner = withInnerCircleAsOuter(inner, outer);  // entry `outer` is now the old unit circle
  std::vector<int> order;
  for (std::size_t k = 1; k < r.circles.size(); ++k) {
    const int c = originalCircle(r.circles[k]);
    order.push_back(c < 0 ? outer : c);
  }
  return normalizeCircleDomainInOrder(inner, order).invariants;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

}  // namespace

TEST(CircleDomainEstimate, CoversTheErrorAgainstTheSmoothDomainWithoutOverstatingIt) {
  // The estimate (Richardson between the mesh and its interpolatory subdivision) claims the error of each invariant
  // relative to the smooth surface the mesh samples: here the exact invariants of the circle domain the surfaces
  // are conformal to. Claim (issue #9): true error <= estimate for >= 95 % of the invariants, and estimate <= 10 ×
  // true error.
  // Floor: on the Möbius class the discrete flow is exact up to its non-Möbius-invariant parts (measured: true errors
  // 1e-16..3e-9, estimates 1e-8..2e-7, unchanged with a 200× tighter curvature tolerance, so not the solver's
  // tolerance). Errors below kFloor = 1e-6 (5× the largest of those estimates, 10⁻⁴ of a typical invariant, below
  // what a verdict resolves) are not told apart: an invariant is covered if true error <= max(estimate, kFloor),
  // and overstated if estimate > 10 × max(true error, kFloor).
  //
  // Measured (2 domains with 3 and 4 loops × 3 sizes 150/300/600 vertices, 27 invariants per kind; this test prints
  // the table; ratio = estimate / true error where the true error is above kFloor; README "Error estimate of circle
  // domains" has the same with the midpoint subdivision the estimate used before):
  //   kind                                    covered overstated below floor  ratio min / median / max
  //   planar, disk automorphism, 1/(z - p),
  //   inverted lift (each)                        27       0         27        -
  //   univalent image                             26       0          1        0.86 / 1.55 / 1.92
  //   lifted univalent image                      26       0          1        0.87 / 1.55 / 1.93
  //   univalent image on a cylinder               26       0          1        0.99 / 1.57 / 6.35
  //   inverted univalent image on a cylinder      26       0          1        0.91 / 1.62 / 5.29
  //   all: 212/216 covered (98.1 %), none overstated; ratio q10 / median / q90 = 1.42 / 1.56 / 2.35
  //   (midpoint subdivision: 206/216 covered, 188 overstated, median ratio 116).
  constexpr double kFloor = 1e-6;
  const std::vector<int> sizes = {150, 300, 600};
  struct Tally {
    int total = 0, covered = 0, overstated = 0, belowFloor = 0;
    std::vector<double> ratios;                 // estimate / true error, true error above the floor
  };
  std::map<std::string, Tally> byKind;
  Tally all;
  std::vector<double> orders;  // log2(|error on the mesh| / |error on its subdivision|)
  for (const Domain& d : kDomains)
    for (std::size_t level = 0; level < sizes.size(); ++level) {
      const int n = sizes[level];
      const GeneratedSurface s = inscribedMesh(d, n);
      for (const auto& [name, V] : exactDomains(s.V, d)) {
        SCOPED_TRACE(std::string(name) + ", " + std::to_string(d.radii.size()) + " holes, n = " + std::to_string(n));
        const TriangleMesh mesh = triangleMeshFromArrays(V, s.F);
        const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
        const CircleDomainResult r = computeCircleDomain(mesh, conn);  // with the estimate (the default)
        ASSERT_TRUE(r.estimate.computed);
        ASSERT_EQ(r.uncertainty.size(), r.invariants.size());
        const std::vector<double> exact = exactInvariants(r, mesh, conn, s, d);
        ASSERT_EQ(exact.size(), r.invariants.size());
        // The order the estimate assumes, between the mesh and its subdivision (two kinds, the two coarser sizes).
        if (level < 2 && (name == std::string("univalent image") || name == std::string("univalent image on a cylinder"))) {
          const TriangleMesh fine = subdivideTriangleMesh(mesh);
          const SurfaceMesh fineConn(fine.F, static_cast<int>(fine.V.rows()), &fine.inputVertex);
          const std::vector<double> x1 =
              invariantsInOrderOf(computeCircleDomain(fine, fineConn, optionsWithRolesOf(r, conn, {})), r);
          for (std::size_t i = 0; i < x1.size(); ++i)
            if (std::fabs(r.invariants[i] - exact[i]) > kFloor)
              orders.push_back(std::log2(std::fabs(r.invariants[i] - exact[i]) / std::fabs(x1[i] - exact[i])));
        }
        for (std::size_t i = 0; i < r.invariants.size(); ++i) {
          const double trueError = std::fabs(r.invariants[i] - exact[i]), estimate = r.uncertainty[i];
          const bool covered = trueError <= std::max(estimate, kFloor);
          const bool overstated = estimate > 10 * std::max(trueError, kFloor);
          if (!covered) std::printf("  not covered (%s, %zu holes, n = %d): invariant %zu, true error %.3g > estimate %.3g\n",
                                    name, d.radii.size(), n, i, trueError, estimate);
          if (overstated) std::printf("  overstated (%s, %zu holes, n = %d): invariant %zu, estimate %.3g > 10 × true error %.3g\n",
                                      name, d.radii.size(), n, i, estimate, trueError);
          for (Tally* t : {&byKind[name], &all}) {
            ++t->total;
            t->covered += covered;
            t->overstated += overstated;
            t->belowFloor += trueError < kFloor;
            if (trueError >= kFloor) {
              t->ratios.push_back(estimate / trueError);
            }
          }
        }
      }
    }
  for (const auto& [name, t] : byKind) {
    std::printf("  %-40s %3d %3d %3d %3d", name.c_str(), t.total, t.covered, t.overstated, t.belowFloor);
    if (t.ratios.empty()) std::printf("  -\n");
    else std::printf("  %.2f / %.2f / %.2f\n", quantile(t.ratios, 0), median(t.ratios), quantile(t.ratios, 1));
  }
  RecordProperty("coverage", std::to_string(all.covered) + "/" + std::to_string(all.total));
  std::printf("  covered %d/%d (%d below the floor); estimate / true error above the floor: min %.2f, q10 %.2f, "
              "median %.2f, q90 %.2f, max %.2f over %zu; order under subdivision: q10 %.2f, q25 %.2f, median %.2f, q75 %.2f, q90 %.2f over %zu\n",
              all.covered, all.total, all.belowFloor, quantile(all.ratios, 0), quantile(all.ratios, 0.1),
              median(all.ratios), quantile(all.ratios, 0.9), quantile(all.ratios, 1), all.ratios.size(),
              quantile(orders, 0.1), quantile(orders, 0.25), median(orders), quantile(orders, 0.75),
              quantile(orders, 0.9), orders.size());
  EXPECT_GE(all.covered, 0.95 * all.total);
  EXPECT_EQ(all.overstated, 0);
  // The order p = 2 the estimate assumes (kCircleDomainErrorOrder). Measured: median 2.04, quartiles 1.71 and 2.33
  // over 36 invariants, so the median is known to about ±0.1 (1.25 σ/√n with σ ≈ IQR/1.35): window 2 ± 0.3.
  const double p = median(orders);
  RecordProperty("median_order", std::to_string(p));
  EXPECT_GT(p, kCircleDomainErrorOrder - 0.3);
  EXPECT_LT(p, kCircleDomainErrorOrder + 0.3);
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
