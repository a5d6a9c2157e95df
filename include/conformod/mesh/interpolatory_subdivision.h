#pragma once
/// \file interpolatory_subdivision.h
/// 1-to-4 subdivision that keeps the connectivity of midpoint subdivision (mesh/generators.h subdivideMidpoint: old
/// vertices keep their ids, one new vertex per edge appended, face f becomes faces 4f..4f+3) but places the new
/// vertices on the smooth surface the mesh samples instead of on the chords:
/// - a boundary edge (a, b) with loop neighbours a⁻², a⁻, b⁺, b⁺² gets a point exact on circles and O(h⁶) from a
///   smooth curve: the circle-preserving 4-point scheme's point m (the mean of the arc midpoints of the circles
///   through a⁻, a, b and a, b, b⁺, after Sabin and Dodgson 2005; O(h⁴)), corrected by the 6-point Lagrange
///   interpolant of the loop's offsets from the circle through a, m, b (radial and across its plane, as functions of
///   its angle: zero on a circle) at the angle halfway between a and b (4 points on loops of 5 or 6 vertices). The
///   correction is kept where it is under a fifth of m's sagitta: where it is larger the stencil does not resolve
///   the loop and m errs less. m alone where the points are not in angular order or the weights are large, and the
///   linear 4-point scheme (−1, 9, 9, −1)/16 where the loop is jagged; then moved along the surface normal onto the
///   surface fitted to the edge's one-sided patch (below), since the circles through three points of a loop on a
///   curved surface cut inside it (no move where the patch is on a sphere or plane through the loop's circle);
/// - an interior edge gets the midpoint moved along the edge normal onto a sphere-or-plane fitted to the vertices of
///   the faces around a, b and the two opposite vertices, corrected by a quadric height field fitted to the
///   residual: exactly on the sphere or plane when the patch is on one, O(h³) from any smooth surface, on any mesh
///   (irregular, next to the boundary, where the butterfly stencils lose their accuracy); the midpoint where a fit
///   is rank deficient.
/// Circles and spheres are what a Möbius map of space keeps, so a mesh whose circle-domain flow is exact (a planar
/// circle domain with its vertices on the circles, and its Möbius images, inversions and stereographic lifts: the
/// discrete flow is Möbius invariant) has a subdivision of the same kind.
/// Old vertices are kept (interpolatory), so a mesh of a smooth surface and its subdivision sample the same
/// surface, and the fine piecewise-linear surface is O(h³) from it at the new vertices instead of O(h²): the
/// error of a quantity from the piecewise-linear approximation shrinks with the mesh size as the discretisation
/// error does (the circle-domain error estimate, circle_domain_estimate.h, relies on it). A planar mesh stays
/// planar, with interior new vertices at the midpoints.

#include <Eigen/Core>
#include <vector>

#include "conformod/mesh/surface_mesh.h"

namespace conformod {

/// \param V #V by 3 positions, \param F #F by 3 faces of a manifold, consistently oriented mesh; replaced by the
/// #V + #E vertices and 4·#F faces of the subdivision (layout of subdivideMidpoint).
/// \throw InvalidInputError if F is not a manifold oriented mesh (SurfaceMesh).
void subdivideInterpolatory(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F);
/// The same where the boundary curves may have corners at the vertices `corners` (ids of V; e.g. a quadrilateral's
/// p1..p4, or kinks of a polygon): a boundary stencil does not reach past a corner (the 4-point scheme next to one,
/// the one-sided circle through three points on an edge that ends at one: the midpoint on a straight side), so a
/// polygon's sides stay straight and its corners sharp. Without corners this is subdivideInterpolatory(V, F).
void subdivideInterpolatory(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F, const std::vector<int>& corners);
/// Boundary vertices where the loop turns much more sharply than at its neighbours (turning angle above 0.35 rad and
/// above 3 times both neighbours'): the corners of a polygon, not the vertices of a sampled smooth curve, whose
/// turning angles vary slowly along the loop.
std::vector<int> boundaryKinks(const Eigen::MatrixX3d& V, const SurfaceMesh& conn);

}  // namespace conformod
