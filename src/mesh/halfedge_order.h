#pragma once
// Internal: the ordering of face halfedges by undirected edge that connectivity building starts from.

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "huge_pages.h"

namespace conformod::detail {

/// Halfedges 3f+k (from F(f,k) to F(f,(k+1)%3)) sorted by (smaller endpoint, larger endpoint, halfedge id),
/// so the halfedges of one undirected edge are adjacent. Two stable counting sorts (by the larger endpoint, then by
/// the smaller): linear in the halfedges and vertices whatever the degrees (a hub vertex's bucket is as cheap as
/// any). Indices must lie in [0, nVertices).
inline std::vector<int> halfedgesByEdge(const Eigen::MatrixX3i& F, int nVertices) {
  const int nF = static_cast<int>(F.rows());
  auto lo = [&](int h) { return std::min(F(h / 3, h % 3), F(h / 3, (h % 3 + 1) % 3)); };
  auto hi = [&](int h) { return std::max(F(h / 3, h % 3), F(h / 3, (h % 3 + 1) % 3)); };
  std::vector<int> fill(static_cast<std::size_t>(nVertices) + 1);
  auto countingSort = [&](const auto& key, auto&& forEach, std::vector<int>& out) {  // stable in forEach's order
    std::fill(fill.begin(), fill.end(), 0);
    for (int h = 0; h < 3 * nF; ++h) ++fill[key(h) + 1];
    for (int v = 0; v < nVertices; ++v) fill[v + 1] += fill[v];
    forEach([&](int h) { out[fill[key(h)]++] = h; });
  };
  std::vector<int> byHi, order;
  resizeWithHugePages(byHi, 3 * static_cast<std::size_t>(nF));
  countingSort(hi, [&](const auto& put) { for (int h = 0; h < 3 * nF; ++h) put(h); }, byHi);
  resizeWithHugePages(order, 3 * static_cast<std::size_t>(nF));
  countingSort(lo, [&](const auto& put) { for (int h : byHi) put(h); }, order);
  return order;
}

}  // namespace conformod::detail
