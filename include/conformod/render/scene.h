#pragma once
/// \file scene.h
/// Plain-data scenes for the renderers (planar_render.h, surface_render.h). A scene holds arrays and
/// labels only, so the renderers do not depend on the solvers; scene_builders.h fills scenes from
/// solver results.

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace conformod {

/// A circle |z - center| = radius in the plane of a PlanarScene, e.g. a circle fitted to a boundary loop of
/// a circle-domain image, or the exact circles |z| = 1 and |z| = r of an annulus image.
struct PlanarCircle {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 1;
  std::string role = "outer";  ///< same vocabulary as PlanarScene::curveRoles
};

/// The planar image of a conformal map: a triangle mesh in the plane with its boundary curves, marked
/// corners and fitted circles. Coordinates are mathematical (y up); the renderer flips them to image space.
struct PlanarScene {
  Eigen::MatrixX2d uv;   ///< #V by 2 planar positions
  Eigen::MatrixX3i F;    ///< #F by 3 vertex ids into uv (either orientation; triangles with the minority
                         ///< orientation are drawn as flipped, in red)
  /// Boundary curves as vertex polylines into uv (a whole loop, or a piece of one such as a quadrilateral side).
  std::vector<std::vector<int>> curves;
  /// One role per curve: "outer", "inner", "concentric", "axis", "free", "side", or "cut" (an annulus cut,
  /// dashed); colours in roleColor(), any other string grey.
  std::vector<std::string> curveRoles;
  /// curveClosed[i]: curve i is a closed loop (its last vertex joins its first). Empty: all closed.
  std::vector<bool> curveClosed;
  std::vector<int> marked;                  ///< marked vertices (quadrilateral corners p1..p4), labelled p1, p2, ...
  std::vector<PlanarCircle> circles;              ///< drawn as wide light bands under the boundary curves
  std::string caption;                      ///< drawn below the image; '\n' separates lines
};

/// RGB colour (components in [0, 1]).
struct Rgb {
  double r = 0, g = 0, b = 0;
};

/// A 1-chain drawn on a surface (e.g. a cycle of a homology basis): mesh edges as vertex pairs into the scene's V,
/// drawn as lines over the visible surface in one colour, with a legend entry.
struct SurfacePath {
  std::vector<std::array<int, 2>> edges;
  Rgb color;
  std::string label;
};

/// A surface in space with a planar parametrisation whose checkerboard is used as texture, and optional
/// scalar functions drawn as iso-lines.
struct SurfaceScene {
  enum class Checker {
    Cartesian,  ///< squares of side checkerSize in (u, v)
    Polar,      ///< conformal polar squares: polarSectors sectors in arg(u + iv) and rings of equal
                ///< width 2π/polarSectors in log|u + iv| (the natural checkerboard of an annulus map)
  };
  Eigen::MatrixX3d V;       ///< #V by 3 positions
  Eigen::MatrixX3i F;       ///< #F by 3 vertex ids, consistently oriented
  Eigen::MatrixX2d uv;      ///< #V by 2 texture coordinates (the conformal map); empty: plain grey surface
  Checker checker = Checker::Cartesian;
  double checkerSize = 1.0 / 16;  ///< side of a Cartesian checker square in uv units (> 0)
  int polarSectors = 32;          ///< Polar: number of sectors (even, so the pattern closes around the origin)
  std::vector<Eigen::VectorXd> isoFunctions;  ///< each #V: a piecewise-linear function drawn as iso-lines
  /// isoPeriods[i] > 0: function i is multi-valued with that period (e.g. the conjugate harmonic g of an
  /// annulus jumps by 1 across its cut); values on each triangle are unwrapped before interpolation.
  /// Empty or 0: single-valued.
  std::vector<double> isoPeriods;
  /// Number of intervals between iso-lines: single-valued functions get lines at min + k·(max-min)/isoLines,
  /// 0 < k < isoLines; periodic ones at k·period/isoLines. 0: no iso-lines.
  int isoLines = 10;
  std::vector<SurfacePath> paths;  ///< drawn over the surface (hidden where it is covered), in order
  std::string caption;      ///< drawn below the image; '\n' separates lines (a legend of the paths' labels follows)
};

/// Image options shared by the renderers. Defaults give a 1024-pixel-wide picture.
struct RenderOptions {
  int width = 1024;             ///< image width in pixels (PNG) or points (SVG), 16..16384
  /// Planar: the height follows the aspect ratio of the content, at most maxAspect·width (+ caption band).
  /// Surface: likewise for the projected bounding box.
  double maxAspect = 2.0;
  bool drawMeshEdges = true;    ///< planar: thin mesh edges
  bool drawCaption = true;      ///< caption band with the scene's caption (and a legend of the roles, planar)
  int supersampling = 3;        ///< surface: samples per pixel along each axis (anti-aliasing), 1..4
  /// Surface: direction the camera looks along (world coordinates). Unset: opposite to the area-weighted
  /// mean normal (so the surface faces the camera), then tilted by tiltDegrees for a three-quarter view.
  std::optional<Eigen::Vector3d> viewDirection;
  /// Surface: world direction shown pointing up. Unset: +y (the common convention of mesh files); +z, then +x,
  /// when that is within ~25° of the view direction.
  std::optional<Eigen::Vector3d> upDirection;
  double tiltDegrees = 20;      ///< surface: tilt of the automatic view about the up axis (0: straight on)
};

/// Colour of a boundary role: outer = dark blue, inner = red, concentric = orange, axis = green,
/// free = brown, side = teal, cut = near-black; anything else grey.
Rgb roleColor(const std::string& role);

/// Colour of the fitted-circle bands (light magenta), and of the two checker squares.
inline constexpr Rgb kCircleColor{0.93, 0.55, 0.85};
inline constexpr Rgb kCheckerLight{0.96, 0.95, 0.91};
inline constexpr Rgb kCheckerDark{0.30, 0.42, 0.62};

}  // namespace conformod
