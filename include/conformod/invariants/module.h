#pragma once
/// \file module.h
/// One entry point for "the conformal module of this mesh": picks the method from the topology
/// (disk → quadrilateral, two loops → annulus, three or more → circle domain) and reports the result
/// with stable input vertex ids. Shared by the CLI, the shape index and the Python module.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "conformod/invariants/annulus.h"
#include "conformod/invariants/quadrilateral.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

struct ModuleRequest {
  /// Quadrilateral corners as input vertex ids; empty: automatic corners (autoCorners()).
  std::optional<std::array<long long, 4>> corners;
  double refineTolerance = 0;   ///< see QuadrilateralOptions / AnnulusOptions
  int maxVertices = 3'000'000;
  long long cutStartVertex = -1;  ///< annulus: input id on the outer loop where the cut starts (-1: shortest cut)
};

enum class ModuleKind { Quadrilateral, Annulus, CircleDomain };
/// "quadrilateral", "annulus", "circle_domain".
std::string toString(ModuleKind kind);

struct ModuleReport {
  ModuleKind kind = ModuleKind::Quadrilateral;
  TopologyInfo topology;
  double module = 0;            ///< quadrilateral h, annulus r
  Interval bounds;              ///< rigorous bracket of module for the piecewise-linear surface
  std::vector<double> invariants;  ///< quadrilateral [h], annulus [r]
  std::array<long long, 4> corners{};  ///< quadrilateral corners as input ids
  std::optional<QuadrilateralResult> quadrilateral;
  std::optional<AnnulusResult> annulus;
  std::vector<std::string> warnings;
  double solveSeconds = 0;
};

/// \throw TopologyError for closed, higher-genus or multi-component meshes and other unsupported topologies;
/// InvalidRequestError for bad corners; NumericalError if a solve fails.
ModuleReport computeModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const ModuleRequest& request = {});

}  // namespace conformod
