#pragma once
/// \file input_ids.h
/// Results in the input's numbering: every id and row a user sees is a 0-based position in the input file (or a
/// row of the V given), never an internal id of the cleaned mesh.

#include <Eigen/Core>

#include "conformod/invariants/module.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

/// Per input vertex, its image in the report's map (NaN rows for vertices the cleaning dropped). The map's first
/// rows are the cleaned mesh's vertices (refinement only appends); a torus map is cut open, and each input vertex
/// gets the first of its copies.
Eigen::MatrixX2d inputUv(const TriangleMesh& mesh, const ModuleReport& report);

/// The cleaned mesh's triangles as input vertex ids.
Eigen::MatrixX3i inputFaces(const TriangleMesh& mesh);

}  // namespace conformod
