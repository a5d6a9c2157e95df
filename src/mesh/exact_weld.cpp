#include "exact_weld.h"

#include <Eigen/Core>
#include <algorithm>
#include <numeric>

#include "halfedge_order.h"
#include "id_list.h"
#include "union_find.h"

namespace conformod::detail {
namespace {

Eigen::MatrixX3i facesOf(const std::vector<std::array<int, 3>>& triangles, const std::vector<int>* map) {
  Eigen::MatrixX3i F(static_cast<Eigen::Index>(triangles.size()), 3);
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) F(static_cast<Eigen::Index>(t), k) = map ? (*map)[triangles[t][k]] : triangles[t][k];
  return F;
}

/// Calls f(first, last) for each run of halfedges in `order` with the same undirected edge of F.
template <typename F>
void forEachEdge(const Eigen::MatrixX3i& faces, const std::vector<int>& order, F&& f) {
  auto ends = [&](int h) {
    const int a = faces(h / 3, h % 3), b = faces(h / 3, (h % 3 + 1) % 3);
    return std::pair(std::min(a, b), std::max(a, b));
  };
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i + 1;
    while (j < order.size() && ends(order[j]) == ends(order[i])) ++j;
    f(i, j);
    i = j;
  }
}

/// Whether the edges `link` (pairs of vertex classes) form one path or one cycle: no edge twice, degrees <= 2,
/// connected. `linkVertices` is scratch.
bool isOnePathOrCycle(std::vector<std::pair<int, int>>& link, std::vector<int>& linkVertices) {
  std::sort(link.begin(), link.end());
  if (std::adjacent_find(link.begin(), link.end()) != link.end()) return false;
  linkVertices.clear();
  for (const auto& [x, y] : link) linkVertices.push_back(x), linkVertices.push_back(y);
  std::sort(linkVertices.begin(), linkVertices.end());
  for (std::size_t i = 0; i < linkVertices.size();) {
    std::size_t j = i;
    while (j < linkVertices.size() && linkVertices[j] == linkVertices[i]) ++j;
    if (j - i > 2) return false;
    i = j;
  }
  // With degrees <= 2 the link is paths and cycles: it must be a single one.
  linkVertices.erase(std::unique(linkVertices.begin(), linkVertices.end()), linkVertices.end());
  auto at = [&](int v) {
    return static_cast<int>(std::lower_bound(linkVertices.begin(), linkVertices.end(), v) - linkVertices.begin());
  };
  UnionFind local(static_cast<int>(linkVertices.size()));
  for (const auto& [x, y] : link) local.unite(at(x), at(y));
  for (std::size_t i = 0; i < linkVertices.size(); ++i)
    if (local.find(static_cast<int>(i)) != 0) return false;
  return true;
}

/// The warnings about what stayed apart: coincident points (whatever the reason; named by their smallest input
/// id, `names`), and the coincident edges left apart across components or beside a third face.
void noteNotMerged(const std::vector<int>& pos, const std::vector<int>& start, const std::vector<int>& names,
                   bool components, long long acrossComponents, long long crowded, WeldResult& result) {
  const int nBase = static_cast<int>(pos.size());
  std::vector<std::pair<int, int>> positionClass;
  for (int v = 0; v < nBase; ++v)
    if (start[v + 1] > start[v]) positionClass.emplace_back(pos[v], result.classOf[v]);
  std::sort(positionClass.begin(), positionClass.end());
  positionClass.erase(std::unique(positionClass.begin(), positionClass.end()), positionClass.end());
  std::vector<int> apart;
  for (std::size_t i = 1; i < positionClass.size(); ++i)
    if (positionClass[i].first == positionClass[i - 1].first) apart.push_back(names[positionClass[i].second]);
  std::sort(apart.begin(), apart.end());
  if (!apart.empty())
    result.notMerged.push_back(
        "kept " + std::to_string(apart.size()) + " exactly coincident " + (apart.size() == 1 ? "vertex" : "vertices") +
        " apart (" + idList(apart) + "): merging " + (apart.size() == 1 ? "it" : "them") +
        " would make a non-manifold vertex or edge" + (components ? " or join two components" : ""));
  if (acrossComponents > 0)
    result.notMerged.push_back("left " + std::to_string(acrossComponents) +
                               " coincident edge(s) apart because merging would join two components");
  if (crowded > 0)
    result.notMerged.push_back("left " + std::to_string(crowded) +
                               " coincident edge(s) apart because merging would make an edge of more than two faces");
}

}  // namespace

