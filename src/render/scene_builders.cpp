#include "conformod/render/scene_builders.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {
namespace {

std::string sizeLine(const PlanarMap& map, int refinementRounds) {
  std::string line = std::to_string(map.V.rows() > 0 ? map.V.rows() : map.uv.rows()) + " vertices, " +
                     std::to_string(map.F.rows()) + " faces";
  if (refinementRounds > 0)
    line += " (refined " + std::to_string(refinementRounds) + (refinementRounds == 1 ? " time)" : " times)");
  return line;
}

std::string joinCaption(const std::string& title, const std::string& a, const std::string& b) {
  return (title.empty() ? "" : title + "\n") + a + "\n" + b;
}

void requireMap(const PlanarMap& map, const char* what) {
  if (map.uv.rows() == 0 || map.F.rows() == 0) throw InvalidInputError(std::string(what) + ": the map is empty");
}

}  // namespace

std::string formatNumber(double x, int significantDigits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", significantDigits, x);
  return buffer;
}

std::vector<std::vector<int>> boundaryLoopsOfFaces(const Eigen::MatrixX3i& F, int nVertices) {
  const SurfaceMesh conn(F, nVertices);
  std::vector<std::vector<int>> loops = conn.boundaryLoops();
  for (auto& loop : loops) std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
  std::sort(loops.begin(), loops.end(), [](const auto& a, const auto& b) { return a.front() < b.front(); });
  return loops;
}

namespace {

/// Caption line naming the module, its bracket and (when drawn) the iso-line colours.
std::string moduleCaption(const std::string& name, double module, const Interval& bounds, const std::string& iso = "") {
  return name + " = " + formatNumber(module) + "   bracket [" + formatNumber(bounds.lo) + ", " +
         formatNumber(bounds.hi) + "]" + (iso.empty() ? "" : "   iso-lines: " + iso);
}

}  // namespace

PlanarScene quadrilateralPlanarScene(const QuadrilateralResult& result, const std::string& title) {
  const PlanarMap& map = result.map;
  requireMap(map, "quadrilateral picture");
  PlanarScene scene;
  scene.uv = map.uv;
  scene.F = map.F;
  const auto loops = boundaryLoopsOfFaces(map.F, static_cast<int>(map.uv.rows()));
  const std::vector<int>* loop = nullptr;
  for (const auto& l : loops)
    if (std::find(l.begin(), l.end(), result.corners[0]) != l.end()) loop = &l;
  if (!loop) throw InvalidInputError("quadrilateral picture: corner p1 is not a boundary vertex of the map");
  const int n = static_cast<int>(loop->size());
  std::array<int, 4> position{};
  for (int c = 0; c < 4; ++c) {
    const auto it = std::find(loop->begin(), loop->end(), result.corners[c]);
    if (it == loop->end()) throw InvalidInputError("quadrilateral picture: the corners are not on one boundary loop");
    position[c] = static_cast<int>(it - loop->begin());
  }
  // Corners may run with or against the loop's orientation: walk the way that meets p2 before p3 and p4.
  auto ahead = [&](int from, int to) { return ((to - from) % n + n) % n; };
  const int step = ahead(position[0], position[1]) < ahead(position[0], position[2]) ? 1 : -1;
  const char* roles[4] = {"side", "free", "side", "free"};  // f1 fixed on γ1, γ3; free on γ2, γ4
  for (int c = 0; c < 4; ++c) {
    std::vector<int> side;
    for (int p = position[c];; p = ((p + step) % n + n) % n) {
      side.push_back((*loop)[p]);
      if (p == position[(c + 1) % 4]) break;
    }
    scene.curves.push_back(side);
    scene.curveRoles.push_back(roles[c]);
    scene.curveClosed.push_back(false);
  }
  scene.marked.assign(result.corners.begin(), result.corners.end());
  scene.caption = joinCaption(title,
                              moduleCaption("quadrilateral  h", result.module, result.bounds),
                              sizeLine(map, result.refinementRounds));
  return scene;
}

PlanarScene annulusPlanarScene(const AnnulusResult& result, const std::string& title) {
  const PlanarMap& map = result.map;
  requireMap(map, "annulus picture");
  const auto loops = boundaryLoopsOfFaces(map.F, static_cast<int>(map.uv.rows()));
  if (loops.size() != 2)
    throw InvalidInputError("annulus picture: the map has " + std::to_string(loops.size()) + " boundary loops, not 2");
  auto meanRadius = [&](const std::vector<int>& loop) {
    double sum = 0;
    for (int v : loop) sum += map.uv.row(v).norm();
    return sum / static_cast<double>(loop.size());
  };
  const int outer = meanRadius(loops[0]) >= meanRadius(loops[1]) ? 0 : 1;
  PlanarScene scene;
  scene.uv = map.uv;
  scene.F = map.F;
  scene.curves = {loops[outer], loops[1 - outer]};
  scene.curveRoles = {"outer", "inner"};
  scene.curveClosed = {true, true};
  const bool cutValid = !result.cut.empty() && std::all_of(result.cut.begin(), result.cut.end(), [&](int v) {
    return v >= 0 && v < map.uv.rows();
  });
  if (cutValid) {
    scene.curves.push_back(result.cut);
    scene.curveRoles.push_back("cut");
    scene.curveClosed.push_back(false);
  }
  scene.circles = {PlanarCircle{Eigen::Vector2d::Zero(), 1.0, "outer"}};
  if (result.module > 0 && result.module < 1) scene.circles.push_back(PlanarCircle{Eigen::Vector2d::Zero(), result.module, "inner"});
  scene.caption = joinCaption(title,
                              moduleCaption("annulus  r", result.module, result.bounds),
                              sizeLine(map, result.refinementRounds));
  return scene;
}

