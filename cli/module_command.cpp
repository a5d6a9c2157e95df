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
#include "conformod/mesh/corner_uv_lengths.h"
#include "conformod/render/planar_render.h"
#include "conformod/render/scene_builders.h"
#include "conformod/render/texture_export.h"
#include "conformod/io/input_ids.h"
#include "conformod/io/module_json.h"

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
  /// The options with a field of their own are parsed straight into the request (its defaults are the flags'),
  /// the others (corners, refine-to, no-error-estimate) by makeRequest.
  ModuleRequest request;
  bool noErrorEstimate = false;
  bool samplingUncertainty = false;
  std::string weld = "none";
  std::string solver = "auto";  // --solver, parsed by makeRequest
  std::string method = "auto";  // --method, parsed by makeRequest
  std::string lengthsFrom;      // --lengths-from: "" (the embedding) or "uv"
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

/// The request the flags ask for, checked by the library's validateRequest (a bad value is a usage error).
ModuleRequest makeRequest(const ModuleArgs& args) {
  ModuleRequest request = args.request;
  request.corners = parseCornersOption(args.corners);
  request.refineTolerance =
      args.refineToOption && args.refineToOption->count() > 0 ? refineTolerance(args.refineTo) : 0.0;
  request.errorEstimate = !args.noErrorEstimate;
  try {
    request.solver = parseLinearSolver(args.solver);
    request.method = moduleMethodFromString(args.method);
    validateRequest(request);
  } catch (const InvalidRequestError& e) {  // a flag's value out of range: a usage error (exit 2)
    throw e.field() ? UsageError(*e.field(), e.reason()) : UsageError(e.what());
  }
  return request;
}

/// Everything `module` warns about: repairs, mesh warnings, automatic corners it chose unasked, the report's own.
std::vector<std::string> moduleWarnings(const ModuleArgs& args, const ModuleRequest& request, const LoadedMesh& m,
                                        const ModuleReport& report) {
  std::vector<std::string> notes;
  if (report.kind() == ModuleKind::Quadrilateral && !request.corners && args.corners != "auto")
    notes.push_back("no --corners given: used --corners auto");
  return conformod::moduleWarnings(m.mesh, report, notes);
}

/// A flag given explicitly that would do nothing on this mesh is refused (the library sees only values).
void refuseFlagsThatDoNotApply(const ModuleArgs& args, const ModuleRequest& request, const TopologyInfo& topology) {
  const TopologyClass c = topology.topologyClass;
  if (args.curvatureToleranceOption && args.curvatureToleranceOption->count() > 0 &&
      c != TopologyClass::MultiplyConnected && c != TopologyClass::Closed && c != TopologyClass::Unsupported)
    throw InvalidRequestError("--curvature-tolerance applies to circle domains (3 or more boundary loops); this "
                              "mesh is " + std::string(c == TopologyClass::Disk ? "a disk" : "an annulus"));
  if (args.maxVerticesOption && args.maxVerticesOption->count() > 0 && !(request.refineTolerance > 0))
    throw InvalidRequestError("--max-vertices limits --refine-to, which is not given");
}

