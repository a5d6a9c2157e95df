#include "conformod/invariants/annulus.h"

#include <cmath>
#include <complex>
#include <algorithm>
#include <functional>
#include <limits>
#include <numbers>
#include <queue>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/cut_forms.h"
#include "conformod/mesh/topology.h"
#include "conformod/solve/iterative_harmonic.h"
#include "conformod/solve/lagrange_elements.h"
#include "conformod/solve/outward_rounding.h"
#include "conformod/mesh/refinement.h"

namespace conformod {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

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
  Eigen::VectorXd f, g;  // #dofs
  Interval ef, eg;
  Interval bounds;
  double module = 0;
  std::vector<int> cut;
  CutShifts shifts;
  int outer = -1, inner = -1;
  FactorizationStats stats;
};

double midpoint(const Interval& x) { return 0.5 * (x.lo + x.hi); }

AnnulusSolve solveAnnulus(const SurfaceMesh& conn, const Eigen::MatrixX3d& V, const Eigen::VectorXd& l, int outerLoop,
                          int cutStart, int order, LinearSolver choice, const ExactSurface& exact,
                          double refineTolerance) {
  AnnulusSolve a;
  a.outer = outerLoop;
  a.inner = 1 - outerLoop;
  LagrangeHarmonicSolver solver(conn, l, order, choice, conjugateGradientForTolerance(refineTolerance));
  const int nV = conn.nVertices();
  {
    std::vector<char> fixed(nV, 0);
    Eigen::VectorXd values = Eigen::VectorXd::Zero(nV);
    for (int v : conn.boundaryLoops()[a.outer]) fixed[v] = 1;
    for (int v : conn.boundaryLoops()[a.inner]) fixed[v] = 1, values[v] = 1;
    extendDirichletData(conn, order, fixed, values);
    a.f = solver.solve(fixed, std::move(values));
    a.ef = dirichletEnergyEnclosure(conn, V, order, a.f, nullptr, &exact);
  }
  a.cut = shortestCut(conn, l, a.outer, a.inner, cutStart);
  a.shifts.corner = cutShifts(conn, a.cut, /*closed=*/false);
  // Minimise the energy of g + σ (σ: the face-local shifts, jump 1 across the cut): K g = −c, c = Σ_T K_T σ_T.
  const int n = lagrangeDofCount(conn, order);
  std::vector<char> pin(n, 0);
  pin[conn.boundaryLoops()[a.outer][0]] = 1;  // g is defined up to a constant
  // The iterative solver stops relative to the energy, which includes the shifts' own σᵀKσ.
  const double shiftEnergy =
      solver.iterative()
          ? midpoint(dirichletEnergyEnclosure(conn, V, order, Eigen::VectorXd::Zero(n), &a.shifts, &exact))
          : 0.0;
  a.g = solver.solve(pin, Eigen::VectorXd::Zero(n), cutShiftLoad(conn, l, order, a.shifts), shiftEnergy);
  a.eg = dirichletEnergyEnclosure(conn, V, order, a.g, &a.shifts, &exact);
  if (!(a.ef.lo > 0 && a.eg.lo > 0) || !std::isfinite(a.ef.hi) || !std::isfinite(a.eg.hi))
    throw NumericalError("annulus: harmonic energies are not positive and finite");
  a.bounds = annulusModuleBounds(a.ef, a.eg);
  a.module = std::exp(-kTwoPi * annulusConjugateScale(a.ef, a.eg));
  a.stats = solver.stats();
  return a;
}

}  // namespace

Interval annulusModuleBounds(const Interval& ef, const Interval& eg) {
  // r >= exp(−2π E(g)) and r <= exp(−2π / E(f)) for any upper bounds of the discrete energies.
  const Interval twoPi = twoPiEnclosure();
  // mutant annulus-lower-argument-unenclosed [^(BracketRounding|Annulus)\.]: "-roundedUp(twoPi.hi * eg.hi)" -> "-(kTwoPi * eg.hi)"
  // mutant annulus-upper-argument-unenclosed [^(BracketRounding|Annulus)\.]: "-roundedDown(twoPi.lo / ef.hi)" -> "-(kTwoPi / ef.hi)"
  // mutant annulus-lower-exp-rounding [^(BracketRounding|Annulus)\.]: "expDown(-roundedUp" -> "std::exp(-roundedUp"
  // mutant annulus-upper-exp-rounding [^(BracketRounding|Annulus)\.]: "expUp(-roundedDown" -> "std::exp(-roundedDown"
  return {expDown(-roundedUp(twoPi.hi * eg.hi)), expUp(-roundedDown(twoPi.lo / ef.hi))};
}

