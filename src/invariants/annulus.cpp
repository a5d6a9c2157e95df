#include "conformod/invariants/annulus.h"

#include <cmath>
#include <complex>
#include <algorithm>
#include <functional>
#include <memory>
#include <limits>
#include <numbers>
#include <queue>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/cut_forms.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/topology.h"
#include "conformod/solve/harmonic.h"

namespace conformod {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;
/// Relative widening of the energies covering floating-point rounding in their sums.
constexpr double kRoundingMargin = 1e-11;

/// Shortest edge path from the outer loop (or from `start`) to the inner loop whose intermediate vertices
/// are interior, so that cutting along it leaves a topological disk.
std::vector<int> shortestCut(const SurfaceMesh& conn, const Eigen::VectorXd& lengths, int outerLoop, int innerLoop,
                             int start) {
  const int nV = conn.nVertices();
  std::vector<double> dist(nV, std::numeric_limits<double>::infinity());
  std::vector<int> parent(nV, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  if (start >= 0) {
    if (conn.boundaryLoopOf(start) != outerLoop)
      throw InvalidRequestError("the cut must start on the outer boundary loop");
    dist[start] = 0;
    queue.emplace(0.0, start);
  } else {
    for (int v : conn.boundaryLoops()[outerLoop]) {
      dist[v] = 0;
      queue.emplace(0.0, v);
    }
  }
  int target = -1;
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    if (conn.boundaryLoopOf(v) == innerLoop) {
      target = v;
      break;
    }
    if (conn.isBoundaryVertex(v) && dist[v] > 0) continue;  // never walk along or through a boundary
    for (int h : conn.outgoingHalfedges(v)) {
      const int w = conn.tipVertex(h);
      const double nd = d + lengths[conn.edge(h)];
      if (nd < dist[w]) {
        dist[w] = nd;
        parent[w] = v;
        queue.emplace(nd, w);
      }
    }
  }
  if (target < 0) throw TopologyError("annulus: no path joins the two boundary loops through the interior");
  std::vector<int> path;
  for (int v = target; v >= 0; v = parent[v]) path.push_back(v);
  std::reverse(path.begin(), path.end());
  return path;
}

struct AnnulusSolve {
  Eigen::VectorXd f, g;
  double ef = 0, eg = 0;
  std::vector<int> cut;
  std::vector<char> shift;
  int outer = -1, inner = -1;
  FactorizationStats stats;
};

AnnulusSolve solveAnnulus(const SurfaceMesh& conn, const Eigen::MatrixX3d& V, int outerLoop, int cutStart) {
  AnnulusSolve a;
  a.outer = outerLoop;
  a.inner = 1 - outerLoop;
  const Eigen::VectorXd l = edgeLengths(conn, V);
  HarmonicSolver solver(cotanLaplacian(conn, l));
  const int nV = conn.nVertices();
  {
    std::vector<char> fixed(nV, 0);
    Eigen::VectorXd values = Eigen::VectorXd::Zero(nV);
    for (int v : conn.boundaryLoops()[a.outer]) fixed[v] = 1;
    for (int v : conn.boundaryLoops()[a.inner]) fixed[v] = 1, values[v] = 1;
    a.f = solver.solve(fixed, values);
    a.ef = dirichletEnergy(solver.laplacian(), a.f);
  }
  a.cut = shortestCut(conn, l, a.outer, a.inner, cutStart);
  a.shift = cutShifts(conn, a.cut, /*closed=*/false);
  // Energy Σ_faces Σ_h w_h (g_j − g_i + ω_h)² with ω the jump form of the cut (cut_forms.h).
  const Eigen::VectorXd halfW = halfedgeCotanWeights(conn, l);
  const Eigen::VectorXd omega = jumpForm(conn, a.shift);
  const Eigen::VectorXd c = closedFormRhs(conn, halfW, omega);
  std::vector<char> pin(nV, 0);
  pin[conn.boundaryLoops()[a.outer][0]] = 1;  // g is defined up to a constant
  a.g = solver.solve(pin, Eigen::VectorXd::Zero(nV), c);
  for (int h = 0; h < conn.nInteriorHalfedges(); ++h) {
    const double d = a.g[conn.tipVertex(h)] - a.g[conn.tailVertex(h)] + omega[h];
    a.eg += halfW[h] * d * d;
  }
  if (!(a.ef > 0 && a.eg > 0) || !std::isfinite(a.ef) || !std::isfinite(a.eg))
    throw NumericalError("annulus: harmonic energies are not positive and finite");
  a.stats = solver.stats();
  return a;
}

}  // namespace

