// The circle-domain error estimate (circle_domain_estimate.h) against the error it claims to estimate, the error
// relative to the smooth domain, on exact domains (docs/math.md "Circle domains": input circle domains, Möbius images,
// univalent images, spherical lifts, isometric rolls onto a cylinder, inversions) over three mesh sizes, with the
// observed convergence order; and the map written on the intrinsic faces (no inverted triangle).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "../cli/exit_codes.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/invariants/mobius.h"
#include "conformod/mesh/generators.h"
#include "support/exact_circle_domains.h"
#include "support/test_support.h"

using namespace conformod;

namespace {

using test::CircleDomainSpec;
using test::ExactDomainKind;

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

// Floor: on the Möbius class the discrete flow is exact up to its non-Möbius-invariant parts (measured: true errors
// 1e-16..3e-9, estimates 1e-8..3e-7, unchanged with a 200× tighter curvature tolerance, so not the solver's
// tolerance). Errors below kFloor = 1e-6 (5× the largest of those estimates, 10⁻⁴ of a typical invariant, below
// what a verdict resolves) are not told apart: an invariant is covered if true error <= max(estimate, kFloor), and
// overstated if estimate > 10 × max(true error, kFloor).
constexpr double kFloor = 1e-6;

struct Tally {
  int total = 0, covered = 0, overstated = 0, belowFloor = 0;
  std::vector<double> ratios;  // estimate / true error, true error above the floor
  double maxOverstatement = 0;  // max estimate / max(true error, floor)
};

struct CoverageRun {
  std::map<std::string, Tally> byKind;
  Tally all;
  std::vector<double> orders;  // log2(|error on the mesh| / |error on its subdivision|), for `orderKinds`
};

/// Every invariant of every (domain, kind, size) against the exact invariants of the smooth domain.
CoverageRun measureCoverage(const std::vector<CircleDomainSpec>& domains, const std::vector<ExactDomainKind>& kinds,
                            const std::vector<int>& sizes, const std::vector<std::string>& orderKinds = {}) {
  CoverageRun run;
  for (const CircleDomainSpec& d : domains)
    for (std::size_t level = 0; level < sizes.size(); ++level) {
      const int n = sizes[level];
      const GeneratedSurface s = test::inscribedCircleDomainMesh(d, n);
      for (const ExactDomainKind& kind : kinds) {
        const std::string name = kind.family + " | " + kind.surface;
        SCOPED_TRACE(name + ", " + std::to_string(d.radii.size()) + " holes, n = " + std::to_string(n));
        const TriangleMesh mesh = triangleMeshFromArrays(kind.make(s.V, d), s.F);
        const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
        const CircleDomainResult r = computeCircleDomain(mesh, conn);  // with the estimate (the default)
        EXPECT_TRUE(r.estimate.computed);
        EXPECT_EQ(r.uncertainty.size(), r.invariants.size());
        const std::vector<double> exact = test::exactCircleDomainInvariants(r, mesh, conn, s, d);
        EXPECT_EQ(exact.size(), r.invariants.size());
        if (exact.size() != r.invariants.size() || r.uncertainty.size() != r.invariants.size()) continue;
        // The order the estimate assumes, between the mesh and its subdivision (the two coarser sizes).
        if (level < 2 && std::find(orderKinds.begin(), orderKinds.end(), name) != orderKinds.end()) {
          const TriangleMesh fine = subdivideTriangleMesh(mesh);
          const SurfaceMesh fineConn(fine.F, static_cast<int>(fine.V.rows()), &fine.inputVertex);
          const std::vector<double> x1 =
              invariantsInOrderOf(computeCircleDomain(fine, fineConn, optionsWithRolesOf(r, conn, {})), r);
          for (std::size_t i = 0; i < x1.size(); ++i)
            if (std::fabs(r.invariants[i] - exact[i]) > kFloor)
              run.orders.push_back(std::log2(std::fabs(r.invariants[i] - exact[i]) / std::fabs(x1[i] - exact[i])));
        }
        for (std::size_t i = 0; i < r.invariants.size(); ++i) {
          const double trueError = std::fabs(r.invariants[i] - exact[i]), estimate = r.uncertainty[i];
          const bool covered = trueError <= std::max(estimate, kFloor);
          const bool overstated = estimate > 10 * std::max(trueError, kFloor);
          if (!covered) std::printf("  not covered (%s, %zu holes, n = %d): invariant %zu, true error %.3g > estimate %.3g\n",
                                    name.c_str(), d.radii.size(), n, i, trueError, estimate);
          if (overstated) std::printf("  overstated (%s, %zu holes, n = %d): invariant %zu, estimate %.3g > 10 × true error %.3g\n",
                                      name.c_str(), d.radii.size(), n, i, estimate, trueError);
          for (Tally* t : {&run.byKind[name], &run.all}) {
            ++t->total;
            t->covered += covered;
            t->overstated += overstated;
            t->belowFloor += trueError < kFloor;
            t->maxOverstatement = std::max(t->maxOverstatement, estimate / std::max(trueError, kFloor));
            if (trueError >= kFloor) t->ratios.push_back(estimate / trueError);
          }
        }
      }
    }
  std::printf("  %-70s total covered overstated below-floor  ratio min / median / max\n", "kind");
  for (const auto& [name, t] : run.byKind) {
    std::printf("  %-70s %3d %3d %3d %3d", name.c_str(), t.total, t.covered, t.overstated, t.belowFloor);
    if (t.ratios.empty()) std::printf("  -\n");
    else std::printf("  %.2f / %.2f / %.2f\n", quantile(t.ratios, 0), median(t.ratios), quantile(t.ratios, 1));
  }
  const Tally& all = run.all;
  std::printf("  covered %d/%d (%d below the floor), %d overstated (max estimate / max(true, floor) %.3g); estimate / true "
              "error above the floor: min %.2f, q10 %.2f, median %.2f, q90 %.2f, max %.2f over %zu\n",
              all.covered, all.total, all.belowFloor, all.overstated, all.maxOverstatement, quantile(all.ratios, 0),
              quantile(all.ratios, 0.1), median(all.ratios), quantile(all.ratios, 0.9), quantile(all.ratios, 1),
              all.ratios.size());
  return run;
}

/// The claim of issue #9: true error <= estimate for >= 95 % of the invariants, and estimate <= 10 × true error.
/// Where the error changes sign between the mesh and its subdivision by more than the estimate's design allows
/// (|1 − ρ| > 7.5 / safety = 4.4, ρ = e_{h/2} / e_h: beyond the 99 % quantile of the measured spread,
/// circle_domain_estimate.h), the estimate overstates: measured 0 on the designed-on set and on this test's sample of
/// the held-out set at every size (bench/RESULTS.md: 3 of the full held-out set's 756 at 200 and 400 vertices), so
/// `maxOverstated` is 0 here.
void expectTheClaim(const Tally& all, int maxOverstated) {
  EXPECT_GE(all.covered, 0.95 * all.total);
  EXPECT_LE(all.overstated, maxOverstated);
}

}  // namespace

