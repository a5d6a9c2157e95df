#pragma once
/// \file schottky_double.h
/// The Schottky double of a bordered surface (docs/math.md "Period matrices"): the mesh glued to its mirror image
/// (a copy with its faces reversed) along the boundary. A closed surface of genus 2g + n − 1 for genus g with n
/// boundary loops, with the anti-holomorphic involution that swaps the copies; no geometry is needed beyond the
/// mesh's own edge lengths. An interior edge joining two boundary vertices would be glued to its mirror image
/// (four faces on one edge), so such edges are first split at their midpoints in the flat metric of their two
/// faces (the polyhedral surface does not change).

#include <Eigen/Core>
#include <vector>

#include "conformod/mesh/surface_mesh.h"

namespace conformod {

struct SchottkyDouble {
  Eigen::MatrixX3i F;          ///< faces of the double: the (split) surface's, then their mirror images
  int nVertices = 0;
  Eigen::VectorXd lengths;     ///< #E of SurfaceMesh(F, nVertices)
  std::vector<int> source;     ///< per vertex of the double: the vertex of the split surface it copies
  std::vector<int> mirror;     ///< per vertex: its mirror image (itself on the boundary)
  std::vector<char> mirrored;  ///< per vertex: 1 on the mirror copy's interior vertices
  int splitEdges = 0;          ///< interior edges split first
  Eigen::MatrixX3d sourcePositions;  ///< positions of the split surface's vertices (if V was given)
  int genus = 0, loops = 0;    ///< of the bordered surface
};

/// \param V optional #V by 3 positions, carried through the splits (midpoints). \throw TopologyError if conn is
/// closed; InvalidRequestError if lengths has the wrong size.
SchottkyDouble schottkyDouble(const SurfaceMesh& conn, const Eigen::VectorXd& lengths,
                              const Eigen::MatrixX3d* V = nullptr);

}  // namespace conformod
