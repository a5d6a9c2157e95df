#include "conformod/invariants/sampling_uncertainty.h"

#include <chrono>
#include <cmath>
#include <limits>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/invariants/error_estimate.h"
#include "conformod/mesh/interpolatory_subdivision.h"

#include <algorithm>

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

/// Whether v lies on the open segment (p, q) to rounding.
bool onSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& q) {
  const Eigen::Vector3d d = q - p;
  const double t = (v - p).dot(d), dd = d.squaredNorm();
  return t > 0 && t < dd && (v - p).cross(d).norm() <= kInterpolatedSampleTolerance * dd;
}

/// The point of the circle through a, b, c nearest to v (v itself if a, b, c are collinear to rounding).
Eigen::Vector3d ontoCircleThrough(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                  const Eigen::Vector3d& v) {
  const Eigen::Vector3d u = b - a, w = c - a, normal = u.cross(w);
  const double nn = normal.squaredNorm();
  if (!(nn > kInterpolatedSampleTolerance * u.squaredNorm() * w.squaredNorm())) return v;
  const Eigen::Vector3d center = a + (w.squaredNorm() * normal.cross(u) + u.squaredNorm() * w.cross(normal)) / (2 * nn);
  Eigen::Vector3d r = v - center;
  r -= r.dot(normal) / nn * normal;  // into the circle's plane
  return r.norm() > 0 ? Eigen::Vector3d(center + (a - center).norm() * r.normalized()) : v;
}

}  // namespace

TriangleMesh withInterpolatedBoundarySamplesOnCurves(const TriangleMesh& mesh, const SurfaceMesh& conn, int* moved) {
  TriangleMesh out = mesh;
  auto turning = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    return std::acos(std::clamp((b - a).normalized().dot((c - b).normalized()), -1.0, 1.0));
  };
  int count = 0;
  for (const std::vector<int>& loop : conn.boundaryLoops()) {
    const int n = static_cast<int>(loop.size());
    if (n < 6) continue;
    auto at = [&](int i) -> Eigen::Vector3d { return mesh.V.row(loop[((i % n) + n) % n]).transpose(); };
    std::vector<char> interpolated(n);
    for (int i = 0; i < n; ++i) interpolated[i] = onSegment(at(i - 1), at(i), at(i + 1));
    if (std::all_of(interpolated.begin(), interpolated.end(), [](char c) { return c; })) continue;
    auto sampleFrom = [&](int i, int step) {  // the nearest sample (not interpolated) from i on, in direction step
      while (interpolated[((i % n) + n) % n]) i += step;
      return i;
    };
    for (int i = 0; i < n; ++i) {
      if (!interpolated[i] || interpolated[((i - 1) % n + n) % n]) continue;  // i starts a run
      const int p = i - 1, q = sampleFrom(i, 1);
      const int before = sampleFrom(p - 1, -1), after = sampleFrom(q + 1, 1);
      if (q - p - 1 > kMaxInterpolatedRun || turning(at(before), at(p), at(q)) > kChordMaxTurning ||
          turning(at(p), at(q), at(after)) > kChordMaxTurning)
        continue;
      for (int k = p + 1; k < q; ++k) {
        const Eigen::Vector3d v = at(k);
        const Eigen::Vector3d onCurve =
            0.5 * (ontoCircleThrough(at(before), at(p), at(q), v) + ontoCircleThrough(at(p), at(q), at(after), v));
        out.V.row(loop[k % n]) = onCurve.transpose();
        ++count;
      }
    }
  }
  if (moved) *moved = count;
  return out;
}

TriangleMesh smoothRefinement(const TriangleMesh& mesh, const SurfaceMesh& conn, const ModuleReport& report) {
  return subdivideTriangleMesh(normalizedMesh(mesh), boundaryCorners(mesh, conn, report));
}

