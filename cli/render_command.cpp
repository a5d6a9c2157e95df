#include "render_command.h"

#include "cli_common.h"

#include <array>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/module.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/file_checks.h"
#include "conformod/render/scene_builders.h"
#include "conformod/render/surface_render.h"

namespace conformod::cli {
namespace {

struct RenderArgs {
  std::string path;
  std::string corners;
  std::string pngPath;
  std::string up;
  int width = 1024;
  int isoLines = 0;
  std::string weld = "none";
};


/// "x", "-y", "+z" or three comma-separated numbers.
Eigen::Vector3d parseUp(const std::string& text) {
  const std::string axis = text.size() > 1 && (text[0] == '+' || text[0] == '-') ? text.substr(1) : text;
  const double sign = text[0] == '-' ? -1 : 1;
  if (axis == "x" || axis == "X") return sign * Eigen::Vector3d::UnitX();
  if (axis == "y" || axis == "Y") return sign * Eigen::Vector3d::UnitY();
  if (axis == "z" || axis == "Z") return sign * Eigen::Vector3d::UnitZ();
  Eigen::Vector3d v;
  std::stringstream stream(text);
  std::string item;
  int k = 0;
  while (std::getline(stream, item, ',')) {
    try {
      std::size_t used = 0;
      if (k < 3) v[k] = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      k = -10;
      break;
    }
    ++k;
  }
  if (k != 3 || !v.allFinite() || v.norm() == 0)
    throw UsageError("--up takes x, y, z, -x, -y, -z or a non-zero vector such as 0,0,1; got '" + text + "'");
  return v;
}

std::string fileName(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

void run(const RenderArgs& args) {
  if (args.pngPath.empty()) throw UsageError("render needs --png OUT.png");
  (void)outputDestination(args.pngPath);  // a device or FIFO there is refused before the work
  RenderOptions options;
  options.width = args.width;
  if (!args.up.empty()) options.upDirection = parseUp(args.up);
  const std::optional<std::array<long long, 4>> corners = parseCornersOption(args.corners);

  LoadedMesh loaded = loadMesh(args.path, CleanOptions{weldModeFromString(args.weld)});
  loaded.soup = PolygonSoup();  // the picture needs the cleaned mesh only
  const TriangleMesh& mesh = loaded.mesh;
  const SurfaceMesh& conn = *loaded.conn;
  const TopologyInfo& topology = loaded.topology;
  const std::string title = fileName(args.path);

  SurfaceScene scene;
  std::string summary;
  aboutFile(args.path, [&] {
  if (topology.topologyClass == TopologyClass::MultiplyConnected) {
    if (corners) throw UsageError("--corners applies to disks (quadrilaterals) only; this mesh has " +
                                  std::to_string(topology.loops.size()) + " boundary loops");
    CircleDomainOptions options;
    options.errorEstimate = false;  // the picture needs the map only, not the estimate's second flow
    CircleDomainResult result = computeCircleDomain(mesh, conn, topology, options);
    result.map.F = mesh.F;  // the picture textures the input surface (like --uv), not the intrinsic faces of --map
    scene = circleDomainSurfaceScene(result, args.isoLines, title);
    summary = "circle domain r1 = " + formatNumber(result.module);
  } else {
    ModuleRequest request;
    request.corners = corners;
    const ModuleReport report = computeModule(mesh, conn, topology, request);
    if (const QuadrilateralModule* q = report.quadrilateral()) {
      scene = quadrilateralSurfaceScene(*q, args.isoLines, title);
      summary = "quadrilateral h = " + formatNumber(report.module);
    } else if (const AnnulusResult* a = report.annulus()) {
      scene = annulusSurfaceScene(*a, args.isoLines, title);
      summary = "annulus r = " + formatNumber(report.module);
    } else if (const TorusResult* t = report.torus()) {
      scene = torusSurfaceScene(*t, args.isoLines, title);
      summary = "torus tau = " + formatNumber(t->tau.real()) + " + " + formatNumber(t->tau.imag()) + "i";
    } else if (const PeriodMatrixModule* p = report.periodMatrix()) {
      scene = periodMatrixSurfaceScene(*p, mesh.V, mesh.F, title);
      summary = p->classKey + " smallest energy = " + formatNumber(report.module) +
                (p->loops.empty() ? " (the basis lives on the Schottky double)" : ", homology basis drawn");
    } else {
      throw TopologyError("render supports disks, annuli, circle domains, tori and period matrices");
    }
    for (const auto& w : report.warnings) std::cerr << "conformod: warning: " << w << "\n";
  }
  });
  const RgbaImage image = renderSurface(scene, options);
  writePng(image, args.pngPath);
  std::cout << "wrote " << args.pngPath << " (" << image.width << "x" << image.height << "): " << summary << "\n";
}

}  // namespace

void registerRenderCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Picture of the surface textured with the checkerboard of its conformal map");
  auto args = std::make_shared<RenderArgs>();
  cmd->add_option("MESH", args->path, "mesh file (.obj, .off, .ply, .stl)")->required();
  cmd->add_option("--png", args->pngPath, "output PNG")->required();
  addCornersOption(*cmd, "--corners", args->corners,
                  "quadrilateral corners P1,P2,P3,P4 (0-based input vertex ids) or 'auto' (the default)");
  cmd->add_option("--width", args->width, "image width in pixels (16..16384; the height follows the surface)")
      ->check(CLI::Range(16, 16384));
  cmd->add_option("--iso", args->isoLines,
                  "draw N-1 iso-lines of f1 and f2 (quadrilateral), f and g (annulus), log|z| and arg z (circle "
                  "domain) or Re z and Im z (torus); 0: none")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--up", args->up, "world direction shown up: x, y, z, -x, -y, -z or a vector a,b,c (default y)");
  addWeldOption(*cmd, args->weld);
  cmd->callback([args] { run(*args); });
}

}  // namespace conformod::cli
