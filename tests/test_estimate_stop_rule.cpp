// The error estimate's early stop of its fine solves (invariants/estimate_stop_rule.h): the rule's bound holds on a
// Newton iteration with a known limit, and on a real scan the uncertainties it gives agree with those of fully
// converged fine solves to the rule's fraction (it must also actually stop early there, or it saves nothing).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <vector>

#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/invariants/error_estimate.h"
#include "conformod/invariants/estimate_stop_rule.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/solve/solver_tuning.h"
#include "conformod/mesh/generators.h"
#include "support/surfaces.h"
#include "support/test_support.h"

namespace conformod {
namespace {

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }

// Newton on two coupled equations with known root (√2, ∛3): x² = 2, y³ = 3 (+ a coupling that vanishes at the
// root). Whenever the rule stops, the true iteration error of every quantity is within the fraction of its difference
// to the reference; and it stops at most one iterate after the true errors first allow it.
TEST(EstimateStopRule, BoundHoldsOnANewtonIterationAndStopsPromptly) {
  const double xs = std::sqrt(2.0), ys = std::cbrt(3.0);
  for (double difference : {1e-2, 1e-4, 1e-6}) {
    SCOPED_TRACE(difference);
    EstimateStopRule rule({xs + difference, ys - 0.5 * difference});
    double x = 2.5, y = 0.7;
    int firstAllowed = -1, stoppedAt = -1;
    for (int k = 0; k < 12 && stoppedAt < 0; ++k) {
      const double fx = x * x - 2 + 0.3 * (y * y * y - 3), fy = y * y * y - 3;
      const double residual = std::max(std::abs(fx), std::abs(fy));
      const bool allowed = std::abs(x - xs) <= kEstimateStopFraction * std::abs(x - xs - difference) &&
                           std::abs(y - ys) <= kEstimateStopFraction * std::abs(y - ys + 0.5 * difference);
      if (allowed && firstAllowed < 0) firstAllowed = k;
      if (rule.worthChecking(residual) && rule.converged({x, y}, residual)) {
        stoppedAt = k;
        EXPECT_TRUE(allowed) << "stopped at iterate " << k << " with errors " << x - xs << ", " << y - ys;
      }
      // Newton step on (fx, fy): Jacobian [[2x, 0.9 y²], [0, 3 y²]].
      const double dy = -fy / (3 * y * y);
      const double dx = -(fx + 0.9 * y * y * dy) / (2 * x);
      x += dx;
      y += dy;
    }
    ASSERT_GE(stoppedAt, 0);
    EXPECT_LE(stoppedAt, firstAllowed + 1);
  }
}

// No stop without contraction (ρ > kMaxContraction), nor on a reference equal to the iterate (exact domains: the
// difference is at rounding level, so the fine solve runs to its tolerance).
TEST(EstimateStopRule, NeedsContractionAndADifference) {
  EstimateStopRule slow({1.0});
  EXPECT_FALSE(slow.converged({1.5}, 1e-3));
  EXPECT_FALSE(slow.converged({1.5 + 1e-12}, 0.5e-3));  // ρ = 0.5: linear convergence, the bound is not trusted
  EstimateStopRule exact({1.0});
  EXPECT_FALSE(exact.converged({1.0 + 1e-9}, 1e-4));
  EXPECT_FALSE(exact.converged({1.0}, 1e-9));  // tiny change, but |x − reference| = 0
}

// What the rule guarantees (estimate_stop_rule.h): each quantity x it watches stops within `fraction` of its
// difference to the reference, |x_k − x*| <= f·|x_k − x_h|, so an uncertainty proportional to |x_h − x_{h/2}| moves
// by at most f = kEstimateStopFraction = 1e-3 of itself. The hyperbolic lengths are watched directly: their
// uncertainties must agree with those of fully converged fine solves within 1e-3 relative (the tolerance is the
// rule's promise, not derived from the constant, so loosening the rule fails here). The invariants are functions of
// the watched circles; their differences can cancel where the circles' do not, so the circles' 1e-3 becomes a
// bound of 1e-3 · (the invariant's condition), which holds on these domains too. Measured worst relative changes
// (invariant, length): 1.4e-4, 2.9e-6 on the alex face; 4.6e-4, 1.6e-4 on the generated circle domain. With the
// rule loosened to 0.3 the circle domain's exceed 1e-3 (docs/mutants.md).
void expectUncertaintiesOfFullyConvergedFineSolves(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                                   const CircleDomainResult& r, double invariantTolerance,
                                                   double lengthTolerance) {
  ASSERT_TRUE(r.estimate.computed);
  // Fully converged fine solves, with the roles and the warm start of the estimate.
  const EstimateMesh fine = estimateFineMesh(mesh);
  CircleDomainOptions o = optionsWithRolesOf(r, conn, CircleDomainOptions{});
  o.initialU = prolongToSubdivision(r.u, mesh, fine.mesh);
  const CircleDomainResult f = computeCircleDomain(fine.mesh, fine.conn, o);
  const std::vector<double> fineInvariants = invariantsInOrderOf(f, r);
  double worstInvariant = 0, worstLength = 0;
  for (std::size_t k = 0; k < r.invariants.size(); ++k) {
    const double full =
        richardson(r.invariants[k], fineInvariants[k], kCircleDomainErrorOrder, kCircleDomainErrorSafety).coarseError;
    worstInvariant = std::max(worstInvariant, std::abs(r.uncertainty[k] - full) / full);
    EXPECT_LE(std::abs(r.uncertainty[k] - full), invariantTolerance * full)
        << "invariant " << k << ": " << r.uncertainty[k] << " vs " << full;
  }
  // Hyperbolic lengths: the same solve as the estimate's (cold start) without the stop.
  const HyperbolicMetricResult h = hyperbolicMetric(fine.conn, edgeLengths(fine.conn, fine.mesh.V));
  // The reported uncertainties of a domain with a loop below the validated size are the estimate widened
  // (circle_domain.h).
  const bool hasCoarseLoop = std::any_of(r.circles.begin(), r.circles.end(),
                                         [](const CircleDomainCircle& c) { return c.hyperbolicLengthBelowValidatedSize; });
  for (std::size_t k = 0; k < r.circles.size(); ++k) {
    const CircleDomainCircle& c = r.circles[k];
    const double length = h.loopLengths[fine.conn.boundaryLoopOf(conn.boundaryLoops()[c.loop].front())];
    const double full = richardson(c.hyperbolicLength, length, kHyperbolicLengthErrorOrder).coarseError *
                        (hasCoarseLoop ? kCoarseLoopWidening : 1.0);
    worstLength = std::max(worstLength, std::abs(c.hyperbolicLengthUncertainty - full) / full);
    EXPECT_LE(std::abs(c.hyperbolicLengthUncertainty - full), lengthTolerance * full)
        << "length " << k << ": " << c.hyperbolicLengthUncertainty << " vs " << full;
  }
  std::printf("%d vertices: stopped early %d/%d, worst relative change of an uncertainty: invariant %.2e, length %.2e\n",
              static_cast<int>(mesh.V.rows()), r.estimate.fineFlow.stoppedEarly, r.fineHyperbolicFlow.stoppedEarly,
              worstInvariant, worstLength);
}

// The alex face (14K vertices, 4 loops): both fine solves stop early. Sanitized builds use the 5K face mask (3x
// slower there), whose fine solves need no early stop: then the agreement is exact.
TEST(EstimateStopRule, RealScanUncertaintiesMatchFullyConvergedFineSolves) {
  REQUIRE_MESH_DIR();
  setSolverTuning(true);  // as the CLI: a third of the CPU time of the stock solver (results identical)
  const bool small = sanitized();
  const char* file = small ? "multi4_face_mask_eyes_mouth_choi.obj" : "multi4_face_alex_eyes_mouth_choi.obj";
  std::optional<SurfaceMesh> conn;
  const TriangleMesh mesh = normalizedMesh(loadTriangleMesh(test::meshPath(file), &conn));
  const CircleDomainResult r = computeCircleDomain(mesh, *conn);
  if (!small) {
    EXPECT_TRUE(r.estimate.fineFlow.stoppedEarly);
    EXPECT_TRUE(r.fineHyperbolicFlow.stoppedEarly);
  }
  expectUncertaintiesOfFullyConvergedFineSolves(mesh, *conn, r, 1e-3, 1e-3);
}

// A generated three-circle domain (the JSON snapshot's), whose fine solves also stop early.
TEST(EstimateStopRule, CircleDomainUncertaintiesMatchFullyConvergedFineSolves) {
  setSolverTuning(true);
  const auto s = test::makeSurface(circlePolygonDomainMesh({{0.3, 0.2}, {-0.4, -0.1}}, {0.2, 0.25}, 0.25));
  const CircleDomainResult r = computeCircleDomain(s.mesh, *s.conn);
  EXPECT_TRUE(r.estimate.fineFlow.stoppedEarly);
  EXPECT_TRUE(r.fineHyperbolicFlow.stoppedEarly);
  expectUncertaintiesOfFullyConvergedFineSolves(s.mesh, *s.conn, r, 1e-3, 1e-3);
}

}  // namespace
}  // namespace conformod
