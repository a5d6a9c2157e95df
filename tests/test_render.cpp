// Pictures of the maps (render/): sizes, pixel statistics, colours at known positions, SVG well-formedness,
// atomic writes and determinism. Scenes are built in memory with known geometry, so every sampled pixel
// position is computed from the same view transform the renderer uses.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/mesh/generators.h"
#include "conformod/render/image.h"
#include "conformod/render/planar_render.h"
#include "conformod/render/scene_builders.h"
#include "conformod/render/surface_render.h"
#include "conformod/render/texture_export.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace conformod;

namespace {

struct Pixel {
  double r, g, b;
};

Pixel at(const RgbaImage& image, double x, double y) {
  const int ix = std::clamp(static_cast<int>(std::floor(x)), 0, image.width - 1);
  const int iy = std::clamp(static_cast<int>(std::floor(y)), 0, image.height - 1);
  const std::uint8_t* p = image.pixel(ix, iy);
  return {p[0] / 255.0, p[1] / 255.0, p[2] / 255.0};
}

double distance(const Pixel& p, const Rgb& c) { return std::max({std::abs(p.r - c.r), std::abs(p.g - c.g), std::abs(p.b - c.b)}); }
bool isWhite(const Pixel& p) { return p.r > 0.99 && p.g > 0.99 && p.b > 0.99; }

/// Fraction of non-white pixels and number of distinct colours in the rows [0, rows).
std::pair<double, int> statistics(const RgbaImage& image, int rows) {
  std::set<std::uint32_t> colours;
  long long nonWhite = 0;
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      if (p[0] < 250 || p[1] < 250 || p[2] < 250) ++nonWhite;
      colours.insert((p[0] << 16) | (p[1] << 8) | p[2]);
    }
  return {static_cast<double>(nonWhite) / (static_cast<double>(rows) * image.width), static_cast<int>(colours.size())};
}

/// Planar grid [0,a] x [0,b], nx x ny cells, counter-clockwise triangles.
PlanarScene gridScene(double a, double b, int nx, int ny) {
  PlanarScene s;
  s.uv.resize((nx + 1) * (ny + 1), 2);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) s.uv.row(j * (nx + 1) + i) << a * i / nx, b * j / ny;
  s.F.resize(2 * nx * ny, 3);
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int v = j * (nx + 1) + i;
      s.F.row(f++) << v, v + 1, v + nx + 2;
      s.F.row(f++) << v, v + nx + 2, v + nx + 1;
    }
  return s;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A small strict well-formedness check: one root element, every tag closed in order, attributes quoted,