WeldResult weldAlongEdges(const std::vector<std::array<int, 3>>& triangles, const std::vector<int>& pos,
                          const std::vector<int>* component, const std::vector<int>& names) {
  const int nBase = static_cast<int>(pos.size());
  const int nT = static_cast<int>(triangles.size());
  auto corner = [&](int h) { return triangles[h / 3][h % 3]; };
  auto tipCorner = [&](int h) { return triangles[h / 3][(h % 3 + 1) % 3]; };

  // Boundary halfedges of the connectivity as given.
  const Eigen::MatrixX3i F = facesOf(triangles, nullptr);
  std::vector<char> boundary(3 * static_cast<std::size_t>(nT), 0);
  const std::vector<int> byEdge = halfedgesByEdge(F, nBase);
  forEachEdge(F, byEdge, [&](std::size_t i, std::size_t j) {
    if (j - i == 1) boundary[byEdge[i]] = 1;
  });

  // Candidate glues: the two boundary halfedges alone at one pair of distinct positions.
  const Eigen::MatrixX3i Fp = facesOf(triangles, &pos);
  const std::vector<int> byPosition = halfedgesByEdge(Fp, nBase);
  std::vector<std::pair<int, int>> glues;
  long long crowded = 0, acrossComponents = 0;
  forEachEdge(Fp, byPosition, [&](std::size_t i, std::size_t j) {
    const int h = byPosition[i];
    if (pos[corner(h)] == pos[tipCorner(h)]) return;
    std::size_t nBoundary = 0;
    for (std::size_t x = i; x < j; ++x) nBoundary += boundary[byPosition[x]];
    if (nBoundary == 0 || j - i == 1) return;  // already an edge of the file, or nothing to glue to
    if (j - i != 2 || nBoundary != 2) {
      ++crowded;
      return;
    }
    const int g = byPosition[i + 1];
    if (component && (*component)[corner(h)] != (*component)[corner(g)]) {
      ++acrossComponents;
      return;
    }
    glues.emplace_back(h, g);
  });

  // Faces around each base vertex.
  std::vector<int> start(nBase + 1, 0), incident(3 * static_cast<std::size_t>(nT));
  for (const auto& t : triangles)
    for (int v : t) ++start[v + 1];
  for (int v = 0; v < nBase; ++v) start[v + 1] += start[v];
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int h = 0; h < 3 * nT; ++h) incident[fill[corner(h)]++] = h;
  }

  WeldResult result;
  std::vector<char> blocked(nBase, 0);  // by position class representative
  std::vector<int> members, memberStart(nBase + 1);
  std::vector<std::pair<int, int>> link;
  std::vector<int> linkVertices;
  for (;;) {
    UnionFind uf(nBase);
    for (const auto& [h, g] : glues) {
      const int a = corner(h), b = tipCorner(h), c = corner(g), d = tipCorner(g);
      if (blocked[pos[a]] || blocked[pos[b]]) continue;
      if (pos[a] == pos[d]) uf.unite(a, d), uf.unite(b, c);
      else uf.unite(a, c), uf.unite(b, d);
    }
    // Members of each class (counting sort by representative).
    std::fill(memberStart.begin(), memberStart.end(), 0);
    std::vector<int> root(nBase);
    for (int v = 0; v < nBase; ++v) ++memberStart[(root[v] = uf.find(v)) + 1];
    for (int v = 0; v < nBase; ++v) memberStart[v + 1] += memberStart[v];
    members.resize(nBase);
    {
      std::vector<int> fill(memberStart.begin(), memberStart.end() - 1);
      for (int v = 0; v < nBase; ++v) members[fill[root[v]]++] = v;
    }
    bool anyBlocked = false;
    for (int r = 0; r < nBase; ++r) {
      if (memberStart[r + 1] - memberStart[r] < 2) continue;
      // The link of the merged vertex must be one path or one cycle: degrees <= 2, connected, no repeats.
      link.clear();
      bool ok = true;
      for (int m = memberStart[r]; m < memberStart[r + 1] && ok; ++m)
        for (int k = start[members[m]]; k < start[members[m] + 1]; ++k) {
          const int h = incident[k];
          const int x = root[tipCorner(h)], y = root[triangles[h / 3][(h % 3 + 2) % 3]];
          if (x == r || y == r || x == y) ok = false;
          link.emplace_back(std::min(x, y), std::max(x, y));
        }
      if (ok) ok = isOnePathOrCycle(link, linkVertices);
      if (!ok) {
        blocked[pos[r]] = 1;
        anyBlocked = true;
      }
    }
    if (anyBlocked) continue;
    result.classOf = std::move(root);
    for (int v = 0; v < nBase; ++v) result.merged += result.classOf[v] != v;
    break;
  }
  noteNotMerged(pos, start, names, component != nullptr, acrossComponents, crowded, result);
  return result;
}

}  // namespace conformod::detail