PlanarScene circleDomainPlanarScene(const PlanarMap& map, const std::vector<PlanarCircle>& circles, const std::string& caption) {
  requireMap(map, "circle-domain picture");
  PlanarScene scene;
  scene.uv = map.uv;
  scene.F = map.F;
  scene.circles = circles;
  scene.caption = caption;
  for (const auto& loop : boundaryLoopsOfFaces(map.F, static_cast<int>(map.uv.rows()))) {
    std::string role = "inner";
    double best = std::numeric_limits<double>::infinity();
    for (const PlanarCircle& c : circles) {
      double sum = 0;
      for (int v : loop) sum += std::abs((map.uv.row(v).transpose() - c.center).norm() - c.radius);
      if (sum < best) {
        best = sum;
        role = c.role;
      }
    }
    scene.curves.push_back(loop);
    scene.curveRoles.push_back(role);
    scene.curveClosed.push_back(true);
  }
  return scene;
}

PlanarScene circleDomainPlanarScene(const CircleDomainResult& result, const std::string& title) {
  const PlanarMap& map = result.map;
  requireMap(map, "circle-domain picture");
  PlanarScene scene;
  scene.uv = map.uv;
  scene.F = map.F;
  // CircleDomainCircle::loop indexes SurfaceMesh::boundaryLoops() of the mesh the map lives on.
  const SurfaceMesh conn(map.F, static_cast<int>(map.uv.rows()));
  const auto& loops = conn.boundaryLoops();
  double roundness = 0;
  for (const CircleDomainCircle& c : result.circles) {
    scene.circles.push_back(PlanarCircle{c.center, c.radius, c.role});
    roundness = std::max(roundness, c.roundness);
    if (c.loop >= 0 && c.loop < static_cast<int>(loops.size())) {
      scene.curves.push_back(loops[c.loop]);
      scene.curveRoles.push_back(c.role);
      scene.curveClosed.push_back(true);
    }
  }
  const int holes = std::max(0, static_cast<int>(result.circles.size()) - 1);
  scene.caption = joinCaption(title,
                              "circle domain  r1 = " + formatNumber(result.module) + "   " + std::to_string(holes) +
                                  (holes == 1 ? " hole" : " holes") + "   max roundness " + formatNumber(roundness, 3),
                              sizeLine(map, 0));
  return scene;
}

namespace {

/// What the surface pictures of quadrilaterals and annuli share: the mapped mesh.
SurfaceScene surfaceSceneOf(const PlanarMap& map, const char* what, int isoLines) {
  requireMap(map, what);
  SurfaceScene scene;
  scene.V = map.V;
  scene.F = map.F;
  scene.uv = map.uv;
  scene.isoLines = isoLines;
  return scene;
}

}  // namespace

SurfaceScene quadrilateralSurfaceScene(const QuadrilateralResult& result, int isoLines, const std::string& title) {
  const PlanarMap& map = result.map;
  SurfaceScene scene = surfaceSceneOf(map, "quadrilateral surface picture", isoLines);
  scene.checker = SurfaceScene::Checker::Cartesian;
  scene.checkerSize = 1.0 / 16;  // the rectangle has width 1
  if (isoLines > 0 && result.f1.size() == map.V.rows() && result.f2.size() == map.V.rows())
    scene.isoFunctions = {result.f1, result.f2};
  scene.caption = joinCaption(title,
                              moduleCaption("quadrilateral  h", result.module, result.bounds,
                                            scene.isoFunctions.empty() ? "" : "f1 red, f2 black"),
                              sizeLine(map, result.refinementRounds));
  return scene;
}

SurfaceScene annulusSurfaceScene(const AnnulusResult& result, int isoLines, const std::string& title) {
  const PlanarMap& map = result.map;
  SurfaceScene scene = surfaceSceneOf(map, "annulus surface picture", isoLines);
  scene.checker = SurfaceScene::Checker::Polar;
  scene.polarSectors = 32;
  if (isoLines > 0 && result.f.size() == map.V.rows() && result.g.size() == map.V.rows()) {
    scene.isoFunctions = {result.f, result.g};
    scene.isoPeriods = {0, 1};
  }
  scene.caption = joinCaption(title,
                              moduleCaption("annulus  r", result.module, result.bounds,
                                            scene.isoFunctions.empty() ? "" : "f red, g black"),
                              sizeLine(map, result.refinementRounds));
  return scene;
}

