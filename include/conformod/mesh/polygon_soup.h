#pragma once
/// \file polygon_soup.h
/// Reading mesh files into a raw polygon soup (points + index polygons), exactly as stored in the file.

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace conformod {

/// Raw file contents. Vertex i is the i-th vertex of the file (0-based); polygons index into it.
/// Polygons are stored flat (CSR-like): one allocation for all corners, however many faces.
struct PolygonSoup {
  Eigen::MatrixX3d points;              ///< #P by 3
  std::vector<int> indices;             ///< the point indices of all polygons, concatenated
  std::vector<std::size_t> offsets{0};  ///< polygon f is indices[offsets[f], offsets[f + 1])
  /// True for STL, which has no indices: the reader made the points by welding exactly equal corner
  /// coordinates, so the connectivity comes from coordinates (cleanPolygonSoup re-checks that welding).
  bool weldedByCoordinates = false;

  std::size_t nPolygons() const { return offsets.size() - 1; }
  std::span<const int> polygon(std::size_t f) const {
    return {indices.data() + offsets[f], indices.data() + offsets[f + 1]};
  }
  void addPolygon(std::span<const int> corners) {
    indices.insert(indices.end(), corners.begin(), corners.end());
    offsets.push_back(indices.size());
  }
};

/// Reads OBJ, OFF, PLY (ASCII or binary) or STL (ASCII or binary), chosen by extension (case-insensitive).
/// STL stores unwelded triangles: points are welded by exact coordinate equality in order of first appearance,
/// so STL vertex ids are the positions in that welded list.
/// \throw InvalidInputError if the file is missing, unreadable, empty, truncated or not a mesh.
PolygonSoup readPolygonSoup(const std::string& path);

/// The same readers on bytes in memory (fuzzing, tests): `extension` (".obj", ".off", ".ply" or ".stl")
/// chooses the reader and `name` is what messages call the file.
/// \throw InvalidInputError as readPolygonSoup.
PolygonSoup readPolygonSoupFromBytes(std::string_view bytes, const std::string& extension, const std::string& name);

/// Writes an OBJ file atomically (temp file + rename), so a failure never leaves a partial file.
/// `uv` (optional, #V by 2) is written as texture coordinates with one `vt` per vertex.
/// \throw InvalidInputError if the file cannot be written.
void writeObj(const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
              const Eigen::MatrixX2d* uv = nullptr, const std::string& mtlLib = "",
              const std::string& material = "");

/// Writes a file atomically: `writer` fills a temp file beside `path`, which is then renamed.
/// \throw InvalidInputError if the file cannot be written.
void writeFileAtomically(const std::string& path, const std::string& contents);

}  // namespace conformod
