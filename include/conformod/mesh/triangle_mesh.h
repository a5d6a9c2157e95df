#pragma once
/// \file triangle_mesh.h
/// Loading a mesh file into a clean, validated triangle mesh that keeps the map back to input vertex ids.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {

/// A validated triangle mesh: finite coordinates, no unreferenced or exactly duplicated vertices,
/// no degenerate faces, manifold, consistently oriented. Internal vertex ids are 0..#V-1;
/// every id a user sees is an *input* id (0-based position in the file), obtained via inputVertex.
struct TriangleMesh {
  Eigen::MatrixX3d V;              ///< #V by 3 positions
  Eigen::MatrixX3i F;              ///< #F by 3 internal vertex ids, consistently oriented
  std::vector<int> inputVertex;    ///< #V: smallest input vertex id merged into each internal vertex
  std::vector<int> internalVertex; ///< #input vertices: internal id, or -1 if the vertex was dropped
  int nInputVertices = 0;
  int nInputFaces = 0;             ///< polygons in the file (before triangulation)
  std::vector<std::string> repairs; ///< human-readable notes on every repair applied

  /// Internal id of input vertex `id`. \throw InvalidRequestError if out of range or dropped.
  int internalFromInput(long long id) const;
};

/// Builds a TriangleMesh from a polygon soup. Repairs applied (and reported in `repairs`): polygons
/// fan-triangulated, unreferenced vertices dropped, exactly coincident vertices merged, orientation made
/// consistent.
/// \throw InvalidInputError for empty input, non-finite coordinates, indices out of range, polygons with
/// repeated vertices, degenerate (zero-area) triangles, non-manifold edges or vertices, non-orientable surfaces.
/// \param connectivity if given, receives the halfedge connectivity built to validate the mesh, so that
/// callers need not build it a second time.
TriangleMesh cleanPolygonSoup(const PolygonSoup& soup, std::optional<SurfaceMesh>* connectivity = nullptr);

/// readPolygonSoup + cleanPolygonSoup.
TriangleMesh loadTriangleMesh(const std::string& path, std::optional<SurfaceMesh>* connectivity = nullptr);

/// A mesh built in memory from (V, F) arrays, with input ids equal to rows of V (same validation).
TriangleMesh triangleMeshFromArrays(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

}  // namespace conformod
