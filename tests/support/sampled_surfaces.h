#pragma once
// Coarse meshes of smooth surfaces with exact invariants, for the sampling uncertainty
// (invariants/sampling_uncertainty.h): tori of revolution and their inversions (Dupin cyclides, the same τ),
// revolution annuli (cylinder, frustum, catenoid; docs/math.md "Annulus") and their inversions, disk quadrilaterals and spherical
// caps (the elliptic-integral formula), eccentric annuli, bent rectangles and the Schwarz–Christoffel polygons
// (polygonal: the smooth surface is the PL one). Every vertex is on the smooth surface (boundary Steiner points
// moved onto their circles). Shared by tests/test_sampling_uncertainty.cpp and bench/bench_sampling_uncertainty.cpp.

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "conformod/invariants/exact_moduli.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/torus_generators.h"
#include "support/surfaces.h"

namespace conformod::test {

/// One surface at one mesh size: the mesh, quadrilateral corners (vertex ids; empty for other kinds) and the exact
/// invariant vector of the smooth surface (ModuleReport::invariants: [h], [r] or [Re τ, Im τ]).
struct SampledSurface {
  std::string family, surface;
  int size = 0;  ///< the family's size parameter (vertices around, or 1 / edge length)
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
  std::vector<int> corners;
  std::vector<double> exact;
};

/// Inversion in the sphere of radius `radius` · diag centred at `offset` · diag beyond the bounding box's max corner.
inline Eigen::MatrixX3d invertOutside(const Eigen::MatrixX3d& V, const Eigen::RowVector3d& offset, double radius) {
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  const double diag = (hi - lo).norm();
  const Eigen::RowVector3d c = hi + offset * diag;
  const double R = radius * diag;
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i) {
    const Eigen::RowVector3d d = V.row(i) - c;
    W.row(i) = c + R * R * d / d.squaredNorm();
  }
  return W;
}

inline SampledSurface sampled(const std::string& family, const std::string& surface, int size,
                              const GeneratedSurface& g, std::vector<double> exact) {
  return {family, surface, size, g.V, g.F, g.marked, std::move(exact)};
}

inline SampledSurface torusCase(const std::string& surface, double R, double r, int nTube, int twist, bool inverted) {
  GeneratedSurface g = torusOfRevolutionMesh(R, r, static_cast<int>(std::lround(nTube * R / r)), nTube, twist);
  if (inverted) g.V = invertOutside(g.V, {0.3, 0.2, 0.5}, 1.0);
  const std::complex<double> tau = exactTorusOfRevolution(R, r);
  return sampled("torus", surface, nTube, g, {tau.real(), tau.imag()});
}

inline SampledSurface diskQuadrilateralCase(const std::string& surface, const std::vector<double>& angles, int size) {
  GeneratedSurface g = diskMesh(angles, 2.0 / size);
  moveBoundaryOntoCircles(g, {Eigen::Vector2d::Zero()}, {1.0});
  return sampled("disk quadrilateral", surface, size, g, {quadrilateralModuleOfCircle(angles)});
}

/// The stereographic image of the disk quadrilateral (sphericalCapMesh's map, after the boundary is on the circle).
inline SampledSurface capQuadrilateralCase(const std::string& surface, const std::vector<double>& angles, double zCut,
                                           int size) {
  const double rho = std::sqrt((1 - zCut) / (1 + zCut));
  GeneratedSurface g = diskMesh(angles, 2.0 / (size * rho));
  moveBoundaryOntoCircles(g, {Eigen::Vector2d::Zero()}, {1.0});
  for (Eigen::Index i = 0; i < g.V.rows(); ++i) {
    const double x = rho * g.V(i, 0), y = rho * g.V(i, 1), q = x * x + y * y;
    g.V.row(i) << 2 * x / (1 + q), 2 * y / (1 + q), (1 - q) / (1 + q);
  }
  return sampled("spherical cap quadrilateral", surface, size, g, {quadrilateralModuleOfCircle(angles)});
}

inline SampledSurface eccentricAnnulusCase(const std::string& surface, double c, double rho, int size) {
  const GeneratedSurface g = circleDomainMesh({Eigen::Vector2d(c, 0)}, {rho}, 2.0 / size);  // boundary on the circles
  return sampled("eccentric annulus", surface, size, g, {eccentricAnnulusModule(c, rho)});
}

