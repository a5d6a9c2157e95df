#include "conformod/io/module_json.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <variant>

#include "conformod/invariants/circle_domain_estimate.h"
#include "json_text.h"
#include "period_matrix_json.h"

namespace conformod {
namespace {

using nlohmann::json;

/// A double whose absence is NaN / inf (an unknown uncertainty) → null.
json numberOrNull(double x) { return std::isfinite(x) ? json(x) : json(); }
json interval(const Interval& i) { return {i.lo, i.hi}; }

/// A boundary loop's name and size: {"min_vertex", "vertices", "length"}.
json loopObject(int minVertex, std::size_t vertices, double length) {
  return {{"min_vertex", minVertex}, {"vertices", vertices}, {"length", length}};
}
json loopObject(const BoundaryLoop& loop) { return loopObject(loop.minVertex, loop.vertices.size(), loop.length); }

/// Per stage of a circle-domain run (issue #23): Newton steps, numeric factorizations and seconds of the hyperbolic
/// solve, the flow, and the estimate's two fine solves; null for a stage that did not run.
json circleDomainStages(const CircleDomainResult& c) {
  auto stage = [](int steps, int factorizations, double seconds, bool secondThread = false) {
    return json{{"newton_steps", steps}, {"factorizations", factorizations}, {"seconds", seconds},
                {"second_thread", secondThread}};
  };
  const bool hyperbolic = c.circles.size() >= 3, fine = c.estimate.computed;
  const HyperbolicFlowStats &h = c.hyperbolicFlow, &fh = c.fineHyperbolicFlow;
  const FlowStats& ff = c.estimate.fineFlow;
  return {{"hyperbolic", hyperbolic ? stage(h.newtonSteps, h.factorizations, h.seconds) : json()},
          {"flow", stage(c.flow.newtonSteps, c.flow.factorizations, c.flow.seconds, c.flowAhead)},
          {"fine_hyperbolic", hyperbolic && fine ? stage(fh.newtonSteps, fh.factorizations, fh.seconds,
                                                         c.estimate.secondThread) : json()},
          {"fine_flow", fine ? stage(ff.newtonSteps, ff.factorizations, ff.seconds) : json()}};
}

/// Per loop (in topology.loops order, `loop` its index there): the boundary geodesic's length and uncertainty.
json borderedHyperbolicLengthsJson(const BorderedHyperbolicLengths& h) {
  json out = json::array();
  for (std::size_t k = 0; k < h.loops.size(); ++k) {
    const BorderedHyperbolicLength& l = h.loops[k];
    out.push_back({{"loop", k}, {"min_vertex", l.minVertex}, {"vertices", l.vertices}, {"length", l.length},
                   {"uncertainty", numberOrNull(l.uncertainty)}, {"below_validated_size", l.belowValidatedSize}});
  }
  return out;
}

/// How the lengths and their uncertainties were computed (bordered_hyperbolic_lengths.h).
json borderedHyperbolicEstimateJson(const BorderedHyperbolicLengths& h) {
  return {{"method", h.estimated ? json("richardson_interpolatory_subdivision") : json()},
          {"order", kHyperbolicLengthErrorOrder},
          {"coarse_loop_widening", kCoarseLoopWidening},
          {"validated_from_loop_vertices", kHyperbolicLengthValidatedLoopVertices},
          {"fine_vertices", h.fineVertices},
          {"newton_steps", h.flow.newtonSteps},
          {"final_angle_error", h.flow.finalAngleError},
          {"degenerate_triangles", h.flow.degenerateTriangles},
          {"delaunay_start", h.delaunayStart},
          {"area", h.area},
          {"fine_newton_steps", h.fineFlow.newtonSteps},
          {"fine_stopped_early", h.fineFlow.stoppedEarly},
          {"seconds", h.seconds}};
}

json factorizationObject(const FactorizationStats& s) {
  json j = {{"analyze_s", s.analyzeSeconds}, {"factor_s", s.factorSeconds}, {"solve_s", s.solveSeconds},
            {"factorizations", s.factorCount}, {"inlined_openmp_regions", s.inlinedOpenMPRegions}};
  // Quadrilaterals and annuli (iterative_harmonic.h): which solver ran; the iterative one's work and accuracy.
  j["method"] = s.cgSolves > 0 ? "conjugate_gradient_multigrid" : "cholesky";
  if (s.cgSolves > 0) {
    j["cg_iterations"] = s.cgIterations;
    j["cg_relative_energy_excess"] = s.cgRelativeEnergyExcess;
    j["multigrid_levels"] = s.multigridLevels;
  }
  if (s.directMemoryEstimate > 0) j["direct_memory_estimate_mb"] = s.directMemoryEstimate / (1024.0 * 1024.0);
  return j;
}

/// The `refinement` object of the bracketed finite-element classes: final mesh, element order, one entry per solve.
template <typename Result>
json refinementObject(const Result& r, double tolerance) {
  json steps = json::array();
  for (const auto& s : r.refinementHistory)
    steps.push_back({{"vertices", s.vertices}, {"dofs", s.dofs}, {"relative_width", s.relativeWidth},
                     {"indicator", s.indicator}});
  const double width = r.refinementHistory.back().relativeWidth;
  json j = {{"rounds", r.refinementRounds}, {"vertices", r.map.V.rows()}, {"triangles", r.map.F.rows()},
            {"limited", r.refinementLimited}, {"order", r.order}, {"dofs", r.dofs},
            {"strategy", "adaptive (Dorfler 0.8 on the conformality defect, red-green)"},
            {"tolerance", tolerance}, {"relative_width", width},
            {"reached", tolerance > 0 && width <= tolerance}, {"history", steps}};
  if (r.refinementLimited) j["missed_by"] = width / tolerance;
  return j;
}

/// Each class adds its own fields to the common document j (one function per alternative of ModuleResult).
struct ClassFields {
  const ModuleReport& report;
  const TriangleMesh& mesh;
  json& j;

