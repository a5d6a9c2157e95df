#pragma once
/// \file annulus.h
/// Conformal module of a topological annulus: the map onto {r < |z| < 1}, module = r (docs/math.md "Annulus").
/// f is harmonic with f = 0 on the outer loop (the longer loop in 3D) and f = 1 on the inner loop;
/// g is its conjugate on the surface cut along a shortest edge path between the loops (jump 1 across the
/// cut); the map is z = exp(-2π h f + 2π i g) with h = sqrt(E(g)/E(f)) = -log(r)/(2π).

#include <vector>

#include "conformod/invariants/planar_map.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/solve/iterative_harmonic.h"

namespace conformod {

struct AnnulusOptions {
  /// Internal id of the vertex on the outer loop where the cut starts; -1: the globally shortest cut.
  int cutStartVertex = -1;
  /// Refine adaptively (Dörfler marking of the conformality defect ∫_T |∇g ± h J∇f|², red–green refinement at
  /// edge midpoints; the piecewise-linear surface is unchanged) until bounds.width()/module <= refineTolerance.
  /// 0: none.
  double refineTolerance = 0;
  int maxVertices = 3'000'000;
  int order = 2;              ///< Lagrange elements: 1 (P1) or 2 (P2)
  /// Cholesky or conjugate gradient with multigrid (iterative_harmonic.h); Auto: by the dof count (memory).
  LinearSolver solver = LinearSolver::Auto;
  double dorflerTheta = 0.8;  ///< each round refines the faces carrying this fraction of the defect
};

struct AnnulusResult {
  double module = 0;        ///< r = exp(-2π sqrt(E(g)/E(f)))
  /// [exp(-2π E(g)), exp(-2π / E(f))] with the energies enclosed in outward-rounded interval arithmetic (and
  /// exp, 2π enclosed): rigorous for the piecewise-linear surface of the (refined) mesh
  Interval bounds;
  double energyF = 0;       ///< midpoint of energyFBounds
  double energyG = 0;
  Interval energyFBounds;   ///< encloses the exact energy of the computed f
  Interval energyGBounds;
  Eigen::VectorXd f;        ///< #V': 0 on the outer loop, 1 on the inner loop (P2: sampled at the vertices)
  Eigen::VectorXd g;        ///< #V': conjugate harmonic, defined up to its period 1 (multi-valued across the cut)
  int order = 2;
  int dofs = 0;             ///< unknowns of the final solve
  std::vector<RefinementStep> refinementHistory;  ///< one entry per solve (the first is the input mesh)
  std::vector<int> cut;     ///< internal vertex path from the outer loop to the inner loop
  int outerLoop = -1;       ///< index into SurfaceMesh::boundaryLoops()
  int innerLoop = -1;
  PlanarMap map;            ///< image in {r <= |z| <= 1}; outer loop -> unit circle
  int refinementRounds = 0;
  bool refinementLimited = false;
  FactorizationStats solver;
};

/// The module's bracket [exp(−2π E(g)), exp(−2π / E(f))] from enclosures of the two energies, rounded outward:
/// rigorous whenever ef.hi and eg.hi bound the energies from above (docs/math.md, Rigorous bounds).
Interval annulusModuleBounds(const Interval& ef, const Interval& eg);
/// h = √(E(g)/E(f)) from the energies' midpoints. The reported module is exp(−2π h): −log r is the geometric
/// mean of the bounds' −log, in which their first-order errors nearly cancel (docs/math.md, Annulus).
double annulusConjugateScale(const Interval& ef, const Interval& eg);

/// \pre mesh is a genus-0 annulus. \throw TopologyError otherwise; NumericalError if a solve fails.
AnnulusResult computeAnnulusModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const AnnulusOptions& options = {});
/// The same with the caller's topology (\pre topology == analyzeTopology(mesh, conn), up to the unit of the loop
/// lengths), so that one call computes it once.
AnnulusResult computeAnnulusModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const TopologyInfo& topology,
                                   const AnnulusOptions& options = {});

}  // namespace conformod
