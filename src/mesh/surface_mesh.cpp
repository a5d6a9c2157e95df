#include "conformod/mesh/surface_mesh.h"

#include <numeric>
#include <string>
#include <algorithm>

#include "conformod/errors.h"
#include "halfedge_order.h"
#include "huge_pages.h"
#include "union_find.h"

namespace conformod {
SurfaceMesh::SurfaceMesh(const Eigen::MatrixX3i& F, int nVertices, const std::vector<int>* vertexNames)
    : SurfaceMesh(F, nVertices, vertexNames, {}) {}

SurfaceMesh::SurfaceMesh(const Eigen::MatrixX3i& F, int nVertices, const std::vector<int>* vertexNames,
                         std::vector<int> halfedgeOrder, std::vector<int> twins)
    : nVertices_(nVertices), nInterior_(3 * static_cast<int>(F.rows())) {
  auto name = [vertexNames](int v) { return std::to_string(vertexNames ? (*vertexNames)[v] : v); };
  const int nF = static_cast<int>(F.rows());
  const int nInterior = nInterior_;
  for (int f = 0; f < nF; ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      if (a < 0 || a >= nVertices) throw InvalidInputError("face " + std::to_string(f) + " has a vertex index out of range");
      if (a == b) throw InvalidInputError("face " + std::to_string(f) + " repeats vertex " + name(a));
    }

  // Halfedges sorted by undirected edge, so twins are neighbours in the list (sorted here unless given).
  if (halfedgeOrder.empty()) halfedgeOrder = detail::halfedgesByEdge(F, nVertices);
  const std::vector<int>& byEdge = halfedgeOrder;
  auto tail = [&](int h) { return F(h / 3, h % 3); };
  auto tip = [&](int h) { return F(h / 3, h % 3 == 2 ? 0 : h % 3 + 1); };
  const bool paired = !twins.empty();  // twins given: an edge is a halfedge and, if not -1, its twin (next in byEdge)
  if (paired) twin_ = std::move(twins);
  auto sameEdge = [&](int x, int y) {
    const int a = tail(x), b = tip(x), c = tail(y), d = tip(y);
    return (a == c && b == d) || (a == d && b == c);
  };
  auto edgeEnd = [&](std::size_t i) {  // one past the halfedges of byEdge[i]'s edge
    if (paired) return i + (twin_[byEdge[i]] >= 0 ? 2 : 1);  // byEdge[i] not reached yet: its twin as given
    std::size_t j = i + 1;
    while (j < byEdge.size() && sameEdge(byEdge[j], byEdge[i])) ++j;
    return j;
  };
  // Boundary halfedges are appended after the interior ones: count them to size every array once.
  std::size_t nBoundary = 0, nEdges = 0;
  for (std::size_t i = 0; i < byEdge.size(); ++nEdges) {
    const std::size_t j = edgeEnd(i);
    nBoundary += j - i == 1;
    i = j;
  }
  const std::size_t nAll = nInterior + nBoundary;
  if (paired) {
    twin_.reserve(nAll);
  } else {
    detail::reserveWithHugePages(twin_, nAll);
    twin_.assign(nInterior, -1);
  }
  detail::reserveWithHugePages(edge_, nAll);
  edge_.resize(nInterior);
  detail::reserveWithHugePages(edgeHalfedge_, nEdges);
  boundaryTip_.reserve(nBoundary);
  std::vector<int> boundaryFrom(nVertices, -1);  // boundary halfedge leaving each vertex

  // Twins and edges, numbered in the order of byEdge.
  for (std::size_t i = 0; i < byEdge.size();) {
    const std::size_t j = edgeEnd(i);
    const int h = byEdge[i];
    const int a = tail(h), b = tip(h);
    if (j - i > 2)
      throw InvalidInputError("non-manifold edge (" + name(a) + ", " + name(b) + ") is shared by " +
                              std::to_string(j - i) + " faces");
    const int e = nEdges_++;
    edgeHalfedge_.push_back(h);
    edge_[h] = e;
    if (j - i == 2) {
      const int t = byEdge[i + 1];
      if (tip(t) == b)
        throw InvalidInputError("edge (" + name(a) + ", " + name(b) +
                                ") is used twice in the same direction: inconsistent orientation");
      twin_[h] = t;
      twin_[t] = h;
      edge_[t] = e;
    } else {
      const int bh = static_cast<int>(twin_.size());
      twin_.push_back(h);
      boundaryTip_.push_back(a);
      edge_.push_back(e);
      twin_[h] = bh;
      if (boundaryFrom[b] >= 0)
        throw InvalidInputError("vertex " + name(b) + " is non-manifold (two boundary loops touch there)");
      boundaryFrom[b] = bh;
    }
    i = j;
  }
  detail::freeStorage(halfedgeOrder);  // freed before the arrays below are made
  boundaryNext_.resize(nBoundary);
  for (std::size_t b = 0; b < nBoundary; ++b) boundaryNext_[b] = boundaryFrom[boundaryTip_[b]];
  detail::freeStorage(boundaryFrom);
  faces_ = F;

  findVertexHalfedges(vertexNames);
  traceBoundaryLoops();
  numberComponents(F);
}

void SurfaceMesh::findVertexHalfedges(const std::vector<int>* vertexNames) {
  // For boundary vertices, the interior halfedge leaving v along the boundary.
  const int nVertices = nVertices_, nInterior = nInterior_;
  auto tail = [&](int h) { return faces_(h / 3, h % 3); };
  std::vector<int> faceCount(nVertices, 0);
  vertexHalfedge_.assign(nVertices, -1);
  for (int h = 0; h < nInterior; ++h) {
    const int v = tail(h);
    ++faceCount[v];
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
      throw InvalidInputError("vertex " + std::to_string(vertexNames ? (*vertexNames)[v] : v) +
                              " is non-manifold (its faces do not form one fan)");
  }
  detail::freeStorage(faceCount);
}

void SurfaceMesh::traceBoundaryLoops() {
  // Listed in the direction of the interior halfedges.
  const int nInterior = nInterior_;
  const std::size_t nBoundary = boundaryTip_.size();
  boundaryLoopOf_.assign(nVertices_, -1);
  std::vector<char> visited(nBoundary, 0);
  for (int bh = nInterior; bh < nHalfedges(); ++bh) {
    if (visited[bh - nInterior]) continue;
    std::vector<int> loop;
    const int loopId = static_cast<int>(boundaryLoops_.size());
    int h = bh;
    do {
      visited[h - nInterior] = 1;
      loop.push_back(tipVertex(h));
      boundaryLoopOf_[tipVertex(h)] = loopId;
      h = next(h);
    } while (h != bh);
    std::reverse(loop.begin(), loop.end());
    boundaryLoops_.push_back(std::move(loop));
  }
}

void SurfaceMesh::numberComponents(const Eigen::MatrixX3i& F) {
  // Union-find, then each root numbered in increasing vertex order.
  const int nF = static_cast<int>(F.rows()), nVertices = nVertices_;
  detail::UnionFind uf(nVertices);
  for (int f = 0; f < nF; ++f) {
    uf.unite(F(f, 0), F(f, 1));
    uf.unite(F(f, 1), F(f, 2));
  }
  component_.resize(nVertices);
  for (int v = 0; v < nVertices; ++v) {
    const int r = uf.find(v);  // r <= v: the smallest id is the root, so r's number is known already
    component_[v] = r == v ? nComponents_++ : component_[r];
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