SurfaceScene circleDomainSurfaceScene(const CircleDomainResult& result, int isoLines, const std::string& title) {
  const PlanarMap& map = result.map;
  SurfaceScene scene = surfaceSceneOf(map, "circle-domain surface picture", isoLines);
  scene.checker = SurfaceScene::Checker::Polar;  // the outer circle and the concentric hole are rings of it
  scene.polarSectors = 32;
  if (isoLines > 0) {
    // log|z| and arg z / 2π (multi-valued, period 1): orthogonal families, like the annulus's f and g.
    Eigen::VectorXd logRadius(map.uv.rows()), turns(map.uv.rows());
    for (Eigen::Index v = 0; v < map.uv.rows(); ++v) {
      logRadius[v] = std::log(std::max(map.uv.row(v).norm(), 1e-300));
      turns[v] = std::atan2(map.uv(v, 1), map.uv(v, 0)) / (2 * M_PI);
    }
    scene.isoFunctions = {logRadius, turns};
    scene.isoPeriods = {0, 1};
  }
  const int holes = std::max(0, static_cast<int>(result.circles.size()) - 1);
  scene.caption = joinCaption(title,
                              "circle domain  r1 = " + formatNumber(result.module) + "   " + std::to_string(holes) +
                                  (holes == 1 ? " hole" : " holes") +
                                  (scene.isoFunctions.empty() ? "" : "   iso-lines: log|z| red, arg z black"),
                              sizeLine(map, 0));
  return scene;
}

namespace {

std::string torusCaption(const TorusResult& result) {
  return "torus  tau = " + formatNumber(result.tau.real()) + " + " + formatNumber(result.tau.imag()) +
         "i   box Re [" + formatNumber(result.re.lo) + ", " + formatNumber(result.re.hi) + "] x Im [" +
         formatNumber(result.im.lo) + ", " + formatNumber(result.im.hi) + "]";
}

}  // namespace

PlanarScene torusPlanarScene(const TorusResult& result, const std::string& title) {
  const PlanarMap& map = result.map;
  requireMap(map, "torus picture");
  // Every face translated by the lattice vector that brings its centroid into the cell {s + tτ : 0 <= s, t < 1}:
  // the image of the whole torus tiles that fundamental parallelogram.
  const std::complex<double> tau = result.tauOriented;
  PlanarScene scene;
  scene.uv.resize(3 * map.F.rows() + 4, 2);
  scene.F.resize(map.F.rows(), 3);
  for (Eigen::Index f = 0; f < map.F.rows(); ++f) {
    std::complex<double> z[3], centroid = 0;
    for (int k = 0; k < 3; ++k) {
      z[k] = {map.uv(map.F(f, k), 0), map.uv(map.F(f, k), 1)};
      centroid += z[k] / 3.0;
    }
    const double tt = centroid.imag() / tau.imag();  // centroid = ss + tt·τ
    const double t = std::floor(tt), s = std::floor(centroid.real() - tt * tau.real());
    for (int k = 0; k < 3; ++k) {
      const std::complex<double> w = z[k] - s - t * tau;
      scene.uv.row(3 * f + k) << w.real(), w.imag();
      scene.F(f, k) = static_cast<int>(3 * f + k);
    }
  }
  const Eigen::Index c = 3 * map.F.rows();
  const std::complex<double> corner[4] = {0.0, 1.0, 1.0 + tau, tau};
  for (int k = 0; k < 4; ++k) scene.uv.row(c + k) << corner[k].real(), corner[k].imag();
  scene.curves = {{static_cast<int>(c), static_cast<int>(c + 1), static_cast<int>(c + 2), static_cast<int>(c + 3)}};
  scene.curveRoles = {"side"};
  scene.curveClosed = {true};
  scene.caption = joinCaption(title, torusCaption(result),
                              sizeLine(map, result.refinementRounds) + "   cell 0, 1, 1 + t, t   (oriented t = " +
                                  formatNumber(tau.real()) + " + " + formatNumber(tau.imag()) + "i)");
  return scene;
}

SurfaceScene torusSurfaceScene(const TorusResult& result, int isoLines, const std::string& title) {
  const PlanarMap& map = result.map;
  SurfaceScene scene = surfaceSceneOf(map, "torus surface picture", isoLines);
  scene.checker = SurfaceScene::Checker::Cartesian;
  scene.checkerSize = 1.0 / 8;  // the lattice vector 1 spans 8 squares
  if (isoLines > 0) scene.isoFunctions = {map.uv.col(0), map.uv.col(1)};
  scene.caption = joinCaption(title, torusCaption(result),
                              sizeLine(map, result.refinementRounds) + (isoLines > 0 ? "   iso-lines: Re z red, Im z black" : ""));
  return scene;
}

}  // namespace conformod
