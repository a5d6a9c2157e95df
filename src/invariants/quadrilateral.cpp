#include "conformod/invariants/quadrilateral.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/topology.h"
#include "conformod/solve/iterative_harmonic.h"
#include "conformod/solve/lagrange_elements.h"
#include "conformod/solve/lagrange_prolongation.h"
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

/// Fraction of the tolerated relative gap each corner's singular part may keep after grading.
constexpr double kGradingShare = 0.1;

/// Each iterative solve stops when its estimated relative energy excess is below this fraction of its round's
/// tolerance (conjugateGradientForTolerance). The two excesses add to the bracket's width, at most 8 % of the
/// tolerance on top of the gap the last round aims at (kLastRoundAim, below); warm-started solves stop below their
/// target, and on the SC quadrilaterals the final widths moved by < 1 % from those at 1 %, with 9-10 % fewer
/// iterations.
constexpr double kSolveShareOfTolerance = 0.04;

struct QuadSolve {
  Eigen::VectorXd f1, f2;  // #dofs
  Interval e1, e2;         // enclosures, or (not `enclosed`) the energies computed in floating point
  double relativeWidth = 0;
  bool enclosed = false;
  FactorizationStats stats;
};

/// Starting points of a round's iterative solves: the previous round's f1 and f2 on the refined mesh (#dofs each;
/// empty: start from 0).
struct QuadStart {
  Eigen::VectorXd f1, f2;
};

double midpoint(const Interval& x) { return 0.5 * (x.lo + x.hi); }

/// The bracket's relative width with no discretization gap left and the energies at their enclosures' midpoints: half
/// of the two enclosures' relative widths (outward rounding of coordinates, cotangents and sums; docs/math.md,
/// Rigorous bounds). Refinement shrinks the gap, not this; it grows slowly with the faces and the corners' grading.
double roundingFloor(const Interval& e1, const Interval& e2) {
  return 0.5 * (e1.width() / e1.lo + e2.width() / e2.lo);
}

/// Sets q's energies and width: rigorous enclosures (docs/math.md, Rigorous bounds), or from the energies computed in
/// floating point (`pointEnergies`: E(f1), E(f2)), which a round whose width is far above the tolerance reports
/// instead (it cannot be the last; its enclosure would cost as much as its solves).
void setEnergies(QuadSolve& q, const SurfaceMesh& conn, const Eigen::MatrixX3d& V, int order, const ExactSurface& exact,
                 const std::array<double, 2>* pointEnergies) {
  if (pointEnergies) {
    q.e1 = {(*pointEnergies)[0], (*pointEnergies)[0]};
    q.e2 = {(*pointEnergies)[1], (*pointEnergies)[1]};
  } else {
    const std::vector<Interval> energies = dirichletEnergyEnclosures(conn, V, order, {&q.f1, &q.f2}, nullptr, &exact);
    q.e1 = energies[0];
    q.e2 = energies[1];
  }
  q.enclosed = !pointEnergies;
  if (!(q.e1.lo > 0 && q.e2.lo > 0) || !std::isfinite(q.e1.hi) || !std::isfinite(q.e2.hi))
    throw NumericalError("quadrilateral: harmonic energies are not positive and finite");
  q.relativeWidth = quadrilateralModuleBounds(q.e1, q.e2).width() / quadrilateralModuleValue(q.e1, q.e2);
}