/// '&' only in entities, no '<' inside attribute values or text.
bool wellFormedXml(const std::string& xml, std::string& why) {
  std::vector<std::string> stack;
  std::size_t i = 0;
  int roots = 0;
  auto fail = [&](const std::string& m) {
    why = m + " at offset " + std::to_string(i);
    return false;
  };
  auto checkText = [&](std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to; ++k)
      if (xml[k] == '&') {
        const std::size_t semi = xml.find(';', k);
        if (semi == std::string::npos || semi - k > 10) return false;
      }
    return true;
  };
  while (i < xml.size()) {
    const std::size_t lt = xml.find('<', i);
    if (lt == std::string::npos) {
      if (!checkText(i, xml.size())) return fail("bad entity in text");
      break;
    }
    if (!checkText(i, lt)) return fail("bad entity in text");
    if (stack.empty() && roots > 0 && xml.find_first_not_of(" \t\r\n", i) < lt) return fail("text after the root");
    i = lt;
    if (xml.compare(i, 4, "<!--") == 0) {
      const std::size_t end = xml.find("-->", i);
      if (end == std::string::npos) return fail("unterminated comment");
      i = end + 3;
      continue;
    }
    if (xml.compare(i, 2, "<?") == 0) {
      const std::size_t end = xml.find("?>", i);
      if (end == std::string::npos) return fail("unterminated declaration");
      i = end + 2;
      continue;
    }
    if (xml.compare(i, 9, "<![CDATA[") == 0) {
      const std::size_t end = xml.find("]]>", i);
      if (end == std::string::npos) return fail("unterminated CDATA");
      i = end + 3;
      continue;
    }
    const bool closing = xml[i + 1] == '/';
    std::size_t k = i + (closing ? 2 : 1);
    const std::size_t nameStart = k;
    while (k < xml.size() && (std::isalnum(static_cast<unsigned char>(xml[k])) || xml[k] == ':' || xml[k] == '-' || xml[k] == '_' || xml[k] == '.')) ++k;
    const std::string name = xml.substr(nameStart, k - nameStart);
    if (name.empty()) return fail("empty tag name");
    // attributes: name="value" or name='value'
    while (k < xml.size() && xml[k] != '>' && !(xml[k] == '/' && xml[k + 1] == '>')) {
      if (std::isspace(static_cast<unsigned char>(xml[k]))) {
        ++k;
        continue;
      }
      if (closing) return fail("attribute in a closing tag");
      while (k < xml.size() && xml[k] != '=' && !std::isspace(static_cast<unsigned char>(xml[k]))) ++k;
      if (k >= xml.size() || xml[k] != '=') return fail("attribute without value");
      ++k;
      const char quote = xml[k];
      if (quote != '"' && quote != '\'') return fail("unquoted attribute");
      const std::size_t end = xml.find(quote, k + 1);
      if (end == std::string::npos) return fail("unterminated attribute");
      if (xml.substr(k + 1, end - k - 1).find('<') != std::string::npos) return fail("'<' in an attribute");
      if (!checkText(k + 1, end)) return fail("bad entity in an attribute");
      k = end + 1;
    }
    if (k >= xml.size()) return fail("unterminated tag");
    const bool selfClosing = xml[k] == '/';
    i = k + (selfClosing ? 2 : 1);
    if (closing) {
      if (stack.empty() || stack.back() != name) return fail("mismatched </" + name + ">");
      stack.pop_back();
    } else {
      if (stack.empty()) ++roots;
      if (roots > 1) return fail("more than one root element");
      if (!selfClosing) stack.push_back(name);
    }
  }
  if (!stack.empty()) {
    why = "unclosed <" + stack.back() + ">";
    return false;
  }
  if (roots != 1) {
    why = "no root element";
    return false;
  }
  return true;
}

}  // namespace

TEST(RenderPlanar, PngHasTheExpectedSizeAndIsNotBlank) {
  PlanarScene scene = gridScene(1.0, 0.5, 20, 10);
  scene.caption = "rectangle\nh = 0.5";
  RenderOptions options;
  options.width = 600;
  const PlanarView view = planarView(scene, options);
  const std::string path = conformod::test::scratchDir("planar") + "/rect.png";
  writePlanarPng(scene, path, options);
  const RgbaImage image = readPng(path);
  EXPECT_EQ(image.width, 600);
  EXPECT_EQ(image.height, view.height);
  // Width 1, height 0.5: the drawing is half as high as wide (plus margins), the caption band below it.
  EXPECT_NEAR(view.contentHeight, 0.5 * view.scale + (600 - view.scale), 2.0);
  EXPECT_GT(view.height, view.contentHeight + 20);
  const auto [inked, colours] = statistics(image, view.contentHeight);
  // The rectangle fills (600 - 2·36) x (300 - 36) of the 600 x 336 drawing: 69%.
  EXPECT_GT(inked, 0.65);
  EXPECT_LT(inked, 0.73);
  EXPECT_GT(colours, 20);
  // Inside the rectangle the pale domain fill (or a thin edge over it), outside white.
  const Eigen::Vector2d inside = view.toImage({0.535, 0.263});  // a cell interior, 5+ px off the mesh edges
  EXPECT_LT(distance(at(image, inside.x(), inside.y()), {0.91, 0.94, 0.98}), 0.03);
  const Eigen::Vector2d outside = view.toImage({0.5, 0.7});
  EXPECT_TRUE(isWhite(at(image, outside.x(), outside.y())));
  // The caption band has text.
  int dark = 0;
  for (int y = view.contentHeight; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.pixel(x, y)[0] < 100) ++dark;
  EXPECT_GT(dark, 100);
}