  void operator()(const QuadrilateralModule& q) const {
    j["corners"] = q.inputCorners;
    j["energies"] = {{"f1", q.energyF1}, {"f2", q.energyF2}};
    j["energy_bounds"] = {{"f1", interval(q.energyF1Bounds)}, {"f2", interval(q.energyF2Bounds)}};
    j["refinement"] = refinementObject(q, report.request.refineTolerance);
    j["refinement"]["corner_grading_levels"] = q.cornerGradingLevels;
    j["refinement"]["rounding_floor"] = q.roundingFloor;
    if (q.belowRoundingFloor) j["refinement"]["below_rounding_floor"] = true;
    if (q.predictedDofs > 0) j["refinement"]["predicted_dofs"] = q.predictedDofs;  // stopped on the prediction
    j["solver"] = factorizationObject(q.solver);
  }

  void operator()(const AnnulusResult& a) const {
    j["energies"] = {{"f", a.energyF}, {"g", a.energyG}};
    j["outer_loop"] = loopObject(report.topology.loops[0]);
    // Core geodesic of the annulus (docs/math.md "Hyperbolic lengths"), increasing in r: the bracket of r gives its bracket.
    j["hyperbolic_length"] = annulusCoreGeodesicLength(report.module);
    j["hyperbolic_length_bounds"] = {annulusCoreGeodesicLength(report.bounds->lo),
                                     annulusCoreGeodesicLength(report.bounds->hi)};
    auto inputId = [this](int v) { return v < mesh.V.rows() ? mesh.inputVertex[v] : -1; };  // -1: added by refinement
    j["cut"] = {{"vertices", a.cut.size()}, {"start_vertex", inputId(a.cut.front())},
                {"end_vertex", inputId(a.cut.back())}};
    j["energy_bounds"] = {{"f", interval(a.energyFBounds)}, {"g", interval(a.energyGBounds)}};
    j["refinement"] = refinementObject(a, report.request.refineTolerance);
    j["solver"] = factorizationObject(a.solver);
  }

