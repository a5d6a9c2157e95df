#include "conformod/invariants/circle_domain.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <future>
#include <optional>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/error_estimate.h"
#include "conformod/invariants/estimate_stop_rule.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/topology.h"
#include "conformod/solve/harmonic.h"
#include "conformod/solve/solver_tuning.h"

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

/// Largest number of tied labellings compared (7! : seven mutually tied loops).
constexpr long long kMaxTieCandidates = 5040;

struct LoopHyperbolicLengths {
  std::vector<double> value;   ///< per SurfaceMesh loop
  HyperbolicMetricResult coarse;
  double seconds = 0;
  bool delaunayStart = false;  ///< the input triangulation stalled: solved on its intrinsic Delaunay triangulation
};

/// Hyperbolic boundary lengths of the mesh.
LoopHyperbolicLengths hyperbolicLoopLengths(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                            HyperbolicFlowOptions& ho) {
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<HyperbolicMetricResult> coarse;
  try {
    coarse = hyperbolicMetric(conn, edgeLengths(conn, mesh.V), ho);
  } catch (const NumericalError&) {
    // Sliver triangles can stall the fixed-triangulation flow: retry on the intrinsic Delaunay triangulation.
    ho.intrinsicDelaunayStart = true;
    coarse = hyperbolicMetric(conn, edgeLengths(conn, mesh.V), ho);
  }
  LoopHyperbolicLengths out{{}, std::move(*coarse), 0, ho.intrinsicDelaunayStart};
  out.value = out.coarse.loopLengths;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

struct FineHyperbolicLengths {
  std::vector<double> uncertainty;  ///< per SurfaceMesh loop of the coarse mesh
  HyperbolicFlowStats stats;
  double seconds = 0;
};

/// The Richardson error of the coarse lengths from a second solve on the estimate's fine mesh (old vertices keep
/// their ids, so each loop is found by its first vertex), started from the coarse solution prolonged
/// (prolongToSubdivision) and stopped once its lengths are converged far below their difference to the coarse ones
/// (estimate_stop_rule.h). The solution does not depend on the start (hyperbolic_flow.h: flat ears settled).
FineHyperbolicLengths fineHyperbolicLengths(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                            const LoopHyperbolicLengths& coarse, HyperbolicFlowOptions ho,
                                            const EstimateMesh& fine) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<double>& value = coarse.value;
  ho.initialU = prolongToSubdivision(coarse.coarse.u, mesh, fine.mesh);
  ho.initialRelativeShift = coarse.coarse.stats.relativeShift;
  std::vector<int> fineLoop(value.size());
  for (std::size_t li = 0; li < value.size(); ++li) fineLoop[li] = fine.conn.boundaryLoopOf(conn.boundaryLoops()[li].front());
  const Eigen::VectorXd fineLengths = edgeLengths(fine.conn, fine.mesh.V);
  auto rule = std::make_shared<EstimateStopRule>(value);
  ho.acceptEarly = [rule, &fine, &fineLengths, &fineLoop](const Eigen::VectorXd& u, double error) {
    if (!rule->worthChecking(error)) return false;
    const std::vector<double> all = hyperbolicLoopLengths(fine.conn, fineLengths, u);
    std::vector<double> x;
    for (int fl : fineLoop) x.push_back(all[fl]);
    return rule->converged(x, error);
  };
  const HyperbolicMetricResult r = solveOnSubdivision([&] { return hyperbolicMetric(fine.conn, fineLengths, ho); }, fine);
  FineHyperbolicLengths out;
  out.stats = r.stats;
  for (std::size_t li = 0; li < value.size(); ++li)
    out.uncertainty.push_back(richardson(value[li], r.loopLengths[fineLoop[li]], kHyperbolicLengthErrorOrder).coarseError);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

/// Role assignment: position 0 outer, 1 concentric, 2 axis, then free; entries are SurfaceMesh loop indices.
using Labelling = std::vector<int>;

/// The invariant vector of a labelling, from the circles of one layout (loop `layoutOuter` is the unit circle,
/// `circleOf[li]` the fitted circle of every other loop): other outer loops by a Möbius re-normalization.
std::vector<double> invariantsOf(const Labelling& lab, int layoutOuter, const std::vector<Circle>& circleOf) {
  const int n = static_cast<int>(circleOf.size());
  std::vector<int> innerLoops;
  std::vector<Circle> inner;
  for (int li = 0; li < n; ++li)
    if (li != layoutOuter) {
      innerLoops.push_back(li);
      inner.push_back(circleOf[li]);
    }
  if (lab[0] != layoutOuter) {
    const int k = static_cast<int>(std::find(innerLoops.begin(), innerLoops.end(), lab[0]) - innerLoops.begin());
    inner = withInnerCircleAsOuter(inner, k);
    innerLoops[k] = layoutOuter;  // entry k is now the old outer circle
  }
  std::vector<int> order;
  for (std::size_t p = 1; p < lab.size(); ++p)
    order.push_back(static_cast<int>(std::find(innerLoops.begin(), innerLoops.end(), lab[p]) - innerLoops.begin()));
  return normalizeCircleDomainInOrder(inner, order).invariants;
}

double roundness(const std::vector<Complex>& z, const Circle& c) {
  double dev = 0;
  for (const Complex& p : z) dev = std::max(dev, std::abs(std::abs(p - c.center) - c.radius));
  return dev;
}

std::vector<Complex> loopPoints(const std::vector<int>& loop, const Eigen::MatrixX2d& Q) {
  std::vector<Complex> z;
  for (int v : loop) z.emplace_back(Q(v, 0), Q(v, 1));
  return z;
}

/// The flat metric (flow triangulation and lengths) laid out with loop `outer` fitted onto the unit circle at 0.
Eigen::MatrixX2d unitDiskLayout(const IntrinsicTriangulation& tri, const Eigen::VectorXd& lengths,
                                const std::vector<std::vector<int>>& loops, int outer) {
  const Eigen::MatrixX2d P = layoutFlatMetric(tri, lengths);
  const Circle outerFit = fitCircle(loopPoints(loops[outer], P));
  Eigen::MatrixX2d Z(P.rows(), 2);
  for (int v = 0; v < P.rows(); ++v) {
    const Complex z = (Complex(P(v, 0), P(v, 1)) - outerFit.center) / outerFit.radius;
    Z(v, 0) = z.real();
    Z(v, 1) = z.imag();
  }
  return Z;
}

/// Fitted circle of every loop but `outer` (circleOf[outer] unset).
/// \throw NumericalError if one is not inside the unit circle.
std::vector<Circle> innerCircleFits(const Eigen::MatrixX2d& Z, const std::vector<std::vector<int>>& loops, int outer) {
  const int nLoops = static_cast<int>(loops.size());
  std::vector<Circle> circleOf(nLoops);
  for (int li = 0; li < nLoops; ++li)
    if (li != outer) circleOf[li] = fitCircle(loopPoints(loops[li], Z));
  for (int li = 0; li < nLoops; ++li)
    if (li != outer && !(std::abs(circleOf[li].center) + circleOf[li].radius < 1))
      throw NumericalError("circle domain: an inner circle of the layout is not inside the outer circle");
  return circleOf;
}

/// The Möbius normalisation of the inner circles (n >= 3: in the order of `labelling`; n = 2: by the roles).
struct NormalizedInner {
  std::vector<int> innerLoops;  ///< SurfaceMesh loop of each entry of the normalisation's input
  CircleDomainNormalization norm;
};
NormalizedInner normalizeInner(const std::vector<Circle>& circleOf, int outerLoop, const Labelling& labelling,
                               int concentricLoop, int axisLoop, const std::vector<int>& loopMinVertex) {
  const int nLoops = static_cast<int>(circleOf.size());
  NormalizedInner out;
  std::vector<Circle> innerCircles;
  std::vector<int> tieBreak;
  int concentricIndex = -1, axisIndex = -1;
  for (int li = 0; li < nLoops; ++li) {
    if (li == outerLoop) continue;
    if (li == concentricLoop) concentricIndex = static_cast<int>(out.innerLoops.size());
    if (li == axisLoop) axisIndex = static_cast<int>(out.innerLoops.size());
    out.innerLoops.push_back(li);
    innerCircles.push_back(circleOf[li]);
    tieBreak.push_back(loopMinVertex[li]);
  }
  if (nLoops >= 3) {
    std::vector<int> order;
    for (std::size_t p = 1; p < labelling.size(); ++p)
      order.push_back(static_cast<int>(std::find(out.innerLoops.begin(), out.innerLoops.end(), labelling[p]) -
                                       out.innerLoops.begin()));
    out.norm = normalizeCircleDomainInOrder(innerCircles, order);
  } else {
    out.norm = normalizeCircleDomain(innerCircles, concentricIndex, axisIndex, tieBreak);
  }
  return out;
}

/// Centre x, y and radius of every circle of `reference` (matched by min vertex) in a normalisation: the quantities
/// whose differences the error estimate reports.
std::vector<double> circleParameters(const NormalizedInner& n, const std::vector<CircleDomainCircle>& reference,
                                     const std::vector<int>& loopMinVertex) {
  std::vector<double> x;
  for (const CircleDomainCircle& ref : reference) {
    Circle c{0, 1};  // the outer circle, or a loop this run does not have (never: same loops)
    for (std::size_t k = 0; k < n.norm.order.size(); ++k)
      if (loopMinVertex[n.innerLoops[n.norm.order[k]]] == ref.minVertex) c = n.norm.circles[k];
    x.insert(x.end(), {c.center.real(), c.center.imag(), c.radius});
  }
  return x;
}

/// Floors of every uncertainty from the computation itself (docs/verdicts.md, "Floors"): the flow's final residual
/// times kFlowResidualFloorFactor (absolute, in units of the outer radius) and kUncertaintyFloorUlps ulps of the
/// value; the hyperbolic lengths likewise from the hyperbolic solve's final angle residual. Loops with fewer than
/// kHyperbolicLengthValidatedLoopVertices vertices are flagged, and if the domain has one, every length's
/// uncertainty is widened by kCoarseLoopWidening (circle_domain.h). Entries without an estimate (NaN) stay unknown.
void applyUncertaintyFloors(CircleDomainResult& r) {
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const bool hasCoarseLoop = std::any_of(r.circles.begin(), r.circles.end(), [](const CircleDomainCircle& c) {
    return c.nVertices < kHyperbolicLengthValidatedLoopVertices;
  });
  const double flowFloor = kFlowResidualFloorFactor * r.flow.finalCurvatureError;
  auto floored = [&](double u, double x, double residualFloor) {
    return std::isnan(u) ? u : std::max({u, residualFloor, kUncertaintyFloorUlps * eps * std::abs(x)});
  };
  for (std::size_t i = 0; i < r.invariants.size(); ++i)
    r.uncertainty[i] = floored(r.uncertainty[i], r.invariants[i], flowFloor);
  const double angleFloor = kFlowResidualFloorFactor * r.hyperbolicFlow.finalAngleError;
  for (CircleDomainCircle& c : r.circles) {
    c.centerUncertainty = {floored(c.centerUncertainty.x(), c.center.x(), flowFloor),
                           floored(c.centerUncertainty.y(), c.center.y(), flowFloor)};
    c.radiusUncertainty = floored(c.radiusUncertainty, c.radius, flowFloor);
    if (std::isnan(c.hyperbolicLength)) continue;
    c.hyperbolicLengthBelowValidatedSize = c.nVertices < kHyperbolicLengthValidatedLoopVertices;
    double u = c.hyperbolicLengthUncertainty;
    // mutant coarse-loop-unwidened [CoarseLoopUncertainty]: "if (hasCoarseLoop)" -> "if (c.hyperbolicLengthBelowValidatedSize)"
    if (hasCoarseLoop) u *= kCoarseLoopWidening;
    c.hyperbolicLengthUncertainty = floored(u, c.hyperbolicLength, angleFloor * c.hyperbolicLength);
  }
}

/// The loops of the surface and the roles the options fix (SurfaceMesh loop indices, −1 where the rule decides).
struct LoopRoles {
  std::vector<double> length;  ///< per loop: 3D length
  std::vector<int> minVertex, size;  ///< per loop: smallest input id, vertex count
  int outer = -1, concentric = -1, axis = -1;
};

/// Checks the topology and the role overrides of `options`.
/// \throw TopologyError unless genus 0, one component, >= 2 loops; InvalidRequestError for a bad override.
LoopRoles loopRoles(const TriangleMesh& mesh, const SurfaceMesh& conn, const TopologyInfo& info,
                    const CircleDomainOptions& options) {
  const int nLoops = static_cast<int>(info.loops.size());
  if (info.components != 1)
    throw TopologyError("circle domain needs one connected surface; this mesh has " +
                        std::to_string(info.components) + " components");
  if (info.genus != 0)
    throw TopologyError("circle domain needs a genus-0 surface with >= 2 boundary loops; this mesh has genus " +
                        std::to_string(info.genus) + " and " + std::to_string(nLoops) + " boundary loops");
  if (nLoops < 2)
    throw TopologyError("circle domain needs a genus-0 surface with >= 2 boundary loops; this mesh has " +
                        std::to_string(nLoops) + (nLoops == 1 ? " (a disk: use the quadrilateral module)" : ""));

  // Options name internal vertices; messages name the input id a user gave.
  auto field = [&](const char* name, int v) {
    const bool valid = v >= 0 && v < conn.nVertices();
    return RequestField{name, std::to_string(valid ? mesh.inputVertex[v] : v)};
  };
  auto loopOfVertex = [&](int v, const char* name) {
    if (v < 0 || v >= conn.nVertices()) throw InvalidRequestError(field(name, v), "vertex does not exist");
    const int loop = conn.boundaryLoopOf(v);
    if (loop < 0) throw InvalidRequestError(field(name, v), "the vertex is not on a boundary loop");
    return loop;
  };
  // Per SurfaceMesh loop: its 3D length and smallest input id (from the topology summary).
  LoopRoles r;
  r.length.resize(nLoops);
  r.minVertex.resize(nLoops);
  r.size.resize(nLoops);
  for (const BoundaryLoop& bl : info.loops) {
    const int li = conn.boundaryLoopOf(bl.vertices.front());
    r.length[li] = bl.length;
    r.minVertex[li] = bl.minVertex;
    r.size[li] = static_cast<int>(bl.vertices.size());
  }
  r.outer = options.outerVertex >= 0 ? loopOfVertex(options.outerVertex, "outer_vertex") : -1;
  if (options.concentricVertex >= 0) {
    r.concentric = loopOfVertex(options.concentricVertex, "concentric_vertex");
    if (r.concentric == r.outer)
      throw InvalidRequestError(field("concentric_vertex", options.concentricVertex),
                                "the vertex is on the outer loop; pick an inner loop");
  }
  if (options.axisVertex >= 0) {
    const RequestField axis = field("axis_vertex", options.axisVertex);
    r.axis = loopOfVertex(options.axisVertex, "axis_vertex");
    if (r.axis == r.outer) throw InvalidRequestError(axis, "the vertex is on the outer loop; pick an inner loop");
    if (r.axis == r.concentric)
      throw InvalidRequestError(axis, "the vertex is on the concentric loop; pick another inner loop");
    if (nLoops < 3) throw InvalidRequestError(axis, "needs at least 3 boundary loops");
  }
  return r;
}

/// The rule's labelling before the flow (circle_domain.h): for n >= 3 the loops without an override by decreasing
/// hyperbolic length (the coarse hyperbolic solve), overrides in their positions.
struct RuleLabelling {
  std::optional<LoopHyperbolicLengths> hyperbolic;
  Labelling base;         ///< the rule's labelling (ties unresolved); empty for n = 2
  std::vector<int> free;  ///< n >= 3: loops without an override, by decreasing hyperbolic length (or in loop order)
  int outerLoop = -1;
  /// The options of the fine solve of the lengths' uncertainty (with the estimate), set with the coarse solve's
  /// outcome: that solve is independent of the Euclidean flow (which needs only the order of the lengths) and runs
  /// after it, where the ties need it. (A thread beside the flow was measured: more CPU and memory than the wall
  /// time it saves, bench/RESULTS.md.)
  std::optional<HyperbolicFlowOptions> fineLengthsOptions;
};

RuleLabelling ruleLabelling(const TriangleMesh& mesh, const SurfaceMesh& conn, const TopologyInfo& info,
                            const LoopRoles& roles, const CircleDomainOptions& options, CircleDomainResult& result) {
  const int nLoops = static_cast<int>(info.loops.size());
  RuleLabelling r;
  r.outerLoop = roles.outer;
  if (nLoops < 3) {
    if (r.outerLoop < 0) r.outerLoop = conn.boundaryLoopOf(info.loops.front().vertices.front());  // the longest in 3D
    return r;
  }
  for (int li = 0; li < nLoops; ++li)
    if (li != roles.outer && li != roles.concentric && li != roles.axis) r.free.push_back(li);
  if (options.hyperbolicLabelling) {
    HyperbolicFlowOptions ho;
    ho.log = options.log;
    r.hyperbolic = hyperbolicLoopLengths(mesh, conn, ho);
    if (r.hyperbolic->delaunayStart)
      result.warnings.push_back("the hyperbolic flow stalled on the input triangulation (sliver triangles); the "
                                "hyperbolic lengths come from its intrinsic Delaunay triangulation (the same "
                                "surface), so they are Möbius-invariant only up to their discretisation error");
    if (options.errorEstimate) r.fineLengthsOptions = ho;
    const auto& L = r.hyperbolic->value;
    std::stable_sort(r.free.begin(), r.free.end(), [&](int a, int b) { return L[a] > L[b]; });
  }
  r.base.assign(nLoops, -1);
  if (roles.outer >= 0) r.base[0] = roles.outer;
  if (roles.concentric >= 0) r.base[1] = roles.concentric;
  if (roles.axis >= 0) r.base[2] = roles.axis;
  std::size_t next = 0;
  for (int& slot : r.base)
    if (slot < 0) slot = r.free[next++];
  r.outerLoop = r.base[0];
  return r;
}

/// The Euclidean flow with loop `rule.outerLoop` outer. The estimate's second run (options.earlyStopReference, no
/// hyperbolic labelling) stops once the circles are converged far below their difference to the first run's
/// (EstimateStopRule); its labelling is known (no ties), so every flow state normalises like the result.
CircleFlowResult circleFlow(const TriangleMesh& mesh, const SurfaceMesh& conn, const LoopRoles& roles,
                            const RuleLabelling& rule, const CircleDomainOptions& options) {
  FlowOptions flowOptions;
  flowOptions.curvatureTolerance = options.curvatureTolerance;
  flowOptions.maxNewtonSteps = options.maxNewtonSteps;
  flowOptions.keepDelaunay = options.keepDelaunay;
  flowOptions.log = options.log;
  flowOptions.initialU = options.initialU;
  const auto& loops = conn.boundaryLoops();
  if (!options.earlyStopReference.empty() && !rule.hyperbolic) {
    std::vector<double> reference;
    for (const CircleDomainCircle& c : options.earlyStopReference)
      reference.insert(reference.end(), {c.center.x(), c.center.y(), c.radius});
    auto stop = std::make_shared<EstimateStopRule>(std::move(reference));
    flowOptions.acceptEarly = [stop, &loops, &rule, &roles, &options](const IntrinsicTriangulation& tri,
                                                                      const Eigen::VectorXd& lengths, double error) {
      if (!stop->worthChecking(error)) return false;
      const Eigen::MatrixX2d Z = unitDiskLayout(tri, lengths, loops, rule.outerLoop);
      const NormalizedInner n = normalizeInner(innerCircleFits(Z, loops, rule.outerLoop), rule.outerLoop, rule.base,
                                               roles.concentric, roles.axis, roles.minVertex);
      return stop->converged(circleParameters(n, options.earlyStopReference, roles.minVertex), error);
    };
  }
  return circleDomainFlow(conn, edgeLengths(conn, mesh.V), rule.outerLoop, flowOptions);
}

/// The outer loop the rule most likely picks, known before the hyperbolic solve that decides it (n >= 3): the
/// loop given as outer, else among the loops without a role the one of largest capacity (the Dirichlet energy of
/// the harmonic function that is 1 on it and 0 on the other loops: conformally invariant, one factorization; on the
/// five sample scans it is always the loop of longest hyperbolic length, where the longest in 3D is not on two).
/// With a second thread the flow starts on it beside that solve (computeCircleDomain), and is redone on the rule's
/// loop if the guess was wrong: the result is the rule's either way. \pre flowCanRunAhead.
int likelyOuterLoop(const TriangleMesh& mesh, const SurfaceMesh& conn, const LoopRoles& roles) {
  if (roles.outer >= 0) return roles.outer;
  const auto& loops = conn.boundaryLoops();
  const int nLoops = static_cast<int>(loops.size());
  HarmonicSolver harmonic(cotanLaplacian(conn, edgeLengths(conn, mesh.V)));
  std::vector<char> onLoop(conn.nVertices(), 0);
  Eigen::MatrixXd values = Eigen::MatrixXd::Zero(conn.nVertices(), nLoops);
  for (int li = 0; li < nLoops; ++li)
    for (int v : loops[li]) onLoop[v] = 1, values(v, li) = 1;
  const Eigen::MatrixXd u = harmonic.solve(onLoop, values, Eigen::MatrixXd());
  int best = -1;
  double bestCapacity = 0;
  for (int li = 0; li < nLoops; ++li) {
    if (li == roles.concentric || li == roles.axis) continue;
    const double capacity = dirichletEnergy(harmonic.laplacian(), u.col(li));
    if (best < 0 || capacity > bestCapacity) best = li, bestCapacity = capacity;
  }
  return best;
}

/// Whether a hyperbolic solve decides the flow's outer loop (n >= 3, a first run): only then can the flow start
/// before the rule's labelling.
bool flowCanRunAhead(const SurfaceMesh& conn, const CircleDomainOptions& options) {
  return conn.boundaryLoops().size() >= 3 && options.hyperbolicLabelling && options.earlyStopReference.empty();
}

/// Loops the hyperbolic lengths `L` cannot order (relative kLabellingTieTolerance, the same rule with and without
/// the estimate: its uncertainties may not decide the labelling), each group sorted by loop index.
std::vector<std::vector<int>> tieGroupsOf(const std::vector<double>& L, const std::vector<int>& free) {
  std::vector<std::vector<int>> groups;
  auto tied = [&](int a, int b) { return std::abs(L[a] - L[b]) <= kLabellingTieTolerance * std::max(L[a], L[b]); };
  for (std::size_t k = 0; k < free.size(); ++k) {
    if (k > 0 && tied(free[k - 1], free[k])) groups.back().push_back(free[k]);
    else groups.push_back({free[k]});
  }
  std::erase_if(groups, [](const std::vector<int>& g) { return g.size() < 2; });
  for (auto& g : groups) std::sort(g.begin(), g.end());
  return groups;
}

/// The unit-disk layout of the flow, its fitted circles and the labelling with ties resolved.
struct ResolvedLayout {
  Eigen::MatrixX2d Z;
  std::vector<Circle> circleOf;
  Labelling labelling;
  int outerLoop = -1;
};

/// Relative difference below which two entries of candidate invariant vectors count as equal in the lexicographic
/// order: a mirror-symmetric scan's labellings agree in their first entries to ~1e-12, so rounding would decide.
constexpr double kLexicographicRounding = 1e-8;

/// A tied labelling with its invariant vector.
using Candidate = std::pair<std::vector<double>, Labelling>;

/// a before b in the lexicographic order of the invariant vectors, entries within kLexicographicRounding (relative)
/// counting as equal; candidates equal to that tolerance in every entry are ordered exactly (vector, then labelling).
bool candidateBefore(const Candidate& a, const Candidate& b) {
  for (std::size_t k = 0; k < a.first.size() && k < b.first.size(); ++k)
    if (std::abs(a.first[k] - b.first[k]) > kLexicographicRounding * std::max(1.0, std::abs(a.first[k])))
      return a.first[k] < b.first[k];
  return a < b;
}

/// Ties: every permutation of the tied loops is a candidate; the smallest invariant vector wins (circle_domain.h).
/// The layout is re-normalised if the winner has another outer loop.
void resolveTies(ResolvedLayout& lay, const std::vector<std::vector<int>>& tieGroups, const Labelling& base,
                 const std::vector<int>& loopMinVertex, const std::vector<std::vector<int>>& loops,
                 std::vector<std::string>& warnings) {
  const int nLoops = static_cast<int>(base.size());
  long long count = 1;
  for (const auto& g : tieGroups)
    for (std::size_t k = 2; k <= g.size(); ++k) count *= static_cast<long long>(k);
  auto describeGroups = [&] {
    std::string text;
    for (const auto& g : tieGroups) {
      text += text.empty() ? "" : "; ";
      for (std::size_t k = 0; k < g.size(); ++k)
        text += (k ? ", " : "") + std::to_string(loopMinVertex[g[k]]);
    }
    return text;
  };
  if (count > kMaxTieCandidates) {
    warnings.push_back("hyperbolic lengths tie among loops (min vertex) " + describeGroups() + ": " +
                       std::to_string(count) + " labellings are too many to compare; kept the order of the "
                       "computed lengths, which is not conformally invariant");
  } else {
    std::vector<std::vector<int>> perm = tieGroups;
    std::vector<Candidate> candidates;
    for (long long c = 0; c < count; ++c) {
      // Positions of each group's loops in `base` receive the group's current permutation.
      Labelling lab = base;
      for (std::size_t gi = 0; gi < tieGroups.size(); ++gi) {
        std::vector<int> slots;
        for (int p = 0; p < nLoops; ++p)
          if (std::find(tieGroups[gi].begin(), tieGroups[gi].end(), base[p]) != tieGroups[gi].end()) slots.push_back(p);
        for (std::size_t k = 0; k < slots.size(); ++k) lab[slots[k]] = perm[gi][k];
      }
      candidates.emplace_back(invariantsOf(lab, lay.outerLoop, lay.circleOf), lab);
      for (auto& g : perm)  // odometer over the groups' permutations
        if (std::next_permutation(g.begin(), g.end())) break;
    }
    std::size_t winner = 0;
    for (std::size_t c = 1; c < candidates.size(); ++c)
      if (candidateBefore(candidates[c], candidates[winner])) winner = c;
    lay.labelling = candidates[winner].second;
    // Unbreakable: another labelling gives the same invariants within the tie tolerance.
    const double delta = kLabellingTieTolerance;
    const auto& best = candidates[winner].first;
    bool unbreakable = false;
    for (std::size_t c = 0; c < candidates.size() && !unbreakable; ++c) {
      if (c == winner) continue;
      bool same = true;
      for (std::size_t k = 0; k < best.size() && same; ++k)
        same = std::abs(best[k] - candidates[c].first[k]) <= delta * std::max(1.0, std::abs(best[k]));
      unbreakable = same;
    }
    if (unbreakable)
      warnings.push_back("hyperbolic lengths tie among loops (min vertex) " + describeGroups() +
                         " and the labellings give the same invariants within " + std::to_string(delta) +
                         " (a symmetric surface?): the roles of these loops are not determined by the conformal "
                         "class; chose the labelling with the lexicographically smallest invariant vector");
  }
  if (lay.labelling[0] != lay.outerLoop) {
    // Re-normalize the layout so the chosen loop is the unit circle: z ↦ ρ / (z − c) (mobius.h).
    const Circle c = lay.circleOf[lay.labelling[0]];
    for (int v = 0; v < lay.Z.rows(); ++v) {
      const Complex w = c.radius / (Complex(lay.Z(v, 0), lay.Z(v, 1)) - c.center);
      lay.Z(v, 0) = w.real();
      lay.Z(v, 1) = w.imag();
    }
    lay.outerLoop = lay.labelling[0];
    lay.circleOf = innerCircleFits(lay.Z, loops, lay.outerLoop);
  }
}

/// The result's map, circles and invariants from the resolved layout.
void writeDomain(CircleDomainResult& result, const TriangleMesh& mesh, const SurfaceMesh& conn,
                 const CircleFlowResult& flow, const ResolvedLayout& lay, const LoopRoles& roles,
                 const std::optional<LoopHyperbolicLengths>& hyperbolic) {
  const auto& loops = conn.boundaryLoops();
  const NormalizedInner normalized =
      normalizeInner(lay.circleOf, lay.outerLoop, lay.labelling, roles.concentric, roles.axis, roles.minVertex);
  const std::vector<int>& innerLoops = normalized.innerLoops;
  const CircleDomainNormalization& norm = normalized.norm;
  result.flow = flow.stats;
  result.u = flow.u;
  result.map.V = mesh.V;
  result.map.F = flow.triangulation.faces();  // the layout's own triangles: the map is an embedding on them
  result.map.uv.resize(lay.Z.rows(), 2);
  for (int v = 0; v < lay.Z.rows(); ++v) {
    const Complex w = norm.map(Complex(lay.Z(v, 0), lay.Z(v, 1)));
    result.map.uv(v, 0) = w.real();
    result.map.uv(v, 1) = w.imag();
  }
  auto makeCircle = [&](int li, const std::string& role, const Circle& c, double cr) {
    CircleDomainCircle out;
    out.loop = li;
    out.minVertex = roles.minVertex[li];
    out.nVertices = roles.size[li];
    out.length = roles.length[li];
    out.role = role;
    out.center = Eigen::Vector2d(c.center.real(), c.center.imag());
    out.radius = c.radius;
    out.roundness = roundness(loopPoints(loops[li], result.map.uv), c);
    out.concentricRadius = cr;
    if (hyperbolic) out.hyperbolicLength = hyperbolic->value[li];  // its uncertainty: the estimate's fine solve
    return out;
  };
  result.circles.push_back(makeCircle(lay.outerLoop, "outer", Circle{0, 1}, 0));
  for (std::size_t k = 0; k < norm.order.size(); ++k) {
    const std::string role = k == 0 ? "concentric" : k == 1 ? "axis" : "free";
    result.circles.push_back(makeCircle(innerLoops[norm.order[k]], role, norm.circles[k], norm.concentricRadii[k]));
  }
  result.invariants = norm.invariants;
  result.module = norm.invariants.front();
  result.flippedInputTriangles = countFlippedTriangles(result.map.uv, mesh.F);
  result.mapFlippedTriangles = countFlippedTriangles(result.map.uv, result.map.F);
  if (hyperbolic) {
    result.hyperbolicFlow = hyperbolic->coarse.stats;
    result.hyperbolicArea = hyperbolic->coarse.area;
    result.hyperbolicSeconds = hyperbolic->seconds;
  }
}

}  // namespace

