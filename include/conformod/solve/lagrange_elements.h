#pragma once
/// \file lagrange_elements.h
/// Conforming Lagrange finite elements of order 1 (P1) or 2 (P2) on the piecewise-flat surface of a triangle
/// mesh. The surface is exactly the union of its flat triangles, so these elements are exact geometry, and the
/// energy of any function in the space with the right boundary values bounds the continuous minimum from above.
///
/// Degrees of freedom: vertex v → dof v; for P2 also edge e → dof #V + e (the value at the edge's midpoint).
/// Face-local node order: corners F(f,0), F(f,1), F(f,2), then the edge nodes of halfedges 3f, 3f+1, 3f+2.
///
/// Per face, with (a, b) the endpoints of halfedge k and c the opposite corner (angle θ_k), both orders use one
/// formula: ∫_T |∇u|² = Σ_k cot θ_k · q_k(u), where q_k = (u_a − u_b)²/2 for P1 and, for P2,
/// q_k = (δ_a² + δ_b² + δ_c² + (δ_a + δ_b + δ_c)²)/24 with δ the barycentric coefficients of ∂u/∂λ_a − ∂u/∂λ_b:
/// δ_a = 3u_a − 4u_ab + u_b, δ_b = 4u_ab − u_a − 3u_b, δ_c = 4u_ca − 4u_bc − u_a + u_b.
/// (Use ∇λ_a·∇λ_b·|T| = −cot θ_c/2, Σ_a ∇λ_a = 0 and ∫ λ_iλ_j = |T|(1 + δ_ij)/12.)

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <vector>

#include "conformod/invariants/planar_map.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {

/// #V for P1, #V + #E for P2. \throw InvalidRequestError for other orders.
int lagrangeDofCount(const SurfaceMesh& mesh, int order);

/// The 3 (P1) or 6 (P2) dofs of face f in the face-local node order.
void faceDofs(const SurfaceMesh& mesh, int order, int f, int* dofs);

/// Stiffness matrix K (#dofs by #dofs, symmetric positive semi-definite, K·1 = 0) from intrinsic edge lengths:
/// uᵀ K u = ∫ |∇u|² dA. For order 1 this is cotanLaplacian. Every dof pair of a face is stored (also zeros).
Eigen::SparseMatrix<double> lagrangeStiffness(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order);
/// lagrangeStiffness's nonzeros counted from the mesh alone (without assembling): the diagonal and every dof pair of
/// a face (P1: a pair per edge; P2: 15 a face, of which an interior edge's 3 are shared by its two faces).
double lagrangeStiffnessNonZeros(const SurfaceMesh& mesh, int order);
/// The entries of the lower triangle (diagonal included) of K's principal block on the dofs not flagged in isFixed
/// (#dofs flags; empty: all of K), counted from the mesh alone: each free dof and each pair of free dofs sharing a face.
double lagrangeLowerNonZeros(const SurfaceMesh& mesh, int order, const std::vector<char>& isFixed = {});
/// The principal block of K on the dofs d with blockOf[d] ≥ 0 (#dofs entries; blockOf[d] is d's row in the block,
/// 0..blockSize−1), assembled without the rest of K. With `lowerOnly`, its lower triangle (diagonal included) alone:
/// what a symmetric factorization reads, in about half the memory.
Eigen::SparseMatrix<double> lagrangeStiffnessBlock(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                                                   const std::vector<int>& blockOf, int blockSize,
                                                   bool lowerOnly = false);
/// P2: the edges (#E flags) whose bubble is coupled to another free edge's bubble with |k_ef| ≥ θ·√(k_ee·k_ff),
/// both free (isFixed: #dofs flags). Computed face by face: two edges share one face, so k_ef is that face's entry.
std::vector<char> strongEdgeBubbles(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths,
                                    const std::vector<char>& isFixed, double theta);

/// Face-local shifts of a function on the surface cut open along an edge path (the annulus' conjugate problem):
/// corner[h] is added at the corner tail(h) of face(h) (size 3·#F, values 0/1). For P2 the edge node of halfedge
/// h gets corner[h]·corner[next(h)] (both endpoints on the shifted side), which keeps the shifted function
/// continuous away from the cut and gives it the same jump along the cut edges.
struct CutShifts {
  std::vector<char> corner;
};

