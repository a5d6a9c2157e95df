#pragma once
/// \file quadrilateral.h
/// Conformal module of a topological quadrilateral (disk with four marked boundary vertices), after
/// Zeng, Lui, Gu, Yau, "Shape analysis by conformal modules" (harmonic functions + holomorphic 1-form).
/// Convention (MATH.md): the conformal map onto a rectangle sends p1→0, p2→1, p3→1+ih, p4→ih; module = h.

#include <array>

#include "conformod/invariants/planar_map.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

struct QuadrilateralOptions {
  /// Refine (midpoint bisection of edges near the corners, then 1-to-4 subdivision; the piecewise-linear
  /// surface is unchanged) until bounds.width()/module <= refineTolerance. 0: no refinement.
  double refineTolerance = 0;
  int maxVertices = 3'000'000;  ///< refinement stops (refinementLimited) before exceeding this
};

struct QuadrilateralResult {
  double module = 0;      ///< h = sqrt(E(f2)/E(f1)), the conjugate scale λ (geometric mean of the bounds)
  Interval bounds;        ///< [1/E(f1), E(f2)], widened by 1e-11 relative for rounding: rigorous for the PL surface
  double energyF1 = 0;    ///< E(f1) = f1ᵀ L f1
  double energyF2 = 0;
  Eigen::VectorXd f1;     ///< #V': 0 on p1→p2, 1 on p3→p4
  Eigen::VectorXd f2;     ///< #V': 0 on p2→p3, 1 on p4→p1
  PlanarMap map;          ///< rectangle [0,1] x [0,h]: uv = (1 - f2, h·f1)
  std::array<int, 4> corners{};  ///< internal ids of p1..p4 on the final mesh (same as input ids' internal ids)
  int refinementRounds = 0;
  bool refinementLimited = false;  ///< refinement stopped by maxVertices before reaching the tolerance
  FactorizationStats solver;
};

/// Validates user corners (input ids) and returns internal ids p1..p4.
/// \throw InvalidRequestError if a corner does not exist, is not a boundary vertex, corners repeat,
/// or they are not in cyclic order along the loop (either direction).
std::array<int, 4> resolveCorners(const TriangleMesh& mesh, const SurfaceMesh& conn, const std::array<long long, 4>& inputIds);

/// `--corners auto`: four boundary vertices at (nearly) equal arc length along the loop, starting at
/// the loop's smallest input id and going in the loop's orientation (surface on the left).
std::array<int, 4> autoCorners(const TriangleMesh& mesh, const SurfaceMesh& conn);

/// \pre mesh is a genus-0 disk; corners are internal ids from resolveCorners/autoCorners.
/// \throw TopologyError if the mesh is not a disk; NumericalError if a solve fails.
QuadrilateralResult computeQuadrilateralModule(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                               const std::array<int, 4>& corners,
                                               const QuadrilateralOptions& options = {});

}  // namespace conformod