TEST(RenderPlanar, WidthOptionScalesTheImage) {
  const PlanarScene scene = gridScene(1.0, 1.0, 4, 4);
  for (int width : {64, 333, 2000}) {
    RenderOptions options;
    options.width = width;
    const RgbaImage image = renderPlanar(scene, options);
    EXPECT_EQ(image.width, width);
    EXPECT_EQ(image.height, planarView(scene, options).height);
  }
  // A tall domain is capped at maxAspect x width.
  RenderOptions options;
  options.width = 400;
  options.drawCaption = false;
  const PlanarView tall = planarView(gridScene(1.0, 10.0, 2, 20), options);
  EXPECT_LE(tall.height, 2 * 400 + 1);
  EXPECT_GE(tall.height, 2 * 400 - 1);
}

TEST(RenderPlanar, DrawnCirclesLieWhereTheCirclesAre) {
  // Circles inside a square domain, away from every curve: each is a band of kCircleColor 7 px wide.
  PlanarScene scene = gridScene(2.0, 2.0, 8, 8);
  scene.circles = {{{0.7, 0.8}, 0.45, "concentric"}, {{1.45, 1.3}, 0.3, "axis"}, {{1.0, 1.0}, 0.93, "outer"}};
  RenderOptions options;
  options.width = 1024;
  options.drawMeshEdges = false;
  const RgbaImage image = renderPlanar(scene, options);
  const PlanarView view = planarView(scene, options);
  const Rgb fill{0.91, 0.94, 0.98};
  for (const PlanarCircle& c : scene.circles) {
    for (int a = 0; a < 32; ++a) {
      const double t = 2 * M_PI * (a + 0.37) / 32;
      const Eigen::Vector2d dir(std::cos(t), std::sin(t));
      const Eigen::Vector2d onCircle = view.toImage(c.center + c.radius * dir);
      EXPECT_LT(distance(at(image, onCircle.x(), onCircle.y()), kCircleColor), 0.03) << c.role << " circle, angle " << t;
      const Eigen::Vector2d dirImage(dir.x(), -dir.y());
      for (double side : {-1.0, 1.0}) {
        const Eigen::Vector2d inBand = onCircle + side * 2.0 * dirImage;
        EXPECT_LT(distance(at(image, inBand.x(), inBand.y()), kCircleColor), 0.03) << c.role << " circle, angle " << t;
        const Eigen::Vector2d off = onCircle + side * 6.0 * dirImage;  // band half-width 3.5 px + anti-aliasing
        EXPECT_LT(distance(at(image, off.x(), off.y()), fill), 0.03) << c.role << " circle, angle " << t;
      }
    }
  }
}

