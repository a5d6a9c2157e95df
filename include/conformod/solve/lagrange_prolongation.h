#pragma once
/// \file lagrange_prolongation.h
/// A finite-element function carried over to a refinement of its mesh: every child face lies flat inside its parent
/// (refinement.h), so a P1 or P2 function of the parent mesh is a P1 or P2 function of the child mesh, and its node
/// values are the parent's polynomial evaluated at the child's nodes. Used as the starting point of the next
/// round's iterative solves (any start is admissible: only the solves' iteration counts depend on it).

#include <Eigen/Core>

#include "conformod/mesh/refinement.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {

/// #F by 3 (P1) or 6 (P2): the node values of each face in the face-local node order of lagrange_elements.h, so that
/// they stay usable once the mesh itself is refined.
Eigen::MatrixXd faceNodeValues(const SurfaceMesh& mesh, int order, const Eigen::VectorXd& u);

/// The function whose per-face node values on the parent mesh are `parentValues`, as #dofs of `child`, where
/// `step` says where each child face lies on the parent mesh (AdaptiveMesh::step()).
Eigen::VectorXd prolongToRefinement(const Eigen::MatrixXd& parentValues, int order, const SurfaceMesh& child,
                                    const FaceOrigin& step);

}  // namespace conformod
