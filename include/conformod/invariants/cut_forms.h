#pragma once
/// \file cut_forms.h
/// Closed 1-forms as P1 functions on a surface cut open along edge paths, with constant jumps across the cuts
/// (the annulus's conjugate problem, the torus's harmonic 1-forms). A form lives on interior halfedges:
/// ω(h) is its integral along h, with ω(twin h) = −ω(h) for a consistent form.
///
/// A cut along an edge path is described by corner shifts s(h) ∈ {0, 1} per interior halfedge h (the corner at
/// tail(h) inside face(h)): 1 on the faces to the left of the path at its vertices, 0 elsewhere. The jump form
/// η(h) = s(next h) − s(h) is closed; a P1 function g plus the shifts is continuous on the cut-open surface, and
/// ω = dg + c·η is a closed form whose period across the cut is c. Crossing the path from its right to its left
/// side adds −1 to the integral of η.

#include <Eigen/Core>
#include <vector>

#include "conformod/mesh/surface_mesh.h"

namespace conformod {

/// Relative widening of P1 energies covering the floating-point rounding of their sums (of |w_e| ω_e²), so that
/// an energy used as an upper bound stays one.
constexpr double kEnergyRoundingMargin = 1e-11;

/// Corner shifts of a cut along the vertex path `path` (internal ids, consecutive vertices joined by edges).
/// closed = false: an open path whose two ends lie on boundary loops (its inner vertices interior);
/// closed = true: a simple cycle (first vertex not repeated at the end), e.g. a homology generator.
/// \return #interior halfedges shifts. \throw NumericalError if consecutive path vertices share no edge.
std::vector<char> cutShifts(const SurfaceMesh& conn, const std::vector<int>& path, bool closed);

/// The jump form η(h) = s(next h) − s(h) of a cut, per interior halfedge.
Eigen::VectorXd jumpForm(const SurfaceMesh& conn, const std::vector<char>& shift);

/// Half cotan weights per interior halfedge, w_h = cot(angle opposite h in face(h)) / 2 (0 in degenerate
/// faces), so that Σ_h w_h ω(h)² over interior halfedges is the Dirichlet energy of a consistent form.
Eigen::VectorXd halfedgeCotanWeights(const SurfaceMesh& conn, const Eigen::VectorXd& lengths);

/// Linear term c = Σ_h w_h ω(h) (e_tip(h) − e_tail(h)) of the energy Σ_h w_h (g_tip − g_tail + ω(h))²
/// = gᵀ L g + 2 gᵀ c + const, in HarmonicSolver's convention (its minimiser solves L g = −c).
Eigen::VectorXd closedFormRhs(const SurfaceMesh& conn, const Eigen::VectorXd& halfedgeWeights,
                              const Eigen::VectorXd& omega);

/// Halfedge from v to w. \throw NumericalError if there is none.
int halfedgeBetween(const SurfaceMesh& conn, int v, int w);

}  // namespace conformod
