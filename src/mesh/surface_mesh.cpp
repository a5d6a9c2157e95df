#include "conformod/mesh/surface_mesh.h"

#include <numeric>
#include <string>
#include <algorithm>

#include "conformod/errors.h"
#include "halfedge_order.h"
#include "union_find.h"

namespace conformod {
SurfaceMesh::SurfaceMesh(const Eigen::MatrixX3i& F, int nVertices, const std::vector<int>* vertexNames)
    : SurfaceMesh(F, nVertices, vertexNames, {}) {}

SurfaceMesh::SurfaceMesh(const Eigen::MatrixX3i& F, int nVertices, const std::vector<int>* vertexNames,
                         std::vector<int> halfedgeOrder)
    : nVertices_(nVertices), faces_(F) {
  auto name = [vertexNames](int v) { return std::to_string(vertexNames ? (*vertexNames)[v] : v); };
  const int nF = static_cast<int>(F.rows());
  const int nInterior = 3 * nF;
  for (int f = 0; f < nF; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a < 0 || a >= nVertices) throw InvalidInputError("face " + std::to_string(f) + " has a vertex index out of range");
      if (a == b) throw InvalidInputError("face " + std::to_string(f) + " repeats vertex " + name(a));
    }

  // Halfedges sorted by undirected edge, so twins are neighbours in the list (sorted here unless given).
  if (halfedgeOrder.empty()) halfedgeOrder = detail::halfedgesByEdge(F, nVertices);
  const std::vector<int>& byEdge = halfedgeOrder;
  auto sameEdge = [&](int x, int y) {
    const int a = F(x / 3, x % 3), b = F(x / 3, (x % 3 + 1) % 3);
    const int c = F(y / 3, y % 3), d = F(y / 3, (y % 3 + 1) % 3);
    return (a == c && b == d) || (a == d && b == c);
  };
  // Boundary halfedges are appended after the interior ones: count them to size every array once.
  std::size_t nBoundary = 0, nEdges = 0;
  for (std::size_t i = 0; i < byEdge.size(); ++nEdges) {
    const std::size_t first = i++;
    if (i < byEdge.size() && sameEdge(byEdge[i], byEdge[first])) ++i;
    else ++nBoundary;
    while (i < byEdge.size() && sameEdge(byEdge[i], byEdge[first])) ++i;  // non-manifold: reported below
  }
  for (auto* array : {&twin_, &tip_, &next_, &edge_}) array->reserve(nInterior + nBoundary);
  edgeHalfedge_.reserve(nEdges);
  next_.resize(nInterior);
  tip_.resize(nInterior);
  twin_.assign(nInterior, -1);
  edge_.assign(nInterior, -1);
  std::vector<int> faceCount(nVertices, 0);
  for (int f = 0; f < nF; ++f)
    for (int k = 0; k < 3; ++k) {
      tip_[3 * f + k] = F(f, (k + 1) % 3);
      next_[3 * f + k] = 3 * f + (k + 1) % 3;
      ++faceCount[F(f, k)];
    }

  // Twins and edges.
  std::vector<int> boundaryFrom(nVertices, -1);  // boundary halfedge leaving each vertex
  for (std::size_t i = 0; i < byEdge.size();) {
    std::size_t j = i;
    while (j < byEdge.size() && sameEdge(byEdge[j], byEdge[i])) ++j;
    const int h = byEdge[i];
    const int a = tip_[next_[next_[h]]], b = tip_[h];
    if (j - i > 2)
      throw InvalidInputError("non-manifold edge (" + name(a) + ", " + name(b) + ") is shared by " +
                              std::to_string(j - i) + " faces");
    const int e = nEdges_++;
    edgeHalfedge_.push_back(h);
    edge_[h] = e;
    if (j - i == 2) {
      const int t = byEdge[i + 1];
      if (tip_[t] == b)
        throw InvalidInputError("edge (" + name(a) + ", " + name(b) +
                                ") is used twice in the same direction: inconsistent orientation");
      twin_[h] = t;
      twin_[t] = h;
      edge_[t] = e;
    } else {
      const int bh = static_cast<int>(twin_.size());
      twin_.push_back(h);
      tip_.push_back(a);
      next_.push_back(-1);
      edge_.push_back(e);
      twin_[h] = bh;
      if (boundaryFrom[b] >= 0)
        throw InvalidInputError("vertex " + name(b) + " is non-manifold (two boundary loops touch there)");
      boundaryFrom[b] = bh;
    }
    i = j;
  }
  for (int bh = nInterior; bh < nHalfedges(); ++bh) next_[bh] = boundaryFrom[tip_[bh]];

  // Vertex halfedges: for boundary vertices, the interior halfedge leaving v along the boundary.
  vertexHalfedge_.assign(nVertices, -1);
  for (int h = 0; h < nInterior; ++h) {
    const int v = tip_[next_[next_[h]]];
    if (vertexHalfedge_[v] < 0 || isBoundaryHalfedge(twin_[h])) vertexHalfedge_[v] = h;
  }
  for (int v = 0; v < nVertices; ++v) {
    if (vertexHalfedge_[v] < 0) continue;
    int seen = 0;
    const int start = vertexHalfedge_[v];
    int h = start;
    do {
      ++seen;
      h = twin_[prev(h)];
      if (seen > faceCount[v]) break;
    } while (h != start && !isBoundaryHalfedge(h));
    if (seen != faceCount[v])
      throw InvalidInputError("vertex " + name(v) + " is non-manifold (its faces do not form one fan)");
  }

  // Boundary loops, listed in the direction of the interior halfedges.
  boundaryLoopOf_.assign(nVertices, -1);
  std::vector<char> visited(nHalfedges() - nInterior, 0);
  for (int bh = nInterior; bh < nHalfedges(); ++bh) {
    if (visited[bh - nInterior]) continue;
    std::vector<int> loop;
    const int loopId = static_cast<int>(boundaryLoops_.size());
    int h = bh;
    do {
      visited[h - nInterior] = 1;
      loop.push_back(tip_[h]);
      boundaryLoopOf_[tip_[h]] = loopId;
      h = next_[h];
    } while (h != bh);
    std::reverse(loop.begin(), loop.end());
    boundaryLoops_.push_back(std::move(loop));
  }

  detail::UnionFind uf(nVertices);
  for (int f = 0; f < nF; ++f) {
    uf.unite(F(f, 0), F(f, 1));
    uf.unite(F(f, 1), F(f, 2));
  }
  component_.assign(nVertices, -1);
  std::vector<int> rootId(nVertices, -1);
  for (int v = 0; v < nVertices; ++v) {
    const int r = uf.find(v);
    if (rootId[r] < 0) rootId[r] = nComponents_++;
    component_[v] = rootId[r];
  }
}

int SurfaceMesh::eulerCharacteristic() const {
  int referenced = 0;
  for (int v = 0; v < nVertices_; ++v) referenced += vertexHalfedge_[v] >= 0;
  return referenced - nEdges_ + nFaces();
}

std::vector<int> SurfaceMesh::outgoingHalfedges(int v) const {
  std::vector<int> out;
  const int start = vertexHalfedge_[v];
  if (start < 0) return out;
  int h = start;
  do {
    out.push_back(h);
    if (isBoundaryHalfedge(h)) break;
    h = twin_[prev(h)];
  } while (h != start);
  return out;
}

}  // namespace conformod
