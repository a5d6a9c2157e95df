#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "module_options.h"
#include "staged_outputs.h"
#include "conformod/errors.h"
#include "conformod/invariants/module.h"
#include "conformod/render/planar_render.h"
#include "conformod/render/scene_builders.h"
#include "conformod/render/texture_export.h"

namespace conformod::cli {
namespace {

struct ModuleArgs {
  std::string path;
  std::string corners;
  bool json = false;
  std::string mapPath;
  std::string uvPath;
  std::string pngPath;
  std::string svgPath;
  int width = 1024;
  std::string refineTo;  // validated by refineTolerance()
  CLI::Option* refineToOption = nullptr;  // set by addRequestOptions: was --refine-to given?
  int order = 0;  // 0: not given (P2)
  int maxVertices = 3'000'000;
  long long cutVertex = -1;
  long long outerVertex = -1, concentricVertex = -1, axisVertex = -1;
  double curvatureTolerance = 1e-10;
  bool noErrorEstimate = false;
  std::string weld = "none";
  CLI::Option* maxVerticesOption = nullptr;         // set by addRequestOptions: a flag must never do nothing
  CLI::Option* curvatureToleranceOption = nullptr;
};

/// --refine-to: a positive finite number (absent: no refinement).
double refineTolerance(const std::string& text) {
  std::size_t used = 0;
  double tol = 0;
  try {
    tol = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size()) throw UsageError("--refine-to: '" + text + "' is not a number");
  if (!std::isfinite(tol) || !(tol > 0))
    throw UsageError("--refine-to must be a positive finite relative width (got " + text + ")");
  return tol;
}

ModuleRequest makeRequest(const ModuleArgs& args) {
  ModuleRequest request;
  request.corners = parseCornersOption(args.corners);
  request.refineTolerance =
      args.refineToOption && args.refineToOption->count() > 0 ? refineTolerance(args.refineTo) : 0.0;
  request.order = args.order;
  request.maxVertices = args.maxVertices;
  request.cutStartVertex = args.cutVertex;
  request.outerVertex = args.outerVertex;
  request.concentricVertex = args.concentricVertex;
  request.axisVertex = args.axisVertex;
  request.curvatureTolerance = args.curvatureTolerance;
  request.errorEstimate = !args.noErrorEstimate;
  return request;
}

std::vector<std::string> moduleWarnings(const ModuleArgs& args, const ModuleRequest& request, const LoadedMesh& m,
                                        const ModuleReport& report) {
  std::vector<std::string> warnings = m.mesh.repairs;
  for (auto& w : warnings) w = "repaired: " + w;
  warnings.insert(warnings.end(), m.mesh.warnings.begin(), m.mesh.warnings.end());
  if (report.kind == ModuleKind::Quadrilateral && !request.corners && args.corners != "auto")
    warnings.push_back("no --corners given: used --corners auto");
  warnings.insert(warnings.end(), report.warnings.begin(), report.warnings.end());
  return warnings;
}

/// The options that shape the ModuleRequest; view and serve take the same ones (addModuleRequestOptions).
void addRequestOptions(CLI::App& cmd, ModuleArgs& args) {
  addCornersOption(cmd, "--corners", args.corners,
                  "quadrilateral corners P1,P2,P3,P4 (0-based input vertex ids, cyclic order along the boundary, "
                  "either direction) or 'auto' (equal boundary arc length from the smallest boundary vertex id)");
  args.refineToOption = cmd.add_option("--refine-to", args.refineTo,
                  "refine (without changing the surface) until the bracket's relative width is <= TOL");
  cmd.add_option("--order", args.order, "finite elements for quadrilaterals and annuli: 1 (P1) or 2 (P2, default)")
      ->check(CLI::IsMember({1, 2}));
  args.maxVerticesOption =
      cmd.add_option("--max-vertices", args.maxVertices, "vertex limit for --refine-to")->check(CLI::PositiveNumber);
  cmd.add_option("--cut-vertex", args.cutVertex, "annulus: outer-loop vertex id where the cut path starts");
  cmd.add_option("--outer-vertex", args.outerVertex,
                  "circle domain: a vertex on the loop that becomes the unit circle (default: the longest loop)");
  cmd.add_option("--concentric-vertex", args.concentricVertex,
                  "circle domain: a vertex on the loop made concentric (default: largest concentric radius)");
  cmd.add_option("--axis-vertex", args.axisVertex,
                  "circle domain: a vertex on the loop whose centre goes on the +imaginary axis");
  args.curvatureToleranceOption = cmd.add_option("--curvature-tolerance", args.curvatureTolerance,
                  "circle domain: stop Newton when max |K - K*| is below this")->check(CLI::PositiveNumber);
  cmd.add_flag("--no-error-estimate", args.noErrorEstimate, kNoErrorEstimateHelp);
}

/// A double for JSON: NaN / inf (an unknown uncertainty) → null.
nlohmann::json numberOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

/// The input surface (file vertex order) with the map as texture coordinates, normalised to [0,1]²
/// without changing the aspect ratio (a conformal checkerboard stays square).
void writeUvObj(const std::string& path, const LoadedMesh& m, const PlanarMap& map) {
  const int nIn = m.mesh.nInputVertices;
  Eigen::MatrixX2d uv = Eigen::MatrixX2d::Zero(nIn, 2);
  const Eigen::Vector2d lo = map.uv.colwise().minCoeff(), hi = map.uv.colwise().maxCoeff();
  const double scale = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  for (int i = 0; i < nIn; ++i) {
    const int v = m.mesh.internalVertex[i];
    if (v >= 0) uv.row(i) = (map.uv.row(v) - lo.transpose()) / scale;
  }
  Eigen::MatrixX3i F(m.mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) F(f, k) = m.mesh.inputVertex[m.mesh.F(f, k)];
  // Material + checkerboard texture first, so the OBJ never names files that do not exist.
  const UvTextureFiles texture = writeUvTexture(path);
  writeObj(path, m.soup.points, F, &uv, texture.mtlLib, texture.material);
}

/// Torus: the surface cut open along its homology basis (seam vertices duplicated, so vertex ids are those of
/// the cut mesh) with the flat-torus coordinates z / 4 as uv: the lattice vector 1 spans four checker squares.
void writeCutUvObj(const std::string& path, const PlanarMap& map) {
  const Eigen::MatrixX2d uv = map.uv / 4.0;  // one lattice unit = 1/4 texture repeat = 4 checker squares
  const UvTextureFiles texture = writeUvTexture(path);
  writeObj(path, map.V, map.F, &uv, texture.mtlLib, texture.material);
}

/// The torus part of the JSON (torus.h conventions).
nlohmann::json torusJson(const TorusResult& t, const TriangleMesh& mesh) {
  auto loop = [&mesh](const std::vector<int>& l) {
    std::vector<int> ids;
    for (int v : l) ids.push_back(mesh.inputVertex[v]);
    return ids;
  };
  return {{"re", t.tau.real()},
          {"im", t.tau.imag()},
          {"box", {{"re", {t.re.lo, t.re.hi}}, {"im", {t.im.lo, t.im.hi}}}},
          {"convention", "0 <= Re tau <= 1/2, |tau| >= 1: mirror images identified"},
          {"oriented", {{"re", t.tauOriented.real()}, {"im", t.tauOriented.imag()},
                        {"box", {{"re", {t.reOriented.lo, t.reOriented.hi}}, {"im", {t.im.lo, t.im.hi}}}},
                        {"convention", "-1/2 <= Re tau < 1/2, |tau| >= 1, Re tau <= 0 on |tau| = 1"}}},
          {"unreduced", {{"re", t.tauUnreduced.real()}, {"im", t.tauUnreduced.imag()}}},
          {"periods", {{"a", {1.0, 0.0}}, {"b", {t.tauUnreduced.real(), t.tauUnreduced.imag()}}}},
          {"reduction", t.reduction},
          {"homology_basis", {{"a", loop(t.loopA)}, {"b", loop(t.loopB)}}},
          {"energies", {{"0,1", t.energies[0]}, {"1,0", t.energies[1]}, {"1,1", t.energies[2]}, {"1,-1", t.energies[3]}}}};
}

/// The JSON `refinement` object: the final mesh, the element order, and one entry per solve.
nlohmann::json refinementJson(int rounds, const PlanarMap& map, bool limited, int order, int dofs,
                              const std::vector<RefinementStep>& history, double tolerance) {
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : history)
    steps.push_back({{"vertices", s.vertices}, {"dofs", s.dofs}, {"relative_width", s.relativeWidth},
                     {"indicator", s.indicator}});
  nlohmann::json j = {{"rounds", rounds}, {"vertices", map.V.rows()}, {"triangles", map.F.rows()},
                      {"limited", limited}, {"order", order}, {"dofs", dofs},
                      {"strategy", "adaptive (Dorfler 0.8 on the conformality defect, red-green)"},
                      {"tolerance", tolerance}, {"relative_width", history.back().relativeWidth},
                      {"reached", tolerance > 0 && history.back().relativeWidth <= tolerance}, {"history", steps}};
  if (limited) j["missed_by"] = history.back().relativeWidth / tolerance;
  return j;
}

/// The planar image as a flat mesh (z = 0).
void writeMapObj(const std::string& path, const PlanarMap& map) {
  Eigen::MatrixX3d P = Eigen::MatrixX3d::Zero(map.uv.rows(), 3);
  P.leftCols(2) = map.uv;
  writeObj(path, P, map.F);
}

void run(const ModuleArgs& args) {
  const auto t0 = Clock::now();
  const ModuleRequest request = makeRequest(args);
  // Output folders are checked before the work; the files appear all together at the end, or none do.
  StagedOutputs outputs;
  auto staged = [&outputs](const std::string& path) { return path.empty() ? path : outputs.stage(path); };
  const std::string mapFile = staged(args.mapPath), uvFile = staged(args.uvPath), pngFile = staged(args.pngPath),
                    svgFile = staged(args.svgPath);

  const LoadedMesh m = loadMesh(args.path, CleanOptions{weldModeFromString(args.weld)});
  const ModuleReport report = aboutFile(args.path, [&] {
    const TopologyClass c = m.topology.topologyClass;
    if (args.curvatureToleranceOption && args.curvatureToleranceOption->count() > 0 &&
        c != TopologyClass::MultiplyConnected && c != TopologyClass::Closed && c != TopologyClass::Unsupported)
      throw InvalidRequestError("--curvature-tolerance applies to circle domains (3 or more boundary loops); this "
                                "mesh is " + std::string(c == TopologyClass::Disk ? "a disk" : "an annulus"));
    if (args.maxVerticesOption && args.maxVerticesOption->count() > 0 && !(request.refineTolerance > 0))
      throw InvalidRequestError("--max-vertices limits --refine-to, which is not given");
    return computeModule(m.mesh, *m.conn, request);
  });
  const std::vector<std::string> warnings = moduleWarnings(args, request, m, report);

  const PlanarMap& map = report.map();
  const auto tWrite = Clock::now();
  if (!mapFile.empty()) writeMapObj(mapFile, map);
  if (!uvFile.empty()) {
    if (report.torus) writeCutUvObj(uvFile, map);
    else writeUvObj(uvFile, m, map);
  }
  if (!args.pngPath.empty() || !args.svgPath.empty()) {
    const std::string title = std::filesystem::path(args.path).filename().string();
    const PlanarScene scene = report.quadrilateral ? quadrilateralPlanarScene(*report.quadrilateral, title)
                              : report.annulus     ? annulusPlanarScene(*report.annulus, title)
                              : report.torus       ? torusPlanarScene(*report.torus, title)
                                                   : circleDomainPlanarScene(*report.circleDomain, title);
    RenderOptions options;
    options.width = args.width;
    if (!pngFile.empty()) writePlanarPng(scene, pngFile, options);
    if (!svgFile.empty()) writePlanarSvg(scene, svgFile, options);
  }
  outputs.commit();
  const double writeSeconds = secondsSince(tWrite);

  nlohmann::json loops = nlohmann::json::array();
  for (const auto& l : report.topology.loops) loops.push_back(loopJson(l));
  nlohmann::json j = {{"input", inputJson(m)},
                      {"topology", topologyJson(report.topology)},
                      {"method", toString(report.kind)},
                      {"module", report.module},
                      {"bounds", report.hasBounds ? nlohmann::json{report.bounds.lo, report.bounds.hi} : nlohmann::json()},
                      {"invariants", report.invariants},
                      {"loops", loops}};
  nlohmann::json solver;
  if (report.quadrilateral) {
    const auto& q = *report.quadrilateral;
    j["corners"] = report.corners;
    j["energies"] = {{"f1", q.energyF1}, {"f2", q.energyF2}};
    j["energy_bounds"] = {{"f1", {q.energyF1Bounds.lo, q.energyF1Bounds.hi}},
                          {"f2", {q.energyF2Bounds.lo, q.energyF2Bounds.hi}}};
    j["refinement"] = refinementJson(q.refinementRounds, q.map, q.refinementLimited, q.order, q.dofs,
                                     q.refinementHistory, request.refineTolerance);
    j["refinement"]["corner_grading_levels"] = q.cornerGradingLevels;
    solver = {{"analyze_s", q.solver.analyzeSeconds}, {"factor_s", q.solver.factorSeconds},
              {"solve_s", q.solver.solveSeconds}, {"factorizations", q.solver.factorCount}};
  } else if (report.circleDomain) {
    const auto& c = *report.circleDomain;
    nlohmann::json circles = nlohmann::json::array();
    for (const auto& circle : c.circles)
      circles.push_back({{"loop", {{"min_vertex", circle.minVertex}, {"vertices", circle.nVertices}, {"length", circle.length}}},
                         {"role", circle.role},
                         {"center", {circle.center.x(), circle.center.y()}},
                         {"radius", circle.radius},
                         {"roundness", circle.roundness},
                         {"uncertainty", {{"center", {numberOrNull(circle.centerUncertainty.x()),
                                                      numberOrNull(circle.centerUncertainty.y())}},
                                          {"radius", numberOrNull(circle.radiusUncertainty)}}},
                         {"hyperbolic_length", numberOrNull(circle.hyperbolicLength)},
                         {"hyperbolic_length_uncertainty", numberOrNull(circle.hyperbolicLengthUncertainty)}});
    j["circles"] = circles;
    nlohmann::json uncertainty = nlohmann::json::array();
    for (double u : c.uncertainty) uncertainty.push_back(numberOrNull(u));
    j["uncertainty"] = uncertainty;
    j["error_estimate"] = c.estimate.computed
                              ? nlohmann::json{{"method", "richardson_midpoint_subdivision"},
                                               {"reported", "coarse"},
                                               {"order", c.estimate.order},
                                               {"safety", c.estimate.safety},
                                               {"fine_vertices", c.estimate.fineVertices},
                                               {"fine_newton_steps", c.estimate.fineFlow.newtonSteps},
                                               {"seconds", c.estimate.seconds}}
                              : nlohmann::json();
    j["map_faces"] = "intrinsic_delaunay";
    j["flipped_triangles"] = c.flippedInputTriangles;
    j["map_flipped_triangles"] = c.mapFlippedTriangles;
    j["hyperbolic"] = {{"area", c.hyperbolicArea},
                       {"newton_steps", c.hyperbolicFlow.newtonSteps},
                       {"final_angle_error", c.hyperbolicFlow.finalAngleError},
                       {"degenerate_triangles", c.hyperbolicFlow.degenerateTriangles},
                       {"seconds", c.hyperbolicSeconds},
                       {"error_estimate", !args.noErrorEstimate},
                       {"tie_tolerance", c.tieTolerance}};
    j["flow"] = {{"newton_steps", c.flow.newtonSteps},
                 {"flips", c.flow.flips},
                 {"final_curvature_error", c.flow.finalCurvatureError},
                 {"max_gauss_bonnet_error", c.flow.maxGaussBonnetError},
                 {"seconds", c.flow.seconds},
                 {"step_seconds", c.flow.stepSeconds}};
    solver = {{"symbolic_analyses", c.flow.symbolicAnalyses}};
  } else if (report.torus) {
    const auto& t = *report.torus;
    j["tau"] = torusJson(t, m.mesh);
    j["refinement"] = {{"rounds", t.refinementRounds}, {"vertices", t.vertices}, {"limited", t.refinementLimited}};
    solver = {{"analyze_s", t.solver.analyzeSeconds}, {"factor_s", t.solver.factorSeconds},
              {"solve_s", t.solver.solveSeconds}, {"factorizations", t.solver.factorCount}};
  } else {
    const auto& a = *report.annulus;
    j["energies"] = {{"f", a.energyF}, {"g", a.energyG}};
    j["outer_loop"] = loopJson(report.topology.loops[0]);
    // Core geodesic of the annulus (MATH.md), increasing in r: the bracket of r gives its bracket.
    j["hyperbolic_length"] = annulusCoreGeodesicLength(report.module);
    j["hyperbolic_length_bounds"] = {annulusCoreGeodesicLength(report.bounds.lo), annulusCoreGeodesicLength(report.bounds.hi)};
    std::vector<int> cut;
    for (int v : a.cut) cut.push_back(v < m.mesh.V.rows() ? m.mesh.inputVertex[v] : -1);
    j["cut"] = {{"vertices", a.cut.size()}, {"start_vertex", cut.front()}, {"end_vertex", cut.back()}};
    j["energy_bounds"] = {{"f", {a.energyFBounds.lo, a.energyFBounds.hi}},
                          {"g", {a.energyGBounds.lo, a.energyGBounds.hi}}};
    j["refinement"] = refinementJson(a.refinementRounds, a.map, a.refinementLimited, a.order, a.dofs,
                                     a.refinementHistory, request.refineTolerance);
    solver = {{"analyze_s", a.solver.analyzeSeconds}, {"factor_s", a.solver.factorSeconds},
              {"solve_s", a.solver.solveSeconds}, {"factorizations", a.solver.factorCount}};
  }
  j["solver"] = solver;
  j["warnings"] = warnings;
  j["timings_s"] = {{"read", m.readSeconds}, {"clean", m.cleanSeconds}, {"solve", report.solveSeconds},
                    {"write", writeSeconds}, {"total", secondsSince(t0)}};
  if (args.json) {
    printJson(j);
    return;
  }
  std::cout << std::setprecision(10);
  std::cout << m.path << ": " << toString(report.topology.topologyClass) << ", " << m.mesh.nInputVertices
            << " vertices, " << m.mesh.nInputFaces << " faces\n";
  if (report.quadrilateral)
    std::cout << "quadrilateral module h = " << report.module << "  (corners " << report.corners[0] << ","
              << report.corners[1] << "," << report.corners[2] << "," << report.corners[3] << ")\n";
  else if (report.annulus)
    std::cout << "annulus module r = " << report.module << "  (core geodesic hyperbolic length "
              << annulusCoreGeodesicLength(report.module) << ")\n";
  if (report.torus) {
    const auto& t = *report.torus;
    std::cout << "torus modulus tau = " << t.tau.real() << " + " << t.tau.imag() << " i  (mirror images identified)\n"
              << "rigorous box Re [" << t.re.lo << ", " << t.re.hi << "] x Im [" << t.im.lo << ", " << t.im.hi
              << "]\n";
  } else if (report.hasBounds) {
    std::cout << "rigorous bounds [" << report.bounds.lo << ", " << report.bounds.hi << "]  (relative width "
              << std::setprecision(3) << report.bounds.width() / report.module << ")\n";
  } else {
    const auto& c = *report.circleDomain;
    std::cout << "circle domain, " << c.circles.size() << " circles (" << c.flow.newtonSteps << " Newton steps, "
              << "curvature error " << std::setprecision(2) << c.flow.finalCurvatureError << ")\n"
              << std::setprecision(8);
    for (const auto& circle : c.circles)
      std::cout << "  " << std::setw(10) << std::left << circle.role << std::right << " loop min_vertex "
                << circle.minVertex << ": center (" << circle.center.x() << ", " << circle.center.y()
                << ") radius " << circle.radius << "  hyperbolic length " << circle.hyperbolicLength
                << "  roundness " << std::setprecision(2) << circle.roundness << std::setprecision(8) << "\n";
    std::cout << "invariants:";
    for (double x : report.invariants) std::cout << " " << x;
    std::cout << "\nuncertainty:" << std::setprecision(2);
    for (double u : c.uncertainty) std::cout << " " << u;
    std::cout << (c.estimate.computed ? "  (Richardson estimate, mesh vs midpoint subdivision)" : "  (not estimated)")
              << "\ninput faces flipped by the map: " << c.flippedInputTriangles << std::setprecision(8) << "\n";
  }
  std::cout << "time " << std::setprecision(3) << secondsSince(t0) << " s\n";
  for (const auto& w : warnings) std::cerr << "conformod: warning: " << w << "\n";
}

}  // namespace