/// The options that shape the ModuleRequest; view and serve take the same ones (addModuleRequestOptions).
void addRequestOptions(CLI::App& cmd, ModuleArgs& args) {
  addCornersOption(cmd, "--corners", args.corners,
                  "quadrilateral corners P1,P2,P3,P4 (0-based input vertex ids, cyclic order along the boundary, "
                  "either direction) or 'auto' (equal boundary arc length from the smallest boundary vertex id)");
  args.refineToOption = cmd.add_option("--refine-to", args.refineTo,
                  "refine (without changing the surface) until the bracket's relative width is <= TOL");
  // The values' ranges are checked by validateRequest (makeRequest), the same for the CLI and Python; only the
  // flag's own rule stays here: --order 0 (the library's "default") is not a value a user may type.
  cmd.add_option("--order", args.request.order, "finite elements: 1 (P1) or 2 (P2); default 2 for quadrilaterals and annuli, 1 for period matrices")
      ->check(CLI::IsMember({1, 2}));
  cmd.add_option("--solver", args.solver,
                 "quadrilaterals and annuli: linear solver auto (default: Cholesky while its memory, estimated first, fits "
                 "640 MiB; else conjugate gradient with multigrid), direct or iterative")
      ->check(CLI::IsMember({"auto", "direct", "iterative"}));
  args.maxVerticesOption = cmd.add_option("--max-vertices", args.request.maxVertices, "vertex limit for --refine-to");
  cmd.add_option("--cut-vertex", args.request.cutStartVertex, "annulus: outer-loop vertex id where the cut path starts");
  cmd.add_option("--outer-vertex", args.request.outerVertex,
                  "circle domain: a vertex on the loop that becomes the unit circle (default: the longest loop)");
  cmd.add_option("--concentric-vertex", args.request.concentricVertex,
                  "circle domain: a vertex on the loop made concentric (default: largest concentric radius)");
  cmd.add_option("--axis-vertex", args.request.axisVertex,
                  "circle domain: a vertex on the loop whose centre goes on the +imaginary axis");
  args.curvatureToleranceOption = cmd.add_option("--curvature-tolerance", args.request.curvatureTolerance,
                  "circle domain: stop Newton when max |K - K*| is below this");
  cmd.add_flag("--no-error-estimate", args.noErrorEstimate, kNoErrorEstimateHelp);
  cmd.add_flag("--hyperbolic-lengths", args.request.hyperbolicLengths,
               "bordered surfaces with a period matrix (genus >= 1, or --method double) and Euler characteristic < 0: "
               "also the boundary geodesics' hyperbolic lengths with their uncertainties");
  cmd.add_option("--method", args.method,
                 "auto (default: by topology; closed genus >= 2 and bordered genus >= 1 get a period matrix) or "
                 "double (the period matrix of the Schottky double, for any surface with boundary)")
      ->check(CLI::IsMember({"auto", "double"}));
}

/// The input surface (file vertex order) with the map as texture coordinates, normalised to [0,1]²
/// without changing the aspect ratio (a conformal checkerboard stays square).
/// Vertices the cleaning dropped get uv (0, 0).
void writeUvObj(const std::string& path, const LoadedMesh& m, const ModuleReport& report) {
  const PlanarMap& map = report.map();
  const Eigen::Vector2d lo = map.uv.colwise().minCoeff(), hi = map.uv.colwise().maxCoeff();
  const double scale = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  Eigen::MatrixX2d uv = inputUv(m.mesh, report);
  for (Eigen::Index i = 0; i < uv.rows(); ++i)
    uv.row(i) = std::isnan(uv(i, 0)) ? Eigen::RowVector2d::Zero() : Eigen::RowVector2d((uv.row(i) - lo.transpose()) / scale);
  // Material + checkerboard texture first, so the OBJ never names files that do not exist.
  const UvTextureFiles texture = writeUvTexture(path);
  writeObj(path, m.inputPoints(), inputFaces(m.mesh), &uv, texture.mtlLib, texture.material);
}

/// Torus: the surface cut open along its homology basis (seam vertices duplicated, so vertex ids are those of
/// the cut mesh) with the flat-torus coordinates z / 4 as uv: the lattice vector 1 spans four checker squares.
void writeCutUvObj(const std::string& path, const PlanarMap& map) {
  const Eigen::MatrixX2d uv = map.uv / 4.0;  // one lattice unit = 1/4 texture repeat = 4 checker squares
  const UvTextureFiles texture = writeUvTexture(path);
  writeObj(path, map.V, map.F, &uv, texture.mtlLib, texture.material);
}

/// The planar image as a flat mesh (z = 0).
void writeMapObj(const std::string& path, const PlanarMap& map) {
  Eigen::MatrixX3d P = Eigen::MatrixX3d::Zero(map.uv.rows(), 3);
  P.leftCols(2) = map.uv;
  writeObj(path, P, map.F);
}

/// The output files, staged: their folders are checked before the work, and they appear all together at the end
/// (StagedOutputs::commit), or none do. Empty: not asked for.
struct OutputFiles {
  StagedOutputs outputs;
  std::string map, uv, png, svg;
};

void stageOutputs(const ModuleArgs& args, OutputFiles& files) {
  auto staged = [&files](const std::string& path) { return path.empty() ? path : files.outputs.stage(path); };
  files.map = staged(args.mapPath);
  files.uv = staged(args.uvPath);
  files.png = staged(args.pngPath);
  files.svg = staged(args.svgPath);
}

