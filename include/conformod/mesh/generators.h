#pragma once
/// \file generators.h
/// Surfaces with known conformal invariants (docs/math.md: the "Exact answers" of each section), for tests, demos and users
/// (`conformod generate`). Each returns positions, faces and marked boundary vertices; the exact values
/// themselves are formulas in invariants/exact_moduli.h.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "conformod/mesh/refinement.h"  // subdivideMidpoint, for the generators' callers

namespace conformod {

struct GeneratedSurface {
  Eigen::MatrixX3d V;              ///< #V by 3
  Eigen::MatrixX3i F;              ///< #F by 3, counter-clockwise seen from +z for planar domains
  std::vector<int> marked;         ///< quadrilateral corners p1..p4 (vertex ids), empty if none
  double exactModule = 0;          ///< exact module of the smooth surface (quadrilateral h or annulus r); 0 if unknown
};

/// Planar straight-line domain: an outer polygon and polygonal holes (counter-clockwise or not).
struct PlanarDomain {
  std::vector<Eigen::Vector2d> outer;
  std::vector<std::vector<Eigen::Vector2d>> holes;
};

/// Conforming constrained-Delaunay mesh of a planar domain (CGAL Mesh_2), triangles of edge length about
/// `maxEdge` and no angle below ~20°. Every input polygon vertex is a mesh vertex; `marked` lists the mesh
/// ids of the outer polygon's vertices, in input order. Boundary edges are split only at their midpoints
/// recursively, so the domain is exactly the input polygon.
GeneratedSurface meshPlanarDomain(const PlanarDomain& domain, double maxEdge);

/// Rectangle [0,a] x [0,b], regular nx x ny grid with alternating diagonals; corners (0,0),(a,0),(a,b),(0,b).
/// exactModule = b / a.
GeneratedSurface rectangleMesh(double a, double b, int nx, int ny);

/// The same rectangle bent isometrically onto a cylinder of the given radius (x wraps around the axis;
/// requires a < 2π·radius). exactModule = b / a.
GeneratedSurface bentRectangleMesh(double a, double b, double radius, int nx, int ny);

/// Planar quadrilateral with corners 0, 1, A, B (counter-clockwise). exactModule must be supplied by the
/// caller (Schwarz–Christoffel values in docs/math.md "Quadrilateral"); left 0.
GeneratedSurface polygonQuadrilateralMesh(const Eigen::Vector2d& A, const Eigen::Vector2d& B, double maxEdge);

/// Unit disk (as an inscribed polygon with boundary edges of about maxEdge) whose boundary contains vertices at
/// the four given angles (radians, increasing). exactModule = quadrilateralModuleOfCircle(angles)
/// (invariants/exact_moduli.h).
GeneratedSurface diskMesh(const std::vector<double>& markedAngles, double maxEdge);

/// Spherical cap of the unit sphere above the plane z = zCut (−1 < zCut < 1), marked rim vertices at the
/// given angles: stereographic projection keeps rim angles, so exactModule is the disk formula.
GeneratedSurface sphericalCapMesh(const std::vector<double>& markedAngles, double zCut, double maxEdge);

/// Circular cylinder, radius R, height H, nAround vertices per ring; rings spaced to make near-square
/// triangles. exactModule = cylinderModule(R, H).
GeneratedSurface cylinderMesh(double R, double H, int nAround);

/// Cone frustum with radii R1 < R2 and slant length L. exactModule = coneFrustumModule(R1, R2, L).
GeneratedSurface coneFrustumMesh(double R1, double R2, double L, int nAround);

/// Catenoid ρ(z) = c cosh(z/c) over z ∈ [−H, H]. exactModule = catenoidModule(c, H).
GeneratedSurface catenoidMesh(double c, double H, int nAround);

/// Unit disk minus circular holes (centres, radii), sampled: every boundary vertex lies on its circle (the
/// mesher's Steiner points on the polygons' chords are moved radially onto the arcs), boundary edges of about
/// maxEdge. A planar mesh whose boundary loops are cocircular is its own discrete circle domain, so its invariants
/// are the smooth domain's (docs/math.md, "Circle domains"). exactModule = 0.
GeneratedSurface circleDomainMesh(const std::vector<Eigen::Vector2d>& centers, const std::vector<double>& radii,
                                  double maxEdge);

/// The polygonal domain behind circleDomainMesh: unit disk minus holes, each circle an inscribed polygon with edges
/// of about maxEdge, meshed as a polygon (Steiner points on the chords). Not a sample of the circle domain.
GeneratedSurface circlePolygonDomainMesh(const std::vector<Eigen::Vector2d>& centers, const std::vector<double>& radii,
                                         double maxEdge);

/// Every boundary vertex of the planar mesh `s` moved radially onto the nearest of the circles (centres, radii; list
/// the unit circle too where it bounds). Throws NumericalError if a triangle loses its counter-clockwise orientation.
void moveBoundaryOntoCircles(GeneratedSurface& s, const std::vector<Eigen::Vector2d>& centers,
                             const std::vector<double>& radii);

}  // namespace conformod
