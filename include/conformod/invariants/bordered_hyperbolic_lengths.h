#pragma once
/// \file bordered_hyperbolic_lengths.h
/// The lengths of the boundary geodesics of the hyperbolic metric with geodesic boundary (geometry/hyperbolic_flow.h)
/// of any connected bordered surface with χ < 0, with an estimate of their discretisation error relative to the
/// smooth surface the mesh samples (docs/bordered-hyperbolic.md; docs/math.md "Hyperbolic lengths").
///
/// The estimate is the circle domains' (circle_domain.h): a second hyperbolic solve on the interpolatory subdivision
/// (circle_domain_estimate.h, estimateFineMesh), Richardson with order kHyperbolicLengthErrorOrder and no safety
/// factor, every length's uncertainty × kCoarseLoopWidening when some loop has fewer than
/// kHyperbolicLengthValidatedLoopVertices vertices, floored by the solve's angle residual and by
/// kUncertaintyFloorUlps ulps. On a genus-0 domain the numbers are those of computeCircleDomain's circles. Validated
/// on k-fold covers of planar domains (lengths k·L exactly) in bench/bench_bordered_hyperbolic_coverage.cpp.

#include <limits>
#include <vector>

#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

struct BorderedHyperbolicLength {
  int minVertex = -1;  ///< smallest input id on the loop (its name)
  int vertices = 0;    ///< vertices on the loop
  double length = std::numeric_limits<double>::quiet_NaN();       ///< on the mesh (the reported value)
  double fineLength = std::numeric_limits<double>::quiet_NaN();   ///< on the estimate's subdivision (NaN without)
  double uncertainty = std::numeric_limits<double>::quiet_NaN();  ///< estimate of |length − smooth| (NaN without)
  bool belowValidatedSize = false;  ///< fewer than kHyperbolicLengthValidatedLoopVertices vertices on the loop
};

struct BorderedHyperbolicLengths {
  std::vector<BorderedHyperbolicLength> loops;  ///< per SurfaceMesh boundary loop, in conn.boundaryLoops() order
  double area = 0;                              ///< hyperbolic area (−2πχ by Gauss–Bonnet)
  HyperbolicFlowStats flow;                     ///< the solve on the mesh
  HyperbolicFlowStats fineFlow;                 ///< the solve on the subdivision (estimated only)
  int fineVertices = 0;                         ///< vertices of the subdivision (0 without the estimate)
  bool estimated = false;                       ///< the uncertainties were estimated
  bool delaunayStart = false;  ///< the input triangulation stalled: solved on its intrinsic Delaunay triangulation
  double seconds = 0;
};

/// The boundary geodesics' lengths of `mesh` (its embedding's edge lengths), with their uncertainties when
/// `errorEstimate`. \throw TopologyError unless connected, bordered and χ < 0; NumericalError if a solve fails.
BorderedHyperbolicLengths borderedHyperbolicLengths(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                                    bool errorEstimate = true);

/// The reported uncertainty of a length from its Richardson value: × kCoarseLoopWidening in a surface with a loop
/// below kHyperbolicLengthValidatedLoopVertices vertices, then floored by the solve's angle residual (relative) and
/// kUncertaintyFloorUlps ulps. NaN stays NaN (no estimate).
double hyperbolicLengthUncertainty(double richardsonValue, double length, bool surfaceHasCoarseLoop,
                                   double finalAngleError);

}  // namespace conformod