TEST(RenderPlanar, CircleDomainLoopsTakeTheRolesOfTheirCircles) {
  // Unit disk minus two round holes, meshed as a circle domain: the loops are (inscribed in) the circles.
  const std::vector<Eigen::Vector2d> centers = {{0.3, 0.1}, {-0.35, -0.2}};
  const std::vector<double> radii = {0.2, 0.15};
  const GeneratedSurface domain = circlePolygonDomainMesh(centers, radii, 0.03);
  PlanarMap map;
  map.V = domain.V;
  map.F = domain.F;
  map.uv = domain.V.leftCols(2);
  const std::vector<PlanarCircle> circles = {{{0, 0}, 1.0, "outer"}, {centers[0], radii[0], "concentric"},
                                             {centers[1], radii[1], "axis"}};
  const PlanarScene scene = circleDomainPlanarScene(map, circles, "two holes");
  ASSERT_EQ(scene.curves.size(), 3u);
  std::multiset<std::string> roles(scene.curveRoles.begin(), scene.curveRoles.end());
  EXPECT_EQ(roles, (std::multiset<std::string>{"outer", "concentric", "axis"}));
  for (std::size_t i = 0; i < scene.curves.size(); ++i) {
    const auto& c = *std::find_if(circles.begin(), circles.end(), [&](const auto& c) { return c.role == scene.curveRoles[i]; });
    // Within the sagitta of a boundary chord (boundary edges are split at their midpoints).
    for (int v : scene.curves[i]) EXPECT_NEAR((map.uv.row(v).transpose() - c.center).norm(), c.radius, 2e-3);
  }

  RenderOptions options;
  options.width = 1024;
  options.drawMeshEdges = false;
  const RgbaImage image = renderPlanar(scene, options);
  const PlanarView view = planarView(scene, options);
  const Rgb fill{0.91, 0.94, 0.98};
  for (const PlanarCircle& c : circles) {
    for (int a = 0; a < 24; ++a) {
      const double t = 2 * M_PI * (a + 0.37) / 24;
      const Eigen::Vector2d dir(std::cos(t), std::sin(t));
      const Eigen::Vector2d onCircle = view.toImage(c.center + c.radius * dir);
      const Eigen::Vector2d dirImage(dir.x(), -dir.y());
      // On the circle: the loop drawn in its role colour over the band (the polygon is within 1 px of the circle).
      const Pixel p = at(image, onCircle.x(), onCircle.y());
      EXPECT_TRUE(distance(p, roleColor(c.role)) < 0.35 || distance(p, kCircleColor) < 0.1) << c.role << " at " << t;
      EXPECT_GT(distance(p, fill), 0.1);
      // Well off the circle: the domain fill, or white inside a hole / outside the disk.
      for (double side : {-1.0, 1.0}) {
        const Eigen::Vector2d off = onCircle + side * 9.0 * dirImage;
        const Pixel q = at(image, off.x(), off.y());
        EXPECT_TRUE(distance(q, fill) < 0.02 || isWhite(q)) << c.role << " circle, angle " << t << ", side " << side;
      }
    }
  }
  const Eigen::Vector2d hole = view.toImage(centers[0]);
  EXPECT_TRUE(isWhite(at(image, hole.x(), hole.y())));
  const Eigen::Vector2d domainPoint = view.toImage({0.0, 0.6});
  EXPECT_LT(distance(at(image, domainPoint.x(), domainPoint.y()), fill), 0.02);
}

TEST(RenderPlanar, CurvesCornersAndFlippedTrianglesAreDrawnWhereTheyAre) {
  PlanarScene scene = gridScene(1.0, 1.0, 4, 4);
  // Flip one triangle of the cell [0.5,0.75]x[0.5,0.75] by swapping two of its vertices.
  const int f = 2 * (2 * 4 + 2);
  std::swap(scene.F(f, 1), scene.F(f, 2));
  scene.curves = {{0, 1, 2, 3, 4}};  // the bottom side y = 0
  scene.curveRoles = {"inner"};
  scene.curveClosed = {false};
  scene.marked = {24};  // corner (1, 1)
  RenderOptions options;
  options.width = 1024;  // line widths as designed: curves 2.4 px, marker radius 5.5 px, ring 2 px
  options.drawMeshEdges = false;
  const RgbaImage image = renderPlanar(scene, options);
  const PlanarView view = planarView(scene, options);
  const Eigen::Vector2d onSide = view.toImage({0.4, 0.0});
  EXPECT_LT(distance(at(image, onSide.x(), onSide.y()), roleColor("inner")), 0.1);
  // The flipped triangle (0.5,0.5), (0.75,0.5), (0.75,0.75) is red.
  const Eigen::Vector2d flipped = view.toImage({0.68, 0.57});
  const Pixel red = at(image, flipped.x(), flipped.y());
  EXPECT_GT(red.r, 0.8);
  EXPECT_LT(red.g, 0.4);
  // The corner marker: white centre, dark ring 5.5k px out, label "p1" nearby.
  const Eigen::Vector2d corner = view.toImage({1.0, 1.0});
  EXPECT_TRUE(isWhite(at(image, corner.x(), corner.y())));
  const Pixel ring = at(image, corner.x() + 5.5, corner.y());
  EXPECT_LT(ring.r, 0.3);
  int labelInk = 0;
  for (int dy = -30; dy <= -5; ++dy)
    for (int dx = 5; dx <= 30; ++dx)
      if (at(image, corner.x() + dx, corner.y() + dy).r < 0.3) ++labelInk;
  EXPECT_GT(labelInk, 10);
}