  void operator()(const CircleDomainResult& c) const {
    json circles = json::array();
    for (const auto& circle : c.circles)
      circles.push_back(
          {{"loop", loopObject(circle.minVertex, static_cast<std::size_t>(circle.nVertices), circle.length)},
           {"role", circle.role},
           {"center", {circle.center.x(), circle.center.y()}},
           {"radius", circle.radius},
           {"roundness", circle.roundness},
           {"uncertainty", {{"center", {numberOrNull(circle.centerUncertainty.x()),
                                        numberOrNull(circle.centerUncertainty.y())}},
                            {"radius", numberOrNull(circle.radiusUncertainty)}}},
           {"hyperbolic_length", numberOrNull(circle.hyperbolicLength)},
           {"hyperbolic_length_uncertainty", numberOrNull(circle.hyperbolicLengthUncertainty)},
           {"hyperbolic_length_below_validated_size", circle.hyperbolicLengthBelowValidatedSize}});
    j["circles"] = circles;
    json uncertainty = json::array();
    for (double u : c.uncertainty) uncertainty.push_back(numberOrNull(u));
    j["uncertainty"] = uncertainty;
    j["error_estimate"] = c.estimate.computed ? json{{"method", "richardson_interpolatory_subdivision"},
                                                     {"reported", "coarse"},
                                                     {"order", c.estimate.order},
                                                     {"safety", c.estimate.safety},
                                                     {"fine_vertices", c.estimate.fineVertices},
                                                     {"fine_newton_steps", c.estimate.fineFlow.newtonSteps},
                                                     {"fine_final_curvature_error", c.estimate.fineFlow.finalCurvatureError},
                                                     {"fine_stopped_early", c.estimate.fineFlow.stoppedEarly},
                                                     {"fine_hyperbolic_newton_steps", c.fineHyperbolicFlow.newtonSteps},
                                                     {"fine_hyperbolic_stopped_early", c.fineHyperbolicFlow.stoppedEarly},
                                                     {"seconds", c.estimate.seconds},
                                                     {"validated_from_vertices", kCircleDomainEstimateValidatedVertices},
                                                     {"below_validated_size", c.estimate.belowValidatedSize}}
                                              : json();
    j["map_faces"] = "intrinsic_delaunay";
    j["flipped_triangles"] = c.flippedInputTriangles;
    j["map_flipped_triangles"] = c.mapFlippedTriangles;
    j["hyperbolic"] = {{"area", c.hyperbolicArea},
                       {"newton_steps", c.hyperbolicFlow.newtonSteps},
                       {"final_angle_error", c.hyperbolicFlow.finalAngleError},
                       {"degenerate_triangles", c.hyperbolicFlow.degenerateTriangles},
                       {"seconds", c.hyperbolicSeconds},
                       {"error_estimate", report.request.errorEstimate},
                       {"tie_tolerance", c.tieTolerance}};
    j["flow"] = {{"newton_steps", c.flow.newtonSteps},
                 {"flips", c.flow.flips},
                 {"final_curvature_error", c.flow.finalCurvatureError},
                 {"max_gauss_bonnet_error", c.flow.maxGaussBonnetError},
                 {"seconds", c.flow.seconds},
                 {"step_seconds", c.flow.stepSeconds},
                 {"pivoting_fallbacks", c.flow.pivotingFallbacks}};
    j["solver"] = {{"symbolic_analyses", c.flow.symbolicAnalyses}};
    j["stages"] = circleDomainStages(c);
  }

  /// torus.h conventions.
  void operator()(const TorusResult& t) const {
    auto inputIds = [this](const std::vector<int>& loop) {
      std::vector<int> ids;
      for (int v : loop) ids.push_back(mesh.inputVertex[v]);
      return ids;
    };
    j["tau"] = {
        {"re", t.tau.real()},
        {"im", t.tau.imag()},
        {"box", {{"re", interval(t.re)}, {"im", interval(t.im)}}},
        {"convention", "0 <= Re tau <= 1/2, |tau| >= 1: mirror images identified"},
        {"oriented", {{"re", t.tauOriented.real()}, {"im", t.tauOriented.imag()},
                      {"box", {{"re", interval(t.reOriented)}, {"im", interval(t.im)}}},
                      {"convention", "-1/2 <= Re tau < 1/2, |tau| >= 1, Re tau <= 0 on |tau| = 1"}}},
        {"unreduced", {{"re", t.tauUnreduced.real()}, {"im", t.tauUnreduced.imag()}}},
        {"periods", {{"a", {1.0, 0.0}}, {"b", {t.tauUnreduced.real(), t.tauUnreduced.imag()}}}},
        {"reduction", t.reduction},
        {"homology_basis", {{"a", inputIds(t.loopA)}, {"b", inputIds(t.loopB)}}},
        {"energies", {{"0,1", t.energies[0]}, {"1,0", t.energies[1]}, {"1,1", t.energies[2]}, {"1,-1", t.energies[3]}}}};
    j["refinement"] = {{"rounds", t.refinementRounds}, {"vertices", t.vertices}, {"limited", t.refinementLimited}};
    j["solver"] = factorizationObject(t.solver);
  }

