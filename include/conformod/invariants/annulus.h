#pragma once
/// \file annulus.h
/// Conformal module of a topological annulus: the map onto {r < |z| < 1}, module = r (MATH.md).
/// f is harmonic with f = 0 on the outer loop (the longer loop in 3D) and f = 1 on the inner loop;
/// g is its conjugate on the surface cut along a shortest edge path between the loops (jump 1 across the
/// cut); the map is z = exp(-2π h f + 2π i g) with h = sqrt(E(g)/E(f)) = -log(r)/(2π).

#include <vector>

#include "conformod/invariants/planar_map.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

struct AnnulusOptions {
  /// Internal id of the vertex on the outer loop where the cut starts; -1: the globally shortest cut.
  int cutStartVertex = -1;
  /// Refine by 1-to-4 midpoint subdivision until bounds.width()/module <= refineTolerance. 0: none.
  double refineTolerance = 0;
  int maxVertices = 3'000'000;
};

struct AnnulusResult {
  double module = 0;        ///< r = exp(-2π sqrt(E(g)/E(f)))
  Interval bounds;          ///< [exp(-2π E(g)), exp(-2π / E(f))]: rigorous for the piecewise-linear surface
  double energyF = 0;
  double energyG = 0;
  Eigen::VectorXd f;        ///< #V': 0 on the outer loop, 1 on the inner loop
  Eigen::VectorXd g;        ///< #V': conjugate harmonic, defined up to its period 1 (multi-valued across the cut)
  std::vector<int> cut;     ///< internal vertex path from the outer loop to the inner loop
  int outerLoop = -1;       ///< index into SurfaceMesh::boundaryLoops()
  int innerLoop = -1;
  PlanarMap map;            ///< image in {r <= |z| <= 1}; outer loop -> unit circle
  int refinementRounds = 0;
  bool refinementLimited = false;
  FactorizationStats solver;
};

/// \pre mesh is a genus-0 annulus. \throw TopologyError otherwise; NumericalError if a solve fails.
AnnulusResult computeAnnulusModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const AnnulusOptions& options = {});

}  // namespace conformod