TEST(RenderPlanar, SvgIsWellFormedXmlWithTheImageSize) {
  PlanarScene scene = gridScene(1.0, 0.5, 6, 3);
  scene.curves = {{0, 1, 2, 3, 4, 5, 6}};
  scene.curveRoles = {"side"};
  scene.marked = {0, 6};
  scene.circles = {{{0.5, 0.25}, 0.2, "inner"}};
  scene.caption = "caption with <angle> & \"quotes\"";
  RenderOptions options;
  options.width = 500;
  const std::string path = conformod::test::scratchDir("svg") + "/rect.svg";
  writePlanarSvg(scene, path, options);
  const std::string svg = slurp(path);
  std::string why;
  EXPECT_TRUE(wellFormedXml(svg, why)) << why;
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  const PlanarView view = planarView(scene, options);
  EXPECT_NE(svg.find("width=\"500\""), std::string::npos) << svg.substr(0, 400);
  EXPECT_NE(svg.find("height=\"" + std::to_string(view.height) + "\""), std::string::npos) << svg.substr(0, 400);
  // A real XML parser, when one is installed.
  if (std::system("python3 -c 'import xml.dom.minidom' >/dev/null 2>&1") == 0) {
    const std::string command = "python3 -c 'import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])' '" + path + "'";
    EXPECT_EQ(std::system(command.c_str()), 0) << "python's XML parser rejects " << path;
  }
}

TEST(RenderPlanar, OutputIsDeterministic) {
  PlanarScene scene = gridScene(1.0, 0.7, 9, 7);
  scene.caption = "same every time";
  scene.circles = {{{0.5, 0.35}, 0.3, "outer"}};
  const std::string dir = conformod::test::scratchDir("determinism");
  writePlanarPng(scene, dir + "/a.png");
  writePlanarPng(scene, dir + "/b.png");
  EXPECT_EQ(slurp(dir + "/a.png"), slurp(dir + "/b.png"));
  writePlanarSvg(scene, dir + "/a.svg");
  writePlanarSvg(scene, dir + "/b.svg");
  EXPECT_EQ(slurp(dir + "/a.svg"), slurp(dir + "/b.svg"));
}

TEST(RenderPlanar, FailuresThrowAndLeaveNoFile) {
  const std::string dir = conformod::test::scratchDir("failures");
  const PlanarScene good = gridScene(1, 1, 2, 2);
  EXPECT_THROW(writePlanarPng(good, dir + "/missing/sub/a.png"), InvalidInputError);
  EXPECT_THROW(writePlanarSvg(good, dir + "/missing/sub/a.svg"), InvalidInputError);
  PlanarScene bad = good;
  bad.F(0, 0) = 99;
  std::ofstream(dir + "/old.png") << "previous contents";
  EXPECT_THROW(writePlanarPng(bad, dir + "/old.png"), InvalidInputError);
  EXPECT_EQ(slurp(dir + "/old.png"), "previous contents");
  PlanarScene roles = good;
  roles.curves = {{0, 1}};
  EXPECT_THROW(renderPlanar(roles), InvalidInputError);
  RenderOptions tiny;
  tiny.width = 5;
  EXPECT_THROW(renderPlanar(good, tiny), InvalidInputError);
  EXPECT_THROW(renderPlanar(PlanarScene{}), InvalidInputError);
  // Nothing but old.png is left behind (no temp files).
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "old.png");
  }
  EXPECT_EQ(files, 1);
}

namespace {

/// The unit square in the plane z = 0, n x n cells, normals +z, uv = (x, y).
SurfaceScene flatSquare(int n) {
  const PlanarScene grid = gridScene(1, 1, n, n);
  SurfaceScene s;
  s.V = Eigen::MatrixX3d::Zero(grid.uv.rows(), 3);
  s.V.leftCols(2) = grid.uv;
  s.F = grid.F;
  s.uv = grid.uv;
  return s;
}

RenderOptions straightOn(int width) {
  RenderOptions options;
  options.width = width;
  options.viewDirection = Eigen::Vector3d(0, 0, -1);
  options.upDirection = Eigen::Vector3d(0, 1, 0);
  options.drawCaption = false;
  return options;
}

// Straight-on view of the unit square: margin 4% of the width on each side.
Eigen::Vector2d squareToImage(double x, double y, int width) {
  const double margin = 0.04 * width, scale = width - 2 * margin;
  return {margin + x * scale, margin + (1 - y) * scale};
}

bool isCheckerDark(const Pixel& p) { return p.b > p.r + 0.15; }
bool isCheckerLight(const Pixel& p) { return std::abs(p.b - p.r) < 0.08 && p.r > 0.6; }

}  // namespace

