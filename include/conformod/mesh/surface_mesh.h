#pragma once
/// \file surface_mesh.h
/// Compact array-based halfedge connectivity of a manifold, consistently oriented triangle mesh
/// with boundary. Geometry lives elsewhere (geometry/intrinsic_geometry.h): this is connectivity only.
///
/// Halfedges 3f, 3f+1, 3f+2 belong to face f, and halfedge 3f+k runs from F(f,k) to F(f,(k+1)%3).
/// Boundary halfedges (face -1) are numbered from 3·#F on; each one is the twin of an interior halfedge
/// on the boundary and runs along its loop with the surface on its right.

#include <Eigen/Core>
#include <vector>

namespace conformod {

class SurfaceMesh {
 public:
  /// \param F #F by 3 vertex indices in [0, nVertices).
  /// \param vertexNames optional #V ids used for vertices in error messages (e.g. input file ids).
  /// \throw InvalidInputError on non-manifold edges/vertices, inconsistent orientation or degenerate index triples.
  SurfaceMesh(const Eigen::MatrixX3i& F, int nVertices, const std::vector<int>* vertexNames = nullptr);
  /// The same, given `halfedgeOrder`: the halfedges 3f+k of F sorted by (smaller endpoint, larger endpoint,
  /// halfedge id), for a caller that has sorted them already (loading a file does, to orient the faces), and
  /// optionally `twins`: each halfedge's twin (-1 on the boundary), for F that the caller has checked to be
  /// consistently oriented with no edge in more than two faces (then no edge is compared again, and the vector
  /// becomes the twin array: room reserved for the boundary halfedges saves a copy).
  SurfaceMesh(const Eigen::MatrixX3i& F, int nVertices, const std::vector<int>* vertexNames,
              std::vector<int> halfedgeOrder, std::vector<int> twins = {});

  int nVertices() const { return nVertices_; }
  int nFaces() const { return static_cast<int>(faces_.rows()); }
  int nEdges() const { return nEdges_; }
  int nInteriorHalfedges() const { return 3 * nFaces(); }
  int nHalfedges() const { return static_cast<int>(twin_.size()); }
  const Eigen::MatrixX3i& faces() const { return faces_; }

  int next(int h) const { return h < nInterior_ ? (h % 3 == 2 ? h - 2 : h + 1) : boundaryNext_[h - nInterior_]; }
  int twin(int h) const { return twin_[h]; }
  int tipVertex(int h) const {
    return h < nInterior_ ? faces_(h / 3, h % 3 == 2 ? 0 : h % 3 + 1) : boundaryTip_[h - nInterior_];
  }
  int tailVertex(int h) const { return tipVertex(twin_[h]); }
  int face(int h) const { return h < 3 * nFaces() ? h / 3 : -1; }
  int edge(int h) const { return edge_[h]; }
  bool isBoundaryHalfedge(int h) const { return h >= 3 * nFaces(); }
  /// An interior halfedge of edge e (for a boundary edge: the one inside the surface).
  int edgeHalfedge(int e) const { return edgeHalfedge_[e]; }
  bool isBoundaryEdge(int e) const { return isBoundaryHalfedge(twin_[edgeHalfedge_[e]]); }

  /// An outgoing halfedge of v; for a boundary vertex, the outgoing interior halfedge whose twin is a
  /// boundary halfedge, so that rotating with twin(prev) ... sweeps the whole fan. -1 for isolated vertices.
  int vertexHalfedge(int v) const { return vertexHalfedge_[v]; }
  bool isBoundaryVertex(int v) const { return boundaryLoopOf_[v] >= 0; }
  /// Index of the boundary loop containing v, or -1.
  int boundaryLoopOf(int v) const { return boundaryLoopOf_[v]; }

  /// Boundary loops as vertex cycles, in the direction of the interior halfedges (surface on the left).
  const std::vector<std::vector<int>>& boundaryLoops() const { return boundaryLoops_; }

  /// Connected component id of each vertex (isolated vertices get their own component).
  const std::vector<int>& componentOfVertex() const { return component_; }
  int nComponents() const { return nComponents_; }
  /// V - E + F over the referenced vertices.
  int eulerCharacteristic() const;

  /// Previous halfedge within a face (interior halfedges only).
  int prev(int h) const { return h % 3 == 0 ? h + 2 : h - 1; }
  /// Outgoing halfedges of v in counter-clockwise order, starting from vertexHalfedge(v).
  std::vector<int> outgoingHalfedges(int v) const;

 private:
  // The constructor's phases after twins and edges: each vertex's halfedge (and the check that its faces form one
  // fan), the boundary loops, the components.
  void findVertexHalfedges(const std::vector<int>* vertexNames);
  void traceBoundaryLoops();
  void numberComponents(const Eigen::MatrixX3i& F);
  int nVertices_;
  int nEdges_ = 0;
  int nComponents_ = 0;
  int nInterior_ = 0;  ///< 3 #F: an interior halfedge's tip and next follow from faces_, only the boundary's are stored
  Eigen::MatrixX3i faces_;
  std::vector<int> twin_, edge_, boundaryTip_, boundaryNext_, edgeHalfedge_, vertexHalfedge_, boundaryLoopOf_,
      component_;
  std::vector<std::vector<int>> boundaryLoops_;
};

}  // namespace conformod
