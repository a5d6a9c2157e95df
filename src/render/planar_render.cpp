#include "conformod/render/planar_render.h"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cctype>
#include <map>
#include <set>
#include <utility>

#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"
#include "render_internal.h"

namespace conformod {

Rgb roleColor(const std::string& role) {
  if (role == "outer") return {0.12, 0.25, 0.60};
  if (role == "inner") return {0.84, 0.15, 0.16};
  if (role == "concentric") return {1.00, 0.50, 0.05};
  if (role == "axis") return {0.17, 0.63, 0.17};
  if (role == "free") return {0.55, 0.34, 0.20};
  if (role == "side") return {0.09, 0.60, 0.65};
  if (role == "cut") return {0.20, 0.20, 0.20};
  return {0.45, 0.45, 0.45};
}

namespace {

using render_detail::appendToString;
using render_detail::LegendEntry;

void validate(const PlanarScene& scene) {
  const int n = static_cast<int>(scene.uv.rows());
  if (n == 0) throw InvalidInputError("planar scene has no vertices");
  if (!scene.uv.allFinite()) throw InvalidInputError("planar scene has non-finite coordinates");
  if (scene.F.size() > 0 && (scene.F.minCoeff() < 0 || scene.F.maxCoeff() >= n))
    throw InvalidInputError("planar scene has a face index out of range 0.." + std::to_string(n - 1));
  if (scene.curveRoles.size() != scene.curves.size())
    throw InvalidInputError("planar scene has " + std::to_string(scene.curves.size()) + " curves but " +
                            std::to_string(scene.curveRoles.size()) + " curve roles");
  if (!scene.curveClosed.empty() && scene.curveClosed.size() != scene.curves.size())
    throw InvalidInputError("planar scene: curveClosed must be empty or have one entry per curve");
  for (const auto& curve : scene.curves)
    for (int v : curve)
      if (v < 0 || v >= n) throw InvalidInputError("planar scene has a curve vertex out of range");
  for (int v : scene.marked)
    if (v < 0 || v >= n) throw InvalidInputError("planar scene has a marked vertex out of range");
  for (const PlanarCircle& c : scene.circles)
    if (!c.center.allFinite() || !std::isfinite(c.radius) || c.radius <= 0)
      throw InvalidInputError("planar scene has a circle with a non-finite centre or non-positive radius");
}

bool hasLegend(const PlanarScene& scene) { return !scene.curves.empty() || !scene.circles.empty(); }

std::vector<LegendEntry> legendOf(const PlanarScene& scene, bool anyFlipped) {
  std::vector<LegendEntry> legend;
  std::vector<std::string> seen;
  for (const std::string& role : scene.curveRoles) {
    if (std::find(seen.begin(), seen.end(), role) != seen.end()) continue;
    seen.push_back(role);
    legend.push_back({roleColor(role), role});
  }
  if (!scene.circles.empty()) legend.push_back({kCircleColor, "fitted circle"});
  if (anyFlipped) legend.push_back({{0.9, 0.2, 0.2}, "flipped triangle"});
  return legend;
}

// Orientation of each face: +1 majority orientation, -1 flipped, 0 degenerate.
std::vector<int> faceOrientation(const PlanarScene& scene) {
  std::vector<double> area(scene.F.rows());
  int positive = 0, negative = 0;
  for (Eigen::Index f = 0; f < scene.F.rows(); ++f) {
    const Eigen::Vector2d a = scene.uv.row(scene.F(f, 0)), b = scene.uv.row(scene.F(f, 1)), c = scene.uv.row(scene.F(f, 2));
    area[f] = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (area[f] > 0) ++positive;
    if (area[f] < 0) ++negative;
  }
  const double sign = positive >= negative ? 1 : -1;
  std::vector<int> orientation(scene.F.rows());
  for (std::size_t f = 0; f < area.size(); ++f) orientation[f] = area[f] * sign > 0 ? 1 : (area[f] == 0 ? 0 : -1);
  return orientation;
}

struct FullView : PlanarView {
  bool drawMeshEdges = true;
  bool drawCaption = true;
};

/// The marked points (the quadrilateral's corners), each a white dot labelled p1, p2, ... away from the middle.
void drawMarkedPoints(cairo_t* cr, const PlanarScene& scene, const FullView& view) {
  if (scene.marked.empty()) return;
  const double k = view.width / 1024.0;  // line widths are designed at 1024 px
  const Eigen::Vector2d center = 0.5 * (scene.uv.colwise().minCoeff() + scene.uv.colwise().maxCoeff()).transpose();
  render_detail::selectCaptionFont(cr, true);
  cairo_set_font_size(cr, render_detail::captionFontSize(view.width) * 1.1);
  for (std::size_t i = 0; i < scene.marked.size(); ++i) {
    const Eigen::Vector2d uv = scene.uv.row(scene.marked[i]).transpose();
    const Eigen::Vector2d p = view.toImage(uv);
    cairo_new_path(cr);
    cairo_arc(cr, p.x(), p.y(), 5.5 * k, 0, 2 * M_PI);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.05, 0.05, 0.05);
    cairo_set_line_width(cr, 2 * k);
    cairo_stroke(cr);
    // Label pushed away from the middle of the picture, so it sits outside the domain at a corner.
    Eigen::Vector2d away = uv - center;
    away = away.norm() > 0 ? away.normalized() : Eigen::Vector2d(1, 1).normalized();
    std::string label = "p";  // (not "p" + to_string: GCC 12 -Wrestrict false positive)
    label += std::to_string(i + 1);
    cairo_text_extents_t extents;
    cairo_text_extents(cr, label.c_str(), &extents);
    const double dist = 18 * k;
    const double lx = p.x() + away.x() * dist - extents.width / 2 - extents.x_bearing;
    const double ly = p.y() - away.y() * dist - extents.height / 2 - extents.y_bearing;
    cairo_move_to(cr, lx, ly);
    cairo_show_text(cr, label.c_str());
  }
}

void drawPlanar(cairo_t* cr, const PlanarScene& scene, const FullView& view) {
  const double k = view.width / 1024.0;  // line widths are designed at 1024 px
  auto moveTo = [&](int v) {
    const Eigen::Vector2d p = view.toImage(scene.uv.row(v).transpose());
    cairo_move_to(cr, p.x(), p.y());
  };
  auto lineTo = [&](int v) {
    const Eigen::Vector2d p = view.toImage(scene.uv.row(v).transpose());
    cairo_line_to(cr, p.x(), p.y());
  };

  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);