  /// period_matrix.h conventions (docs/period-matrices.md).
  void operator()(const PeriodMatrixModule& p) const {
    j.update(detail::periodMatrixFields(p, report.topology, mesh));
    j["hyperbolic_lengths"] = p.hyperbolicLengths ? borderedHyperbolicLengthsJson(*p.hyperbolicLengths) : json();
    j["hyperbolic_lengths_estimate"] =
        p.hyperbolicLengths ? borderedHyperbolicEstimateJson(*p.hyperbolicLengths) : json();
    j["solver"] = factorizationObject(p.solver);
  }
};

}  // namespace

ModuleJsonContext moduleJsonContext(const LoadedMesh& m) {
  ModuleJsonContext context;
  context.path = m.path;
  context.readSeconds = m.readSeconds;
  context.cleanSeconds = m.cleanSeconds + m.topologySeconds;
  return context;
}

std::vector<std::string> moduleWarnings(const TriangleMesh& mesh, const ModuleReport& report,
                                        const std::vector<std::string>& requestNotes) {
  std::vector<std::string> warnings = meshWarnings(mesh);
  warnings.insert(warnings.end(), requestNotes.begin(), requestNotes.end());
  warnings.insert(warnings.end(), report.warnings.begin(), report.warnings.end());
  return warnings;
}

namespace io {

json toJson(const BoundaryLoop& loop) { return loopObject(loop); }

json toJson(const TopologyInfo& info) {
  return {{"genus", info.genus},
          {"boundary_loops", info.loops.size()},
          {"components", info.components},
          {"euler_characteristic", info.eulerCharacteristic},
          {"class", toString(info.topologyClass)}};
}

json toJson(const ModuleReport& report, const TriangleMesh& mesh, const ModuleJsonContext& context) {
  json loops = json::array();
  for (const auto& l : report.topology.loops) loops.push_back(loopObject(l));
  json j = {{"input", {{"path", context.path ? json(*context.path) : json()},
                       {"vertices", mesh.nInputVertices},
                       {"faces", mesh.nInputFaces},
                       {"mesh_vertices", mesh.V.rows()},
                       {"mesh_triangles", mesh.F.rows()}}},
            {"topology", toJson(report.topology)},
            {"method", toString(report.kind())},
            {"module", report.module},
            {"bounds", report.bounds ? interval(*report.bounds) : json()},
            {"invariants", report.invariants},
            {"loops", loops}};
  std::visit(ClassFields{report, mesh, j}, report.result);
  if (const auto& s = context.sampling) {
    json perInvariant = json::array();
    for (double u : s->uncertainty) perInvariant.push_back(std::isfinite(u) ? json(u) : json());
    const std::vector<int> side = s->side.empty() ? std::vector<int>(s->uncertainty.size(), 0) : s->side;
    j["sampling_uncertainty"] = {{"per_invariant", perInvariant}, {"side", side}, {"source", s->source},
                                 {"extrapolated", s->extrapolated}, {"order", s->order},
                                 {"fine_vertices", s->fineVertices}, {"safety", s->safety},
                                 {"below_validated_size", s->belowValidatedSize},
                                 {"interpolated_boundary_vertices", s->interpolatedBoundaryVertices},
                                 {"seconds", s->seconds}};
  }
  j["warnings"] = context.warnings;
  j["timings_s"] = {{"read", context.readSeconds}, {"clean", context.cleanSeconds}, {"solve", report.solveSeconds},
                    {"write", context.writeSeconds}, {"total", context.totalSeconds}};
  return j;
}

}  // namespace io

std::string moduleReportToJson(const ModuleReport& report, const TriangleMesh& mesh, const ModuleJsonContext& context) {
  return detail::jsonText(io::toJson(report, mesh, context));
}
std::string boundaryLoopToJson(const BoundaryLoop& loop) { return detail::jsonText(io::toJson(loop)); }
std::string topologyToJson(const TopologyInfo& info) { return detail::jsonText(io::toJson(info)); }

}  // namespace conformod
