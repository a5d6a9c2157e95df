#pragma once
/// \file homology_basis.h
/// Integer homology and cohomology of a closed oriented triangle mesh of genus g (docs/math.md "Period matrices").
///
/// Tree–cotree (Eppstein 2003): a shortest-path tree T of the vertices from vertex 0, a spanning tree of the faces
/// (depth first from face 0) across the edges not in T; the 2g edges left over are the generators. Generator k
/// closes the loop γ_k in T (trimmed at the lowest common ancestor, so it is simple) and defines the integer
/// cocycle w_k: 1 on the generator, 0 on T and on the other generators, and on the cotree edges the values that
/// make it closed around every face. Hence ∫_{γ_j} w_k = δ_jk: the γ are a Z-basis of H_1, the w the dual basis
/// of H^1.
///
/// The wedge pairing W_jk = ∫ w_j ∧ w_k = Σ_T ½(α01 β02 − α02 β01) (α = w_j, β = w_k on the positively oriented
/// triangle (v0, v1, v2)) is exact, integral and unimodular. symplecticChange finds an integer C with
/// Cᵀ W C = J = [[0, I], [−I, 0]]: the cocycles α_m = Σ_k C_km w_k have the periods e_m along a canonical basis
/// (a_1..a_g, b_1..b_g) of H_1 (a_i · b_j = δ_ij), whose cycles are the rows of C⁻¹ in the loops γ.

#include <Eigen/Core>
#include <vector>

#include "conformod/mesh/surface_mesh.h"

namespace conformod {

struct TreeCotreeBasis {
  std::vector<int> generators;          ///< the 2g generator edges, increasing
  std::vector<std::vector<int>> loops;  ///< γ_k as vertex cycles (first vertex not repeated), along edgeHalfedge
  Eigen::MatrixXd cocycles;             ///< #E by 2g integers: w_k on edge e, oriented as edgeHalfedge(e)
  Eigen::MatrixXi wedge;                ///< 2g by 2g: W_jk = ∫ w_j ∧ w_k
};

/// Tree–cotree basis of a closed connected surface; `lengths` (#E) weight the vertex tree.
/// \throw TopologyError if the surface has a boundary; NumericalError if the basis is inconsistent (a bug).
TreeCotreeBasis treeCotreeBasis(const SurfaceMesh& conn, const Eigen::VectorXd& lengths);

/// Integer C (2g by 2g, determinant 1) with Cᵀ W C = J for an antisymmetric unimodular integer W (symplectic
/// Gram–Schmidt with Euclid's algorithm). \throw NumericalError if W is not antisymmetric and unimodular, which
/// for a tree–cotree wedge matrix is a bug (exit 5), never a property of the input.
Eigen::MatrixXi symplecticChange(const Eigen::MatrixXi& wedge);

/// J = [[0, I], [−I, 0]] of size 2g.
Eigen::MatrixXi standardSymplectic(int genus);

}  // namespace conformod
