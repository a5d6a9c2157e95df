#include "conformod/invariants/circle_domain.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/mesh/topology.h"

namespace conformod {
namespace {

/// Algebraic (Kåsa) least-squares circle through points, refined by Gauss–Newton on the geometric error.
Circle fitCircle(const std::vector<Complex>& z) {
  const int n = static_cast<int>(z.size());
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd b(n);
  Complex mean = 0;
  for (const Complex& p : z) mean += p;
  mean /= static_cast<double>(n);
  for (int i = 0; i < n; ++i) {
    const Complex p = z[i] - mean;  // centred for conditioning
    A(i, 0) = p.real();
    A(i, 1) = p.imag();
    A(i, 2) = 1;
    b[i] = -std::norm(p);
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(b);
  Complex c(-s[0] / 2, -s[1] / 2);
  double r = std::sqrt(std::max(0.0, std::norm(c) - s[2]));
  for (int it = 0; it < 5; ++it) {
    Eigen::MatrixXd J(n, 3);
    Eigen::VectorXd res(n);
    for (int i = 0; i < n; ++i) {
      const Complex d = z[i] - mean - c;
      const double dist = std::abs(d);
      res[i] = dist - r;
      J(i, 0) = -d.real() / dist;
      J(i, 1) = -d.imag() / dist;
      J(i, 2) = -1;
    }
    const Eigen::Vector3d step = J.colPivHouseholderQr().solve(-res);
    c += Complex(step[0], step[1]);
    r += step[2];
    if (step.norm() < 1e-15 * r) break;
  }
  return {c + mean, r};
}

double roundness(const std::vector<Complex>& z, const Circle& c) {
  double dev = 0;
  for (const Complex& p : z) dev = std::max(dev, std::abs(std::abs(p - c.center) - c.radius));
  return dev;
}

}  // namespace

CircleDomainResult computeCircleDomain(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                       const CircleDomainOptions& options) {
  const TopologyInfo info = analyzeTopology(mesh, conn);
  const int nLoops = static_cast<int>(info.loops.size());
  if (info.components != 1)
    throw TopologyError("circle domain needs one connected surface; this mesh has " +
                        std::to_string(info.components) + " components");
  if (info.genus != 0)
    throw TopologyError("circle domain needs a genus-0 surface with >= 3 boundary loops; this mesh has genus " +
                        std::to_string(info.genus) + " and " + std::to_string(nLoops) + " boundary loops");
  if (nLoops < 2)
    throw TopologyError("circle domain needs a genus-0 surface with >= 2 boundary loops; this mesh has " +
                        std::to_string(nLoops) + (nLoops == 1 ? " (a disk: use the quadrilateral module)" : ""));

  auto loopOfVertex = [&](int v, const char* what) {
    if (v < 0 || v >= conn.nVertices())
      throw InvalidRequestError(std::string(what) + ": vertex does not exist");
    const int loop = conn.boundaryLoopOf(v);
    if (loop < 0)
      throw InvalidRequestError(std::string(what) + ": vertex " + std::to_string(mesh.inputVertex[v]) +
                                " is not on a boundary loop");
    return loop;
  };
  // Per SurfaceMesh loop: its 3D length and smallest input id (from the topology summary).
  std::vector<double> loopLength(nLoops);
  std::vector<int> loopMinVertex(nLoops), loopSize(nLoops);
  for (const BoundaryLoop& bl : info.loops) {
    const int li = conn.boundaryLoopOf(bl.vertices.front());
    loopLength[li] = bl.length;
    loopMinVertex[li] = bl.minVertex;
    loopSize[li] = static_cast<int>(bl.vertices.size());
  }
  const int outerLoop = options.outerVertex >= 0 ? loopOfVertex(options.outerVertex, "--outer-vertex")
                                                 : conn.boundaryLoopOf(info.loops.front().vertices.front());
  int concentricLoop = -1, axisLoop = -1;
  if (options.concentricVertex >= 0) {
    concentricLoop = loopOfVertex(options.concentricVertex, "--concentric-vertex");
    if (concentricLoop == outerLoop)
      throw InvalidRequestError("--concentric-vertex: the vertex is on the outer loop; pick an inner loop");
  }
  if (options.axisVertex >= 0) {
    axisLoop = loopOfVertex(options.axisVertex, "--axis-vertex");
    if (axisLoop == outerLoop)
      throw InvalidRequestError("--axis-vertex: the vertex is on the outer loop; pick an inner loop");
    if (axisLoop == concentricLoop)
      throw InvalidRequestError("--axis-vertex: the vertex is on the concentric loop; pick another inner loop");
    if (nLoops < 3) throw InvalidRequestError("--axis-vertex needs at least 3 boundary loops");
  }

  FlowOptions flowOptions;
  flowOptions.curvatureTolerance = options.curvatureTolerance;
  flowOptions.maxNewtonSteps = options.maxNewtonSteps;
  flowOptions.keepDelaunay = options.keepDelaunay;
  flowOptions.log = options.log;
  flowOptions.initialU = options.initialU;
  const CircleFlowResult flow = circleDomainFlow(conn, edgeLengths(conn, mesh.V), outerLoop, flowOptions);

  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::MatrixX2d P = layoutFlatMetric(flow.triangulation, flow.lengths);
  const auto& loops = conn.boundaryLoops();
  auto loopPoints = [&](int li, const Eigen::MatrixX2d& Q) {
    std::vector<Complex> z;
    for (int v : loops[li]) z.emplace_back(Q(v, 0), Q(v, 1));
    return z;
  };
  // Outer loop onto the unit circle at the origin.
  const Circle outerFit = fitCircle(loopPoints(outerLoop, P));
  Eigen::MatrixX2d Z(P.rows(), 2);
  for (int v = 0; v < P.rows(); ++v) {
    const Complex z = (Complex(P(v, 0), P(v, 1)) - outerFit.center) / outerFit.radius;
    Z(v, 0) = z.real();
    Z(v, 1) = z.imag();
  }
  std::vector<int> innerLoops;
  std::vector<Circle> innerCircles;
  std::vector<int> tieBreak;
  int concentricIndex = -1, axisIndex = -1;
  for (int li = 0; li < nLoops; ++li) {
    if (li == outerLoop) continue;
    if (li == concentricLoop) concentricIndex = static_cast<int>(innerLoops.size());
    if (li == axisLoop) axisIndex = static_cast<int>(innerLoops.size());
    innerLoops.push_back(li);
    innerCircles.push_back(fitCircle(loopPoints(li, Z)));
    tieBreak.push_back(loopMinVertex[li]);
  }
  for (const Circle& c : innerCircles)
    if (!(std::abs(c.center) + c.radius < 1))
      throw NumericalError("circle domain: an inner circle of the layout is not inside the outer circle");
  const CircleDomainNormalization norm = normalizeCircleDomain(innerCircles, concentricIndex, axisIndex, tieBreak);

  CircleDomainResult result;
  result.flow = flow.stats;
  result.u = flow.u;
  result.map.V = mesh.V;
  result.map.F = flow.triangulation.faces();  // the layout's own triangles: the map is an embedding on them
  result.map.uv.resize(Z.rows(), 2);
  for (int v = 0; v < Z.rows(); ++v) {
    const Complex w = norm.map(Complex(Z(v, 0), Z(v, 1)));
    result.map.uv(v, 0) = w.real();
    result.map.uv(v, 1) = w.imag();
  }
  auto makeCircle = [&](int li, const std::string& role, const Circle& c, double cr) {
    CircleDomainCircle out;
    out.loop = li;
    out.minVertex = loopMinVertex[li];
    out.nVertices = loopSize[li];
    out.length = loopLength[li];
    out.role = role;
    out.center = Eigen::Vector2d(c.center.real(), c.center.imag());
    out.radius = c.radius;
    out.roundness = roundness(loopPoints(li, result.map.uv), c);
    out.concentricRadius = cr;
    return out;
  };
  result.circles.push_back(makeCircle(outerLoop, "outer", Circle{0, 1}, 0));
  for (std::size_t k = 0; k < norm.order.size(); ++k) {
    const std::string role = k == 0 ? "concentric" : k == 1 ? "axis" : "free";
    result.circles.push_back(makeCircle(innerLoops[norm.order[k]], role, norm.circles[k], norm.concentricRadii[k]));
  }
  result.invariants = norm.invariants;
  result.module = norm.invariants.front();
  result.flippedInputTriangles = countFlippedTriangles(result.map.uv, mesh.F);
  result.mapFlippedTriangles = countFlippedTriangles(result.map.uv, result.map.F);
  result.layoutSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.uncertainty.assign(result.invariants.size(), NAN);
  if (options.errorEstimate) estimateCircleDomainError(result, mesh, conn, options);
  return result;
}

}  // namespace conformod