/// The picture of the planar image of whichever method ran.
PlanarScene planarScene(const ModuleReport& report, const std::string& title) {
  if (const auto* q = report.quadrilateral()) return quadrilateralPlanarScene(*q, title);
  if (const auto* a = report.annulus()) return annulusPlanarScene(*a, title);
  if (const auto* t = report.torus()) return torusPlanarScene(*t, title);
  return circleDomainPlanarScene(*report.circleDomain(), title);
}

/// Writes the requested files (--map, --uv, --png, --svg) and commits them; returns the seconds it took.
double writeOutputs(const ModuleArgs& args, const LoadedMesh& m, const ModuleReport& report, OutputFiles& files) {
  const auto t0 = Clock::now();
  files.outputs.writeThenCommit([&] {
    const PlanarMap& map = report.map();
    if (!files.map.empty()) writeMapObj(files.map, map);
    if (!files.uv.empty()) {
      if (report.torus()) writeCutUvObj(files.uv, map);
      else writeUvObj(files.uv, m, report);
    }
    if (!files.png.empty() || !files.svg.empty()) {
      const PlanarScene scene = planarScene(report, std::filesystem::path(args.path).filename().string());
      RenderOptions options;
      options.width = args.width;
      if (!files.png.empty()) writePlanarPng(scene, files.png, options);
      if (!files.svg.empty()) writePlanarSvg(scene, files.svg, options);
    }
  });
  return secondsSince(t0);
}

/// The circle-domain part of the text summary: circles, invariants and their estimated uncertainties.
void printCircleDomainText(const ModuleReport& report, const CircleDomainResult& c) {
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
  std::cout << (c.estimate.computed ? "  (Richardson estimate, mesh vs interpolatory subdivision)" : "  (not estimated)")
            << "\ninput faces flipped by the map: " << c.flippedInputTriangles << std::setprecision(8) << "\n";
}

/// The period-matrix part of the text summary: reduced Ω and the energy spectrum with its brackets.
void printPeriodMatrixText(const PeriodMatrixModule& p) {
  std::cout << "period matrix, genus " << p.genus << (p.schottkyDouble ? " (of the Schottky double)" : "") << ", class "
            << p.classKey << "; Siegel-reduced Omega (re | im):\n" << std::setprecision(8);
  for (Eigen::Index i = 0; i < p.reduced.rows(); ++i) {
    std::cout << " ";
    for (Eigen::Index j = 0; j < p.reduced.cols(); ++j) std::cout << " " << p.reduced(i, j).real();
    std::cout << "  |";
    for (Eigen::Index j = 0; j < p.reduced.cols(); ++j) std::cout << " " << p.reduced(i, j).imag();
    std::cout << "\n";
  }
  std::cout << "energy spectrum (rigorous brackets):\n";
  for (const SpectrumValue& v : p.spectrum)
    std::cout << "  " << v.energy << "  [" << v.bounds.lo << ", " << v.bounds.hi << "]\n";
  if (!p.adapted) return;
  std::cout << "canonical reflection-adapted Omega = H'/2 + iT', T' (rows):\n";
  for (Eigen::Index i = 0; i < p.adapted->canonical.rows(); ++i) {
    std::cout << " ";
    for (Eigen::Index j = 0; j < p.adapted->canonical.cols(); ++j) std::cout << " " << p.adapted->canonical(i, j).imag();
    std::cout << "\n";
  }
  std::cout << "reflection spectrum (forms with zero periods on the reflection-invariant cycles; rigorous brackets):\n";
  for (const SpectrumValue& v : p.adapted->spectrum)
    std::cout << "  " << v.energy << "  [" << v.bounds.lo << ", " << v.bounds.hi << "]\n";
}