TEST(RenderSurface, CheckerboardLandsOnTheUvSquares) {
  SurfaceScene scene = flatSquare(8);
  scene.checkerSize = 0.25;
  const RgbaImage image = renderSurface(scene, straightOn(400));
  EXPECT_EQ(image.width, 400);
  EXPECT_EQ(image.height, 400);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector2d p = squareToImage((i + 0.5) / 4, (j + 0.5) / 4, 400);
      const Pixel pixel = at(image, p.x(), p.y());
      if ((i + j) % 2 == 0)
        EXPECT_TRUE(isCheckerLight(pixel)) << "square " << i << "," << j;
      else
        EXPECT_TRUE(isCheckerDark(pixel)) << "square " << i << "," << j;
    }
  // Outside the square: background.
  EXPECT_TRUE(isWhite(at(image, 3, 3)));
}

TEST(RenderSurface, PolarCheckerboardIsConformalSquaresAroundTheOrigin) {
  SurfaceScene scene = flatSquare(16);
  scene.uv.col(0).array() -= 0.5;  // origin at the square's centre
  scene.uv.col(1).array() -= 0.5;
  scene.checker = SurfaceScene::Checker::Polar;
  scene.polarSectors = 8;
  const RgbaImage image = renderSurface(scene, straightOn(400));
  // Along a circle of radius ρ, with log ρ in the middle of a ring, colours alternate every π/4.
  const double step = 2 * M_PI / 8;
  const double rho = std::exp(-1.5 * step);
  for (int sector = -4; sector < 4; ++sector) {
    const double t = (sector + 0.5) * step;
    const Eigen::Vector2d p = squareToImage(0.5 + rho * std::cos(t), 0.5 + rho * std::sin(t), 400);
    const Pixel pixel = at(image, p.x(), p.y());
    const bool light = ((sector + -2) % 2 + 2) % 2 == 0;  // ring index floor(log ρ / step) = -2
    EXPECT_EQ(isCheckerLight(pixel), light) << "sector " << sector;
    EXPECT_EQ(isCheckerDark(pixel), !light) << "sector " << sector;
  }
  EXPECT_THROW(([&] {
                 SurfaceScene odd = scene;
                 odd.polarSectors = 7;
                 renderSurface(odd);
               })(),
               InvalidInputError);
}

TEST(RenderSurface, IsoLinesAreDrawnAtTheirLevels) {
  SurfaceScene scene = flatSquare(10);
  scene.uv.resize(0, 2);  // plain grey surface
  scene.isoFunctions = {scene.V.col(0)};  // f = x
  scene.isoLines = 4;                     // lines at x = 0.25, 0.5, 0.75
  const RgbaImage image = renderSurface(scene, straightOn(400));
  auto redness = [&](double x, double y) {
    const Eigen::Vector2d p = squareToImage(x, y, 400);
    const Pixel pixel = at(image, p.x(), p.y());
    return pixel.r - pixel.g;
  };
  for (double x : {0.25, 0.5, 0.75}) EXPECT_GT(redness(x, 0.33), 0.4) << "line x = " << x;
  for (double x : {0.05, 0.4, 0.62, 0.95}) EXPECT_LT(redness(x, 0.33), 0.05) << "no line at x = " << x;

  // A periodic function stored with a jump of one period draws the same lines as the unwrapped one.
  SurfaceScene wrapped = scene;
  Eigen::VectorXd g = scene.V.col(0);
  for (Eigen::Index v = 0; v < g.size(); ++v)
    if (scene.V(v, 0) > 0.55) g[v] -= 1;
  wrapped.isoFunctions = {g};
  wrapped.isoPeriods = {1.0};
  SurfaceScene unwrapped = scene;
  unwrapped.isoPeriods = {1.0};
  const RgbaImage a = renderSurface(wrapped, straightOn(400)), b = renderSurface(unwrapped, straightOn(400));
  int different = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i)
    if (std::abs(int(a.rgba[i]) - int(b.rgba[i])) > 2) ++different;
  EXPECT_LT(different, 20);
}

