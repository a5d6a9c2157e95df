#include "conformod/invariants/bordered_hyperbolic_lengths.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/invariants/error_estimate.h"
#include "conformod/invariants/estimate_stop_rule.h"

namespace conformod {
namespace {

/// The hyperbolic metric of (conn, lengths); a flow stalled by sliver triangles is retried from the intrinsic
/// Delaunay triangulation (the circle domains' rule), which `options` then keeps for the subdivision's solve.
HyperbolicMetricResult solveWithDelaunayFallback(const SurfaceMesh& conn, const Eigen::VectorXd& lengths,
                                                 HyperbolicFlowOptions& options) {
  try {
    return hyperbolicMetric(conn, lengths, options);
  } catch (const NumericalError&) {
    if (options.intrinsicDelaunayStart) throw;
    options.intrinsicDelaunayStart = true;
    return hyperbolicMetric(conn, lengths, options);
  }
}

/// The lengths on the estimate's subdivision of the loops of `conn` (found by their first vertex, which keeps its
/// id), the solve stopped once they are converged far below their difference to `coarse` (estimate_stop_rule.h).
std::vector<double> fineLoopLengths(const SurfaceMesh& conn, const std::vector<double>& coarse,
                                    HyperbolicFlowOptions options, const EstimateMesh& fine,
                                    HyperbolicFlowStats& stats) {
  std::vector<int> fineLoop;
  for (const auto& loop : conn.boundaryLoops()) fineLoop.push_back(fine.conn.boundaryLoopOf(loop.front()));
  const Eigen::VectorXd fineEdgeLengths = edgeLengths(fine.conn, fine.mesh.V);
  auto pick = [&fineLoop](const std::vector<double>& all) {
    std::vector<double> x;
    for (int fl : fineLoop) x.push_back(all[fl]);
    return x;
  };
  auto rule = std::make_shared<EstimateStopRule>(coarse);
  options.acceptEarly = [rule, &fine, &fineEdgeLengths, &pick](const Eigen::VectorXd& u, double error) {
    return rule->worthChecking(error) &&
           rule->converged(pick(hyperbolicLoopLengths(fine.conn, fineEdgeLengths, u)), error);
  };
  const HyperbolicMetricResult r =
      solveOnSubdivision([&] { return hyperbolicMetric(fine.conn, fineEdgeLengths, options); }, fine);
  stats = r.stats;
  return pick(r.loopLengths);
}

}  // namespace

double hyperbolicLengthUncertainty(double richardsonValue, double length, bool surfaceHasCoarseLoop,
                                   double finalAngleError) {
  if (std::isnan(richardsonValue)) return richardsonValue;
  const double widened = surfaceHasCoarseLoop ? kCoarseLoopWidening * richardsonValue : richardsonValue;
  return std::max({widened, kFlowResidualFloorFactor * finalAngleError * length,
                   kUncertaintyFloorUlps * std::numeric_limits<double>::epsilon() * length});
}

BorderedHyperbolicLengths borderedHyperbolicLengths(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                                    bool errorEstimate) {
  const auto t0 = std::chrono::steady_clock::now();
  BorderedHyperbolicLengths out;
  HyperbolicFlowOptions options;
  const HyperbolicMetricResult coarse = solveWithDelaunayFallback(conn, edgeLengths(conn, mesh.V), options);
  out.flow = coarse.stats;
  out.area = coarse.area;
  out.delaunayStart = options.intrinsicDelaunayStart;
  const auto& loops = conn.boundaryLoops();
  bool hasCoarseLoop = false;
  for (std::size_t li = 0; li < loops.size(); ++li) {
    BorderedHyperbolicLength l;
    l.vertices = static_cast<int>(loops[li].size());
    l.minVertex = mesh.inputVertex[loops[li].front()];
    for (int v : loops[li]) l.minVertex = std::min(l.minVertex, mesh.inputVertex[v]);
    l.length = coarse.loopLengths[li];
    l.belowValidatedSize = l.vertices < kHyperbolicLengthValidatedLoopVertices;
    hasCoarseLoop = hasCoarseLoop || l.belowValidatedSize;
    out.loops.push_back(l);
  }
  if (errorEstimate) {
    const EstimateMesh fine = estimateFineMesh(mesh);
    options.initialU = prolongToSubdivision(coarse.u, mesh, fine.mesh);  // as the circle domains' fine solve
    options.initialRelativeShift = coarse.stats.relativeShift;
    const std::vector<double> fineLengths = fineLoopLengths(conn, coarse.loopLengths, options, fine, out.fineFlow);
    for (std::size_t li = 0; li < loops.size(); ++li) {
      BorderedHyperbolicLength& l = out.loops[li];
      l.fineLength = fineLengths[li];
      // mutant bordered-lengths-under-covering [^BorderedHyperbolicLengths\.]: ".coarseError;" -> ".coarseError / 2;"
      const double richardsonValue = richardson(l.length, l.fineLength, kHyperbolicLengthErrorOrder).coarseError;
      l.uncertainty = hyperbolicLengthUncertainty(richardsonValue, l.length, hasCoarseLoop, out.flow.finalAngleError);
    }
    out.estimated = true;
    out.fineVertices = static_cast<int>(fine.mesh.V.rows());
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace conformod