TEST(CircleDomainEstimate, CoversTheErrorAgainstTheSmoothDomainWithoutOverstatingIt) {
  // The estimate (Richardson between the mesh and its interpolatory subdivision) claims the error of each invariant
  // relative to the smooth surface the mesh samples: here the exact invariants of the circle domain the surfaces
  // are conformal to. The set the estimate was designed on (test::exactTestKinds: 2 domains with 3 and 4 loops × 8
  // kinds × 3 sizes 150/300/600 vertices, 216 invariants); measured (this test prints the table;
  // docs/estimate-validation.md):
  //   Möbius class (identity, disk automorphism, 1/(z − p), inverted lift): 27/27 each, all below the floor
  //   z + 0.35 z² planar, lifted, on a cylinder, that inverted: 27/27 each, ratio median 1.7–1.8, max 2.1–5.6
  //   all: 216/216 covered, none overstated (max 5.6); the median order under subdivision 2.06 (quartiles 1.76/2.24).
  std::vector<ExactDomainKind> kinds = test::exactTestKinds();
  if (sanitized())  // ASan: the univalent image, lifted and on a cylinder only
    std::erase_if(kinds, [](const ExactDomainKind& k) {
      return k.family != "z + 0.35z^2" || k.surface.find("inverted") != std::string::npos;
    });
  const CoverageRun run = measureCoverage(test::exactTestDomains(), kinds, {150, 300, 600},
                                          {"z + 0.35z^2 | planar", "z + 0.35z^2 | cylinder 0.9"});
  RecordProperty("coverage", std::to_string(run.all.covered) + "/" + std::to_string(run.all.total));
  expectTheClaim(run.all, 0);
  // The order p = 2 the estimate assumes (kCircleDomainErrorOrder). Measured: median 2.06, quartiles 1.76 and 2.24
  // over 36 invariants, so the median is known to about ±0.1 (1.25 σ/√n with σ ≈ IQR/1.35): window 2 ± 0.3.
  const double p = median(run.orders);
  std::printf("  order under subdivision: q25 %.2f, median %.2f, q75 %.2f over %zu\n", quantile(run.orders, 0.25), p,
              quantile(run.orders, 0.75), run.orders.size());
  RecordProperty("median_order", std::to_string(p));
  EXPECT_GT(p, kCircleDomainErrorOrder - 0.3);
  EXPECT_LT(p, kCircleDomainErrorOrder + 0.3);
}

