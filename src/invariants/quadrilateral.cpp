#include "conformod/invariants/quadrilateral.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/topology.h"
#include "conformod/solve/harmonic.h"
#include "conformod/solve/lagrange_elements.h"
#include "conformod/solve/outward_rounding.h"

namespace conformod {
namespace {

/// Position of each corner on the (single) boundary loop and the walking direction p1 → p2 → p3 → p4.
struct CornerWalk {
  const std::vector<int>* loop = nullptr;
  std::array<int, 4> position{};
  int direction = +1;
};

CornerWalk cornerWalk(const SurfaceMesh& conn, const std::array<int, 4>& corners) {
  CornerWalk w;
  const int loopId = conn.boundaryLoopOf(corners[0]);
  w.loop = &conn.boundaryLoops()[loopId];
  const int n = static_cast<int>(w.loop->size());
  for (int k = 0; k < 4; ++k) {
    const auto it = std::find(w.loop->begin(), w.loop->end(), corners[k]);
    w.position[k] = static_cast<int>(it - w.loop->begin());
  }
  auto offset = [&](int k, int dir) { return ((w.position[k] - w.position[0]) * dir % n + n) % n; };
  for (int dir : {+1, -1}) {
    if (offset(1, dir) < offset(2, dir) && offset(2, dir) < offset(3, dir)) {
      w.direction = dir;
      return w;
    }
  }
  throw InvalidRequestError("corners are not in cyclic order along the boundary loop (in either direction)");
}

/// Marks the vertices of the boundary arc from corner a to corner b (inclusive) with `value`.
void markArc(const CornerWalk& w, int a, int b, double value, std::vector<char>& fixed, Eigen::VectorXd& values) {
  const int n = static_cast<int>(w.loop->size());
  for (int p = w.position[a];; p = ((p + w.direction) % n + n) % n) {
    fixed[(*w.loop)[p]] = 1;
    values[(*w.loop)[p]] = value;
    if (p == w.position[b]) break;
  }
}

struct QuadSolve {
  Eigen::VectorXd f1, f2;  // #dofs
  Interval e1, e2;
  double relativeWidth = 0;
  FactorizationStats stats;
};

double midpoint(const Interval& x) { return 0.5 * (x.lo + x.hi); }

QuadSolve solveQuadrilateral(const SurfaceMesh& conn, const Eigen::MatrixX3d& V, const Eigen::VectorXd& lengths,
                             const std::array<int, 4>& corners, int order, const ExactSurface& exact) {
  const CornerWalk walk = cornerWalk(conn, corners);
  HarmonicSolver solver(lagrangeStiffness(conn, lengths, order));
  const int nV = conn.nVertices();
  auto solveWith = [&](int zeroFrom, int zeroTo, int oneFrom, int oneTo) {
    std::vector<char> fixed(nV, 0);
    Eigen::VectorXd values = Eigen::VectorXd::Zero(nV);
    markArc(walk, zeroFrom, zeroTo, 0.0, fixed, values);
    markArc(walk, oneFrom, oneTo, 1.0, fixed, values);
    extendDirichletData(conn, order, fixed, values);
    return solver.solve(fixed, values);
  };
  QuadSolve q;
  q.f1 = solveWith(0, 1, 2, 3);  // 0 on γ1 = p1 → p2, 1 on γ3 = p3 → p4
  q.f2 = solveWith(1, 2, 3, 0);  // 0 on γ2 = p2 → p3, 1 on γ4 = p4 → p1
  q.e1 = dirichletEnergyEnclosure(conn, V, order, q.f1, nullptr, &exact);
  q.e2 = dirichletEnergyEnclosure(conn, V, order, q.f2, nullptr, &exact);
  if (!(q.e1.lo > 0 && q.e2.lo > 0) || !std::isfinite(q.e1.hi) || !std::isfinite(q.e2.hi))
    throw NumericalError("quadrilateral: harmonic energies are not positive and finite");
  q.relativeWidth = (q.e2.hi - 1 / q.e1.hi) / std::sqrt(midpoint(q.e2) / midpoint(q.e1));
  q.stats = solver.stats();
  return q;
}

}  // namespace

std::array<int, 4> resolveCorners(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                  const std::array<long long, 4>& inputIds) {
  std::array<int, 4> c{};
  for (int k = 0; k < 4; ++k) {
    c[k] = mesh.internalFromInput(inputIds[k]);
    if (!conn.isBoundaryVertex(c[k]))
      throw InvalidRequestError("corner p" + std::to_string(k + 1) + " = vertex " + std::to_string(inputIds[k]) +
                                " is not a boundary vertex");
  }
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      if (c[a] == c[b])
        throw InvalidRequestError("corners p" + std::to_string(a + 1) + " and p" + std::to_string(b + 1) +
                                  " are the same vertex (" + std::to_string(inputIds[a]) + ")");
  for (int k = 1; k < 4; ++k)
    if (conn.boundaryLoopOf(c[k]) != conn.boundaryLoopOf(c[0]))
      throw InvalidRequestError("corners must lie on one boundary loop; p1 and p" + std::to_string(k + 1) + " do not");
  cornerWalk(conn, c);  // cyclic order
  return c;
}

std::array<int, 4> autoCorners(const TriangleMesh& mesh, const SurfaceMesh& conn) {
  if (conn.boundaryLoops().size() != 1)
    throw TopologyError("--corners auto needs exactly one boundary loop; this mesh has " +
                        std::to_string(conn.boundaryLoops().size()));
  const auto& loop = conn.boundaryLoops()[0];
  const int n = static_cast<int>(loop.size());
  if (n < 4) throw TopologyError("boundary loop has fewer than 4 vertices");
  int start = 0;
  for (int i = 1; i < n; ++i)
    if (mesh.inputVertex[loop[i]] < mesh.inputVertex[loop[start]]) start = i;
  std::vector<double> arc(n + 1, 0.0);  // arc length from the start vertex along the loop
  for (int i = 0; i < n; ++i) {
    const int a = loop[(start + i) % n], b = loop[(start + i + 1) % n];
    arc[i + 1] = arc[i] + (mesh.V.row(b) - mesh.V.row(a)).norm();
  }
  std::array<int, 4> corners{};
  int prevIdx = 0;
  for (int k = 0; k < 4; ++k) {
    const double target = arc[n] * k / 4;
    int best = prevIdx + (k > 0);
    for (int i = best; i <= n - (4 - k); ++i)
      if (std::abs(arc[i] - target) < std::abs(arc[best] - target)) best = i;
    corners[k] = loop[(start + best) % n];
    prevIdx = best;
  }
  return corners;
}

QuadrilateralResult computeQuadrilateralModule(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                               const std::array<int, 4>& corners, const QuadrilateralOptions& options) {
  return computeQuadrilateralModule(mesh, conn, analyzeTopology(mesh, conn), corners, options);
}

QuadrilateralResult computeQuadrilateralModule(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                               const TopologyInfo& topology, const std::array<int, 4>& corners,
                                               const QuadrilateralOptions& options) {
  requireGenusZeroWithLoops(topology, 1, "the quadrilateral module");
  QuadrilateralResult r;
  r.corners = corners;
  r.order = options.order;
  Eigen::MatrixX3d V = mesh.V;
  Eigen::MatrixX3i F = mesh.F;
  std::unique_ptr<SurfaceMesh> refined;
  const SurfaceMesh* current = &conn;
  Eigen::VectorXd lengths = edgeLengths(conn, V);
  // Energies are enclosed on the input surface: refined faces by their exact barycentric corners.
  FaceOrigin origin = FaceOrigin::identity(conn.nFaces());
  const ExactSurface exact{&mesh.V, &conn.faces(), &origin};
  QuadSolve q = solveQuadrilateral(conn, V, lengths, corners, options.order, exact);
  r.solver += q.stats;
  for (;;) {
    // The defect of f2 + i·λ·f1 per face: where the bracket's gap lives.
    const double lambda = std::sqrt(midpoint(q.e2) / midpoint(q.e1));
    const Eigen::VectorXd defect =
        facePairIntegrals(*current, lengths, options.order, q.f2, q.f1).defect(lambda);
    r.refinementHistory.push_back({static_cast<int>(V.rows()), static_cast<int>(q.f1.size()), q.relativeWidth,
                                   defect.sum()});
    if (!(options.refineTolerance > 0 && q.relativeWidth > options.refineTolerance)) break;
    Eigen::MatrixX3d V2 = V;
    Eigen::MatrixX3i F2 = F;
    FaceOrigin origin2 = origin;
    refineRedGreen(V2, F2, dorflerMarking(defect, options.dorflerTheta), &origin2);
    if (V2.rows() > options.maxVertices) {
      r.refinementLimited = true;
      break;
    }
    V = std::move(V2);
    F = std::move(F2);
    origin = std::move(origin2);
    refined = std::make_unique<SurfaceMesh>(F, static_cast<int>(V.rows()));
    current = refined.get();
    lengths = edgeLengths(*current, V);
    q = solveQuadrilateral(*current, V, lengths, corners, options.order, exact);
    r.solver += q.stats;
    ++r.refinementRounds;
  }
  r.energyF1Bounds = q.e1;
  r.energyF2Bounds = q.e2;
  r.energyF1 = midpoint(q.e1);
  r.energyF2 = midpoint(q.e2);
  r.bounds = {roundedDown(1 / q.e1.hi), q.e2.hi};
  r.module = std::sqrt(r.energyF2 / r.energyF1);
  r.dofs = static_cast<int>(q.f1.size());
  const Eigen::Index nV = V.rows();
  r.f1 = q.f1.head(nV);
  r.f2 = q.f2.head(nV);
  r.map.V = std::move(V);
  r.map.F = std::move(F);
  r.map.uv.resize(nV, 2);
  r.map.uv.col(0) = 1.0 - r.f2.array();
  r.map.uv.col(1) = r.module * r.f1.array();
  return r;
}

}  // namespace conformod
