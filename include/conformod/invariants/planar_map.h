#pragma once
/// \file planar_map.h
/// Common result types of the conformal-module computations.

#include <Eigen/Core>

#include "conformod/solve/sparse_cholesky.h"

namespace conformod {

/// A closed interval [lo, hi].
struct Interval {
  double lo = 0;
  double hi = 0;
  bool contains(double x) const { return lo <= x && x <= hi; }
  double width() const { return hi - lo; }
};

/// One solve of a refinement sequence (`--refine-to`): the mesh, and the bracket and indicator it gave.
struct RefinementStep {
  int vertices = 0;
  int dofs = 0;              ///< finite-element unknowns (vertices for P1, vertices + edges for P2)
  double relativeWidth = 0;  ///< bracket width / module
  double indicator = 0;      ///< Σ_T of the conformality defect driving the marking (≈ the bracket gap)
};

/// The planar image of a conformal map, per vertex of the mesh it was computed on.
/// When a computation refined the mesh, the input mesh's vertices come first (rows 0..#V-1) and keep their ids.
struct PlanarMap {
  Eigen::MatrixX3d V;   ///< #V' by 3 positions of the mesh the map lives on (input surface, possibly refined)
  Eigen::MatrixX3i F;   ///< #F' by 3 faces of that mesh
  Eigen::MatrixX2d uv;  ///< #V' by 2 planar image
};

/// Number of faces of F (#F by 3 rows of uv) whose image under uv has negative signed area (orientation
/// reversed: the map folds over there). Zero-area images are not counted.
int countFlippedTriangles(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& F);

}  // namespace conformod
