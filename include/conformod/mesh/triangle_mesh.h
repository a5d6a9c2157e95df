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

/// How exactly coincident points of a file are treated (the file's indices are always kept).
enum class WeldMode {
  None,   ///< OBJ/OFF/PLY: two vertices are one only if the faces say so (duplicates are counted in a warning)
  Exact,  ///< also merge exactly coincident points where the surface stays a manifold with the same components
};

/// "none" or "exact". \throw InvalidRequestError (InvalidValue) for any other text.
WeldMode weldModeFromString(const std::string& text);

struct CleanOptions {
  WeldMode weld = WeldMode::None;  ///< ignored for STL, which is always welded by coordinates (with the guard)
};

/// A validated triangle mesh: finite coordinates, no unreferenced vertices, no degenerate faces, manifold,
/// consistently oriented. Internal vertex ids are 0..#V-1; every id a user sees is an *input* id (0-based
/// position in the file), obtained via inputVertex.
struct TriangleMesh {
  Eigen::MatrixX3d V;              ///< #V by 3 positions (in the file's units, unless normalizedMesh made them)
  double lengthUnit = 1;           ///< file-unit length of a unit length in V (1 unless normalised)
  Eigen::MatrixX3i F;              ///< #F by 3 internal vertex ids, consistently oriented
  std::vector<int> inputVertex;    ///< #V: smallest input vertex id merged into each internal vertex
  std::vector<int> internalVertex; ///< #input vertices: internal id, or -1 if the vertex was dropped
  int nInputVertices = 0;
  int nInputFaces = 0;             ///< polygons in the file (before triangulation)
  std::vector<std::string> repairs; ///< human-readable notes on every repair applied
  std::vector<std::string> warnings; ///< notes on what was found and deliberately not repaired

  /// Internal id of input vertex `id`. \throw InvalidRequestError if out of range or dropped.
  int internalFromInput(long long id) const;
};

/// Builds a TriangleMesh from a polygon soup, keeping the soup's connectivity. Repairs applied (and reported
/// in `repairs`): polygons triangulated without creating an edge or triangle the file already has
/// (detail/polygon_triangulation), unreferenced vertices dropped, orientation made consistent, and with
/// WeldMode::Exact (always for STL) exactly coincident points merged where the result stays a manifold with the
/// same number of components (what is left apart is reported in `warnings`). Without welding, exact duplicate
/// points are counted in `warnings`, and so are twisted polygons (every triangulation folds against their best-fit
/// plane), which get the triangulation with the least fold.
/// \throw InvalidInputError for empty input, non-finite coordinates, indices out of range, polygons with
/// repeated vertices, polygons no triangulation of which can be part of a surface, degenerate (zero-area) triangles,
/// non-manifold edges or vertices, non-orientable surfaces. Messages name at most a few ids.
/// \param connectivity if given, receives the halfedge connectivity built to validate the mesh, so that
/// callers need not build it a second time.
TriangleMesh cleanPolygonSoup(const PolygonSoup& soup, std::optional<SurfaceMesh>* connectivity = nullptr,
                              const CleanOptions& options = {});

/// cleanPolygonSoup for a caller that no longer needs the soup's polygons: its polygon lists (indices, offsets) are
/// freed as soon as the triangles are checked, and when every point becomes the mesh vertex of the same id (nothing
/// dropped or merged) its points are moved into `V` (`soup.points` is then empty; otherwise it is left as it was),
/// so a million-vertex file's data are not held twice while the connectivity is built.
TriangleMesh cleanPolygonSoupReleasing(PolygonSoup& soup, std::optional<SurfaceMesh>* connectivity = nullptr,
                                       const CleanOptions& options = {});

/// The mesh and connectivity of loadMesh (load_mesh.h). Errors name the file ("<path>: <what>").
TriangleMesh loadTriangleMesh(const std::string& path, std::optional<SurfaceMesh>* connectivity = nullptr,
                              const CleanOptions& options = {});

/// The same mesh centred and divided by its bounding-box diagonal (lengthUnit multiplied by the diagonal), so
/// that no computation depends on the file's scale: 1e-150 and 1e150 give what 1 gives, without underflow or
/// overflow. Conformal invariants are scale-free; lengths reported from it are multiplied back by lengthUnit.
TriangleMesh normalizedMesh(const TriangleMesh& mesh);

/// A mesh built in memory from (V, F) arrays, with input ids equal to rows of V (same validation).
TriangleMesh triangleMeshFromArrays(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

}  // namespace conformod
