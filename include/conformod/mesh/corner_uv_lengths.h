#pragma once
/// \file corner_uv_lengths.h
/// Intrinsic edge lengths from per-corner flat coordinates (a cone metric given chart by chart, e.g. OBJ texture
/// coordinates): the length of an edge is its length in the uv chart of a face containing it, and the two faces
/// of an edge must agree (relative 1e-9), otherwise the coordinates do not define a metric.

#include <Eigen/Core>
#include <string>

#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

/// cornerUv: 3·#F by 2, row 3f + k for corner k of face f. \throw InvalidInputError "<what>: ..." if the two
/// sides of an edge disagree or an edge has length 0.
Eigen::VectorXd lengthsFromCornerUv(const SurfaceMesh& conn, const Eigen::MatrixX2d& cornerUv, const std::string& what);

/// Writes an OBJ whose faces carry per-corner texture coordinates (row 3f + k of cornerUv for corner k of face f),
/// read back by objCornerUvLengths; V are the positions (any, e.g. placeholders for an intrinsic surface).
/// \throw InvalidInputError if the file cannot be written.
void writeCornerUvObj(const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                      const Eigen::MatrixX2d& cornerUv);

/// Edge lengths of the loaded `mesh` (its connectivity `conn`) from the "vt" coordinates of the OBJ file `path`,
/// corner by corner ("f v/vt ..."); every pair of corners of a polygon gives the length of the segment between them,
/// so a polygon triangulated by the loader is measured in its own chart. \throw InvalidInputError naming the file
/// if a face lacks texture indices, an edge has two different lengths, or an edge of the mesh has none.
Eigen::VectorXd objCornerUvLengths(const std::string& path, const TriangleMesh& mesh, const SurfaceMesh& conn);

}  // namespace conformod
