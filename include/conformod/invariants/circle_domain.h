#pragma once
/// \file circle_domain.h
/// Conformal invariants of a genus-0 surface with n >= 2 boundary loops: the canonical circle domain
/// (unit disk minus n−1 disks, docs/math.md "Circle domains"), computed by the discrete Yamabe flow
/// of yamabe_flow.h (direct route: one flow to a flat metric whose loops are all circles; see that header).
///
/// Pipeline: flow (Newton, intrinsic Delaunay by Ptolemy flips) → layout of the flat intrinsic triangulation
/// (same vertex set as the input, so the map needs no interpolation: each input vertex gets its laid-out
/// position) → outer loop scaled onto the unit circle → least-squares circle fit of every inner loop
/// (roundness = max radial deviation, in units of the outer radius) → Möbius normalization (mobius.h).
///
/// Loop roles for n >= 3 loops (the seed's rule, conformally invariant): the loops are sorted by their hyperbolic
/// lengths (geometry/hyperbolic_flow.h: lengths of the boundary geodesics of the hyperbolic metric in the
/// conformal class), in decreasing order; the longest is the outer circle, the next is made concentric, the next
/// goes on the +imaginary axis ("axis"), the rest ("free") follow in that order. `outerVertex`,
/// `concentricVertex`, `axisVertex` override a role; the other loops keep the rule's order.
///
/// Ties: two loops whose lengths agree within the relative kLabellingTieTolerance are tied (the same rule with and
/// without the error estimate, so the labelling never depends on it). Every labelling that permutes tied loops
/// is then a candidate; the one with the lexicographically smallest invariant vector is taken (depends only on
/// the conformal class; entries that agree to 1e-8 relative count as equal, so rounding does not decide a
/// mirror-symmetric scan's choice). If the smallest and another candidate agree within the tie tolerance in every
/// entry, the tie cannot be broken by the invariants (e.g. a symmetric surface): the choice is still the smallest
/// vector, the invariants are the same either way, and `warnings` says which loops were tied.
/// n = 2: the outer loop is the longest loop in 3D (the annulus module does not depend on it).

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/geometry/yamabe_flow.h"
#include "conformod/invariants/mobius.h"
#include "conformod/invariants/planar_map.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

struct CircleDomainCircle {
  int loop = -1;             ///< index into SurfaceMesh::boundaryLoops()
  int minVertex = -1;        ///< smallest input vertex id on the loop (its stable name)
  int nVertices = 0;         ///< vertices on the loop
  double length = 0;         ///< 3D length of the loop
  std::string role;          ///< "outer", "concentric", "axis" or "free"
  Eigen::Vector2d center{0, 0};
  double radius = 0;
  double roundness = 0;      ///< max_i | |z_i − center| − radius | over the loop's vertices (outer radius = 1)
  double concentricRadius = 0;  ///< concentric radius in the final domain (0 for the outer loop)
  /// n >= 3: length of the loop's boundary geodesic in the hyperbolic metric of the mesh (a conformal invariant of
  /// the piecewise-flat surface, exact under Möbius maps / inversions); NaN for n = 2.
  double hyperbolicLength = std::numeric_limits<double>::quiet_NaN();
  /// Richardson estimate of |hyperbolicLength − smooth-surface value| (NaN without the error estimate or n = 2),
  /// floored and, in a domain with a loop below kHyperbolicLengthValidatedLoopVertices vertices, widened by
  /// kCoarseLoopWidening.
  double hyperbolicLengthUncertainty = std::numeric_limits<double>::quiet_NaN();
  bool hyperbolicLengthBelowValidatedSize = false;  ///< the loop has < kHyperbolicLengthValidatedLoopVertices vertices
  /// Estimated discretisation error of center (x, y) and radius (circle_domain_estimate.h); NaN without an
  /// estimate. 0 where the normalisation fixes the value exactly (outer circle; concentric centre; axis centre x).
  Eigen::Vector2d centerUncertainty{NAN, NAN};
  double radiusUncertainty = NAN;
};