TEST(RenderSurface, BentSurfaceFromAutomaticCameraIsNotBlank) {
  const GeneratedSurface bent = bentRectangleMesh(2.0, 1.0, 1.0, 40, 20);
  SurfaceScene scene;
  scene.V = bent.V;
  scene.F = bent.F;
  // The bent rectangle is developable: its unrolled coordinates are a conformal map.
  scene.uv.resize(bent.V.rows(), 2);
  for (Eigen::Index v = 0; v < bent.V.rows(); ++v) {
    // Vertices are generated row by row over a 41 x 21 grid.
    scene.uv.row(v) << 2.0 * (v % 41) / 40, 1.0 * (v / 41) / 20;
  }
  scene.checkerSize = 0.125;
  scene.caption = "bent rectangle";
  RenderOptions options;
  options.width = 500;
  const std::string path = conformod::test::scratchDir("bent") + "/bent.png";
  writeSurfacePng(scene, path, options);
  const RgbaImage image = readPng(path);
  EXPECT_EQ(image.width, 500);
  EXPECT_GT(image.height, 100);
  const auto [inked, colours] = statistics(image, image.height);
  EXPECT_GT(inked, 0.25);
  EXPECT_GT(colours, 100);  // shading
  int light = 0, dark = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Pixel p = at(image, x, y);
      if (isWhite(p)) continue;
      if (isCheckerDark(p)) ++dark;
      else if (std::abs(p.b - p.r) < 0.08 && p.r > 0.3) ++light;
    }
  EXPECT_GT(dark, image.width * image.height / 20);
  EXPECT_GT(light, image.width * image.height / 20);
  // Deterministic.
  EXPECT_EQ(renderSurface(scene, options).rgba, image.rgba);
}

TEST(RenderSurface, FailuresThrow) {
  SurfaceScene scene = flatSquare(2);
  scene.isoFunctions = {Eigen::VectorXd::Zero(3)};
  EXPECT_THROW(renderSurface(scene), InvalidInputError);
  scene.isoFunctions.clear();
  scene.checkerSize = 0;
  EXPECT_THROW(renderSurface(scene), InvalidInputError);
  scene.checkerSize = 0.5;
  scene.F(0, 2) = -1;
  EXPECT_THROW(renderSurface(scene), InvalidInputError);
  EXPECT_THROW(renderSurface(SurfaceScene{}), InvalidInputError);
  RenderOptions options;
  options.viewDirection = Eigen::Vector3d::Zero();
  EXPECT_THROW(renderSurface(flatSquare(2), options), InvalidInputError);
  const std::string dir = conformod::test::scratchDir("surface-fail");
  EXPECT_THROW(writeSurfacePng(flatSquare(2), dir + "/no/such/dir.png"), InvalidInputError);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(RenderTexture, CheckerboardTextureAndMaterial) {
  const std::string dir = conformod::test::scratchDir("texture");
  writeCheckerboardTexturePng(dir + "/checker.png", 64, 8);
  const RgbaImage texture = readPng(dir + "/checker.png");
  ASSERT_EQ(texture.width, 64);
  ASSERT_EQ(texture.height, 64);
  // uv (0,0) is the bottom-left pixel: a light square; its neighbours across an edge are dark.
  EXPECT_LT(distance(at(texture, 0, 63), kCheckerLight), 0.01);
  EXPECT_LT(distance(at(texture, 8, 63), kCheckerDark), 0.01);
  EXPECT_LT(distance(at(texture, 0, 55), kCheckerDark), 0.01);
  EXPECT_LT(distance(at(texture, 63, 0), kCheckerLight), 0.01);
  long long lightCount = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) lightCount += distance(at(texture, x, y), kCheckerLight) < 0.01;
  EXPECT_EQ(lightCount, 64 * 32);

  const UvTextureFiles files = writeUvTexture(dir + "/face.obj", 128, 16);
  EXPECT_EQ(files.mtlLib, "face.mtl");
  EXPECT_EQ(files.material, "conformod_checker");
  EXPECT_EQ(readPng(files.texturePath).width, 128);
  const std::string mtl = slurp(files.mtlPath);
  EXPECT_NE(mtl.find("newmtl conformod_checker\n"), std::string::npos);
  EXPECT_NE(mtl.find("map_Kd face_checker.png\n"), std::string::npos);
  EXPECT_THROW(writeCheckerboardTexturePng(dir + "/bad.png", 1, 1), InvalidInputError);
  EXPECT_THROW(writeCheckerboardTexturePng(dir + "/bad.png", 16, 17), InvalidInputError);
  EXPECT_FALSE(fs::exists(dir + "/bad.png"));
}