/// The human-readable summary (without --json); warnings go to stderr.
void printText(const LoadedMesh& m, const ModuleReport& report, const std::vector<std::string>& warnings,
               double totalSeconds) {
  std::cout << std::setprecision(10);
  std::cout << m.path << ": " << toString(report.topology.topologyClass) << ", " << m.mesh.nInputVertices
            << " vertices, " << m.mesh.nInputFaces << " faces\n";
  if (const auto* q = report.quadrilateral())
    std::cout << "quadrilateral module h = " << report.module << "  (corners " << q->inputCorners[0] << ","
              << q->inputCorners[1] << "," << q->inputCorners[2] << "," << q->inputCorners[3] << ")\n";
  else if (report.annulus())
    std::cout << "annulus module r = " << report.module << "  (core geodesic hyperbolic length "
              << annulusCoreGeodesicLength(report.module) << ")\n";
  if (const auto* p = report.periodMatrix()) {
    printPeriodMatrixText(*p);
  } else if (const auto* t = report.torus()) {
    std::cout << "torus modulus tau = " << t->tau.real() << " + " << t->tau.imag() << " i  (mirror images identified)\n"
              << "rigorous box Re [" << t->re.lo << ", " << t->re.hi << "] x Im [" << t->im.lo << ", " << t->im.hi
              << "]\n";
  } else if (report.bounds) {
    std::cout << "rigorous bounds [" << report.bounds->lo << ", " << report.bounds->hi << "]  (relative width "
              << std::setprecision(3) << report.bounds->width() / report.module << ")\n";
  } else {
    printCircleDomainText(report, *report.circleDomain());
  }
  std::cout << "time " << std::setprecision(3) << totalSeconds << " s\n";
  for (const auto& w : warnings) std::cerr << "conformod: warning: " << w << "\n";
}

void run(const ModuleArgs& args) {
  const auto t0 = Clock::now();
  const ModuleRequest request = makeRequest(args);
  OutputFiles files;
  stageOutputs(args, files);
  LoadedMesh m = loadMesh(args.path, CleanOptions{weldModeFromString(args.weld)});
  // The solve needs only the cleaned mesh: the file's polygons go before it (and its points unless --uv writes
  // them), ~65 MB at a million vertices.
  {
    PolygonSoup kept;  // (Eigen's move assignment swaps: the old points leave with `kept` at the brace)
    if (!args.uvPath.empty()) kept.points = std::move(m.soup.points);
    std::swap(m.soup, kept);
  }
  const ModuleReport report = aboutFile(args.path, [&] {
    refuseFlagsThatDoNotApply(args, request, m.topology);
    if (usesPeriodMatrix(m.topology, request) &&
        !(args.mapPath.empty() && args.uvPath.empty() && args.pngPath.empty() && args.svgPath.empty()))
      throw InvalidRequestError("--map, --uv, --png and --svg draw a planar image, which a period matrix does not have");
    ModuleRequest withLengths = request;
    if (args.lengthsFrom == "uv")
      withLengths.intrinsicLengths = std::make_shared<const Eigen::VectorXd>(objCornerUvLengths(args.path, m.mesh, *m.conn));
    return computeModule(m.mesh, *m.conn, m.topology, withLengths);
  });
  const std::vector<std::string> warnings = moduleWarnings(args, request, m, report);
  const double writeSeconds = writeOutputs(args, m, report, files);
  std::optional<SamplingUncertainty> sampling;
  if (args.samplingUncertainty)
    sampling = aboutFile(args.path, [&] { return estimateSamplingUncertainty(m.mesh, *m.conn, report); });
  if (!args.json) {
    if (sampling && sampling->computed) {
      std::cout << std::setprecision(3) << "sampling uncertainty (" << sampling->source << ") [";
      for (std::size_t i = 0; i < sampling->uncertainty.size(); ++i)
        std::cout << (i ? ", " : "") << sampling->uncertainty[i];
      std::cout << "]" << (sampling->belowValidatedSize ? " (below the validated mesh size)" : "") << "\n";
    }
    return printText(m, report, warnings, secondsSince(t0));
  }
  ModuleJsonContext context = moduleJsonContext(m);
  context.warnings = warnings;
  context.writeSeconds = writeSeconds;
  context.totalSeconds = secondsSince(t0);
  context.sampling = sampling;
  printJson(io::toJson(report, m.mesh, context));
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
  cmd->add_flag("--sampling-uncertainty", args->samplingUncertainty,
                "also estimate each invariant's distance to the smooth surface the mesh samples (a second solve on "
                "its smooth refinement; docs/sampling-uncertainty.md)");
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
  cmd->add_option("--lengths-from", args->lengthsFrom,
                  "uv: the metric from the OBJ's per-corner texture coordinates (an edge must have the same length in "
                  "its two faces) instead of the positions; closed surfaces of genus >= 1 and --method double")
      ->check(CLI::IsMember({"uv"}));
  cmd->callback([args] { run(*args); });
}

}  // namespace conformod::cli
