// Sampling uncertainty (invariants/sampling_uncertainty.h): coverage of the exact smooth values on held-out sampled
// surfaces, ~0 on polygons (smooth = PL) with their sides kept straight by the subdivision, the convergence order,
// invariance under similarity, and for circle domains the other reading of linearly interpolated boundary samples.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "conformod/invariants/module.h"
#include "conformod/invariants/sampling_uncertainty.h"
#include "conformod/mesh/interpolatory_subdivision.h"
#include "conformod/shape/shape_distance.h"
#include "conformod/shape/shape_json.h"
#include "support/exact_circle_domains.h"
#include "support/sampled_circle_domains.h"
#include "support/sampled_surfaces.h"

namespace conformod {
namespace {

using test::SampledSurface;

struct SampledRun {
  ModuleReport report;
  SamplingUncertainty sampling;
};

SampledRun run(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const std::vector<int>& corners) {
  const TriangleMesh mesh = triangleMeshFromArrays(V, F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  ModuleRequest request;
  if (corners.size() == 4) request.corners = std::array<long long, 4>{corners[0], corners[1], corners[2], corners[3]};
  SampledRun r{computeModule(mesh, conn, request), {}};
  r.sampling = estimateSamplingUncertainty(mesh, conn, r.report);
  return r;
}

/// Distance from the exact value to the rigorous bracket (tori: the box side) of invariant i.
double distanceToBracket(const SampledRun& r, std::size_t i, double exact) {
  Interval b{r.report.invariants[i], r.report.invariants[i]};
  if (r.report.bounds && r.report.kind() != ModuleKind::Torus) b = *r.report.bounds;
  if (const TorusResult* t = r.report.torus()) b = i == 0 ? t->re : t->im;
  return std::max({0.0, b.lo - exact, exact - b.hi});
}

// The held-out set but its tori (below) from the validated size on (bench/sampling_uncertainty.py runs all of it):
// the smooth interval [lo − s, hi + s] contains the exact value for >= 95 % of the invariants, and s never exceeds
// 10× the largest distance from the bracket to it (measured: all covered from 100 vertices on, 34/36 with the
// coarsest meshes, none overstated).
TEST(SamplingUncertainty, CoversTheSmoothValueOnHeldOutSurfaces) {
  int total = 0, covered = 0;
  for (const SampledSurface& s : test::sampledSurfaces("heldout")) {
    if (s.family == "torus" || s.V.rows() < kSamplingValidatedVertices) continue;
    const SampledRun r = run(s.V, s.F, s.corners);
    EXPECT_FALSE(r.sampling.belowValidatedSize);
    ASSERT_TRUE(r.sampling.computed) << s.surface;
    for (std::size_t i = 0; i < s.exact.size(); ++i) {
      const double d = distanceToBracket(r, i, s.exact[i]);
      ++total;
      covered += d <= r.sampling.uncertainty[i];
      const Interval b = *r.report.bounds;
      const double far = std::max(std::fabs(b.lo - s.exact[i]), std::fabs(b.hi - s.exact[i]));
      EXPECT_LE(r.sampling.uncertainty[i], 10 * std::max(far, 1e-9)) << s.surface << " size " << s.size;
    }
  }
  ASSERT_GE(total, 20);
  EXPECT_GE(covered, 0.95 * total) << covered << " of " << total;
}

// A twisted torus of revolution: both Re τ (exactly 0 for the smooth torus, not for the twisted triangulation) and
// Im τ are covered, and the estimate converges with order ~2 (the error of the mesh's τ is O(h²)).
TEST(SamplingUncertainty, TorusIsCoveredAndConvergesWithOrderTwo) {
  std::vector<double> im;
  for (int nTube : {8, 16}) {
    const SampledSurface s = test::torusCase("twisted", 1.6, 1, nTube, 2, false);
    const SampledRun r = run(s.V, s.F, {});
    for (std::size_t i = 0; i < 2; ++i)
      EXPECT_LE(distanceToBracket(r, i, s.exact[i]), r.sampling.uncertainty[i]) << "nTube " << nTube << " entry " << i;
    im.push_back(r.sampling.uncertainty[1]);
  }
  const double order = std::log2(im[0] / im[1]);
  EXPECT_GT(order, 1.5);
  EXPECT_LT(order, 2.6);
}

// Cylinder: the uncertainty shrinks with order 2 in the mesh size (measured 2.1) and covers the true error.
TEST(SamplingUncertainty, CylinderConvergesWithOrderTwo) {
  std::vector<double> u;
  for (int n : {16, 32}) {
    const SampledSurface s = test::revolutionCase("revolution annulus", "cylinder", n, cylinderMesh(1, 1.5, n), false);
    const SampledRun r = run(s.V, s.F, {});
    EXPECT_LE(distanceToBracket(r, 0, s.exact[0]), r.sampling.uncertainty[0]) << n;
    u.push_back(r.sampling.uncertainty[0]);
  }
  EXPECT_NEAR(std::log2(u[0] / u[1]), 2.0, 0.4);
}

// Schwarz–Christoffel quadrilaterals are polygons: the smooth surface is the PL one, the subdivision keeps the
// sides straight and the corners sharp (every new boundary vertex on the polygon), and the sampling uncertainty is
// only the elements' error, far inside the rigorous bracket (measured: 0.03 of its half-width).
TEST(SamplingUncertainty, PolygonsKeepTheirSidesAndHaveNoSamplingError) {
  for (const SampledSurface& s : test::polygonalQuadrilaterals()) {
    if (s.size > 2) continue;
    const TriangleMesh mesh = triangleMeshFromArrays(s.V, s.F);
    const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
    ModuleRequest request;
    request.corners = std::array<long long, 4>{s.corners[0], s.corners[1], s.corners[2], s.corners[3]};
    const ModuleReport report = computeModule(mesh, conn, request);
    const TriangleMesh fine = smoothRefinement(mesh, conn, report);
    // The polygon of the normalised mesh: its corners are the normalised positions of the marked vertices.
    const TriangleMesh normalized = normalizedMesh(mesh);
    const SurfaceMesh fineConn(fine.F, static_cast<int>(fine.V.rows()));
    double off = 0;
    for (int v = static_cast<int>(mesh.V.rows()); v < fine.V.rows(); ++v) {
      if (!fineConn.isBoundaryVertex(v)) continue;
      const Eigen::RowVector3d p = fine.V.row(v);
      double nearest = INFINITY;
      for (int k = 0; k < 4; ++k) {
        const Eigen::RowVector3d a = normalized.V.row(s.corners[k]), b = normalized.V.row(s.corners[(k + 1) % 4]);
        const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        nearest = std::min(nearest, (p - (a + t * (b - a))).norm());
      }
      off = std::max(off, nearest);
    }
    EXPECT_LT(off, 1e-12) << s.surface;
    const SamplingUncertainty u = estimateSamplingUncertainty(mesh, conn, report);
    const double halfWidth = 0.5 * report.bounds->width();
    EXPECT_LT(u.uncertainty[0], 0.2 * halfWidth) << s.surface;
    EXPECT_LE(std::fabs(report.module - s.exact[0]), halfWidth + u.uncertainty[0]) << s.surface;
  }
}

// Without the corners, the boundary scheme rounds a polygon's corners: the kinks are found by boundaryKinks.
TEST(SamplingUncertainty, BoundaryKinksAreThePolygonsCorners) {
  const GeneratedSurface g = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.8);
  const SurfaceMesh conn(g.F, static_cast<int>(g.V.rows()));
  std::vector<int> kinks = boundaryKinks(g.V, conn), marked = g.marked;
  std::sort(kinks.begin(), kinks.end());
  std::sort(marked.begin(), marked.end());
  EXPECT_EQ(kinks, marked);
  // A sampled circle has none, even coarse.
  const SampledSurface disk = test::diskQuadrilateralCase("disk", {0.0, 1.0, 2.5, 4.0}, 6);
  EXPECT_TRUE(boundaryKinks(disk.V, SurfaceMesh(disk.F, static_cast<int>(disk.V.rows()))).empty());
}

// Conformal invariants do not see scale and rigid motion; neither does their sampling uncertainty.
TEST(SamplingUncertainty, InvariantUnderSimilarity) {
  const SampledSurface s = test::eccentricAnnulusCase("eccentric", 0.3, 0.3, 10);
  const SampledRun a = run(s.V, s.F, {});
  const SampledRun b = run(test::rigidMotion(s.V, 1e-3), s.F, {});
  EXPECT_NEAR(b.sampling.uncertainty[0] / a.sampling.uncertainty[0], 1.0, 1e-6);
}

// Circle domains whose boundary vertices are all samples (on the circles): the error estimate is already relative
// to the smooth surface, so the sampling uncertainty adds nothing (0, source "error_estimate"); without the estimate
// it is unknown (NaN).
TEST(SamplingUncertainty, CircleDomainsUseTheirErrorEstimate) {
  const GeneratedSurface g = circleDomainMesh({{0.4, 0.0}, {-0.4, 0.1}}, {0.2, 0.15}, 0.15);
  const TriangleMesh mesh = triangleMeshFromArrays(g.V, g.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  ModuleRequest request;
  const ModuleReport withEstimate = computeModule(mesh, conn, request);
  const SamplingUncertainty u = estimateSamplingUncertainty(mesh, conn, withEstimate);
  EXPECT_EQ(u.source, "error_estimate");
  ASSERT_EQ(u.uncertainty.size(), withEstimate.invariants.size());
  for (double x : u.uncertainty) EXPECT_EQ(x, 0.0);
  request.errorEstimate = false;
  const SamplingUncertainty none = estimateSamplingUncertainty(mesh, conn, computeModule(mesh, conn, request));
  EXPECT_FALSE(none.computed);
  for (double x : none.uncertainty) EXPECT_TRUE(std::isnan(x));
}

// ---- circle domains with linearly interpolated boundary samples ------------------------------------------------

/// The inscribed polygons' domain as the mesher gives it (Steiner points on the chords of the boundary polygons),
/// optionally midpoint-subdivided (every new boundary vertex on a chord too).
GeneratedSurface chordMesh(const test::CircleDomainSpec& d, double maxEdge, bool subdivided) {
  GeneratedSurface g = circlePolygonDomainMesh(d.centers, d.radii, maxEdge);
  if (subdivided) subdivideMidpoint(g.V, g.F);
  return g;
}

/// Distance of a planar point from the nearest circle of `d` (the unit circle or a hole's).
double offCircles(const Eigen::Vector2d& z, const test::CircleDomainSpec& d) {
  double off = std::fabs(z.norm() - 1);
  for (std::size_t k = 0; k < d.centers.size(); ++k) off = std::min(off, std::fabs((z - d.centers[k]).norm() - d.radii[k]));
  return off;
}

const test::CircleDomainSpec kThreeLoops{{{0.4, 0.0}, {-0.4, 0.1}}, {0.2, 0.15}};
const test::CircleDomainSpec kFourLoops{{{0.4, 0.35}, {-0.35, 0.4}, {-0.15, -0.5}}, {0.22, 0.18, 0.12}};

// The re-read samples land on the circles the other samples lie on (the circle rule is exact on circles); a mesh of
// the smooth domain (every boundary vertex on its circle) has none; a polygon's sides (corners of pi/2) stay sides.
TEST(SamplingUncertainty, InterpolatedBoundarySamplesGoOntoTheCurveThroughTheOthers) {
  for (bool subdivided : {false, true}) {
    const GeneratedSurface g = chordMesh(kFourLoops, 0.1, subdivided);
    const TriangleMesh mesh = triangleMeshFromArrays(g.V, g.F);
    const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
    int moved = 0, offBefore = 0;
    const TriangleMesh curved = withInterpolatedBoundarySamplesOnCurves(mesh, conn, &moved);
    for (const auto& loop : conn.boundaryLoops())
      for (int v : loop) {
        offBefore += offCircles(mesh.V.row(v).head<2>().transpose(), kFourLoops) > 1e-9;
        EXPECT_LT(offCircles(curved.V.row(v).head<2>().transpose(), kFourLoops), 1e-12) << "vertex " << v;
      }
    EXPECT_EQ(moved, offBefore);
    EXPECT_GT(moved, 20);
  }
  const GeneratedSurface onCircles = circleDomainMesh(kFourLoops.centers, kFourLoops.radii, 0.1);
  GeneratedSurface rectangle = rectangleMesh(2, 1, 2, 1);
  subdivideMidpoint(rectangle.V, rectangle.F);  // sides with 1 and 3 collinear vertices between corners
  for (const GeneratedSurface* g : std::initializer_list<const GeneratedSurface*>{&onCircles, &rectangle}) {
    const TriangleMesh mesh = triangleMeshFromArrays(g->V, g->F);
    const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
    int moved = -1;
    const TriangleMesh same = withInterpolatedBoundarySamplesOnCurves(mesh, conn, &moved);
    EXPECT_EQ(moved, 0);
    EXPECT_EQ(same.V, mesh.V);
  }
}

// Coverage of the smooth circle domain's exact invariants by the error estimate plus the sampling uncertainty on
// meshes with chord samples (3 and 4 loops, three sizes, as meshed and midpoint-subdivided), and no overstatement:
// the sampling uncertainty is at most 10x the distance to the exact value. Measured: 36 of 36 covered; the error
// estimate alone covers 3 (it reads the chords as a wiggly curve through every vertex; docs/sampling-uncertainty.md).
TEST(SamplingUncertainty, CircleDomainChordSamplesAreCoveredBothWays) {
  int total = 0, covered = 0, coveredByEstimateAlone = 0;
  for (const test::CircleDomainSpec* d : {&kThreeLoops, &kFourLoops})
    for (double h : {0.12, 0.09})
      for (bool subdivided : {false, true}) {
        const GeneratedSurface g = chordMesh(*d, h, subdivided);
        const TriangleMesh mesh = triangleMeshFromArrays(g.V, g.F);
        const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
        GeneratedSurface onCircles = g;  // names each loop by its circle (the test above: every vertex on it)
        onCircles.V = withInterpolatedBoundarySamplesOnCurves(mesh, conn).V;
        const ModuleReport report = computeModule(mesh, conn);
        const SamplingUncertainty s = estimateSamplingUncertainty(mesh, conn, report);
        EXPECT_EQ(s.source, "interpolated_boundary_samples");
        const std::vector<double> exact =
            test::exactCircleDomainInvariants(*report.circleDomain(), mesh, conn, onCircles, *d);
        for (std::size_t i = 0; i < exact.size(); ++i) {
          const double error = std::fabs(report.invariants[i] - exact[i]), u = report.circleDomain()->uncertainty[i];
          ++total;
          covered += error <= u + s.uncertainty[i];
          coveredByEstimateAlone += error <= u;
          EXPECT_LE(s.uncertainty[i], 10 * std::max(error, 1e-9)) << "h " << h << " invariant " << i;
        }
      }
  std::printf("covered %d of %d (error estimate alone: %d)\n", covered, total, coveredByEstimateAlone);
  EXPECT_GE(covered, 0.95 * total) << covered << " of " << total;
  EXPECT_LT(coveredByEstimateAlone, 0.8 * total) << "the chord samples no longer bias the mesh: re-measure";
}

// The generator's circle domains (every boundary vertex on its circle) and what the retrieval benchmark makes of them
// (tests/support/sampled_circle_domains.h), a 3-loop and a face-like 4-loop domain at h = 0.1: the mesh and its Möbius
// images (3D inversion, stereographic lift, disk automorphism, a hole made the outer loop) are discretely conformally
// equivalent to a mesh with cocircular boundary loops, which is its own discrete circle domain, so they give the exact
// invariants (normalised from the circles themselves, mobius.h) to the flow's tolerance; midpoint subdivisions (of the
// mesh, of its univalent image) and the univalent image are covered by the smooth interval (the hull of both
// readings with the error estimate u), and s is never more than 10x the distance to the exact value.
TEST(SamplingUncertainty, GeneratedCircleDomainsAreCoveredAndTheirMoebiusImagesExact) {
  const std::vector<test::CircleDomainSpec> domains = test::retrievalCircleDomains();
  int total = 0, covered = 0;
  for (const test::CircleDomainSpec& d : {domains[0], domains[6]})
    for (const test::SampledCircleDomain& c : test::sampledCircleDomainMembers(d, 0.1, false)) {
      const TriangleMesh mesh = triangleMeshFromArrays(c.V, c.planar.F);
      const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
      const ModuleReport report = computeModule(mesh, conn);
      const SamplingUncertainty s = estimateSamplingUncertainty(mesh, conn, report);
      const CircleDomainResult& r = *report.circleDomain();
      const std::vector<double> exact = test::exactCircleDomainInvariants(r, mesh, conn, c.planar, c.domain);
      ShapeDescriptor smooth = describe(report);  // what describeWithSampling stores, without a third solve
      smooth.samplingUncertainty = s.uncertainty;
      smooth.samplingSide = s.side;
      const bool moebiusImage = c.family.find("subdivided") == std::string::npos && c.family.find("z + ") == std::string::npos;
      EXPECT_EQ(s.interpolatedBoundaryVertices > 0, c.family.find("subdivided") != std::string::npos) << c.family;
      for (std::size_t i = 0; i < exact.size(); ++i) {
        const double error = std::fabs(report.invariants[i] - exact[i]);
        ++total;
        const Interval interval = invariantInterval(smooth, i, 0, true);
        covered += interval.lo <= exact[i] && exact[i] <= interval.hi;
        if (moebiusImage) EXPECT_LT(error, 1e-8) << c.family << " " << c.surface << " invariant " << i;
        EXPECT_LE(s.uncertainty[i], 10 * std::max(error, 1e-9)) << c.family << " " << c.surface << " invariant " << i;
      }
    }
  std::printf("covered %d of %d\n", covered, total);
  EXPECT_GE(covered, 0.95 * total) << covered << " of " << total;
}

ShapeDescriptor smoothDescriptor(const GeneratedSurface& g) {
  const TriangleMesh mesh = triangleMeshFromArrays(g.V, g.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  return describeWithSampling(computeModule(mesh, conn), mesh, conn);
}

// Two meshings of one cylinder are different PL surfaces (rigorously "no" of the meshes) and one smooth surface
// ("yes" of the smooth surfaces); a cylinder of another height is "no" either way. Each verdict says which it is.
TEST(SamplingUncertainty, VerdictsOfTheSmoothSurfacesAndOfTheMeshes) {
  const ShapeDescriptor a = smoothDescriptor(cylinderMesh(1, 1.5, 20)), b = smoothDescriptor(cylinderMesh(1, 1.5, 31));
  const ShapeDescriptor other = smoothDescriptor(cylinderMesh(1, 1.2, 31));
  ComparisonOptions smooth, mesh;
  smooth.of = VerdictOf::Smooth;
  mesh.of = VerdictOf::Mesh;
  const ShapeComparison s = compareShapes(a, b, smooth), m = compareShapes(a, b, mesh);
  EXPECT_EQ(s.equivalent, Equivalence::Yes) << s.reason;
  EXPECT_FALSE(s.rigorous);
  EXPECT_EQ(s.of, VerdictOf::Smooth);
  EXPECT_EQ(m.equivalent, Equivalence::No) << m.reason;
  EXPECT_TRUE(m.rigorous);
  EXPECT_EQ(compareShapes(a, other, smooth).equivalent, Equivalence::No);
  EXPECT_NE(comparisonToJson(s).find("\"of\":\"smooth\""), std::string::npos);
}

// Two meshings of one smooth planar circle domain, as meshed (chord samples) and midpoint-subdivided, are "yes" of
// the smooth surfaces, 3 and 4 loops (meshes whose readings agree within the 0.05 tolerance: loops of 20+ samples);
// the same domain with one hole 15 % larger is "no".
TEST(SamplingUncertainty, CircleDomainMeshingsAreTheSameSmoothDomain) {
  for (const test::CircleDomainSpec* d : {&kThreeLoops, &kFourLoops}) {
    test::CircleDomainSpec larger = *d;
    larger.radii[0] *= 1.15;
    const ShapeDescriptor a = smoothDescriptor(chordMesh(*d, 0.06, false)), b = smoothDescriptor(chordMesh(*d, 0.045, false)),
                          sub = smoothDescriptor(chordMesh(*d, 0.08, true)),
                          other = smoothDescriptor(chordMesh(larger, 0.045, false));
    ComparisonOptions smooth;
    smooth.of = VerdictOf::Smooth;
    for (const ShapeDescriptor* x : {&b, &sub}) {
      const ShapeComparison c = compareShapes(a, *x, smooth);
      EXPECT_EQ(c.equivalent, Equivalence::Yes) << d->centers.size() + 1 << " loops: " << c.reason;
    }
    EXPECT_EQ(compareShapes(b, sub, smooth).equivalent, Equivalence::Yes) << compareShapes(b, sub, smooth).reason;
    EXPECT_EQ(compareShapes(a, other, smooth).equivalent, Equivalence::No) << compareShapes(a, other, smooth).reason;
  }
}

// A midpoint subdivision of a generated circle domain reads as its polygon; the smooth interval is the hull of both
// readings (one-sided, samplingSide), so against the generated mesh (exact) the widest hull is s + 2u: "yes" at the
// default tolerance 0.05. Widened on both sides (the side dropped), the hull is 2 (s + u) = 0.066: "undecided". The
// sides round-trip through the descriptor JSON and the index labelling.
TEST(SamplingUncertainty, SubdividedCircleDomainIsJudgedOnTheHullOfBothReadings) {
  const test::CircleDomainSpec d = test::retrievalCircleDomains()[2];  // holes of radius 0.1 (8 samples) and 0.3
  GeneratedSurface g = circleDomainMesh(d.centers, d.radii, 0.08);
  const ShapeDescriptor exact = smoothDescriptor(g);
  subdivideMidpoint(g.V, g.F);
  const ShapeDescriptor subdivided = smoothDescriptor(g);
  ASSERT_EQ(subdivided.samplingSide.size(), subdivided.invariants.size());
  for (std::size_t i = 0; i < subdivided.invariants.size(); ++i) {
    const Interval v = invariantInterval(subdivided, i, 0, true);
    const double u = subdivided.uncertainty[i], s = subdivided.samplingUncertainty[i], x = subdivided.invariants[i];
    EXPECT_NEAR(v.hi - v.lo, s + 2 * u, 1e-12 * std::max(1.0, std::abs(x))) << i;
    EXPECT_TRUE(v.lo <= exact.invariants[i] && exact.invariants[i] <= v.hi) << i;  // the curved reading is exact
  }
  ComparisonOptions smooth;
  smooth.of = VerdictOf::Smooth;
  const ShapeComparison c = compareShapes(exact, subdivided, smooth);
  EXPECT_EQ(c.equivalent, Equivalence::Yes) << c.reason;
  ShapeDescriptor bothSides = subdivided;
  bothSides.samplingSide.clear();
  const ShapeComparison wide = compareShapes(exact, bothSides, smooth);
  EXPECT_EQ(wide.equivalent, Equivalence::Undecided) << wide.reason;
  EXPECT_EQ(descriptorFromJson(descriptorToJson(subdivided)).samplingSide, subdivided.samplingSide);
  ShapeDescriptor fromLabelling = subdivided;
  labellingFromJson(labellingToJson(subdivided), fromLabelling);
  EXPECT_EQ(fromLabelling.samplingSide, subdivided.samplingSide);
}

// Two meshings of one torus of revolution (τ = i√3) are one smooth torus; the torus with τ = i√8 is not.
TEST(SamplingUncertainty, TorusMeshingsAreTheSameSmoothTorus) {
  const ShapeDescriptor a = smoothDescriptor(torusOfRevolutionMesh(2, 1, 24, 12)),
                        b = smoothDescriptor(torusOfRevolutionMesh(2, 1, 36, 18, 1)),
                        other = smoothDescriptor(torusOfRevolutionMesh(3, 1, 36, 12));
  ComparisonOptions smooth;
  smooth.of = VerdictOf::Smooth;
  smooth.tolerance = 0.5;
  EXPECT_EQ(compareShapes(a, b, smooth).equivalent, Equivalence::Yes) << compareShapes(a, b, smooth).reason;
  EXPECT_EQ(compareShapes(a, other, smooth).equivalent, Equivalence::No) << compareShapes(a, other, smooth).reason;
}

// A descriptor without a sampling uncertainty (an old index row) gives "undecided" about the smooth surface, and the
// descriptor JSON carries the field (absent: unknown) exactly.
TEST(SamplingUncertainty, UnknownSamplingIsUndecidedAndTheJsonRoundTrips) {
  const ShapeDescriptor a = smoothDescriptor(cylinderMesh(1, 1.5, 20));
  ShapeDescriptor bare = a;
  bare.samplingUncertainty.clear();
  ComparisonOptions smooth;
  smooth.of = VerdictOf::Smooth;
  const ShapeComparison c = compareShapes(a, bare, smooth);
  EXPECT_EQ(c.equivalent, Equivalence::Undecided);
  EXPECT_NE(c.reason.find("sampling uncertainty of B is unknown"), std::string::npos) << c.reason;
  EXPECT_EQ(descriptorFromJson(descriptorToJson(a)).samplingUncertainty, a.samplingUncertainty);
  EXPECT_TRUE(descriptorFromJson(descriptorToJson(bare)).samplingUncertainty.empty());
  ShapeDescriptor fromLabelling = a;
  labellingFromJson(labellingToJson(a), fromLabelling);
  EXPECT_EQ(fromLabelling.samplingUncertainty, a.samplingUncertainty);
}

}  // namespace
}  // namespace conformod
