#pragma once
/// \file quadrilateral.h
/// Conformal module of a topological quadrilateral (disk with four marked boundary vertices), after
/// Zeng, Lui, Gu, Yau, "Shape analysis by conformal modules" (harmonic functions + holomorphic 1-form).
/// Convention (docs/math.md "Quadrilateral"): the conformal map onto a rectangle sends p1→0, p2→1, p3→1+ih, p4→ih; module = h.

#include <array>
#include <vector>

#include "conformod/invariants/planar_map.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/solve/iterative_harmonic.h"

namespace conformod {

struct QuadrilateralOptions {
  /// Refine adaptively (Dörfler marking of the conformality defect ∫_T |∇f2 + λ J∇f1|², red–green refinement at
  /// edge midpoints, so the piecewise-linear surface is unchanged) until bounds.width()/module <= refineTolerance.
  /// 0: no refinement.
  double refineTolerance = 0;
  int maxVertices = 3'000'000;  ///< refinement stops (refinementLimited) before exceeding this
  int order = 2;                ///< Lagrange elements: 1 (P1, cotan Laplacian) or 2 (P2, edge-midpoint nodes)
  /// Cholesky or conjugate gradient with multigrid (iterative_harmonic.h); Auto: by the estimated memory.
  LinearSolver solver = LinearSolver::Auto;
  double dorflerTheta = 0.8;    ///< each round refines the faces carrying this fraction of the defect (fewer, larger rounds: 0.8 was fastest on the face scan)
};

struct QuadrilateralResult {
  double module = 0;      ///< h = sqrt(E(f2)/E(f1)), the conjugate scale λ (geometric mean of the bounds)
  /// [1/E(f1), E(f2)] with the energies enclosed in outward-rounded interval arithmetic: rigorous for the
  /// piecewise-linear surface of the (refined) mesh.
  Interval bounds;
  double energyF1 = 0;    ///< E(f1) (midpoint of energyF1Bounds)
  double energyF2 = 0;
  Interval energyF1Bounds;  ///< encloses the exact energy of the computed f1
  Interval energyF2Bounds;
  Eigen::VectorXd f1;     ///< #V': 0 on p1→p2, 1 on p3→p4 (for P2: the solution sampled at the vertices)
  Eigen::VectorXd f2;     ///< #V': 0 on p2→p3, 1 on p4→p1
  int order = 2;
  int dofs = 0;           ///< unknowns of the final solve
  std::vector<RefinementStep> refinementHistory;  ///< one entry per solve (the first is the input mesh)
  PlanarMap map;          ///< rectangle [0,1] x [0,h]: uv = (1 - f2, h·f1)
  std::array<int, 4> corners{};  ///< internal ids of p1..p4 on the final mesh (same as input ids' internal ids)
  int refinementRounds = 0;       ///< Dörfler rounds after the first solve
  /// Halvings of the mesh size around each corner p1..p4 (graded towards the r^γ singularity, γ = π/(2α)): the
  /// a-priori grading before the first solve plus the predicted ones of the rounds.
  std::array<int, 4> cornerGradingLevels{};
  bool refinementLimited = false;  ///< refinement stopped by maxVertices before reaching the tolerance
  /// With refinementLimited: the unknowns the tolerance was predicted to need, beyond what maxVertices allows, when
  /// refinement stopped on that prediction instead of at the limit (0: it stopped at the limit).
  double predictedDofs = 0;
  /// The bracket's relative width from floating point alone on the final mesh (no discretization gap, energies at
  /// their enclosures' midpoints): half the enclosures' relative widths. A refineTolerance below it is not reached.
  double roundingFloor = 0;
  bool belowRoundingFloor = false;  ///< refinement stopped as soon as refineTolerance was found below roundingFloor
  FactorizationStats solver;
};

/// The module's bracket [1/E(f1), E(f2)] from enclosures of the two energies: the lower end rounded down, so it
/// is rigorous whenever e1.hi and e2.hi bound the energies from above (docs/math.md, Rigorous bounds).
Interval quadrilateralModuleBounds(const Interval& e1, const Interval& e2);
/// The reported module √(E(f2)/E(f1)) from the energies' midpoints: the geometric mean of the bounds, in which
/// their first-order errors nearly cancel (docs/math.md, Quadrilateral; tests/test_bracket_value.cpp).
double quadrilateralModuleValue(const Interval& e1, const Interval& e2);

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
/// The same with the caller's topology (\pre topology == analyzeTopology(mesh, conn)), computed once per call.
QuadrilateralResult computeQuadrilateralModule(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                               const TopologyInfo& topology, const std::array<int, 4>& corners,
                                               const QuadrilateralOptions& options = {});

}  // namespace conformod
