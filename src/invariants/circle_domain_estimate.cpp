#include "conformod/invariants/circle_domain_estimate.h"

#include <algorithm>
#include <chrono>

#include "conformod/errors.h"
#include "conformod/invariants/error_estimate.h"
#include "conformod/mesh/interpolatory_subdivision.h"

namespace conformod {
namespace {

/// Index in `other.circles` of the circle on the same loop as `circle` (loops are named by their smallest input id,
/// which subdivision keeps).
int matchingCircle(const CircleDomainResult& other, const CircleDomainCircle& circle) {
  for (std::size_t j = 0; j < other.circles.size(); ++j)
    if (other.circles[j].minVertex == circle.minVertex) return static_cast<int>(j);
  throw NumericalError("circle domain error estimate: the loop with smallest vertex " +
                       std::to_string(circle.minVertex) + " has no circle on the subdivided mesh");
}

}  // namespace

double circleDomainUncertainty(double coarse, double fine) {
  // mutant estimate-under-covering [^CircleDomainEstimate\.]: ".coarseError;" -> ".coarseError / 1.5;"
  return richardson(coarse, fine, kCircleDomainErrorOrder, kCircleDomainErrorSafety).coarseError;
}

TriangleMesh subdivideTriangleMesh(const TriangleMesh& mesh, const std::vector<int>& corners) {
  TriangleMesh fine;
  fine.V = mesh.V;
  fine.F = mesh.F;
  subdivideInterpolatory(fine.V, fine.F, corners);  // the smooth surface the mesh samples, at h/2
  const int nOld = static_cast<int>(mesh.V.rows()), nNew = static_cast<int>(fine.V.rows());
  fine.nInputVertices = mesh.nInputVertices + (nNew - nOld);
  fine.nInputFaces = static_cast<int>(fine.F.rows());
  fine.inputVertex = mesh.inputVertex;
  fine.inputVertex.resize(nNew);
  fine.internalVertex = mesh.internalVertex;
  fine.internalVertex.resize(fine.nInputVertices);
  for (int v = nOld; v < nNew; ++v) {
    const int id = mesh.nInputVertices + (v - nOld);
    fine.inputVertex[v] = id;
    fine.internalVertex[id] = v;
  }
  return fine;
}

EstimateMesh estimateFineMesh(const TriangleMesh& mesh) {
  TriangleMesh fine = subdivideTriangleMesh(mesh);
  SurfaceMesh conn(fine.F, static_cast<int>(fine.V.rows()), &fine.inputVertex);
  return {std::move(fine), std::move(conn)};
}

Eigen::VectorXd prolongToSubdivision(const Eigen::VectorXd& u, const TriangleMesh& coarse, const TriangleMesh& fine) {
  const Eigen::Index nF = coarse.F.rows();
  if (u.size() != coarse.V.rows() || fine.F.rows() != 4 * nF) return {};
  Eigen::VectorXd fineU = Eigen::VectorXd::Constant(fine.V.rows(), NAN);
  fineU.head(u.size()) = u;
  for (Eigen::Index f = 0; f < nF; ++f) {
    const int a = coarse.F(f, 0), b = coarse.F(f, 1), c = coarse.F(f, 2);
    const int ab = fine.F(4 * f, 1), bc = fine.F(4 * f + 1, 2), ca = fine.F(4 * f, 2);
    if (fine.F(4 * f, 0) != a || fine.F(4 * f + 1, 1) != b || fine.F(4 * f + 2, 2) != c) return {};
    fineU[ab] = 0.5 * (u[a] + u[b]);
    fineU[bc] = 0.5 * (u[b] + u[c]);
    fineU[ca] = 0.5 * (u[c] + u[a]);
  }
  return fineU.allFinite() ? fineU : Eigen::VectorXd();
}

CircleDomainOptions optionsWithRolesOf(const CircleDomainResult& reference, const SurfaceMesh& conn,
                                       const CircleDomainOptions& options) {
  CircleDomainOptions o = options;
  o.errorEstimate = false;
  o.hyperbolicLabelling = false;
  const auto& loops = conn.boundaryLoops();
  auto vertexOf = [&](std::size_t k) { return k < reference.circles.size() ? loops[reference.circles[k].loop].front() : -1; };
  o.outerVertex = vertexOf(0);
  o.concentricVertex = vertexOf(1);
  o.axisVertex = vertexOf(2);
  return o;
}

std::vector<double> invariantsInOrderOf(const CircleDomainResult& other, const CircleDomainResult& reference) {
  // Layout of the vector (mobius.h): r1 = radius of circle 1; c2, r2 = centre y and radius of circle 2; then
  // centre x, centre y, radius of circles 3, 4, ...
  std::vector<double> out;
  const std::size_t n = reference.circles.size();
  if (n < 2) return out;
  out.push_back(other.circles[matchingCircle(other, reference.circles[1])].radius);
  for (std::size_t k = 2; k < n; ++k) {
    const CircleDomainCircle& c = other.circles[matchingCircle(other, reference.circles[k])];
    if (k > 2) out.push_back(c.center.x());
    out.push_back(c.center.y());
    out.push_back(c.radius);
  }
  return out;
}

void estimateCircleDomainError(CircleDomainResult& result, const TriangleMesh& mesh, const SurfaceMesh& conn,
                               const CircleDomainOptions& options, const EstimateMesh& fineMesh) {
  const auto t0 = std::chrono::steady_clock::now();
  CircleDomainOptions fineOptions = optionsWithRolesOf(result, conn, options);
  fineOptions.initialU = prolongToSubdivision(result.u, mesh, fineMesh.mesh);
  fineOptions.earlyStopReference = result.circles;  // converged to 1e-3 of the differences it measures
  const CircleDomainResult fine = solveOnSubdivision(
      [&] { return computeCircleDomain(fineMesh.mesh, fineMesh.conn, fineOptions); }, fineMesh);

  const auto error = circleDomainUncertainty;
  const std::vector<double> fineInvariants = invariantsInOrderOf(fine, result);
  result.uncertainty.resize(result.invariants.size());
  for (std::size_t i = 0; i < result.invariants.size(); ++i)
    result.uncertainty[i] = error(result.invariants[i], fineInvariants[i]);
  for (CircleDomainCircle& c : result.circles) {
    const CircleDomainCircle& f = fine.circles[matchingCircle(fine, c)];
    c.centerUncertainty = {error(c.center.x(), f.center.x()), error(c.center.y(), f.center.y())};
    c.radiusUncertainty = error(c.radius, f.radius);
  }
  result.estimate.computed = true;
  result.estimate.order = kCircleDomainErrorOrder;
  result.estimate.safety = kCircleDomainErrorSafety;
  result.estimate.fineVertices = static_cast<int>(fineMesh.mesh.V.rows());
  result.estimate.belowValidatedSize = mesh.V.rows() < kCircleDomainEstimateValidatedVertices;
  result.estimate.fineFlow = fine.flow;
  result.estimate.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace conformod