double annulusConjugateScale(const Interval& ef, const Interval& eg) {
  // mutant annulus-one-sided-value [^(BracketValue|Annulus)\.]: "std::sqrt(midpoint(eg) / midpoint(ef))" -> "midpoint(eg)"
  return std::sqrt(midpoint(eg) / midpoint(ef));
}

AnnulusResult computeAnnulusModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const AnnulusOptions& options) {
  return computeAnnulusModule(mesh, conn, analyzeTopology(mesh, conn), options);
}

AnnulusResult computeAnnulusModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const TopologyInfo& info,
                                   const AnnulusOptions& options) {
  requireGenusZeroWithLoops(info, 2, "the annulus module");
  AnnulusResult r;
  r.order = options.order;
  AdaptiveMesh refined(mesh.V, mesh.F, conn);
  // Energies are enclosed on the input surface: refined faces by their exact barycentric corners.
  const ExactSurface exact{&mesh.V, &conn.faces(), &refined.origin()};
  AnnulusSolve s;
  for (;;) {
    const Eigen::VectorXd lengths = edgeLengths(refined.conn(), refined.V());
    // Loop ids follow boundary order, which refinement preserves; find the outer loop (the longer in 3D: info.loops
    // is sorted by length) by an old vertex.
    s = solveAnnulus(refined.conn(), refined.V(), lengths, refined.conn().boundaryLoopOf(info.loops[0].vertices[0]),
                     options.cutStartVertex, options.order, options.solver, exact, options.refineTolerance);
    r.solver += s.stats;
    const double relativeWidth = s.bounds.width() / s.module;
    // The defect of h·f + i·g per face (h = −log r / 2π): where the bracket's gap lives.
    const double h = annulusConjugateScale(s.ef, s.eg);
    const Eigen::VectorXd defect =
        facePairIntegrals(refined.conn(), lengths, options.order, s.g, s.f, &s.shifts).defect(h);
    r.refinementHistory.push_back({static_cast<int>(refined.V().rows()), static_cast<int>(s.f.size()), relativeWidth,
                                   defect.sum()});
    if (!(options.refineTolerance > 0 && relativeWidth > options.refineTolerance)) break;
    if (!refined.refine(dorflerMarking(defect, options.dorflerTheta), {}, options.maxVertices)) {
      r.refinementLimited = true;
      break;
    }
    ++r.refinementRounds;
  }
  const SurfaceMesh& finalConn = refined.conn();

  r.energyFBounds = s.ef;
  r.energyGBounds = s.eg;
  r.energyF = midpoint(s.ef);
  r.energyG = midpoint(s.eg);
  r.bounds = s.bounds;
  r.module = s.module;
  const double logModulus = kTwoPi * annulusConjugateScale(s.ef, s.eg);  // −log r
  r.dofs = static_cast<int>(s.f.size());
  r.outerLoop = s.outer;
  r.innerLoop = s.inner;
  r.cut = s.cut;

  // Orientation: z = exp(−(−log r) f + 2π i σ g); pick σ so that the image of the (counter-clockwise) faces
  // is counter-clockwise. Corner values use the cut shifts, so faces along the cut are mapped consistently.
  auto image = [&](int h, double sigma) {
    const int v = finalConn.tailVertex(h);
    return std::exp(std::complex<double>(-logModulus * s.f[v], kTwoPi * sigma * (s.g[v] + s.shifts.corner[h])));
  };
  double orientation = 0;
  for (int fc = 0; fc < finalConn.nFaces(); ++fc) {
    const auto z0 = image(3 * fc, 1), z1 = image(3 * fc + 1, 1), z2 = image(3 * fc + 2, 1);
    orientation += std::imag(std::conj(z1 - z0) * (z2 - z0));
  }
  const double sigma = orientation >= 0 ? 1.0 : -1.0;
  if (sigma < 0) s.g = -s.g;
  const Eigen::Index nV = refined.V().rows();
  r.f = s.f.head(nV);
  r.g = s.g.head(nV);
  r.map.V = refined.V();
  r.map.F = refined.F();
  r.map.uv.resize(r.f.size(), 2);
  for (Eigen::Index v = 0; v < r.f.size(); ++v) {
    const auto z = std::exp(std::complex<double>(-logModulus * r.f[v], kTwoPi * r.g[v]));
    r.map.uv.row(v) << z.real(), z.imag();
  }
  return r;
}

}  // namespace conformod