QuadSolve solveQuadrilateral(const SurfaceMesh& conn, const Eigen::VectorXd& lengths,
                             const std::array<int, 4>& corners, int order, LinearSolver choice, double refineTolerance,
                             const QuadStart& start) {
  const CornerWalk walk = cornerWalk(conn, corners);
  LagrangeHarmonicSolver solver(conn, lengths, order, choice,
                                conjugateGradientForTolerance(refineTolerance, kSolveShareOfTolerance));
  const int nV = conn.nVertices();
  auto solveWith = [&](int zeroFrom, int zeroTo, int oneFrom, int oneTo, const Eigen::VectorXd& from) {
    std::vector<char> fixed(nV, 0);
    Eigen::VectorXd values = Eigen::VectorXd::Zero(nV);
    markArc(walk, zeroFrom, zeroTo, 0.0, fixed, values);
    markArc(walk, oneFrom, oneTo, 1.0, fixed, values);
    extendDirichletData(conn, order, fixed, values);
    return solver.solve(fixed, std::move(values), Eigen::VectorXd(), 0, from.size() ? &from : nullptr);
  };
  QuadSolve q;
  q.f1 = solveWith(0, 1, 2, 3, start.f1);  // 0 on γ1 = p1 → p2, 1 on γ3 = p3 → p4
  q.f2 = solveWith(1, 2, 3, 0, start.f2);  // 0 on γ2 = p2 → p3, 1 on γ4 = p4 → p1
  q.stats = solver.stats();
  return q;
}

/// The corner singularity of the module's harmonic functions: near a corner of interior angle α the conformal map
/// onto the rectangle (angle π/2 there) behaves like z^γ, γ = π/(2α), so f1, f2 ~ r^γ.
struct CornerSingularity {
  int vertex = -1;
  double exponent = 1;   ///< γ
  double relativeSize = 0;  ///< the corner's longest edge over the square root of the surface area
};

std::array<CornerSingularity, 4> cornerSingularities(const SurfaceMesh& conn, const Eigen::VectorXd& lengths,
                                                     const std::array<int, 4>& corners) {
  const Eigen::VectorXd angles = cornerAnglesOpposite(conn, lengths);
  const double area = faceAreas(conn, lengths).sum();
  std::array<CornerSingularity, 4> s{};
  for (int k = 0; k < 4; ++k) {
    double alpha = 0, h = 0;
    for (int out : conn.outgoingHalfedges(corners[k])) {
      h = std::max(h, lengths[conn.edge(out)]);
      if (conn.face(out) >= 0) alpha += angles[conn.next(out)];  // the angle at tail(out), opposite next(out)
    }
    s[k] = {corners[k], alpha > 0 ? std::numbers::pi / (2 * alpha) : 1.0, h / std::sqrt(area)};
  }
  return s;
}

/// Mesh-size halvings that bring the corner's share of the relative gap below the tolerance before the first
/// solve: per element of relative size ρ at the corner, the energy missed is about C·ρ^(2γ) (C ≈ 1 measured on
/// the face scan and the SC quadrilaterals; over-refining a corner costs only some twenty vertices per level).
std::vector<GradedVertex> aPrioriGrading(const std::array<CornerSingularity, 4>& singular, double tolerance,
                                         int order) {
  std::vector<GradedVertex> graded;
  // Beyond γ = order the singular part converges at least as fast as the smooth one: no grading.
  for (const CornerSingularity& s : singular) {
    const double halvings = std::log2(std::pow(s.relativeSize, 2 * s.exponent) / (kGradingShare * tolerance)) /
                            (2 * s.exponent);
    graded.push_back({s.vertex, s.exponent < order ? std::clamp(static_cast<int>(std::ceil(halvings)), 0, 40) : 0});
  }
  return graded;
}

/// Halvings at each corner that bring its measured defect, assumed to shrink by 2^(−2γ) per halving, down to
/// kGradingShare · `reduction` of its present value (the rest of the gap is left to the Dörfler marking).
std::vector<GradedVertex> predictedGrading(const AdaptiveMesh& refined, const Eigen::VectorXd& defect,
                                           const std::array<CornerSingularity, 4>& singular, double reduction) {
  std::vector<GradedVertex> graded;
  const double total = defect.sum();
  for (const CornerSingularity& s : singular) {
    double atCorner = 0;  // the corner's one-ring carries a fraction 1 − 2^(−2γ) of its graded part
    for (int out : refined.conn().outgoingHalfedges(s.vertex))
      if (refined.conn().face(out) >= 0) atCorner += defect[refined.conn().face(out)];
    const double share = atCorner / (1 - std::exp2(-2 * s.exponent)) / total;
    const double halvings = std::log2(share / (kGradingShare * reduction)) / (2 * s.exponent);
    graded.push_back({s.vertex, std::clamp(static_cast<int>(std::ceil(halvings)) - 1, 0, 40)});
  }
  return graded;
}

