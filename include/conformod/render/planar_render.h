#pragma once
/// \file planar_render.h
/// Pictures of the planar image of a conformal map (rectangle, annulus, circle domain) with Cairo: the
/// domain filled pale, mesh edges thin, flipped triangles red, fitted circles as light magenta bands, the
/// boundary curves coloured by role (roleColor), the marked corners labelled p1.., and a caption band.

#include <Eigen/Core>
#include <string>

#include "conformod/render/image.h"
#include "conformod/render/scene.h"

namespace conformod {

/// Where the planar content lands in the image: pixel = (offsetX + scale·u, offsetY − scale·v).
struct PlanarView {
  int width = 0;          ///< image width (pixels / points)
  int height = 0;         ///< image height, caption band included
  int contentHeight = 0;  ///< height of the drawing above the caption band
  double scale = 1;
  double offsetX = 0;
  double offsetY = 0;
  Eigen::Vector2d toImage(const Eigen::Vector2d& p) const { return {offsetX + scale * p.x(), offsetY - scale * p.y()}; }
};

/// The view writePlanarPng/writePlanarSvg use: the bounding box of uv and of the circles, with a margin,
/// scaled to options.width (height from the aspect ratio, capped by options.maxAspect).
/// \throw InvalidInputError if the scene is inconsistent (see writePlanarPng) or options are out of range.
PlanarView planarView(const PlanarScene& scene, const RenderOptions& options = {});

/// Draws the scene into an image (deterministic: same scene and options, same pixels).
/// \throw InvalidInputError if uv is empty or non-finite, a face or curve index is out of range,
/// curveRoles / curveClosed sizes do not match curves, or options are out of range.
RgbaImage renderPlanar(const PlanarScene& scene, const RenderOptions& options = {});

/// renderPlanar written as PNG, atomically. \throw InvalidInputError as renderPlanar or if the file cannot be written.
void writePlanarPng(const PlanarScene& scene, const std::string& path, const RenderOptions& options = {});

/// The same drawing as vector SVG (sizes in points), written atomically.
/// \throw InvalidInputError as renderPlanar or if the file cannot be written.
void writePlanarSvg(const PlanarScene& scene, const std::string& path, const RenderOptions& options = {});

}  // namespace conformod
