#pragma once
/// \file texture_export.h
/// A checkerboard texture and its material file, so an OBJ with the conformal map as uv opens textured
/// in MeshLab or Blender (texture repeat: uv outside [0,1] keeps tiling seamlessly).

#include <string>

namespace conformod {

/// Writes a size x size PNG with squares x squares checker squares (kCheckerLight / kCheckerDark, the
/// square at uv (0,0) light), atomically. The pattern tiles seamlessly when squares is even.
/// \throw InvalidInputError if size is not in 2..16384, squares not in 1..size, or the file cannot be written.
void writeCheckerboardTexturePng(const std::string& path, int size, int squares);

/// Files written beside an OBJ by writeUvTexture.
struct UvTextureFiles {
  std::string mtlPath;      ///< <dir>/<stem>.mtl
  std::string texturePath;  ///< <dir>/<stem>_checker.png
  std::string mtlLib;       ///< "<stem>.mtl": the OBJ's mtllib line
  std::string material;     ///< "conformod_checker": the OBJ's usemtl line
};

/// For an OBJ path "<dir>/<stem>.obj": writes the checkerboard texture "<stem>_checker.png" and the
/// material library "<stem>.mtl" (material conformod_checker, map_Kd = the texture) beside it, atomically.
/// One texture repeat covers one uv unit, so a unit-width rectangle map shows `squares` squares across.
/// Pass the returned mtlLib and material to writeObj.
/// \throw InvalidInputError as writeCheckerboardTexturePng, or if a file cannot be written.
UvTextureFiles writeUvTexture(const std::string& objPath, int textureSize = 1024, int squares = 16);

}  // namespace conformod
