#pragma once
/// \file reflection_basis.h
/// A canonical homology basis of a Schottky double adapted to its reflection (docs/math.md "Period matrices";
/// docs/period-matrices.md "Reflection-adapted basis").
///
/// The reflection σ (anti-conformal, fixing the boundary loops of the bordered surface S) acts on H_1 of the double
/// by an integer R with R² = I and σx · σy = −x · y. In a canonical basis where σ(c_m) = Σ_l R_ml c_l, the
/// normalised differentials satisfy conj(Ω) = (R_ba + R_bb Ω)(R_aa + R_ab Ω)⁻¹. The adapted basis has every a-cycle
/// fixed (a Z-basis of the invariant lattice L₊ = ker(R − I), which is Lagrangian), a_1..a_{n−1} the boundary loops
/// 1..n−1 of S, and σ(b_i) = −b_i + Σ_j H_ij a_j with H symmetric, entries 0/1; then R = [[I, 0], [H, −I]] and
/// conj(Ω) = H − Ω, i.e. **Re Ω = H/2 exactly and Ω = H/2 + iT**. H mod 2 has rank 2g (g the genus of S): a planar
/// domain's double has Ω purely imaginary in this basis. T is determined by the a-basis (the dual b-basis is unique).

#include <Eigen/Core>
#include <vector>

#include "conformod/mesh/homology_basis.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {

/// The reflection of a double, on its vertices, with the loops it fixes pointwise.
struct MeshReflection {
  std::vector<int> vertexImage;              ///< σ(v) for every vertex of the double
  std::vector<std::vector<int>> fixedLoops;  ///< the n boundary loops of S as vertex cycles of the double
};

struct ReflectionAdaptedBasis {
  Eigen::MatrixXi change;      ///< P, symplectic: adapted cycle m = Σ_l P_ml (canonical cycle l)
  Eigen::MatrixXi reflection;  ///< σ on the adapted cycles: [[I, 0], [H, −I]]
  Eigen::MatrixXi realPart2;   ///< H = 2 Re Ω (symmetric, entries 0 or 1)
  int boundaryCycles = 0;      ///< a_1..a_k are the fixed loops 1..k (k = n − 1)
};

/// The canonical form of the adapted data (T, H) (docs/period-matrices.md "Canonical form"). The changes of basis
/// that keep a basis adapted are a' = U a, b' = V b + S U a with V = U⁻ᵀ ∈ GL(ĝ, Z) and S integer symmetric; they
/// act by T ↦ V T Vᵀ, H ↦ V H Vᵀ + 2S. So (T, H mod 2) up to GL(ĝ, Z) acting on both is the invariant, and its
/// canonical form is T' = V T Vᵀ Minkowski-reduced (as reduceSiegel reduces Im Ω: Minkowski for ĝ ≤ 3, LLL beyond),
/// with the signs making T'_{i,i+1} ≥ 0, and H' = V H Vᵀ reduced to entries 0/1 (sign changes leave it alone).
struct CanonicalReflectionForm {
  Eigen::MatrixXi change;     ///< V: T' = V T Vᵀ
  Eigen::MatrixXi realPart2;  ///< H' = V H Vᵀ + 2S, entries 0 or 1
  Eigen::MatrixXi transform;  ///< M = [[V, S V⁻ᵀ], [0, V⁻ᵀ]] ∈ Sp(2ĝ, Z): M·(H/2 + iT) = H'/2 + iT'
};

/// The canonical form of T (symmetric positive definite) with H = 2 Re Ω of an adapted basis.
/// \throw NumericalError if T is not positive definite or the reduction leaves the adapted form (a bug).
CanonicalReflectionForm canonicalReflectionForm(const Eigen::MatrixXd& T, const Eigen::MatrixXi& H);

/// R for the canonical basis of (basis, C) (homology_basis.h): row m holds the canonical coordinates of σ(c_m).
/// Also the coordinates of the fixed loops 1..n−1 (rows of `fixedCoordinates`).
/// \throw NumericalError if σ does not map edges to edges or R is not an orientation-reversing involution (a bug).
Eigen::MatrixXi reflectionOnCanonicalBasis(const SurfaceMesh& conn, const TreeCotreeBasis& basis,
                                           const Eigen::MatrixXi& C, const MeshReflection& reflection,
                                           Eigen::MatrixXi& fixedCoordinates);

/// The adapted basis from R and the canonical coordinates of the fixed loops to put first (integer lattice
/// algebra: kernel of R − I, extension of the fixed loops to a basis of it, the dual b-basis, H reduced mod 2).
/// \throw NumericalError if R is not an orientation-reversing involution or the fixed loops are not part of a
/// basis of the invariant lattice (a bug, never a property of the input).
ReflectionAdaptedBasis reflectionAdaptedBasis(const Eigen::MatrixXi& R, const Eigen::MatrixXi& fixedCoordinates);

}  // namespace conformod
