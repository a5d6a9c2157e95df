#pragma once
/// \file intrinsic_triangulation.h
/// A flip-capable intrinsic triangulation: connectivity over a fixed vertex set plus one length per edge.
/// Used by the discrete curvature flow (yamabe_flow.h), where a metric is a vector of per-vertex scale
/// factors u applied to reference lengths λ:  l_ij = exp((u_i + u_j)/2) · λ_ij.
///
/// Connectivity follows SurfaceMesh's interior-halfedge layout (halfedge 3f+k runs from corner k of face f
/// to corner (k+1)%3), but twins of boundary halfedges are -1 and faces may be rewired by edge flips, so the
/// triangulation may contain self-edges and multi-edges (as in Gillespie, Springborn, Crane 2021).
///
/// Flips are *Ptolemy* flips of the reference lengths, λ_cd = (λ_ca λ_db + λ_bc λ_ad) / λ_ab. Ptolemy's relation
/// is homogeneous under vertex scaling, so flipping λ and then scaling equals scaling and then flipping: the
/// reference lengths plus u always describe the current discrete conformal class (GSC 2021, §3).

#include <Eigen/Core>
#include <vector>

#include "conformod/mesh/surface_mesh.h"

namespace conformod {

class IntrinsicTriangulation {
 public:
  /// \param mesh connectivity to copy (faces and edges keep their indices until flipped).
  /// \param lengths #E reference lengths λ, indexed by SurfaceMesh edge.
  IntrinsicTriangulation(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths);

  int nVertices() const { return nVertices_; }
  int nFaces() const { return static_cast<int>(tail_.size() / 3); }
  int nEdges() const { return static_cast<int>(lambda_.size()); }
  int nHalfedges() const { return static_cast<int>(tail_.size()); }

  static int next(int h) { return 3 * (h / 3) + (h % 3 + 1) % 3; }
  static int prev(int h) { return 3 * (h / 3) + (h % 3 + 2) % 3; }
  int tailVertex(int h) const { return tail_[h]; }
  int tipVertex(int h) const { return tail_[next(h)]; }
  /// Opposite halfedge, or -1 for a halfedge on the boundary.
  int twin(int h) const { return twin_[h]; }
  int edge(int h) const { return edge_[h]; }
  int edgeHalfedge(int e) const { return edgeHalfedge_[e]; }
  bool isBoundaryEdge(int e) const { return twin_[edgeHalfedge_[e]] < 0; }

  /// Reference length λ_e (the metric at u = 0).
  double referenceLength(int e) const { return lambda_[e]; }
  const Eigen::VectorXd& referenceLengths() const { return lambda_; }
  /// Length of edge e in the metric scaled by u (#V): exp((u_i + u_j)/2) λ_e.
  double length(int e, const Eigen::VectorXd& u) const;
  /// All #E lengths in the metric scaled by u, with one exp per vertex instead of one per edge.
  Eigen::VectorXd lengths(const Eigen::VectorXd& u) const;

  /// Ptolemy flip of interior edge e (no check of the Delaunay condition). Returns false (and does
  /// nothing) for boundary edges.
  bool flip(int e);

  /// Ptolemy-flips edges of the metric λ·exp(u) until every interior edge is Delaunay, using the criterion
  /// cos α + cos β ≥ 0 written in lengths, (a²+b²−e²)/(ab) + (c²+d²−e²)/(cd) ≥ 0, which is defined even when a
  /// triangle violates the triangle inequality. GSC 2021 show that the result then satisfies it on closed
  /// surfaces; here boundary edges never flip, so a triangle on the boundary can still degenerate (the flow
  /// then uses the convex extension for it: angles 0, 0, π and zero cotan weights).
  /// Returns the number of flips; `maxFlips` bounds the work (NumericalError when exceeded).
  int makeDelaunay(const Eigen::VectorXd& u, long long maxFlips = -1);

  /// Makes the reference metric λ intrinsic Delaunay with *isometric* flips (the new diagonal is measured
  /// in the unfolded quad), so the piecewise-flat surface is unchanged; a flow starts from this triangulation
  /// (Sharp, Soliman, Crane 2019; GSC 2021 §5). Returns the number of flips.
  int makeDelaunayIsometric(long long maxFlips = -1);

  /// Incremented on every flip: a changed value means a changed sparsity pattern.
  long long connectivityVersion() const { return version_; }

  /// #F by 3 vertex ids of the current intrinsic faces (counter-clockwise, like the input).
  Eigen::MatrixX3i faces() const;

 private:
  bool flipImpl(int e, bool euclidean);
  int makeDelaunayImpl(const Eigen::VectorXd& u, long long maxFlips, bool euclidean);

  int nVertices_;
  std::vector<int> tail_, twin_, edge_, edgeHalfedge_;
  Eigen::VectorXd lambda_;
  long long version_ = 0;
};

}  // namespace conformod
