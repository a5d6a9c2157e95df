#pragma once
/// \file image.h
/// A plain 8-bit RGBA image, and PNG input/output for it (Cairo). Used by the renderers, the texture
/// export and the tests (pixel statistics) without exposing Cairo.

#include <cstdint>
#include <string>
#include <vector>

namespace conformod {

/// Row-major 8-bit RGBA, not premultiplied, row 0 at the top.
struct RgbaImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  ///< width·height·4 bytes

  RgbaImage() = default;
  RgbaImage(int w, int h) : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4, 255) {}
  std::uint8_t* pixel(int x, int y) { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
  const std::uint8_t* pixel(int x, int y) const { return &rgba[(static_cast<std::size_t>(y) * width + x) * 4]; }
};

/// Reads a PNG file. \throw InvalidInputError if it is missing or not a readable PNG.
RgbaImage readPng(const std::string& path);

/// Writes a PNG file atomically (temp file beside `path`, then rename).
/// \throw InvalidInputError if the image is empty or the file cannot be written.
void writePng(const RgbaImage& image, const std::string& path);

}  // namespace conformod