/// y = K x (#dofs each) without assembling K, face by face, each face's cotangents computed from the #E edge lengths
/// when it is applied (faceCotangents: the same values as cotanOpposite, so the same matrix as lagrangeStiffness),
/// in O(#dofs) memory and without the 3·#F cotangents stored (52 MB at a million vertices).
void applyLagrangeStiffness(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                            const Eigen::VectorXd& x, Eigen::VectorXd& y);
/// The diagonal of K (#dofs), the same way.
Eigen::VectorXd lagrangeStiffnessDiagonal(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order);

/// Load vector c = Σ_T K_T σ_T of the shifts σ, so that minimising (u+σ)ᵀK(u+σ) is uᵀKu + 2uᵀc + const.
Eigen::VectorXd cutShiftLoad(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order, const CutShifts& shifts);

/// The exact surface an enclosure refers to: the input mesh (#V0 by 3 positions, #F0 faces) and where each face of
/// the evaluated (refined) mesh lies on it. Refined vertices are rounded midpoints; their exact positions are the
/// barycentric combinations in `origin`.
struct ExactSurface {
  const Eigen::MatrixX3d* V = nullptr;
  const Eigen::MatrixX3i* F = nullptr;
  const FaceOrigin* origin = nullptr;  ///< empty: the identity (the evaluated mesh is the input mesh)
};

/// Rigorous enclosure of the exact Dirichlet energy ∫|∇u|² of the finite-element function u (#dofs; plus the
/// shifts, if given) on the exact piecewise-flat surface with vertices V (#V by 3). Every operation — edge
/// vectors, cotangents (p·q)/|p×q| from the coordinates, the per-face forms, the blocked sum — is done in
/// interval arithmetic rounded outward (outward_rounding.h), so [lo, hi] contains the real value.
/// With `exact`, each face's corners are Σ_j bary_j · (input corner j), also in interval arithmetic, so the
/// enclosure is of the energy on the input surface itself; its edge vectors are then Σ_{j=1,2} Δbary_j · (input edge
/// j) and its node values are taken relative to its first corner's, so that the enclosure's relative width stays
/// near the rounding unit however small the refined faces are (not ~ unit · coordinates / face size). Faces whose three vertices are exactly collinear
/// contribute 0 (no area); nearly collinear ones may make hi = inf.
Interval dirichletEnergyEnclosure(const SurfaceMesh& mesh, const Eigen::MatrixX3d& V, int order,
                                  const Eigen::VectorXd& u, const CutShifts* shifts = nullptr,
                                  const ExactSurface* exact = nullptr);

/// dirichletEnergyEnclosure of several functions on the same surface (the shifts, if given, apply to each), the
/// geometry enclosed once per face for all of them.
std::vector<Interval> dirichletEnergyEnclosures(const SurfaceMesh& mesh, const Eigen::MatrixX3d& V, int order,
                                                const std::vector<const Eigen::VectorXd*>& functions,
                                                const CutShifts* shifts = nullptr, const ExactSurface* exact = nullptr);

/// Extends Dirichlet data given on vertices (#V flags and values) to the P2 edge nodes: the node of a boundary edge
/// is fixed when both endpoints are fixed to the same value (the data is constant on boundary arcs). Returns #dofs
/// vectors; for order 1 the input unchanged.
void extendDirichletData(const SurfaceMesh& mesh, int order, std::vector<char>& isFixed, Eigen::VectorXd& values);

/// Per-face integrals of a pair of finite-element functions (for a-posteriori indicators): aa = ∫_T|∇a|²,
/// bb = ∫_T|∇b|², ab = ∫_T ∇a·J∇b with J the rotation by +90° in the face's orientation. Exact quadrature
/// (edge midpoints). #F each. Shifts apply to a.
struct FacePairIntegrals {
  Eigen::VectorXd aa, bb, ab;
  /// Per-face conformality defect ∫_T |∇a ± λ J∇b|², the sign that makes the total smallest: with a, b the
  /// two harmonic problems of a module and λ its estimate, the total is 2(E_a − λ|Σab|) ≈ the bracket gap.
  Eigen::VectorXd defect(double lambda) const {
    const double s = ab.sum() > 0 ? -1.0 : 1.0;
    return aa.array() + lambda * lambda * bb.array() + 2 * lambda * s * ab.array();
  }
};
FacePairIntegrals facePairIntegrals(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                                    const Eigen::VectorXd& a, const Eigen::VectorXd& b, const CutShifts* shiftsA = nullptr);

}  // namespace conformod