  // Domain: one path of all consistently oriented triangles, so anti-aliasing leaves no seams.
  const std::vector<int> orientation = faceOrientation(scene);
  bool anyFlipped = false;
  for (Eigen::Index f = 0; f < scene.F.rows(); ++f) {
    if (orientation[f] < 0) anyFlipped = true;
    if (orientation[f] <= 0) continue;
    moveTo(scene.F(f, 0));
    lineTo(scene.F(f, 1));
    lineTo(scene.F(f, 2));
    cairo_close_path(cr);
  }
  cairo_set_fill_rule(cr, CAIRO_FILL_RULE_WINDING);
  cairo_set_source_rgb(cr, 0.91, 0.94, 0.98);
  cairo_fill(cr);

  if (view.drawMeshEdges && scene.F.rows() > 0) {
    std::set<std::pair<int, int>> edges;
    for (Eigen::Index f = 0; f < scene.F.rows(); ++f)
      for (int c = 0; c < 3; ++c) {
        const int a = scene.F(f, c), b = scene.F(f, (c + 1) % 3);
        edges.emplace(std::min(a, b), std::max(a, b));
      }
    double totalLength = 0;
    for (const auto& [a, b] : edges) {
      moveTo(a);
      lineTo(b);
      totalLength += (scene.uv.row(a) - scene.uv.row(b)).norm();
    }
    // Dense meshes would turn into a grey mass: fade the edges with their on-screen length.
    const double meanPixels = totalLength / static_cast<double>(edges.size()) * view.scale;
    cairo_set_source_rgba(cr, 0.30, 0.36, 0.46, std::clamp(0.12 + meanPixels / 14.0, 0.12, 0.7));
    cairo_set_line_width(cr, std::max(0.25, 0.45 * k));
    cairo_stroke(cr);
  }

  if (anyFlipped) {
    for (Eigen::Index f = 0; f < scene.F.rows(); ++f) {
      if (orientation[f] >= 0) continue;
      moveTo(scene.F(f, 0));
      lineTo(scene.F(f, 1));
      lineTo(scene.F(f, 2));
      cairo_close_path(cr);
    }
    cairo_set_source_rgba(cr, 0.9, 0.2, 0.2, 0.85);
    cairo_fill(cr);
  }

  // Fitted circles under the boundary curves: where a loop is a true circle it runs along the band's middle.
  for (const PlanarCircle& circle : scene.circles) {
    const Eigen::Vector2d c = view.toImage(circle.center);
    cairo_new_path(cr);
    cairo_arc(cr, c.x(), c.y(), circle.radius * view.scale, 0, 2 * M_PI);
    cairo_set_source_rgb(cr, kCircleColor.r, kCircleColor.g, kCircleColor.b);
    cairo_set_line_width(cr, 7 * k);
    cairo_stroke(cr);
  }

  for (std::size_t i = 0; i < scene.curves.size(); ++i) {
    const std::vector<int>& curve = scene.curves[i];
    if (curve.empty()) continue;
    moveTo(curve[0]);
    for (std::size_t j = 1; j < curve.size(); ++j) lineTo(curve[j]);
    if (scene.curveClosed.empty() || scene.curveClosed[i]) cairo_close_path(cr);
    const Rgb color = roleColor(scene.curveRoles[i]);
    cairo_set_source_rgb(cr, color.r, color.g, color.b);
    cairo_set_line_width(cr, 2.4 * k);
    const double dash[2] = {8 * k, 5 * k};
    if (scene.curveRoles[i] == "cut") cairo_set_dash(cr, dash, 2, 0);
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }

  drawMarkedPoints(cr, scene, view);

  if (view.drawCaption)
    render_detail::drawCaption(cr, scene.caption, hasLegend(scene) ? legendOf(scene, anyFlipped) : std::vector<LegendEntry>{},
                               view.contentHeight, view.width);
}

}  // namespace

PlanarView planarView(const PlanarScene& scene, const RenderOptions& options) {
  render_detail::checkOptions(options);
  validate(scene);
  Eigen::Vector2d lo = scene.uv.colwise().minCoeff().transpose();
  Eigen::Vector2d hi = scene.uv.colwise().maxCoeff().transpose();
  for (const PlanarCircle& c : scene.circles) {
    lo = lo.cwiseMin(c.center - Eigen::Vector2d::Constant(c.radius));
    hi = hi.cwiseMax(c.center + Eigen::Vector2d::Constant(c.radius));
  }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-300);
  const double bw = std::max(hi.x() - lo.x(), 1e-3 * extent);
  const double bh = std::max(hi.y() - lo.y(), 1e-3 * extent);
  const int W = options.width;
  const double margin = 0.06 * W;  // room for the corner labels
  double scale = (W - 2 * margin) / bw;
  if (bh * scale + 2 * margin > options.maxAspect * W) scale = (options.maxAspect * W - 2 * margin) / bh;
  scale = std::max(scale, 1e-300);
  PlanarView view;
  view.width = W;
  view.contentHeight = static_cast<int>(std::ceil(bh * scale + 2 * margin));
  view.height = view.contentHeight +
                (options.drawCaption ? render_detail::captionBandHeight(scene.caption, hasLegend(scene), W) : 0);
  view.scale = scale;
  view.offsetX = W / 2.0 - scale * 0.5 * (lo.x() + hi.x());
  view.offsetY = view.contentHeight / 2.0 + scale * 0.5 * (lo.y() + hi.y());
  return view;
}

namespace {

FullView fullView(const PlanarScene& scene, const RenderOptions& options) {
  FullView view;
  static_cast<PlanarView&>(view) = planarView(scene, options);
  view.drawMeshEdges = options.drawMeshEdges;
  view.drawCaption = options.drawCaption;
  return view;
}

// Cairo names SVG groups "surface<N>" with a process-wide counter; renumber them in order of appearance so
// the same scene always gives the same file.
std::string renumberSurfaceIds(const std::string& svg) {
  std::string out;
  out.reserve(svg.size());
  std::map<std::string, int> ids;
  std::size_t i = 0;
  while (true) {
    const std::size_t hit = svg.find("surface", i);
    if (hit == std::string::npos) break;
    std::size_t end = hit + 7;
    while (end < svg.size() && std::isdigit(static_cast<unsigned char>(svg[end]))) ++end;
    out.append(svg, i, hit + 7 - i);
    if (end > hit + 7) {
      const auto [it, inserted] = ids.emplace(svg.substr(hit + 7, end - hit - 7), static_cast<int>(ids.size()) + 1);
      out += std::to_string(it->second);
    }
    i = end;
  }
  out.append(svg, i, std::string::npos);
  return out;
}

}  // namespace

RgbaImage renderPlanar(const PlanarScene& scene, const RenderOptions& options) {
  const FullView view = fullView(scene, options);
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, view.width, view.height);
  if (cairo_surface_status(surface) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw InvalidInputError("cannot allocate a " + std::to_string(view.width) + "x" + std::to_string(view.height) +
                            " image");
  }
  cairo_t* cr = cairo_create(surface);
  drawPlanar(cr, scene, view);
  const cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  if (status != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(surface);
    throw InvalidInputError(std::string("drawing failed: ") + cairo_status_to_string(status));
  }
  RgbaImage image = render_detail::imageFromSurface(surface);
  cairo_surface_destroy(surface);
  return image;
}

void writePlanarPng(const PlanarScene& scene, const std::string& path, const RenderOptions& options) {
  writePng(renderPlanar(scene, options), path);
}

void writePlanarSvg(const PlanarScene& scene, const std::string& path, const RenderOptions& options) {
  const FullView view = fullView(scene, options);
  std::string bytes;
  cairo_surface_t* surface = cairo_svg_surface_create_for_stream(appendToString, &bytes, view.width, view.height);
  cairo_t* cr = cairo_create(surface);
  drawPlanar(cr, scene, view);
  cairo_status_t status = cairo_status(cr);
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS)
    throw InvalidInputError(path + ": SVG drawing failed (" + cairo_status_to_string(status) + ")");
  writeFileAtomically(path, renumberSurfaceIds(bytes));
}

}  // namespace conformod