/// A round whose width, from the energies computed in floating point, is above this many tolerances reports that
/// width instead of enclosing its energies: it is not the last round (the enclosed width differs from it by rounding,
/// ~1e-13), and its enclosure cost as much as its iterative solves.
constexpr double kEnclosedFromTolerances = 2.0;

/// Refinement stops (refinementLimited) as soon as the tolerance is predicted to need more than this many times the
/// unknowns the vertex limit allows (dofsForTolerance): the rounds up to the limit would take minutes and gigabytes
/// to reach the same answer (7+5i to 5e-13: 136 s and 5.6 GB to a width of 1.7x the tolerance).
constexpr double kBeyondTheLimit = 1.0;

/// From this many unknowns on, a round that starts from the previous round's solution is solved iteratively under
/// LinearSolver::Auto (below, a factorization costs no more: measured on the SC quadrilaterals at 6K-60K P2 dofs).
constexpr int kWarmStartDofs = 20'000;

/// Aim of the round expected to be the last: this fraction of the tolerance, so that a round that falls a little
/// short of its prediction still reaches the tolerance.
constexpr double kLastRoundAim = 0.9;

/// The largest Dörfler fraction of a round that is to be the last: nearly every face with a defect, so that one round
/// of up to ~4x the unknowns replaces two (the model below then predicts a reduction of up to ~10).
constexpr double kLastRoundMaxTheta = 0.97;

/// The Dörfler fraction of a round: options.dorflerTheta, unless the tolerance is more than that round but at most
/// one round of kLastRoundMaxTheta away: then the fraction that brings the bracket to kLastRoundAim · tolerance, so
/// that one larger round replaces two. Model: the defect of a refined face shrinks by 2^(−2·order) (one halving of h),
/// the rest stays, and the rounding floor stays. (It is optimistic on scans, whose cone vertices make every face
/// singular, so it never makes a round smaller than options.dorflerTheta.)
double roundDorflerFraction(double width, double floor, double tolerance, int order, double maxTheta) {
  const double aim = kLastRoundAim * tolerance - floor;
  if (!(aim > 0) || width - floor <= aim) return maxTheta;
  const double theta = (1 - aim / (width - floor)) / (1 - std::exp2(-2.0 * order));
  return theta > maxTheta && theta <= kLastRoundMaxTheta ? theta : maxTheta;
}

/// Tolerance the iterative solves of a round stop at (kSolveShareOfTolerance of it): the final one, or
/// half of the width the round is predicted to reach (the previous width × (previous dofs / dofs)^order), whichever
/// is larger; a solve more exact than its round's bracket only costs iterations.
double roundSolveTolerance(const std::vector<RefinementStep>& history, int dofs, int order, double tolerance) {
  if (tolerance <= 0 || history.empty()) return tolerance;
  const RefinementStep& previous = history.back();
  const double predicted = previous.relativeWidth * std::pow(static_cast<double>(previous.dofs) / dofs, order);
  return std::max(tolerance, 0.5 * predicted);
}

