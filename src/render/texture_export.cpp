#include "conformod/render/texture_export.h"

#include <cmath>
#include <filesystem>

#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/render/image.h"
#include "conformod/render/scene.h"

namespace conformod {

void writeCheckerboardTexturePng(const std::string& path, int size, int squares) {
  if (size < 2 || size > 16384) throw InvalidInputError("texture size " + std::to_string(size) + " is out of range 2..16384");
  if (squares < 1 || squares > size)
    throw InvalidInputError("checker squares " + std::to_string(squares) + " is out of range 1.." + std::to_string(size));
  RgbaImage image(size, size);
  auto to8 = [](double c) { return static_cast<std::uint8_t>(std::lround(c * 255)); };
  for (int y = 0; y < size; ++y) {
    // Texture v runs up (OBJ convention): the image's bottom row is v = 0.
    const long long j = static_cast<long long>(size - 1 - y) * squares / size;
    for (int x = 0; x < size; ++x) {
      const long long i = static_cast<long long>(x) * squares / size;
      const Rgb c = (i + j) % 2 == 0 ? kCheckerLight : kCheckerDark;
      std::uint8_t* p = image.pixel(x, y);
      p[0] = to8(c.r);
      p[1] = to8(c.g);
      p[2] = to8(c.b);
      p[3] = 255;
    }
  }
  writePng(image, path);
}

UvTextureFiles writeUvTexture(const std::string& objPath, int textureSize, int squares) {
  namespace fs = std::filesystem;
  const fs::path obj(objPath);
  const std::string stem = obj.stem().string();
  if (stem.empty()) throw InvalidInputError(objPath + ": cannot derive texture file names from this path");
  UvTextureFiles files;
  files.mtlLib = stem + ".mtl";
  files.material = "conformod_checker";
  const std::string textureName = stem + "_checker.png";
  files.mtlPath = (obj.parent_path() / files.mtlLib).string();
  files.texturePath = (obj.parent_path() / textureName).string();
  writeCheckerboardTexturePng(files.texturePath, textureSize, squares);
  const std::string mtl =
      "# conformod: checkerboard texture of the conformal map (uv); one texture repeat per uv unit\n"
      "newmtl " + files.material + "\n"
      "Ka 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\n"
      "map_Kd " + textureName + "\n";
  writeFileAtomically(files.mtlPath, mtl);
  return files;
}

}  // namespace conformod