struct CircleDomainOptions {
  double curvatureTolerance = 1e-10;  ///< Newton stops when max |K − K*| over all vertices is below this
  int maxNewtonSteps = 200;
  bool keepDelaunay = true;           ///< intrinsic Delaunay (Ptolemy flips) during the flow
  int outerVertex = -1;               ///< internal id of a vertex on the outer loop; -1: the rule (see above)
  int concentricVertex = -1;          ///< internal id on the loop to make concentric; -1: rule
  int axisVertex = -1;                ///< internal id on the loop whose centre goes on the +imaginary axis; -1: rule
  /// Estimate the discretisation error of every invariant, the hyperbolic lengths included, by second solves on a
  /// subdivision (interpolatory for the invariants, circle_domain_estimate.h; midpoint for the hyperbolic lengths,
  /// the same piecewise-linear surface); false: one solve, uncertainties
  /// unknown (NaN); the labelling is the same either way.
  bool errorEstimate = true;
  /// n >= 3: solve the hyperbolic metric and order the loops without a role override by their hyperbolic lengths
  /// (the rule above). false: no hyperbolic solve, those loops follow in SurfaceMesh loop order, no ties; for runs
  /// whose roles are already known (the estimate's second run, optionsWithRolesOf in circle_domain_estimate.h).
  bool hyperbolicLabelling = true;
  Eigen::VectorXd initialU;           ///< optional start of the flow (FlowOptions::initialU); empty: u = 0
  /// The estimate's second run (circle_domain_estimate.h): the circles of the run being estimated. When set (and
  /// the labelling has no ties), the flow stops as soon as every circle's centre and radius is converged to
  /// kEstimateStopFraction of its difference to these (estimate_stop_rule.h) instead of at curvatureTolerance.
  std::vector<CircleDomainCircle> earlyStopReference;
  /// Optional progress lines. While the solver tuning is on (solver_tuning.h) the flow and the estimate's fine
  /// hyperbolic solve run on second threads and log from there (docs/performance.md "Speed of the estimate").
  std::function<void(const std::string&)> log;
};

/// Diagnostics of the error estimate (circle_domain_estimate.h).
struct CircleDomainEstimate {
  bool computed = false;     ///< false with options.errorEstimate = false
  double order = 0;          ///< assumed convergence order p of the invariants in the mesh size
  double safety = 0;         ///< factor applied to the Richardson estimate
  int fineVertices = 0;      ///< vertices of the interpolatory subdivision
  FlowStats fineFlow;        ///< the second flow
  double seconds = 0;        ///< subdivision + second solve
  /// The subdivision and the fine hyperbolic solve ran on a second thread, beside the flows (solver tuning on,
  /// computeCircleDomain): their seconds overlap the others'.
  bool secondThread = false;
  /// The mesh has fewer than kCircleDomainEstimateValidatedVertices vertices (circle_domain_estimate.h), below
  /// which the estimate overstated 0.5 % of the exact domains' errors more than 10×.
  bool belowValidatedSize = false;
};

/// Order of the hyperbolic lengths' discretisation error under subdivision (their Richardson uncertainty). Measured
/// successive-difference ratios on planar 4-loop domains are 3.0–3.7 (order 1.6–1.9); 1.5 keeps the estimate on the
/// safe side.
inline constexpr double kHyperbolicLengthErrorOrder = 1.5;

/// Relative difference under which two hyperbolic lengths count as tied (labelling rule above), whatever the
/// options: 1 %, above the 4e-4 by which the tied loops of real symmetric surfaces were measured to differ. Any value
/// keeps the rule conformally invariant (the smallest vector among the tied labellings is); a larger one only
/// compares more candidates. The labelling-free matched distance (circle_domain_matching.h) needs no rule at all.
inline constexpr double kLabellingTieTolerance = 1e-2;