/// The unknowns at which the gap above the rounding floor (width − floor) would reach tolerance − floor, shrinking
/// like dofs^(−p) from the last round: p the larger of the element order and the exponent the last two rounds
/// showed (the optimistic one, so that only a tolerance clearly out of reach is given up). 0 before two rounds.
double dofsForTolerance(const std::vector<RefinementStep>& history, double floor, double tolerance, int order) {
  if (history.size() < 2 || !(tolerance > floor)) return 0;
  const RefinementStep &previous = history[history.size() - 2], &now = history.back();
  const double gap = now.relativeWidth - floor, previousGap = previous.relativeWidth - floor;
  if (!(gap > 0 && previousGap > gap && now.dofs > previous.dofs)) return 0;
  const double observed = std::log(previousGap / gap) / std::log(static_cast<double>(now.dofs) / previous.dofs);
  return now.dofs * std::pow(gap / (tolerance - floor), 1 / std::max<double>(order, observed));
}

}  // namespace

Interval quadrilateralModuleBounds(const Interval& e1, const Interval& e2) {
  // mutant quad-lower-rounding [^(BracketRounding|Quadrilateral)\.]: "roundedDown(1 / e1.hi)" -> "1 / e1.hi"
  // mutant quad-upper-1e-4-too-narrow [^(BracketRounding|Quadrilateral)\.]: "e2.hi}" -> "e2.hi * (1 - 1e-4)}"
  return {roundedDown(1 / e1.hi), e2.hi};
}

