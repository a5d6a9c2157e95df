#pragma once
/// \file intrinsic_geometry.h
/// Intrinsic quantities of a triangle mesh computed from edge lengths only (geometry-central style), so the
/// same code serves embedded meshes and the metrics visited by a curvature flow.

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "conformod/mesh/surface_mesh.h"

namespace conformod {

/// #E edge lengths of an embedded mesh (V: #V by 3).
Eigen::VectorXd edgeLengths(const SurfaceMesh& mesh, const Eigen::MatrixX3d& V);

/// Area of a triangle with side lengths a, b, c (Kahan's stable Heron formula; 0 if the lengths
/// violate the triangle inequality).
double triangleArea(double a, double b, double c);

/// #F face areas from edge lengths.
Eigen::VectorXd faceAreas(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths);

/// Interior angle at the corner opposite halfedge h (i.e. at tip(next(h))), from edge lengths.
/// Indexed by interior halfedge: entry h is the angle opposite h in face(h). Size 3·#F.
Eigen::VectorXd cornerAnglesOpposite(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths);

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