CircleDomainResult computeCircleDomain(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                       const CircleDomainOptions& options) {
  return computeCircleDomain(mesh, conn, analyzeTopology(mesh, conn), options);
}

CircleDomainResult computeCircleDomain(const TriangleMesh& mesh, const SurfaceMesh& conn, const TopologyInfo& info,
                                       const CircleDomainOptions& options) {
  const LoopRoles roles = loopRoles(mesh, conn, info, options);
  CircleDomainResult result;
  // The estimate's fine mesh, built once for both second solves (hyperbolic lengths, circle domain). With the
  // process-wide solver tuning on (the CLI's default, solver_tuning.h) the estimate's parts that nothing else waits
  // for run on a second thread: the subdivision beside the coarse hyperbolic solve, then the fine hyperbolic solve
  // beside the Euclidean flows. Every solve computes the same either way; only the wall time differs.
  const bool twoThreads = solverTuningThreads(2) == 2;
  const bool secondThread = options.errorEstimate && twoThreads;
  std::optional<EstimateMesh> fine;
  std::future<EstimateMesh> fineMeshTask;
  if (options.errorEstimate) {
    if (secondThread) fineMeshTask = std::async(std::launch::async, [&mesh] { return estimateFineMesh(mesh); });
    else fine = estimateFineMesh(mesh);
  }
  // The flow on a second thread beside the hyperbolic solve, on the outer loop that solve will most likely give.
  std::promise<int> guessPromise;
  std::future<int> guessedOuter = guessPromise.get_future();
  std::future<CircleFlowResult> flowTask;
  if (twoThreads && flowCanRunAhead(conn, options))
    flowTask = std::async(std::launch::async, [&] {
      RuleLabelling guess;
      try {
        guess.outerLoop = likelyOuterLoop(mesh, conn, roles);
        guessPromise.set_value(guess.outerLoop);
      } catch (...) {
        guessPromise.set_value(-1);
        throw;
      }
      return circleFlow(mesh, conn, roles, guess, options);
    });
  RuleLabelling rule = ruleLabelling(mesh, conn, info, roles, options, result);
  if (fineMeshTask.valid()) fine = fineMeshTask.get();
  auto fineLengths = [&] { return fineHyperbolicLengths(mesh, conn, *rule.hyperbolic, *rule.fineLengthsOptions, *fine); };
  std::future<FineHyperbolicLengths> fineLengthsTask;
  if (rule.fineLengthsOptions && secondThread) fineLengthsTask = std::async(std::launch::async, fineLengths);
  // mutant flow-ahead-unchecked [^SolverTuning\.]: "guessedOuter.get() == rule.outerLoop" -> "(guessedOuter.get(), true)"
  const bool flowAhead = flowTask.valid() && guessedOuter.get() == rule.outerLoop;
  const CircleFlowResult flow = flowAhead ? flowTask.get() : circleFlow(mesh, conn, roles, rule, options);
  result.flowAhead = flowAhead;

  std::vector<std::vector<int>> tieGroups;  // loops the rule cannot order
  if (rule.hyperbolic) {
    result.tieTolerance = kLabellingTieTolerance;
    tieGroups = tieGroupsOf(rule.hyperbolic->value, rule.free);
  }

  const auto t0 = std::chrono::steady_clock::now();
  const auto& loops = conn.boundaryLoops();
  ResolvedLayout lay;
  lay.Z = unitDiskLayout(flow.triangulation, flow.lengths, loops, rule.outerLoop);
  lay.circleOf = innerCircleFits(lay.Z, loops, rule.outerLoop);
  lay.labelling = rule.base;
  lay.outerLoop = rule.outerLoop;
  if (!tieGroups.empty()) resolveTies(lay, tieGroups, rule.base, roles.minVertex, loops, result.warnings);
  writeDomain(result, mesh, conn, flow, lay, roles, rule.hyperbolic);
  result.layoutSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.uncertainty.assign(result.invariants.size(), NAN);
  if (fine) estimateCircleDomainError(result, mesh, conn, options, *fine);
  if (rule.fineLengthsOptions) {
    const FineHyperbolicLengths f = fineLengthsTask.valid() ? fineLengthsTask.get() : fineLengths();
    for (CircleDomainCircle& c : result.circles) c.hyperbolicLengthUncertainty = f.uncertainty[c.loop];
    result.fineHyperbolicFlow = f.stats;
    result.hyperbolicSeconds += f.seconds;
  }
  result.estimate.secondThread = secondThread;
  applyUncertaintyFloors(result);
  return result;
}

}  // namespace conformod
