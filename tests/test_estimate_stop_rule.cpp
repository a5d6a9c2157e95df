// The error estimate's early stop of its fine solves (invariants/estimate_stop_rule.h): the rule's bound holds on a
// Newton iteration with a known limit, and on a real scan the uncertainties it gives agree with those of fully
// converged fine solves to the rule's fraction (it must also actually stop early there, or it saves nothing).

#include <gtest/gtest.h>

#include <cmath>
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

// The alex face (14K vertices, 4 loops): both fine solves stop early, and the uncertainties (every circle's centre
// and radius, the invariants, the hyperbolic lengths) are those of fully converged fine solves within 2e-3 relative
// (the rule allows 1e-3 of |x_h − x_{h/2}|, i.e. 1e-3 of the uncertainty; measured 1.6e-4). Sanitized builds use the
// 5K face mask (3x slower there), whose fine solves need no early stop: then the agreement is exact.
TEST(EstimateStopRule, RealScanUncertaintiesMatchFullyConvergedFineSolves) {
  REQUIRE_MESH_DIR();
  setSolverTuning(true);  // as the CLI: a third of the CPU time of the stock solver (results identical)
  const bool small = sanitized();
  const char* file = small ? "multi4_face_mask_eyes_mouth_choi.obj" : "multi4_face_alex_eyes_mouth_choi.obj";
  std::optional<SurfaceMesh> conn;
  const TriangleMesh mesh = normalizedMesh(loadTriangleMesh(test::meshPath(file), &conn));
  const CircleDomainResult r = computeCircleDomain(mesh, *conn);
  ASSERT_TRUE(r.estimate.computed);
  if (!small) {
    EXPECT_TRUE(r.estimate.fineFlow.stoppedEarly);
    EXPECT_TRUE(r.fineHyperbolicFlow.stoppedEarly);
  }
  // Fully converged fine solves, with the roles and the warm start of the estimate.
  const EstimateMesh fine = estimateFineMesh(mesh);
  CircleDomainOptions o = optionsWithRolesOf(r, *conn, CircleDomainOptions{});
  o.initialU = prolongToSubdivision(r.u, mesh, fine.mesh);
  const CircleDomainResult f = computeCircleDomain(fine.mesh, fine.conn, o);
  const std::vector<double> fineInvariants = invariantsInOrderOf(f, r);
  auto expectClose = [](double early, double full, const char* what, std::size_t k) {
    EXPECT_LE(std::abs(early - full), 2e-3 * full) << what << " " << k << ": " << early << " vs " << full;
  };
  for (std::size_t k = 0; k < r.invariants.size(); ++k)
    expectClose(r.uncertainty[k],
                richardson(r.invariants[k], fineInvariants[k], kCircleDomainErrorOrder, kCircleDomainErrorSafety).coarseError,
                "invariant", k);
  // Hyperbolic lengths: the same solve as the estimate's (cold start) without the stop.
  const HyperbolicMetricResult h = hyperbolicMetric(fine.conn, edgeLengths(fine.conn, fine.mesh.V));
  for (std::size_t k = 0; k < r.circles.size(); ++k) {
    const CircleDomainCircle& c = r.circles[k];
    const double full = h.loopLengths[fine.conn.boundaryLoopOf(conn->boundaryLoops()[c.loop].front())];
    expectClose(c.hyperbolicLengthUncertainty, richardson(c.hyperbolicLength, full, kHyperbolicLengthErrorOrder).coarseError, "length", k);
  }
}

}  // namespace
}  // namespace conformod