/// Uncertainty floors (applied to every computed uncertainty, docs/verdicts.md "Floors"): the flow's final
/// curvature residual (max |K − K*|) times this factor, as an absolute error in units of the outer radius. Measured
/// |invariant change| / residual between a stopped flow and one converged to 1e-12: 0.04–0.10 (3K–10K vertices,
/// relative for radii); the factor is 10× the largest.
inline constexpr double kFlowResidualFloorFactor = 1.0;
/// ... and never below this many ulps of the value.
inline constexpr double kUncertaintyFloorUlps = 16;
/// Loops with fewer vertices are flagged (hyperbolicLengthBelowValidatedSize): the subdivision reconstructs their
/// curve only roughly, which the Richardson uncertainty cannot see, and that error moves every loop's length, not
/// only theirs. In a domain with such a loop every hyperbolic length's uncertainty is widened by kCoarseLoopWidening.
/// Measured (bench/coarse_loop_coverage.py, docs/estimate-validation.md "Coarse loops"): the Richardson uncertainty
/// alone was 0.47–0.64× the error of 10-vertex elongated ellipses and of the outer loop of domains with them; widened,
/// every loop of the designed-on, held-out and two fresh sets is covered, at a median 3.4× its error (at most 4×).
inline constexpr int kHyperbolicLengthValidatedLoopVertices = 40;
inline constexpr double kCoarseLoopWidening = 3;

struct CircleDomainResult {
  /// One per boundary loop: outer first, then concentric, axis, then free circles (decreasing concentric radius).
  std::vector<CircleDomainCircle> circles;
  /// r1, c2, r2, c3x, c3y, r3, ... (mobius.h); for n = 2 just r1 (= the annulus module).
  std::vector<double> invariants;
  /// Same length as invariants: estimated |error| of each entry (circle_domain_estimate.h), NaN without one.
  std::vector<double> uncertainty;
  double module = 0;         ///< r1
  /// The canonical circle-domain image uv (#V by 2, input vertex set) on the faces it is valid on: F is the
  /// flow's final intrinsic Delaunay triangulation (same vertices as the input, other faces; V = input positions).
  PlanarMap map;
  /// Input-mesh faces whose image under uv has negative signed area (the map drawn on the input faces is then
  /// not an embedding; the intrinsic faces in map.F have none, see mapFlippedTriangles).
  int flippedInputTriangles = 0;
  int mapFlippedTriangles = 0;  ///< the same count over map.F
  CircleDomainEstimate estimate;
  FlowStats flow;
  Eigen::VectorXd u;         ///< #V log scale factors of the flat metric (the flow's solution)
  double layoutSeconds = 0;  ///< layout + fit + normalization
  HyperbolicFlowStats hyperbolicFlow;  ///< n >= 3: the hyperbolic solve on the mesh
  double hyperbolicArea = 0;           ///< n >= 3: Σ of hyperbolic triangle areas (2π(n − 2) by Gauss–Bonnet)
  double hyperbolicSeconds = 0;        ///< n >= 3: hyperbolic solves (mesh, and the estimate's fine mesh)
  HyperbolicFlowStats fineHyperbolicFlow;  ///< n >= 3 with the estimate: the hyperbolic solve on the fine mesh
  /// The flow ran on a second thread beside the hyperbolic solve, on the outer loop the rule then picked (solver
  /// tuning on; computeCircleDomain): its seconds overlap the hyperbolic solve's.
  bool flowAhead = false;
  /// n >= 3: the relative tie tolerance of the labelling rule (kLabellingTieTolerance), else NaN.
  double tieTolerance = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::string> warnings;   ///< e.g. a tie the invariants cannot break
};

/// \pre `conn` is the connectivity of `mesh`.
/// \throw TopologyError unless the surface is one genus-0 component with >= 2 boundary loops;
///        InvalidRequestError for an option vertex out of range / not on a suitable loop;
///        NumericalError if the flow does not converge (CLI exit 5).
CircleDomainResult computeCircleDomain(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                       const CircleDomainOptions& options = {});
/// The same with the caller's topology (\pre topology == analyzeTopology(mesh, conn), up to the unit of the loop
/// lengths), so that one call computes it once.
CircleDomainResult computeCircleDomain(const TriangleMesh& mesh, const SurfaceMesh& conn, const TopologyInfo& topology,
                                       const CircleDomainOptions& options = {});

}  // namespace conformod
