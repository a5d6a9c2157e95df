#pragma once
/// \file surface_render.h
/// Pictures of a surface in space textured with the checkerboard of its conformal map, with optional
/// iso-lines: a small deterministic software rasterizer (orthographic camera fitted to the bounding box,
/// z-buffer, Gouraud-interpolated normals, two-sided headlight, supersampled anti-aliasing), caption by Cairo.

#include <string>

#include "conformod/render/image.h"
#include "conformod/render/scene.h"

namespace conformod {

/// Renders the scene (deterministic). Back faces are drawn darker, so holes show their inside.
/// \throw InvalidInputError if V or F is empty, an index is out of range, uv / isoFunctions / isoPeriods
/// sizes do not match, checkerSize <= 0, polarSectors is not a positive even number, or options are out of range.
RgbaImage renderSurface(const SurfaceScene& scene, const RenderOptions& options = {});

/// renderSurface written as PNG, atomically. \throw InvalidInputError as renderSurface or if the file cannot be written.
void writeSurfacePng(const SurfaceScene& scene, const std::string& path, const RenderOptions& options = {});

}  // namespace conformod
