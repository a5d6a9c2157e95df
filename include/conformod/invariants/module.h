#pragma once
/// \file module.h
/// One entry point for "the conformal module of this mesh": picks the method from the topology
/// (disk → quadrilateral, two loops → annulus, three or more → circle domain, closed genus 1 → torus) and reports the result
/// with stable input vertex ids. Shared by the CLI, the shape index and the Python module.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "conformod/invariants/annulus.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/quadrilateral.h"
#include "conformod/invariants/torus.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

struct ModuleRequest {
  /// Quadrilateral corners as input vertex ids; empty: automatic corners (autoCorners()).
  std::optional<std::array<long long, 4>> corners;
  double refineTolerance = 0;   ///< see QuadrilateralOptions / AnnulusOptions
  int maxVertices = 3'000'000;
  /// Quadrilateral / annulus: Lagrange element order, 1 or 2; 0 = the default (2). Circle domains refuse 1 and 2.
  int order = 0;
  long long cutStartVertex = -1;  ///< annulus: input id on the outer loop where the cut starts (-1: shortest cut)
  /// Circle domains (>= 3 loops), input ids, -1 for the default rule (circle_domain.h): a vertex on the loop
  /// to map to the unit circle, on the loop to make concentric, on the loop whose centre goes on +i·R.
  long long outerVertex = -1;
  long long concentricVertex = -1;
  long long axisVertex = -1;
  double curvatureTolerance = 1e-10;  ///< circle domains: Newton stops at max |K − K*| below this
  bool errorEstimate = true;          ///< circle domains: CircleDomainOptions::errorEstimate
};

enum class ModuleKind { Quadrilateral, Annulus, CircleDomain, Torus };
/// "quadrilateral", "annulus", "circle_domain", "torus".
std::string toString(ModuleKind kind);

struct ModuleReport {
  ModuleKind kind = ModuleKind::Quadrilateral;
  TopologyInfo topology;
  double module = 0;            ///< quadrilateral h, annulus r, circle domain r1, torus Im τ
  /// Rigorous bracket of module for the piecewise-linear surface (quadrilateral, annulus); for circle domains
  /// there is none (hasBounds false, bounds NaN): their quality figures are the circles' roundness.
  /// Torus: the Im τ side of the enclosure box (torus->re, torus->im hold the whole box).
  Interval bounds;
  bool hasBounds = true;
  std::vector<double> invariants;  ///< quadrilateral [h], annulus [r], circle domain r1, c2, r2, c3x, c3y, r3, ...;
                                   ///< torus [Re τ, Im τ] (mirror images identified, torus.h)
  std::array<long long, 4> corners{};  ///< quadrilateral corners as input ids
  std::optional<QuadrilateralResult> quadrilateral;
  std::optional<AnnulusResult> annulus;
  std::optional<CircleDomainResult> circleDomain;
  std::optional<TorusResult> torus;
  std::vector<std::string> warnings;
  double solveSeconds = 0;

  /// The planar image of whichever method ran.
  const PlanarMap& map() const;
};

/// \throw TopologyError for closed surfaces other than tori, genus >= 1 with boundary, multi-component meshes and
/// other unsupported topologies;
/// InvalidRequestError for bad corners; NumericalError if a solve fails.
ModuleReport computeModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const ModuleRequest& request = {});
/// The same with the caller's topology of `mesh` (\pre topology == analyzeTopology(mesh, conn)): the topology is
/// computed once per call and passed to the invariant (the CLI has it from loading the file).
ModuleReport computeModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const TopologyInfo& topology,
                           const ModuleRequest& request = {});

}  // namespace conformod
