#pragma once
/// \file intrinsic_geometry.h
/// Intrinsic quantities of a triangle mesh computed from edge lengths only (geometry-central style), so the
/// same code serves embedded meshes and the metrics visited by a curvature flow. The per-triangle formulas
/// (area, corner angle, cotangent, layout, Delaunay test) are written here once, inline because the flows call them
/// in their innermost loops; the per-mesh functions below and every flow use them.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <utility>

#include "conformod/mesh/surface_mesh.h"

namespace conformod {

/// #E edge lengths of an embedded mesh (V: #V by 3).
Eigen::VectorXd edgeLengths(const SurfaceMesh& mesh, const Eigen::MatrixX3d& V);

/// Area of a triangle with side lengths a, b, c (Kahan's stable Heron formula; 0 if the lengths
/// violate the triangle inequality: the convex extension of Bobenko, Pinkall, Springborn 2015).
inline double triangleArea(double a, double b, double c) {
  // Kahan: sort a >= b >= c, then A = 1/4 sqrt((a+(b+c))(c-(a-b))(c+(a-b))(a+(b-c))).
  if (a < b) std::swap(a, b);
  if (a < c) std::swap(a, c);
  if (b < c) std::swap(b, c);
  const double p = (a + (b + c)) * (c - (a - b)) * (c + (a - b)) * (a + (b - c));
  return p > 0 ? 0.25 * std::sqrt(p) : 0.0;
}

/// Interior angle between the sides a and b of a triangle whose third side is `opposite` (law of cosines, clamped:
/// 0 or π when the triangle inequality fails, the convex extension).
inline double cornerAngle(double a, double b, double opposite) {
  return std::acos(std::clamp((a * a + b * b - opposite * opposite) / (2 * a * b), -1.0, 1.0));
}

/// Cotangent of the angle between sides a and b (third side `opposite`) of a triangle of the given area > 0:
/// (a² + b² − opposite²) / (4 area).
inline double cornerCotan(double a, double b, double opposite, double area) {
  return (a * a + b * b - opposite * opposite) / (4 * area);
}

/// Planar position of corner c of the triangle (a, b, c) laid out with a at the origin and b at (|ab|, 0), c on the
/// left (y >= 0; clamped to the line when the triangle inequality fails).
inline Eigen::Vector2d layoutThirdCorner(double lab, double lbc, double lca) {
  const double x = (lca * lca - lbc * lbc + lab * lab) / (2 * lab);
  return {x, std::sqrt(std::max(0.0, lca * lca - x * x))};
}

/// Intrinsic Delaunay test of an interior edge of length e whose two triangles have the other sides (a, b) and
/// (c, d): cos α + cos β (times 2), (a²+b²−e²)/(ab) + (c²+d²−e²)/(cd), >= 0 iff the edge is Delaunay. Defined for any
/// positive lengths, even when a triangle violates the triangle inequality (Gillespie, Springborn, Crane 2021).
inline double delaunayCosineSum(double e, double a, double b, double c, double d) {
  return (a * a + b * b - e * e) / (a * b) + (c * c + d * d - e * e) / (c * d);
}

/// #F face areas from edge lengths.
Eigen::VectorXd faceAreas(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths);

/// Interior angle at the corner opposite halfedge h (i.e. at tip(next(h))), from edge lengths.
/// Indexed by interior halfedge: entry h is the angle opposite h in face(h). Size 3·#F.
Eigen::VectorXd cornerAnglesOpposite(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths);

/// The cotangents opposite the halfedges 3f, 3f+1, 3f+2 of face f (as cotanOpposite; zeros if the area is 0).
/// Inline: the P2 operator of the iterative solver recomputes them at every application instead of storing them.
inline void faceCotangents(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int f, double cot[3]) {
  const double side[3] = {lengths[mesh.edge(3 * f)], lengths[mesh.edge(3 * f + 1)], lengths[mesh.edge(3 * f + 2)]};
  const double area = triangleArea(side[0], side[1], side[2]);
  for (int k = 0; k < 3; ++k)  // halfedge 3f+k: next 3f+(k+1)%3, prev 3f+(k+2)%3 (SurfaceMesh's face layout)
    cot[k] = area > 0 ? cornerCotan(side[(k + 1) % 3], side[(k + 2) % 3], side[k], area) : 0.0;
}

/// Cotangent of the angle opposite each interior halfedge h in face(h): (b² + c² − a²) / (4 A), with a the
/// length of h. Size 3·#F; 0 on faces of zero area (they carry no energy).
Eigen::VectorXd cotanOpposite(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths);

/// Cotan weights per edge, w_e = (cot α + cot β)/2 with α, β the angles opposite e (one term for
/// boundary edges). Size #E. Negative for non-Delaunay edges; this is still the exact P1 stiffness.
Eigen::VectorXd cotanWeights(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths);

/// The cotan Laplacian L (#V by #V, symmetric positive semi-definite, L·1 = 0):
/// L_ij = -w_ij, L_ii = Σ_j w_ij, so that the Dirichlet energy of a P1 function u is uᵀ L u = ∫|∇u|².
/// Every edge's two entries are stored even when w_ij = 0, so matrices of one mesh share a pattern.
Eigen::SparseMatrix<double> cotanLaplacian(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths);

}  // namespace conformod
