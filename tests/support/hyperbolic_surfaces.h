#pragma once
// Test surfaces with exactly known hyperbolic boundary lengths (docs/math.md "Hyperbolic lengths": the pillowcase pair of pants).
#include <Eigen/Core>
#include <array>

#include "conformod/mesh/surface_mesh.h"

namespace conformod {

struct PillowcasePants {
  SurfaceMesh conn;                  ///< the doubled hexagon: a pair of pants (connectivity only)
  Eigen::VectorXd lengths;           ///< #E Poincaré-disk chord lengths (a vertex scaling of the hyperbolic metric)
  std::array<int, 3> loopOfSide{};   ///< boundaryLoops() index of the loop made of side a, b, c
  std::array<double, 3> exactLengths{};  ///< 2a, 2b, 2c
  double seamLength = 0;             ///< a′ (the seam opposite a)
};

/// Right-angled hexagon with alternate sides a, b, c, triangulated in the Klein model (straight segments are
/// geodesics) with m segments per side (a triangular grid in six sectors around the Klein centroid), doubled
/// along the sides c′, a′, b′.
PillowcasePants pillowcasePants(double a, double b, double c, int m);

}  // namespace conformod