inline SampledSurface revolutionCase(const std::string& family, const std::string& surface, int nAround,
                                     GeneratedSurface g, bool inverted) {
  if (inverted) g.V = invertOutside(g.V, {0.4, -0.2, 0.6}, 1.2);
  return sampled(family, surface, nAround, g, {g.exactModule});
}

/// The designed-on set (the safety factor is derived on it) or the held-out one ("heldout"), each surface at 4 or 5
/// coarse to moderate sizes (36 to ~1,500 vertices).
inline std::vector<SampledSurface> sampledSurfaces(const std::string& set) {
  std::vector<SampledSurface> out;
  const bool design = set == "design";
  const std::vector<int> around = design ? std::vector<int>{12, 16, 22, 30, 40} : std::vector<int>{14, 19, 26, 35, 45};
  const std::vector<int> sizes = design ? std::vector<int>{8, 11, 15, 20} : std::vector<int>{9, 13, 17, 23};
  for (int n : around) {
    if (design) {
      out.push_back(revolutionCase("revolution annulus", "cylinder R 1 H 1.5", n, cylinderMesh(1, 1.5, n), false));
      out.push_back(revolutionCase("revolution annulus", "frustum 1 2 L 1.5", n, coneFrustumMesh(1, 2, 1.5, n), false));
      out.push_back(revolutionCase("revolution annulus", "catenoid c 1 H 0.8", n, catenoidMesh(1, 0.8, n), false));
      out.push_back(torusCase("torus R 2 r 1", 2, 1, n / 2 + 2, 0, false));
      out.push_back(torusCase("torus R 3 r 1", 3, 1, n / 2 + 2, 1, false));
    } else {
      out.push_back(revolutionCase("revolution annulus", "frustum 0.5 1.5 L 2", n, coneFrustumMesh(0.5, 1.5, 2, n), false));
      out.push_back(revolutionCase("revolution annulus", "catenoid c 1 H 1.2", n, catenoidMesh(1, 1.2, n), false));
      out.push_back(revolutionCase("inverted annulus", "cylinder R 1 H 2, inverted", n, cylinderMesh(1, 2, n), true));
      out.push_back(revolutionCase("inverted annulus", "frustum 1 2 L 1.5, inverted", n, coneFrustumMesh(1, 2, 1.5, n), true));
      out.push_back(torusCase("torus R 1.6 r 1, twisted", 1.6, 1, n / 2 + 2, 2, false));
      out.push_back(torusCase("torus R 2.5 r 1, inverted (Dupin cyclide)", 2.5, 1, n / 2 + 2, 0, true));
    }
  }
  for (int s : sizes) {
    if (design) {
      out.push_back(diskQuadrilateralCase("disk 0 1 2.5 4", {0.0, 1.0, 2.5, 4.0}, s));
      out.push_back(diskQuadrilateralCase("disk 0 0.6 3.2 3.8", {0.0, 0.6, 3.2, 3.8}, s));
      out.push_back(eccentricAnnulusCase("eccentric c 0.3 rho 0.3", 0.3, 0.3, s));
    } else {
      out.push_back(diskQuadrilateralCase("disk 0.3 1 1.7 5.5", {0.3, 1.0, 1.7, 5.5}, s));
      out.push_back(capQuadrilateralCase("cap z 0.2, 0 1.5 3 4.5", {0.0, 1.5, 3.0, 4.5}, 0.2, s));
      out.push_back(eccentricAnnulusCase("eccentric c 0.45 rho 0.2", 0.45, 0.2, s));
      const GeneratedSurface bent = bentRectangleMesh(2, 1, 1, s, s / 2 + 1);
      out.push_back(sampled("bent rectangle", "2 x 1 on radius 1", s, bent, {0.5}));
    }
  }
  return out;
}

/// The Schwarz–Christoffel polygons (docs/math.md "Quadrilateral"): polygonal, so the smooth surface is the mesh's own.
inline std::vector<SampledSurface> polygonalQuadrilaterals() {
  std::vector<SampledSurface> out;
  for (double edge : {0.8, 0.5, 0.3}) {
    out.push_back(sampled("SC polygon", "0 1 7+5i -1+2i", static_cast<int>(std::lround(1 / edge)),
                          polygonQuadrilateralMesh({7, 5}, {-1, 2}, edge), {1.17336589158553}));
    out.push_back(sampled("SC polygon", "0 1 8+3i -1+i", static_cast<int>(std::lround(1 / edge)),
                          polygonQuadrilateralMesh({8, 3}, {-1, 1}, edge), {0.71853428024898}));
  }
  return out;
}

}  // namespace conformod::test
