#pragma once
// Internal: the ordering of face halfedges by undirected edge that connectivity building starts from.

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "huge_pages.h"

namespace conformod::detail {

/// Halfedges 3f+k (from F(f,k) to F(f,(k+1)%3)) sorted by (smaller endpoint, larger endpoint, halfedge id),
/// so the halfedges of one undirected edge are adjacent. A counting sort by the smaller
/// endpoint, then a sort of each vertex's few halfedges by (larger endpoint, id). Indices must lie in [0, nVertices).
inline std::vector<int> halfedgesByEdge(const Eigen::MatrixX3i& F, int nVertices) {
  const int nF = static_cast<int>(F.rows());
  auto lo = [&](int h) { return std::min(F(h / 3, h % 3), F(h / 3, (h % 3 + 1) % 3)); };
  auto hi = [&](int h) { return std::max(F(h / 3, h % 3), F(h / 3, (h % 3 + 1) % 3)); };
  std::vector<int> start(static_cast<std::size_t>(nVertices) + 1, 0);
  for (int h = 0; h < 3 * nF; ++h) ++start[lo(h) + 1];
  for (int v = 0; v < nVertices; ++v) start[v + 1] += start[v];
  std::vector<int> order;
  resizeWithHugePages(order, 3 * static_cast<std::size_t>(nF));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (int h = 0; h < 3 * nF; ++h) order[fill[lo(h)]++] = h;  // ascending h within each bucket
  for (int v = 0; v < nVertices; ++v)
    std::sort(order.begin() + start[v], order.begin() + start[v + 1],
              [&](int x, int y) { return hi(x) != hi(y) ? hi(x) < hi(y) : x < y; });
  return order;
}

}  // namespace conformod::detail
