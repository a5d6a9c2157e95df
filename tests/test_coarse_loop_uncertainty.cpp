// The hyperbolic-length uncertainty of domains with coarse boundary loops (10–40 vertices; circle_domain.h
// kHyperbolicLengthValidatedLoopVertices, kCoarseLoopWidening) against the lengths of the smooth domain, on a domain
// of the held-out family of bench/bench_coarse_loop_coverage.cpp that the Richardson estimate alone under-covers: a
// 10-vertex elongated ellipse sampled at jittered angles, whose curve the subdivision reconstructs only roughly, and
// the outer circle (>= 40 vertices), whose length that reconstruction error also moves. The reference is the same
// smooth curves meshed at half the spacing with the vertices on the exact curves, subdivided twice and extrapolated
// (support/coarse_loop_domains.h; its own error is printed and must stay below a tenth of every true error).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/error_estimate.h"
#include "support/coarse_loop_domains.h"

using namespace conformod;
using namespace conformod::test;

namespace {

Domain coarseEllipseDomain() {
  Domain d;
  d.outer.shape = "circle";
  StarCurve ellipse;
  ellipse.shape = "ellipse", ellipse.center = {0.25, -0.2}, ellipse.scale = 0.13, ellipse.aspect = 2.4;
  ellipse.rot = 0.7, ellipse.samples = 10, ellipse.jitter = 0.25, ellipse.jitterSeed = 11;
  StarCurve circle;
  circle.shape = "circle", circle.center = {-0.35, 0.3}, circle.scale = 0.12, circle.samples = 16;
  d.holes = {ellipse, circle};
  d.edge = 0.11;
  return d;
}

}  // namespace

// Every loop's reported length uncertainty covers its error against the smooth domain and overstates it at most 10×,
// on the planar domain and on its inversion 1/(z − p) about the ellipse's centre (the ellipse becomes the outer loop;
// the discrete lengths are Möbius invariant, the estimate's fine mesh is not). On the planar domain the Richardson
// estimate alone (the reported value without the widening) does not cover the ellipse or the outer circle, so
// removing the widening (or restricting it to the coarse loop itself) fails this test. (On the inversion it covers
// them: measured 1.28× and 1.44×.)
TEST(CoarseLoopUncertainty, CoversTheSmoothDomainsLengthsWhereRichardsonAloneDoesNot) {
  const Domain d = coarseEllipseDomain();
  const Reference ref = referenceLengths(d);
  const DomainMesh m = meshDomain(d, 1.0);
  const Complex p(d.holes[0].center.x(), d.holes[0].center.y());
  const std::vector<Eigen::MatrixX3d> kinds = {m.s.V, planarImage(m.s.V, [p](Complex z) { return 1.0 / (z - p); })};
  for (std::size_t kind = 0; kind < kinds.size(); ++kind) {
    const Eigen::MatrixX3d& V = kinds[kind];
    const TriangleMesh mesh = triangleMeshFromArrays(V, m.s.F);
    const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
    const CircleDomainResult r = computeCircleDomain(mesh, conn);
    const std::vector<int> curveOf = internalCurveLabels(mesh, m);
    const EstimateMesh fine = estimateFineMesh(mesh);
    const std::vector<double> fineLengths = lengthsByCurve(fine.mesh, curveOf, d.holes.size() + 1);
    int rawMisses = 0;
    for (const CircleDomainCircle& c : r.circles) {
      const int curve = curveOf[conn.boundaryLoops()[c.loop].front()] + 1;
      const double error = std::abs(c.hyperbolicLength - ref.value[curve]);
      const double raw = richardson(c.hyperbolicLength, fineLengths[curve], kHyperbolicLengthErrorOrder).coarseError;
      std::printf("%s %s, curve %d (%d vertices): length %.5f, error %.3e, reported %.3e (%.2fx), Richardson alone "
                  "%.3e (%.2fx), reference error %.1e\n",
                  kind == 0 ? "planar" : "inverted", c.role.c_str(), curve, c.nVertices, c.hyperbolicLength, error, c.hyperbolicLengthUncertainty,
                  c.hyperbolicLengthUncertainty / error, raw, raw / error, ref.uncertainty[curve]);
      EXPECT_LT(ref.uncertainty[curve], 0.1 * error) << "the reference is not accurate enough for curve " << curve;
      EXPECT_GE(c.hyperbolicLengthUncertainty, error) << "curve " << curve << " under-covered";
      EXPECT_LE(c.hyperbolicLengthUncertainty, 10 * error) << "curve " << curve << " overstated";
      rawMisses += raw < error;
    }
    // The planar domain is one the widening is needed for (else the test would not guard it).
    if (kind == 0) EXPECT_GE(rawMisses, 2);
  }
}
