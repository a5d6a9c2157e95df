#pragma once
// Internal: triangulating a file's polygons without creating defects.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "conformod/mesh/polygon_soup.h"

namespace conformod::detail {

/// The file's points centred and divided by their bounding-box diagonal, computed where they are used (so no
/// copy of a large file's coordinates is made): nothing depends on the file's units.
struct NormalisedPoints {
  const Eigen::MatrixX3d& points;
  Eigen::RowVector3d centre;
  double size;
  Eigen::Vector3d operator()(int v) const { return ((points.row(v) - centre) / size).transpose(); }
};

struct SoupTriangles {
  std::vector<std::array<int, 3>> triangles;  ///< file vertex ids
  std::vector<int> face;                      ///< the file polygon of each triangle
  int nTriangulated = 0;                      ///< polygons with more than 3 sides
  int nFolded = 0;                            ///< of those, polygons every triangulation of which folds
  int firstFolded = -1;                       ///< the file polygon of the first of them (-1: none)
};

/// Triangles of every polygon of `soup` (whose indices are in range and repeat no vertex within a polygon).
/// Triangles stay triangles. A polygon with more than 3 sides is cut by ear clipping on its best-fit plane
/// (Newell normal), always clipping the ear with the shortest new diagonal among the ears that are
/// convex and non-degenerate, contain no other polygon vertex, and whose diagonal is not an edge already
/// present in the file or added before: so no edge becomes shared by more than two faces and no triangle
/// is created twice (two quads sharing two edges get the diagonals that keep them apart). O(n log n) per
/// polygon: candidate ears in a heap, reflex vertices in a kd-tree with live counts, diagonals looked up only
/// between points that other faces share. `P` are the normalised positions of the file's points.
/// Each polygon has a linear work bound (kd-tree nodes and containment tests); beyond it the polygon is refused.
/// A twisted polygon, one that no ear clipping on its plane can cut (every triangulation folds against that plane,
/// or its vector area is zero), gets, up to 256 vertices, the triangulation with the least fold: the largest
/// smallest agreement of a triangle's normal with the Newell normal among the triangulations whose triangles are
/// non-degenerate and whose diagonals no other face has (counted in `nFolded`). Only a polygon with no such
/// triangulation at all, which cannot be part of a surface, is refused.
/// \throw InvalidInputError naming the polygon if no such triangulation is found, or none within the work bound.
SoupTriangles triangulatePolygons(const PolygonSoup& soup, const NormalisedPoints& P);

}  // namespace conformod::detail