AnnulusResult computeAnnulusModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const AnnulusOptions& options) {
  const TopologyInfo info = analyzeTopology(mesh, conn);
  requireGenusZeroWithLoops(info, 2, "the annulus module");
  // Outer = longer loop in 3D (info.loops is sorted by length).
  const int outer = conn.boundaryLoopOf(info.loops[0].vertices[0]);

  AnnulusResult r;
  Eigen::MatrixX3d V = mesh.V;
  Eigen::MatrixX3i F = mesh.F;
  AnnulusSolve s = solveAnnulus(conn, V, outer, options.cutStartVertex);
  r.solver += s.stats;
  auto relativeWidth = [](const AnnulusSolve& x) {
    return (std::exp(-kTwoPi / x.ef) - std::exp(-kTwoPi * x.eg)) / std::exp(-kTwoPi * std::sqrt(x.eg / x.ef));
  };
  std::unique_ptr<SurfaceMesh> refined;
  while (options.refineTolerance > 0 && relativeWidth(s) > options.refineTolerance) {
    Eigen::MatrixX3d V2 = V;
    Eigen::MatrixX3i F2 = F;
    subdivideMidpoint(V2, F2);
    if (V2.rows() > options.maxVertices) {
      r.refinementLimited = true;
      break;
    }
    V = std::move(V2);
    F = std::move(F2);
    refined = std::make_unique<SurfaceMesh>(F, static_cast<int>(V.rows()));
    // Loop ids follow boundary order, which subdivision preserves; find the outer loop by an old vertex.
    s = solveAnnulus(*refined, V, refined->boundaryLoopOf(info.loops[0].vertices[0]), options.cutStartVertex);
    r.solver += s.stats;
    ++r.refinementRounds;
  }
  const SurfaceMesh& finalConn = refined ? *refined : conn;

  r.energyF = s.ef;
  r.energyG = s.eg;
  r.bounds = {std::exp(-kTwoPi * s.eg * (1 + kRoundingMargin)), std::exp(-kTwoPi / (s.ef * (1 + kRoundingMargin)))};
  const double logModulus = kTwoPi * std::sqrt(s.eg / s.ef);  // −log r
  r.module = std::exp(-logModulus);
  r.outerLoop = s.outer;
  r.innerLoop = s.inner;
  r.cut = s.cut;

  // Orientation: z = exp(−(−log r) f + 2π i σ g); pick σ so that the image of the (counter-clockwise) faces
  // is counter-clockwise. Corner values use the cut shifts, so faces along the cut are mapped consistently.
  auto image = [&](int h, double sigma) {
    const int v = finalConn.tailVertex(h);
    return std::exp(std::complex<double>(-logModulus * s.f[v], kTwoPi * sigma * (s.g[v] + s.shift[h])));
  };
  double orientation = 0;
  for (int fc = 0; fc < finalConn.nFaces(); ++fc) {
    const auto z0 = image(3 * fc, 1), z1 = image(3 * fc + 1, 1), z2 = image(3 * fc + 2, 1);
    orientation += std::imag(std::conj(z1 - z0) * (z2 - z0));
  }
  const double sigma = orientation >= 0 ? 1.0 : -1.0;
  if (sigma < 0) s.g = -s.g;
  r.f = std::move(s.f);
  r.g = std::move(s.g);
  r.map.V = std::move(V);
  r.map.F = std::move(F);
  r.map.uv.resize(r.f.size(), 2);
  for (Eigen::Index v = 0; v < r.f.size(); ++v) {
    const auto z = std::exp(std::complex<double>(-logModulus * r.f[v], kTwoPi * r.g[v]));
    r.map.uv.row(v) << z.real(), z.imag();
  }
  return r;
}

}  // namespace conformod
