#include <cmath>
#include <map>
#include <set>
#include <iostream>
#include <sstream>

#include "cli_common.h"
#include "conformod/errors.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/closed_surface_generators.h"
#include "conformod/mesh/corner_uv_lengths.h"
#include "conformod/mesh/square_tiled_generators.h"
#include "conformod/mesh/torus_generators.h"

#include <random>

namespace conformod::cli {
namespace {

struct GenerateArgs {
  std::string kind;
  std::string out;
  double a = 1, b = 1, radius = 1, maxEdge = 0.03, R1 = 0.5, R2 = 1, L = 1, c = 1, H = 1, zCut = 0;
  int n = 64;
  std::vector<double> angles{0, 1, 2.5, 4};
  std::vector<double> cornerA{7, 5}, cornerB{-1, 2};
  std::vector<double> holes;  // cx, cy, r triples
  std::string input;
  int times = 1;
  double ringRadius = 2, tubeRadius = 1;
  int tubeResolution = 0, twist = 0;
  int genus = 2;
  std::string surface = "L3";
  std::vector<double> tau{0.3, 1.2};
};

/// Intrinsic surfaces (no embedding) are written with placeholder positions (seeded random points: non-degenerate
/// triangles) and their metric as per-corner texture coordinates, for `module --lengths-from uv`.
bool isIntrinsicKind(const std::string& kind) { return kind == "square-tiled" || kind == "flat-torus"; }

void writeIntrinsic(const GenerateArgs& g, nlohmann::json& j) {
  Eigen::MatrixX3i F;
  Eigen::MatrixX2d cornerUv;
  int nV = 0;
  if (g.kind == "square-tiled") {
    const SquareTiledSurface s = squareTiledSurfaceMesh(silholSurface(g.surface), g.n);
    F = s.F, cornerUv = s.cornerUv, nV = s.nVertices;
    j["surface"] = g.surface;
  } else {
    if (g.tau.size() != 2) throw UsageError("--tau takes two numbers re,im");
    const IntrinsicSurface s = flatTorusMesh({g.tau[0], g.tau[1]}, g.n, g.n);
    F = s.F, nV = s.nVertices;
    cornerUv.resize(3 * F.rows(), 2);
    for (Eigen::Index f = 0; f < F.rows(); ++f)  // unwrap each face next to its first corner (cells are small)
      for (int k = 0; k < 3; ++k) {
        Eigen::RowVector2d p = s.developed.row(F(f, k)), o = s.developed.row(F(f, 0));
        const Eigen::RowVector2d a(1, 0), b(g.tau[0], g.tau[1]);
        const Eigen::RowVector2d d = p - o;
        // the lattice translate of p nearest to o: subtract round coordinates of d in the basis (a, b)
        const double nb = std::round(d.y() / b.y()), na = std::round(d.x() - nb * b.x());
        cornerUv.row(3 * f + k) = p - na * a - nb * b;
      }
    j["exact_tau"] = g.tau;
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::MatrixX3d V(nV, 3);
  for (int v = 0; v < nV; ++v) V.row(v) << u(rng), u(rng), u(rng);
  writeCornerUvObj(g.out, V, F, cornerUv);
  j["vertices"] = nV;
  j["faces"] = F.rows();
}

/// The kinds each option shapes; an option given for another kind would do nothing, so it is refused.
void refuseOptionsOfOtherKinds(const CLI::App& cmd, const std::string& kind) {
  static const std::map<std::string, std::set<std::string>> kinds = {
      {"--width", {"rectangle", "bent-rectangle"}},
      {"--height", {"rectangle", "bent-rectangle"}},
      {"--radius", {"cylinder", "bent-rectangle"}},
      {"--max-edge", {"disk", "cap", "polygon", "circle-domain", "pretzel"}},
      {"--angles", {"disk", "cap"}},
      {"--A", {"polygon"}},
      {"--B", {"polygon"}},
      {"--R1", {"frustum"}},
      {"--R2", {"frustum"}},
      {"--slant", {"frustum"}},
      {"--waist", {"catenoid"}},
      {"--half-height", {"cylinder", "catenoid"}},
      {"--z-cut", {"cap"}},
      {"--holes", {"circle-domain"}},
      {"--ring-radius", {"torus"}},
      {"--tube-radius", {"torus"}},
      {"--tube-resolution", {"torus"}},
      {"--twist", {"torus"}},
      {"--input", {"subdivide"}},
      {"--times", {"subdivide"}},
      {"--genus", {"pretzel"}},
      {"--surface", {"square-tiled"}},
      {"--tau", {"flat-torus"}},
  };
  for (const CLI::Option* o : cmd.get_options()) {
    if (o->count() == 0) continue;
    for (const std::string& name : o->get_lnames())
      if (const auto it = kinds.find("--" + name); it != kinds.end() && !it->second.contains(kind))
        throw UsageError(it->first + " does not apply to generate " + kind);
  }
}

GeneratedSurface generate(const GenerateArgs& g) {
  const std::string& k = g.kind;
  if (k == "rectangle") return rectangleMesh(g.a, g.b, g.n, std::max(1, static_cast<int>(std::lround(g.n * g.b / g.a))));
  if (k == "bent-rectangle")
    return bentRectangleMesh(g.a, g.b, g.radius, g.n, std::max(1, static_cast<int>(std::lround(g.n * g.b / g.a))));
  if (k == "disk") return diskMesh(g.angles, g.maxEdge);
  if (k == "cap") return sphericalCapMesh(g.angles, g.zCut, g.maxEdge);
  if (k == "polygon") {
    if (g.cornerA.size() != 2 || g.cornerB.size() != 2) throw UsageError("--A and --B take two numbers each");
    return polygonQuadrilateralMesh({g.cornerA[0], g.cornerA[1]}, {g.cornerB[0], g.cornerB[1]}, g.maxEdge);
  }
  if (k == "cylinder") return cylinderMesh(g.radius, g.H, g.n);
  if (k == "frustum") return coneFrustumMesh(g.R1, g.R2, g.L, g.n);
  if (k == "catenoid") return catenoidMesh(g.c, g.H, g.n);
  if (k == "torus")
    return torusOfRevolutionMesh(g.ringRadius, g.tubeRadius, g.n, g.tubeResolution > 0 ? g.tubeResolution : std::max(3, g.n / 2),
                                 g.twist);
  if (k == "pretzel") return pretzelMesh(g.genus, g.maxEdge);
  if (k == "circle-domain") {
    if (g.holes.size() % 3 != 0) throw UsageError("--holes takes cx,cy,r triples");
    std::vector<Eigen::Vector2d> centers;
    std::vector<double> radii;
    for (std::size_t i = 0; i < g.holes.size(); i += 3) {
      centers.emplace_back(g.holes[i], g.holes[i + 1]);
      radii.push_back(g.holes[i + 2]);
    }
    return circleDomainMesh(centers, radii, g.maxEdge);
  }
  if (k == "subdivide") {
    if (g.input.empty()) throw UsageError("generate subdivide needs --input MESH");
    const TriangleMesh m = loadTriangleMesh(g.input);
    GeneratedSurface s;
    s.V = m.V;
    s.F = m.F;
    if (m.V.rows() != m.nInputVertices)
      throw InvalidInputError(g.input + ": mesh needed repairs; subdivide a clean mesh so vertex ids are kept");
    for (int i = 0; i < g.times; ++i) subdivideMidpoint(s.V, s.F);
    return s;
  }
  throw UsageError("unknown surface kind '" + k + "'");
}

}  // namespace

void registerGenerateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "generate",
      "Write a surface with a known module: rectangle, bent-rectangle, disk, cap, polygon, cylinder, frustum, "
      "catenoid, circle-domain, torus, pretzel (closed genus g), square-tiled and flat-torus (intrinsic: the metric "
      "as per-corner uv); or subdivide an existing mesh (midpoint 1-to-4, same surface)");
  auto g = std::make_shared<GenerateArgs>();
  cmd->add_option("KIND", g->kind, "surface kind")
      ->required()
      ->check(CLI::IsMember({"rectangle", "bent-rectangle", "disk", "cap", "polygon", "cylinder", "frustum",
                             "catenoid", "circle-domain", "torus", "pretzel", "square-tiled", "flat-torus",
                             "subdivide"}));
  cmd->add_option("OUT", g->out, "output OBJ file")->required();
  cmd->add_option("--width", g->a, "rectangle width (p1->p2)");
  cmd->add_option("--height", g->b, "rectangle height");
  cmd->add_option("--radius", g->radius, "cylinder / bending radius");
  cmd->add_option("-n,--resolution", g->n, "grid cells along the width, or vertices around (torus: along the ring)")->check(CLI::PositiveNumber);
  cmd->add_option("--max-edge", g->maxEdge, "target edge length for disk, cap, polygon, circle-domain");
  cmd->add_option("--angles", g->angles, "disk/cap: four marked boundary angles (radians)")->delimiter(',');
  cmd->add_option("--A", g->cornerA, "polygon: third corner x,y (corners 0, 1, A, B)")->delimiter(',');
  cmd->add_option("--B", g->cornerB, "polygon: fourth corner x,y")->delimiter(',');
  cmd->add_option("--R1", g->R1, "frustum: small radius");
  cmd->add_option("--R2", g->R2, "frustum: large radius");
  cmd->add_option("--slant", g->L, "frustum: slant length");
  cmd->add_option("--waist", g->c, "catenoid: waist radius c");
  cmd->add_option("--half-height,-H", g->H, "cylinder height, or catenoid half height");
  cmd->add_option("--z-cut", g->zCut, "cap: keep the unit sphere above z = Z");
  cmd->add_option("--holes", g->holes, "circle-domain: cx,cy,r,cx,cy,r,...")->delimiter(',');
  cmd->add_option("--ring-radius", g->ringRadius, "torus: distance R of the tube's centre from the axis");
  cmd->add_option("--tube-radius", g->tubeRadius, "torus: tube radius r < R");
  cmd->add_option("--tube-resolution", g->tubeResolution, "torus: vertices around the tube (default: n/2)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--twist", g->twist, "torus: shift the rows along the ring by this many cells over one turn of the tube");
  cmd->add_option("--input", g->input, "subdivide: mesh to subdivide");
  cmd->add_option("--times", g->times, "subdivide: number of 1-to-4 rounds")->check(CLI::Range(1, 6));
  cmd->add_option("--genus", g->genus, "pretzel: genus (closed surface: a plate with this many holes)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--surface", g->surface, "square-tiled: L3, S4 or S6 (Silhol's genus-2 surfaces); -n cells per square side")
      ->check(CLI::IsMember({"L3", "S4", "S6"}));
  cmd->add_option("--tau", g->tau, "flat-torus: re,im of the lattice (1, tau); -n cells per side")->delimiter(',');
  cmd->callback([cmd, g] {
    refuseOptionsOfOtherKinds(*cmd, g->kind);
    if (isIntrinsicKind(g->kind)) {
      nlohmann::json j = {{"path", g->out}, {"kind", g->kind}, {"metric", "per-corner uv (--lengths-from uv)"}};
      writeIntrinsic(*g, j);
      return printJson(j);
    }
    const GeneratedSurface s = generate(*g);
    writeObj(g->out, s.V, s.F);
    nlohmann::json j = {{"path", g->out}, {"kind", g->kind}, {"vertices", s.V.rows()}, {"faces", s.F.rows()}};
    if (s.marked.size() == 4) j["corners"] = s.marked;
    if (s.exactModule > 0) j["exact_module"] = s.exactModule;
    if (g->kind == "torus") j["exact_tau"] = {0.0, s.exactModule};
    printJson(j);
  });
}

}  // namespace conformod::cli