namespace {

/// Circle domains: the other reading of linearly interpolated boundary samples (sampling_uncertainty.h). The
/// circle domain solved again on the mesh with those samples on the curves through the others, with the roles of
/// `result`; each invariant's uncertainty is the change and its side the direction of the change, so the one-sided
/// interval holds both readings with the error estimate u.
void addInterpolatedBoundaryReading(SamplingUncertainty& s, const TriangleMesh& mesh, const SurfaceMesh& conn,
                                    const ModuleReport& report, const CircleDomainResult& result) {
  const TriangleMesh curved = withInterpolatedBoundarySamplesOnCurves(mesh, conn, &s.interpolatedBoundaryVertices);
  if (s.interpolatedBoundaryVertices == 0) return;
  CircleDomainOptions base;
  base.curvatureTolerance = report.request.curvatureTolerance;
  CircleDomainOptions options = optionsWithRolesOf(result, conn, base);
  options.earlyStopReference = result.circles;
  const CircleDomainResult other = computeCircleDomain(curved, conn, options);
  s.coarseValues = result.invariants;
  s.fineValues = invariantsInOrderOf(other, result);
  s.side.assign(s.uncertainty.size(), 0);
  for (std::size_t i = 0; i < s.uncertainty.size(); ++i) {
    s.uncertainty[i] = std::fabs(s.coarseValues[i] - s.fineValues[i]);
    s.side[i] = (s.fineValues[i] > s.coarseValues[i]) - (s.fineValues[i] < s.coarseValues[i]);
  }
  s.source = "interpolated_boundary_samples";
  s.safety = 1;
}


/// The reflection spectrum's uncertainty, as the invariants': kSamplingSafety · |reported − Richardson value|.
std::vector<double> reflectionSamplingUncertainty(const PeriodMatrixModule& reported, const PeriodMatrixModule& coarse,
                                                  const PeriodMatrixModule& fine) {
  const std::vector<double> r = reflectionSpectrumEnergies(reported), c = reflectionSpectrumEnergies(coarse),
                            f = reflectionSpectrumEnergies(fine);
  if (c.size() != r.size() || f.size() != r.size())
    throw NumericalError("sampling uncertainty: the subdivided double gave another reflection spectrum size");
  std::vector<double> u;
  for (std::size_t i = 0; i < r.size(); ++i)
    u.push_back(kSamplingSafety * std::fabs(r[i] - richardson(c[i], f[i], kSamplingErrorOrder).extrapolated));
  return u;
}

}  // namespace

SamplingUncertainty estimateSamplingUncertainty(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                                const ModuleReport& report, const SamplingOptions& options) {
  if (options.order != 1 && options.order != 2)
    throw InvalidRequestError("sampling uncertainty: element order " + std::to_string(options.order) +
                              " is not supported (1 or 2)");
  SamplingUncertainty s;
  const std::size_t n = report.invariants.size();
  const auto t0 = std::chrono::steady_clock::now();
  if (report.request.intrinsicLengths) {
    // The metric is given (lengths_from uv): the polyhedral surface is the surface itself, nothing is sampled.
    s.computed = true;
    s.source = "given_metric";
    s.uncertainty.assign(n, 0.0);
    s.coarseValues = s.fineValues = s.extrapolated = report.invariants;
    if (const PeriodMatrixModule* p = report.periodMatrix()) s.reflectionUncertainty.assign(reflectionSpectrumEnergies(*p).size(), 0.0);
    return s;
  }
  if (const CircleDomainResult* c = report.circleDomain()) {
    const bool estimated = c->estimate.computed;
    s.computed = estimated;
    s.source = estimated ? "error_estimate" : "none";
    s.uncertainty.assign(n, estimated ? 0.0 : std::numeric_limits<double>::quiet_NaN());
    if (estimated) addInterpolatedBoundaryReading(s, mesh, conn, report, *c);
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return s;
  }
  const ModuleRequest request = pairRequest(report, options.order);
  const TriangleMesh fine = smoothRefinement(mesh, conn, report);
  const SurfaceMesh fineConn(fine.F, static_cast<int>(fine.V.rows()), &fine.inputVertex);
  const ModuleReport fineReport = computeModule(fine, fineConn, request);
  const bool coarseIsReport = reportIsCoarseSolve(report, request.order == 0 ? 2 : request.order);
  const ModuleReport coarseReport = coarseIsReport ? ModuleReport{} : computeModule(mesh, conn, report.topology, request);
  s.fineValues = fineReport.invariants;
  s.coarseValues = coarseIsReport ? report.invariants : coarseReport.invariants;
  if (const PeriodMatrixModule* p = report.periodMatrix())
    s.reflectionUncertainty = reflectionSamplingUncertainty(*p, coarseIsReport ? *p : *coarseReport.periodMatrix(),
                                                            *fineReport.periodMatrix());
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