TEST(CircleDomainEstimate, CoversTheErrorOnHeldOutDomains) {
  // A sample of the held-out set (bench/RESULTS.md: 3 domains × 14 kinds × 3 sizes, 737/756 covered): its 5-loop
  // domain with a tiny hole (radius 0.06: 8 vertices at every size) under all 14 held-out kinds (other univalent
  // polynomials, the exp map, a Koebe-type map, Möbius compositions, 1/(f − f(p)), lifts of other scales, cylinders
  // and a cone, inversions with near and far centres), 200/400/800 vertices: measured 370/378 covered, none
  // overstated (max 6.0; session 5's O(h⁴) boundary scheme: 1 overstated, z + 0.3z³ on a cylinder of radius 0.6).
  std::vector<ExactDomainKind> kinds = test::heldOutExactKinds();
  std::vector<int> sizes = {200, 400, 800};
  if (sanitized()) sizes = {200, 400};
  const CoverageRun run = measureCoverage({test::heldOutExactDomains()[2]}, kinds, sizes);
  RecordProperty("coverage", std::to_string(run.all.covered) + "/" + std::to_string(run.all.total));
  expectTheClaim(run.all, 0);
}

TEST(CircleDomainEstimate, AStoppedSecondSolveNamesTheSubdivision) {
  const CircleDomainSpec d = test::exactTestDomains()[1];
  const GeneratedSurface s = circlePolygonDomainMesh(d.centers, d.radii, test::circleDomainEdgeFor(300));
  const EstimateMesh fine = estimateFineMesh(triangleMeshFromArrays(s.V, s.F));
  const std::string stop = "circle-domain flow stalled after 3 Newton steps; stopped in the exact Newton stage";
  try {
    solveOnSubdivision([&]() -> int { throw NumericalError(stop); }, fine);
    FAIL() << "expected NumericalError";
  } catch (const NumericalError& e) {
    const std::string what = e.what();
    EXPECT_EQ(cli::exitCode(e.kind()), 5);
    EXPECT_NE(what.find(std::to_string(fine.mesh.V.rows()) + "-vertex subdivision"), std::string::npos) << what;
    EXPECT_NE(what.find(stop), std::string::npos) << what;  // the stage and how far it got
  }
}

TEST(CircleDomainEstimate, SkippedOnRequest) {
  const CircleDomainSpec d = test::exactTestDomains()[1];
  const GeneratedSurface s = circlePolygonDomainMesh(d.centers, d.radii, test::circleDomainEdgeFor(300));
  const TriangleMesh mesh = triangleMeshFromArrays(test::exactTestKinds()[4].make(s.V, d), s.F);  // z + 0.35 z²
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
