#pragma once
// Internal: union-find over vertex ids (path halving; the smaller id becomes the root, so a class is
// named by its smallest member).

#include <numeric>
#include <vector>

namespace conformod::detail {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace conformod::detail
