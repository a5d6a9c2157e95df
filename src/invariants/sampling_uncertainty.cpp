#include "conformod/invariants/sampling_uncertainty.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/invariants/error_estimate.h"
#include "conformod/mesh/interpolatory_subdivision.h"

namespace conformod {
namespace {

/// The request of the pair's two solves: the report's labelling (corners, cut) on the unrefined mesh, with the
/// pair's elements (tori: their P1).
ModuleRequest pairRequest(const ModuleReport& report, int order) {
  ModuleRequest r = report.request;
  r.refineTolerance = 0;
  r.errorEstimate = false;
  r.order = report.kind() == ModuleKind::Torus ? 0 : order;
  if (const QuadrilateralModule* q = report.quadrilateral()) r.corners = q->inputCorners;
  return r;
}

/// Whether the report itself is the mesh's solve of the pair (no refinement, the same elements).
bool reportIsCoarseSolve(const ModuleReport& report, int order) {
  if (report.request.refineTolerance > 0) return false;
  return report.kind() == ModuleKind::Torus || (report.request.order == 0 ? 2 : report.request.order) == order;
}

/// Where the boundary curves of `mesh` may have corners: the quadrilateral's p1..p4 and the loops' kinks.
std::vector<int> boundaryCorners(const TriangleMesh& mesh, const SurfaceMesh& conn, const ModuleReport& report) {
  std::vector<int> corners = boundaryKinks(mesh.V, conn);
  if (const QuadrilateralModule* q = report.quadrilateral())
    for (long long id : q->inputCorners) corners.push_back(mesh.internalFromInput(id));
  return corners;
}

}  // namespace

TriangleMesh smoothRefinement(const TriangleMesh& mesh, const SurfaceMesh& conn, const ModuleReport& report) {
  return subdivideTriangleMesh(normalizedMesh(mesh), boundaryCorners(mesh, conn, report));
}

SamplingUncertainty estimateSamplingUncertainty(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                                const ModuleReport& report, const SamplingOptions& options) {
  if (options.order != 1 && options.order != 2)
    throw InvalidRequestError("sampling uncertainty: element order " + std::to_string(options.order) +
                              " is not supported (1 or 2)");
  SamplingUncertainty s;
  const std::size_t n = report.invariants.size();
  if (const CircleDomainResult* c = report.circleDomain()) {
    const bool estimated = c->estimate.computed;
    s.computed = estimated;
    s.source = estimated ? "error_estimate" : "none";
    s.uncertainty.assign(n, estimated ? 0.0 : std::numeric_limits<double>::quiet_NaN());
    return s;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const ModuleRequest request = pairRequest(report, options.order);
  const TriangleMesh fine = smoothRefinement(mesh, conn, report);
  const SurfaceMesh fineConn(fine.F, static_cast<int>(fine.V.rows()), &fine.inputVertex);
  s.fineValues = computeModule(fine, fineConn, request).invariants;
  s.coarseValues = reportIsCoarseSolve(report, request.order == 0 ? 2 : request.order)
                       ? report.invariants
                       : computeModule(mesh, conn, report.topology, request).invariants;
  if (s.fineValues.size() != n || s.coarseValues.size() != n)
    throw NumericalError("sampling uncertainty: the subdivided mesh gave " + std::to_string(s.fineValues.size()) +
                         " invariants instead of " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double extrapolated = richardson(s.coarseValues[i], s.fineValues[i], kSamplingErrorOrder).extrapolated;
    s.extrapolated.push_back(extrapolated);
    s.uncertainty.push_back(kSamplingSafety * std::fabs(report.invariants[i] - extrapolated));
  }
  s.computed = true;
  s.source = "subdivision";
  s.order = report.kind() == ModuleKind::Torus ? 1 : options.order;
  s.fineVertices = static_cast<int>(fine.V.rows());
  s.belowValidatedSize = mesh.V.rows() < kSamplingValidatedVertices;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

}  // namespace conformod