TEST(RenderScenes, CircleDomainIsoLinesAreLogRadiusAndTurns) {
  // A planar circle domain mapped by the identity: its polar iso-families are log|z| and arg z / 2π.
  const GeneratedSurface domain = circlePolygonDomainMesh({{0.0, 0.0}, {0.5, 0.2}}, {0.3, 0.1}, 0.05);
  CircleDomainResult result;
  result.map.V = domain.V;
  result.map.F = domain.F;
  result.map.uv = domain.V.leftCols(2);
  result.module = 0.3;
  result.circles.resize(3);
  const SurfaceScene scene = circleDomainSurfaceScene(result, 8, "two holes");
  EXPECT_EQ(scene.checker, SurfaceScene::Checker::Polar);
  ASSERT_EQ(scene.isoFunctions.size(), 2u);
  EXPECT_EQ(scene.isoPeriods, (std::vector<double>{0, 1}));
  for (Eigen::Index v = 0; v < domain.V.rows(); ++v) {
    const std::complex<double> z(domain.V(v, 0), domain.V(v, 1));
    EXPECT_NEAR(scene.isoFunctions[0][v], std::log(std::abs(z)), 1e-12);
    EXPECT_NEAR(scene.isoFunctions[1][v], std::arg(z) / (2 * M_PI), 1e-12);
  }
  EXPECT_NE(scene.caption.find("2 holes"), std::string::npos) << scene.caption;
  EXPECT_TRUE(circleDomainSurfaceScene(result, 0).isoFunctions.empty());
  EXPECT_NO_THROW(renderSurface(scene));
}

TEST(RenderScenes, QuadrilateralSidesRunBetweenConsecutiveCorners) {
  const PlanarScene grid = gridScene(2.0, 1.0, 4, 2);
  QuadrilateralResult result;
  result.map.uv = grid.uv;
  result.map.F = grid.F;
  result.map.V = Eigen::MatrixX3d::Zero(grid.uv.rows(), 3);
  result.module = 0.5;
  result.bounds = {0.49, 0.51};
  // Corners (0,0), (2,0), (2,1), (0,1) = vertices 0, 4, 14, 10; then the same corners clockwise.
  for (const std::array<int, 4>& corners : {std::array<int, 4>{0, 4, 14, 10}, std::array<int, 4>{4, 0, 10, 14}}) {
    result.corners = corners;
    const PlanarScene scene = quadrilateralPlanarScene(result, "grid");
    ASSERT_EQ(scene.curves.size(), 4u);
    for (int c = 0; c < 4; ++c) {
      EXPECT_EQ(scene.curves[c].front(), corners[c]);
      EXPECT_EQ(scene.curves[c].back(), corners[(c + 1) % 4]);
    }
    EXPECT_EQ(scene.curves[0].size(), 5u);  // 4 cells along the bottom
    EXPECT_EQ(scene.curves[1].size(), 3u);  // 2 cells up the side
    EXPECT_EQ(scene.curveRoles, (std::vector<std::string>{"side", "free", "side", "free"}));
    EXPECT_EQ(scene.marked, std::vector<int>(corners.begin(), corners.end()));
    EXPECT_NE(scene.caption.find("h = 0.5"), std::string::npos);
    EXPECT_NE(scene.caption.find("[0.49, 0.51]"), std::string::npos);
    EXPECT_NO_THROW(renderPlanar(scene));
  }
}