ModuleRequestOptions addModuleRequestOptions(CLI::App& cmd) {
  auto args = std::make_shared<ModuleArgs>();
  addRequestOptions(cmd, *args);
  return {[args] { return makeRequest(*args); },
          [args](const ModuleRequest& request, const LoadedMesh& m, const ModuleReport& report) {
            return moduleWarnings(*args, request, m, report);
          }};
}

void registerModuleCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "module", "Conformal invariants: quadrilateral (disk + 4 corners), annulus (2 loops), circle domain (3+ loops), "
      "torus (closed genus 1)");
  auto args = std::make_shared<ModuleArgs>();
  cmd->add_option("MESH", args->path, "mesh file (.obj, .off, .ply, .stl)")->required();
  addRequestOptions(*cmd, *args);
  cmd->add_flag("--json", args->json, "print one JSON object on stdout");
  cmd->add_option("--map", args->mapPath,
                  "write the planar image (rectangle, annulus, circle domain or torus) as OBJ; circle domains: on "
                  "the flow's intrinsic Delaunay faces, where it is an embedding");
  cmd->add_option("--uv", args->uvPath,
                  "write the input surface with the map as texture coordinates (OBJ); a torus is cut open along its "
                  "homology basis (seam vertices duplicated)");
  cmd->add_option("--png", args->pngPath, "draw the planar image (mesh, loops by role, corners, caption) as PNG");
  cmd->add_option("--svg", args->svgPath, "the same picture as SVG");
  cmd->add_option("--width", args->width, "picture width in pixels (PNG) or points (SVG)")->check(CLI::Range(16, 16384));
  addWeldOption(*cmd, args->weld);
  cmd->callback([args] { run(*args); });
}

}  // namespace conformod::cli