double quadrilateralModuleValue(const Interval& e1, const Interval& e2) {
  // mutant quad-one-sided-value [^(BracketValue|Quadrilateral)\.]: "std::sqrt(midpoint(e2) / midpoint(e1))" -> "midpoint(e2)"
  return std::sqrt(midpoint(e2) / midpoint(e1));
}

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
    throw TopologyError("automatic corners need exactly one boundary loop; this mesh has " +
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
  AdaptiveMesh refined(mesh.V, mesh.F, conn);
  // Energies are enclosed on the input surface: refined faces by their exact barycentric corners.
  const ExactSurface exact{&mesh.V, &conn.faces(), &refined.origin()};
  const std::array<CornerSingularity, 4> singular = cornerSingularities(conn, edgeLengths(conn, mesh.V), corners);
  if (options.refineTolerance > 0) {
    // Within --max-vertices: when the predicted grading does not fit, halve its levels until it does.
    std::vector<GradedVertex> graded = aPrioriGrading(singular, options.refineTolerance, options.order);
    for (;;) {
      bool any = false;
      for (const GradedVertex& g : graded) any = any || g.levels > 0;
      if (!any || refined.refine({}, graded, options.maxVertices)) break;
      for (GradedVertex& g : graded) g.levels /= 2;
    }
    for (int k = 0; k < 4; ++k) r.cornerGradingLevels[k] = graded[k].levels;
  }
  QuadSolve last;
  QuadStart start;
  for (;;) {
    const Eigen::VectorXd lengths = edgeLengths(refined.conn(), refined.V());
    // Rounds after the first start next to their answer (the previous round's), where a few conjugate-gradient steps
    // beat a factorization once the mesh is not small: auto takes the iterative solver there.
    const int dofs = lagrangeDofCount(refined.conn(), options.order);
    const LinearSolver choice = options.solver == LinearSolver::Auto && start.f1.size() && dofs >= kWarmStartDofs
                                    ? LinearSolver::Iterative
                                    : options.solver;
    QuadSolve q =
        solveQuadrilateral(refined.conn(), lengths, corners, options.order, choice,
                           roundSolveTolerance(r.refinementHistory, dofs, options.order, options.refineTolerance), start);
    r.solver += q.stats;
    const FacePairIntegrals pairs = facePairIntegrals(refined.conn(), lengths, options.order, q.f2, q.f1);
    const std::array<double, 2> pointEnergies{pairs.bb.sum(), pairs.aa.sum()};  // E(f1), E(f2)
    const Interval point1{pointEnergies[0], pointEnergies[0]}, point2{pointEnergies[1], pointEnergies[1]};
    const bool farAbove = options.refineTolerance > 0 && !r.refinementHistory.empty() &&
                          quadrilateralModuleBounds(point1, point2).width() >
                              kEnclosedFromTolerances * options.refineTolerance *
                                  quadrilateralModuleValue(point1, point2);
    setEnergies(q, refined.conn(), refined.V(), options.order, exact, farAbove ? &pointEnergies : nullptr);
    // The defect of f2 + i·λ·f1 per face: where the bracket's gap lives.
    const Eigen::VectorXd defect = pairs.defect(quadrilateralModuleValue(q.e1, q.e2));
    r.refinementHistory.push_back({static_cast<int>(refined.V().rows()), static_cast<int>(q.f1.size()),
                                   q.relativeWidth, defect.sum()});
    last = std::move(q);
    if (last.enclosed) r.roundingFloor = roundingFloor(last.e1, last.e2);
    if (!(options.refineTolerance > 0 && last.relativeWidth > options.refineTolerance)) break;
    if (last.enclosed && options.refineTolerance < r.roundingFloor) {  // no refinement can reach it: say so now
      r.belowRoundingFloor = true;
      break;
    }
    r.predictedDofs = dofsForTolerance(r.refinementHistory, r.roundingFloor, options.refineTolerance, options.order);
    if (r.predictedDofs > kBeyondTheLimit * options.maxVertices * dofs / static_cast<double>(refined.V().rows())) {
      r.refinementLimited = true;  // the vertex limit would stop it later, after most of the time and memory
      break;
    }
    r.predictedDofs = 0;
    std::vector<GradedVertex> graded =
        predictedGrading(refined, defect, singular, options.refineTolerance / last.relativeWidth);
    const std::vector<char> marked =
        dorflerMarking(defect, roundDorflerFraction(last.relativeWidth, r.roundingFloor, options.refineTolerance,
                                                    options.order, options.dorflerTheta));
    const bool warmStart = options.solver != LinearSolver::Direct;  // the next round's solves start from f1, f2
    const Eigen::MatrixXd f1Nodes =
        warmStart ? faceNodeValues(refined.conn(), options.order, last.f1) : Eigen::MatrixXd();
    const Eigen::MatrixXd f2Nodes =
        warmStart ? faceNodeValues(refined.conn(), options.order, last.f2) : Eigen::MatrixXd();
    if (!refined.refine(marked, graded, options.maxVertices)) {
      graded.clear();  // near the limit: the marked faces alone may still fit
      if (!refined.refine(marked, graded, options.maxVertices)) {
        r.refinementLimited = true;
        break;
      }
      graded.assign(4, GradedVertex{});
    }
    for (int k = 0; k < 4; ++k) r.cornerGradingLevels[k] += graded[k].levels;
    ++r.refinementRounds;
    if (warmStart) {
      start.f1 = prolongToRefinement(f1Nodes, options.order, refined.conn(), refined.step());
      start.f2 = prolongToRefinement(f2Nodes, options.order, refined.conn(), refined.step());
    }
  }
  if (!last.enclosed) {  // stopped by the vertex limit after a round far above the tolerance
    setEnergies(last, refined.conn(), refined.V(), options.order, exact, nullptr);
    r.refinementHistory.back().relativeWidth = last.relativeWidth;
    r.roundingFloor = roundingFloor(last.e1, last.e2);
  }
  const QuadSolve& q = last;
  r.energyF1Bounds = q.e1;
  r.energyF2Bounds = q.e2;
  r.energyF1 = midpoint(q.e1);
  r.energyF2 = midpoint(q.e2);
  r.bounds = quadrilateralModuleBounds(q.e1, q.e2);
  r.module = quadrilateralModuleValue(q.e1, q.e2);
  r.dofs = static_cast<int>(q.f1.size());
  const Eigen::Index nV = refined.V().rows();
  r.f1 = q.f1.head(nV);
  r.f2 = q.f2.head(nV);
  r.map.V = refined.V();
  r.map.F = refined.F();
  r.map.uv.resize(nV, 2);
  r.map.uv.col(0) = 1.0 - r.f2.array();
  r.map.uv.col(1) = r.module * r.f1.array();
  return r;
}

}  // namespace conformod
