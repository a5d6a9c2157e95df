#include "conformod/invariants/module.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <utility>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/schottky_double.h"

namespace conformod {

std::string toString(ModuleKind kind) {
  switch (kind) {
    case ModuleKind::Quadrilateral: return "quadrilateral";
    case ModuleKind::Annulus: return "annulus";
    case ModuleKind::CircleDomain: return "circle_domain";
    case ModuleKind::Torus: return "torus";
    case ModuleKind::PeriodMatrix: return "period_matrix";
  }
  return "unknown";
}

ModuleMethod moduleMethodFromString(const std::string& text) {
  if (text == "auto") return ModuleMethod::Auto;
  if (text == "double") return ModuleMethod::Double;
  throw invalidValue({"method", text}, "unknown method (expected 'auto' or 'double')");
}

namespace {

/// The warning of a refinement stopped at the vertex limit with the given relative bracket width.
std::string refinementLimitWarning(const ModuleRequest& request, int vertices, double width) {
  std::ostringstream w;
  w << std::setprecision(3) << "refinement stopped at the vertex limit (" << request.maxVertices
    << "; the last mesh has " << vertices << " vertices) with relative bracket width " << width << ", "
    << width / request.refineTolerance << " times the requested " << request.refineTolerance;
  return w.str();
}

/// Quadrilateral, annulus, torus: a module with a rigorous bracket, possibly from a capped refinement.
void setBracketedResult(ModuleReport& report, double module, const Interval& bounds, bool refinementLimited,
                        int vertices) {
  const ModuleRequest& request = report.request;
  report.module = module;
  report.bounds = bounds;
  report.invariants = {module};
  if (refinementLimited)
    report.warnings.push_back(refinementLimitWarning(request, vertices, bounds.width() / module));
}

/// The boundary loops of conn in the order of the input's topology.loops, each found by one of its input vertices
/// (which keep their ids under midpoint subdivision).
std::vector<std::vector<int>> loopsInTopologyOrder(const SurfaceMesh& conn, const TopologyInfo& topo) {
  std::vector<std::vector<int>> ordered;
  for (const BoundaryLoop& loop : topo.loops)
    for (const auto& candidate : conn.boundaryLoops())
      if (std::find(candidate.begin(), candidate.end(), loop.vertices.front()) != candidate.end())
        ordered.push_back(candidate);
  if (ordered.size() != conn.boundaryLoops().size())
    throw NumericalError("period matrix: the boundary loops of the refined mesh do not match the input's (a bug)");
  return ordered;
}

/// The period matrix of the closed surface (conn, l) or, when it has a boundary, of its Schottky double with the
/// reflection-adapted basis (a-cycles led by the loops in topology order), at one mesh level.
PeriodMatrixModule periodMatrixLevel(const SurfaceMesh& conn, const Eigen::VectorXd& l, const TopologyInfo& topo,
                                     int order) {
  PeriodMatrixModule r;
  PeriodMatrixOptions options;
  options.order = order;
  if (conn.boundaryLoops().empty()) {
    static_cast<PeriodMatrixResult&>(r) = computePeriodMatrix(conn, l, options);
    return r;
  }
  const SchottkyDouble d = schottkyDouble(conn, l);
  if (2 * d.genus + d.loops - 1 == 0)
    throw TopologyError("the Schottky double of a disk is a sphere, which has no conformal modulus",
                        FieldText{"a disk's module needs {} (quadrilateral)", {{"corners", ""}}});
  const MeshReflection reflection{d.mirror, loopsInTopologyOrder(conn, topo)};  // the double keeps conn's ids
  options.reflection = &reflection;
  static_cast<PeriodMatrixResult&>(r) = computePeriodMatrix(SurfaceMesh(d.F, d.nVertices), d.lengths, options);
  r.loops.clear();  // cycles of the double, not of the input
  r.schottkyDouble = true;
  r.splitEdges = d.splitEdges;
  return r;
}

/// The period matrix (P1 unless --order 2), refined by midpoint subdivision of the input surface (its double
/// rebuilt each time) until every energy bracket's relative width is at most --refine-to; the report's module,
/// bracket and invariants are its energy spectrum.
void setPeriodMatrixResult(ModuleReport& report, const SurfaceMesh& conn, const Eigen::VectorXd& l) {
  const ModuleRequest& request = report.request;
  const int order = request.order == 0 ? 1 : request.order;
  const TopologyInfo& topo = report.topology;
  PeriodMatrixModule r = periodMatrixLevel(conn, l, topo, order);
  FactorizationStats stats = r.solver;
  std::unique_ptr<SurfaceMesh> fine;
  Eigen::VectorXd fineLengths;
  while (request.refineTolerance > 0 && spectrumRelativeWidth(r) > request.refineTolerance) {
    const int nextVertices = r.vertices + 3 * (r.vertices + 2 * r.genus - 2);  // V + E of the solved closed mesh
    if (nextVertices > request.maxVertices) {
      report.warnings.push_back(refinementLimitWarning(request, r.vertices, spectrumRelativeWidth(r)));
      r.refinementLimited = true;
      break;
    }
    std::unique_ptr<SurfaceMesh> next;
    Eigen::VectorXd nextLengths = subdivideIntrinsic(fine ? *fine : conn, fine ? fineLengths : l, next).second;
    fine = std::move(next);
    fineLengths = std::move(nextLengths);
    const int rounds = r.refinementRounds + 1;
    const bool limited = r.refinementLimited;
    r = periodMatrixLevel(*fine, fineLengths, topo, order);
    stats += r.solver;
    r.refinementRounds = rounds;
    r.refinementLimited = limited;
    r.loops.clear();  // vertices of the refined mesh, which the input does not have
  }
  r.solver = stats;
  r.classKey = "genus" + std::to_string(topo.genus) + "/" + std::to_string(topo.loops.size());
  report.module = r.spectrum.front().energy;
  report.bounds = r.spectrum.front().bounds;
  report.invariants.clear();
  for (const SpectrumValue& v : r.spectrum) report.invariants.push_back(v.energy);
  report.result = std::move(r);
}

/// The boundary geodesics' lengths of the bordered input (ModuleRequest::hyperbolicLengths), in topology order.
BorderedHyperbolicLengths borderedLengthsInTopologyOrder(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                                        const TopologyInfo& topo, bool errorEstimate) {
  BorderedHyperbolicLengths h = borderedHyperbolicLengths(mesh, conn, errorEstimate);
  std::vector<BorderedHyperbolicLength> ordered;
  for (const BoundaryLoop& loop : topo.loops) ordered.push_back(h.loops[conn.boundaryLoopOf(loop.vertices.front())]);
  h.loops = std::move(ordered);
  return h;
}

}  // namespace

bool usesPeriodMatrix(const TopologyInfo& topo, const ModuleRequest& request) {
  const bool closed = topo.topologyClass == TopologyClass::Closed;
  return (closed && topo.genus >= 2) || (!closed && topo.genus >= 1) || request.method == ModuleMethod::Double;
}

const PlanarMap& ModuleReport::map() const {
  return std::visit([](const auto& r) -> const PlanarMap& { return r.map; }, result);
}

namespace {

std::string number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string cornersText(const std::array<long long, 4>& c) {
  return std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + "," + std::to_string(c[3]);
}

std::string loopsText(std::size_t n) { return std::to_string(n) + " boundary loop" + (n == 1 ? "" : "s"); }

/// The circle-domain role vertices (outer, concentric, axis), refused with `reason` where any is given.
void refuseCircleDomainVertices(const ModuleRequest& request, const std::string& reason) {
  for (const auto& [name, id] : {std::pair{"outer_vertex", request.outerVertex},
                                 std::pair{"concentric_vertex", request.concentricVertex},
                                 std::pair{"axis_vertex", request.axisVertex}})
    if (id >= 0) throw InvalidRequestError({name, std::to_string(id)}, reason);
}

/// --method double and --lengths-from uv where they cannot apply.
void refuseMisplacedIntrinsicInput(const ModuleRequest& request, const TopologyInfo& topo, const SurfaceMesh& conn) {
  const bool closed = topo.topologyClass == TopologyClass::Closed;
  if (request.method == ModuleMethod::Double && closed)
    throw InvalidRequestError({"method", "double"}, "applies to surfaces with boundary; this mesh is closed");
  if (request.intrinsicLengths && !closed && request.method != ModuleMethod::Double)
    throw InvalidRequestError({"lengths_from", "uv"}, "applies to closed surfaces and to the double method; this "
                              "mesh has " + std::to_string(topo.loops.size()) + " boundary loops");
  if (request.intrinsicLengths && request.intrinsicLengths->size() != conn.nEdges())
    throw InvalidRequestError({"lengths_from", "uv"}, "one length per edge is needed");
}

/// Closed genus >= 2, bordered genus >= 1 and --method double: the options that apply to them.
void refusePeriodMatrixMisuse(const ModuleRequest& request) {
  constexpr const char* pm = "this mesh gets a period matrix";
  if (request.corners) throw InvalidRequestError({"corners", cornersText(*request.corners)}, std::string("applies to disks only; ") + pm);
  if (request.cutStartVertex >= 0)
    throw InvalidRequestError({"cut_vertex", std::to_string(request.cutStartVertex)},
                              std::string("applies to annuli only; ") + pm);
  if (request.solver != LinearSolver::Auto)
    throw InvalidRequestError({"solver", toString(request.solver)},
                              std::string("applies to quadrilaterals and annuli; ") + pm);
  refuseCircleDomainVertices(request, std::string("applies to circle domains; ") + pm);
}

/// hyperbolic_lengths where it cannot apply: surfaces without geodesic-boundary metric, the intrinsic input (the
/// estimate reconstructs the smooth surface the embedding samples), circle domains (which always report them).
void refuseMisplacedHyperbolicLengths(const ModuleRequest& request, const TopologyInfo& topo) {
  if (!request.hyperbolicLengths) return;
  const RequestField field{"hyperbolic_lengths", ""};
  if (topo.loops.empty() || topo.eulerCharacteristic >= 0)
    throw InvalidRequestError(field, "applies to surfaces with boundary and Euler characteristic < 0; this one has " +
                                         loopsText(topo.loops.size()) + " and Euler characteristic " +
                                         std::to_string(topo.eulerCharacteristic));
  if (!usesPeriodMatrix(topo, request))
    throw InvalidRequestError(field, "circle domains always report them (circles' hyperbolic_length)");
  if (request.intrinsicLengths)
    throw InvalidRequestError(field, "needs the embedding: their error estimate resamples the surface the vertices "
                                     "lie on, which given lengths do not define");
}

/// The one refusal of each topology computeModule does not handle.
void refuseUnsupportedTopology(const TopologyInfo& topo) {
  if (topo.components != 1)
    throw TopologyError("mesh has " + std::to_string(topo.components) + " connected components; expected one");
  if (topo.topologyClass == TopologyClass::Closed && topo.genus == 0)
    throw TopologyError("a closed genus-0 surface has no conformal modulus (it is conformally a sphere)");
}

/// A request field that would do nothing for this class is refused instead.
void refuseOptionsThatDoNotApply(const ModuleRequest& request, const TopologyInfo& topo) {
  const TopologyClass kind = topo.topologyClass;
  const std::string loops = loopsText(topo.loops.size());
  const char* className = kind == TopologyClass::Disk      ? "a disk"
                          : kind == TopologyClass::Annulus ? "an annulus"
                          : kind == TopologyClass::Closed  ? "a closed torus"
                                                           : "a circle domain";
  if (kind == TopologyClass::MultiplyConnected && request.order != 0)
    throw InvalidRequestError({"order", std::to_string(request.order)},
                              "applies to quadrilaterals and annuli; this mesh has " + loops + " (a circle domain)");
  if ((kind == TopologyClass::MultiplyConnected || kind == TopologyClass::Closed) &&
      request.solver != LinearSolver::Auto)
    throw InvalidRequestError({"solver", toString(request.solver)},
                              std::string("applies to quadrilaterals and annuli; this mesh is ") + className);
  if (kind != TopologyClass::MultiplyConnected)
    refuseCircleDomainVertices(request, "applies to surfaces with 3 or more boundary loops; this mesh has " + loops);
  if (kind != TopologyClass::Annulus && request.cutStartVertex >= 0)
    throw InvalidRequestError({"cut_vertex", std::to_string(request.cutStartVertex)},
                              std::string("applies to annuli (2 boundary loops) only; this mesh is ") + className +
                                  " with " + loops);
  if (kind == TopologyClass::MultiplyConnected && request.refineTolerance > 0)
    throw InvalidRequestError({"refine_to", number(request.refineTolerance)},
                              "applies to quadrilaterals and annuli (rigorous brackets); a circle domain has none");
  if (kind != TopologyClass::Disk && request.corners)
    throw InvalidRequestError({"corners", cornersText(*request.corners)},
                              std::string("applies to disks only; this mesh is ") + className + " with " + loops);
  if (kind == TopologyClass::Closed && request.order == 2)
    throw InvalidRequestError({"order", "2"}, "is not implemented for tori (they use P1 elements); omit it");
}

/// f(), with a request error that names no field attributed to `field` (a vertex id that does not exist, ...).
template <class F>
auto aboutField(const RequestField& field, F&& f) {
  try {
    return f();
  } catch (const InvalidRequestError& e) {
    if (e.field()) throw;
    throw InvalidRequestError(field, e.reason());
  }
}

}  // namespace

void validateRequest(const ModuleRequest& request) {
  if (!(request.refineTolerance >= 0) || std::isinf(request.refineTolerance))
    throw InvalidRequestError({"refine_to", number(request.refineTolerance)},
                              "must be a positive finite relative width, or 0 for no refinement");
  if (request.maxVertices <= 0)
    throw InvalidRequestError({"max_vertices", std::to_string(request.maxVertices)}, "must be positive");
  if (request.order < 0 || request.order > 2)
    throw InvalidRequestError({"order", std::to_string(request.order)}, "element order must be 1 or 2");
  if (!(request.curvatureTolerance > 0) || std::isinf(request.curvatureTolerance))
    throw InvalidRequestError({"curvature_tolerance", number(request.curvatureTolerance)},
                              "must be a positive finite number");
}

ModuleReport computeModule(const TriangleMesh& input, const SurfaceMesh& conn, const ModuleRequest& request) {
  return computeModule(input, conn, analyzeTopology(input, conn), request);
}

ModuleReport computeModule(const TriangleMesh& input, const SurfaceMesh& conn, const TopologyInfo& topology,
                           const ModuleRequest& request) {
  const auto t0 = std::chrono::steady_clock::now();
  const TriangleMesh mesh = normalizedMesh(input);  // the invariants are scale-free; the arithmetic is not
  validateRequest(request);
  const int order = request.order == 0 ? 2 : request.order;
  ModuleReport report;
  report.request = request;
  report.topology = topology;  // of the input; normalizing changes only the rounding of the loop lengths
  const TopologyInfo& topo = report.topology;
  refuseUnsupportedTopology(topo);
  refuseMisplacedIntrinsicInput(request, topo, conn);
  refuseMisplacedHyperbolicLengths(request, topo);
  if (usesPeriodMatrix(topo, request)) {
    refusePeriodMatrixMisuse(request);
    setPeriodMatrixResult(report, conn,
                          request.intrinsicLengths ? *request.intrinsicLengths : edgeLengths(conn, mesh.V));
    if (request.hyperbolicLengths)
      std::get<PeriodMatrixModule>(report.result).hyperbolicLengths =
          borderedLengthsInTopologyOrder(mesh, conn, topo, request.errorEstimate);
    report.solveSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
  }
  refuseOptionsThatDoNotApply(request, topo);

  switch (topo.topologyClass) {
    case TopologyClass::Disk: {
      std::array<int, 4> corners{};
      if (request.corners) {
        corners = aboutField({"corners", cornersText(*request.corners)},
                             [&] { return resolveCorners(mesh, conn, *request.corners); });
      } else {
        corners = autoCorners(mesh, conn);
      }
      QuadrilateralOptions opt;
      opt.refineTolerance = request.refineTolerance;
      opt.maxVertices = request.maxVertices;
      opt.order = order;
      opt.solver = request.solver;
      QuadrilateralModule q{computeQuadrilateralModule(mesh, conn, topo, corners, opt)};
      for (int k = 0; k < 4; ++k) q.inputCorners[k] = mesh.inputVertex[corners[k]];
      setBracketedResult(report, q.module, q.bounds, q.refinementLimited, static_cast<int>(q.map.V.rows()));
      if (q.belowRoundingFloor) {
        std::ostringstream w;
        w << std::setprecision(3) << "the tolerance " << request.refineTolerance
          << " is below this bracket's floating-point floor " << q.roundingFloor << " (measured on "
          << q.map.V.rows() << " vertices); refinement stopped at relative width " << q.bounds.width() / q.module;
        report.warnings.push_back(w.str());
      }
      report.result = std::move(q);
      break;
    }
    case TopologyClass::Annulus: {
      AnnulusOptions opt;
      opt.refineTolerance = request.refineTolerance;
      opt.maxVertices = request.maxVertices;
      opt.order = order;
      opt.solver = request.solver;
      if (request.cutStartVertex >= 0)
        opt.cutStartVertex = aboutField({"cut_vertex", std::to_string(request.cutStartVertex)},
                                        [&] { return mesh.internalFromInput(request.cutStartVertex); });
      auto a = computeAnnulusModule(mesh, conn, topo, opt);
      setBracketedResult(report, a.module, a.bounds, a.refinementLimited, static_cast<int>(a.map.V.rows()));
      report.result = std::move(a);
      break;
    }
    case TopologyClass::MultiplyConnected: {
      CircleDomainOptions opt;
      opt.curvatureTolerance = request.curvatureTolerance;
      opt.errorEstimate = request.errorEstimate;
      auto internal = [&mesh](const char* name, long long id) {
        return id < 0 ? -1 : aboutField({name, std::to_string(id)}, [&] { return mesh.internalFromInput(id); });
      };
      opt.outerVertex = internal("outer_vertex", request.outerVertex);
      opt.concentricVertex = internal("concentric_vertex", request.concentricVertex);
      opt.axisVertex = internal("axis_vertex", request.axisVertex);
      auto c = computeCircleDomain(mesh, conn, topo, opt);
      report.warnings.insert(report.warnings.end(), c.warnings.begin(), c.warnings.end());
      report.module = c.module;
      report.invariants = c.invariants;
      report.result = std::move(c);
      break;
    }
    case TopologyClass::Closed: {
      TorusOptions opt;
      opt.refineTolerance = request.refineTolerance;
      opt.maxVertices = request.maxVertices;
      auto t = request.intrinsicLengths ? computeTorusModule(conn, *request.intrinsicLengths, opt)
                                        : computeTorusModule(mesh, conn, opt);
      setBracketedResult(report, t.tau.imag(), t.im, t.refinementLimited, static_cast<int>(t.map.V.rows()));
      report.invariants = {t.tau.real(), t.tau.imag()};
      report.result = std::move(t);
      break;
    }
    case TopologyClass::Unsupported:
      throw TopologyError("unsupported topology");
  }
  report.solveSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

}  // namespace conformod
