#include "conformod/mesh/square_tiled_generators.h"

#include <map>

#include "conformod/errors.h"
#include "conformod/mesh/corner_uv_lengths.h"
#include "union_find.h"

namespace conformod {

SquareGluing origamiGluing(const std::vector<int>& right, const std::vector<int>& up) {
  const int n = static_cast<int>(right.size());
  SquareGluing g(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) {
    g[s][1] = {right[s], 3};
    g[right[s]][3] = {s, 1};
    g[s][2] = {up[s], 0};
    g[up[s]][0] = {s, 2};
  }
  return g;
}

SquareGluing silholSurface(const std::string& name) {
  if (name == "L3") return origamiGluing({1, 0, 2}, {2, 1, 0});
  // Derived from the quad meshes of SilholsGenusExamples.java (2 by 2 quads per square).
  if (name == "S4")
    return {{{{3, 0}, {1, 3}, {3, 2}, {1, 1}}}, {{{2, 2}, {0, 3}, {2, 0}, {0, 1}}},
            {{{1, 2}, {3, 3}, {1, 0}, {3, 1}}}, {{{0, 0}, {2, 3}, {0, 2}, {2, 1}}}};
  if (name == "S6")
    return {{{{5, 0}, {1, 3}, {5, 2}, {1, 1}}}, {{{2, 2}, {0, 3}, {2, 0}, {0, 1}}},
            {{{1, 2}, {3, 3}, {1, 0}, {3, 1}}}, {{{4, 2}, {2, 3}, {4, 0}, {2, 1}}},
            {{{3, 2}, {5, 3}, {3, 0}, {5, 1}}}, {{{0, 0}, {4, 3}, {0, 2}, {4, 1}}}};
  throw InvalidRequestError("unknown square-tiled surface '" + name + "' (L3, S4 or S6)");
}

SquareTiledSurface squareTiledSurfaceMesh(const SquareGluing& gluing, int m) {
  if (m < 1) throw InvalidRequestError("a square-tiled surface needs m >= 1 cells per side");
  const int nSq = static_cast<int>(gluing.size()), side = m + 1;
  auto point = [&](int s, int i, int j) { return (s * side + j) * side + i; };
  // Parameter x = 0..m along side k, counter-clockwise: the grid point it names.
  auto along = [&](int s, int k, int x) {
    switch (k) {
      case 0: return point(s, x, 0);
      case 1: return point(s, m, x);
      case 2: return point(s, m - x, m);
      default: return point(s, 0, m - x);
    }
  };
  detail::UnionFind uf(nSq * side * side);
  for (int s = 0; s < nSq; ++s)
    for (int k = 0; k < 4; ++k) {
      const SquareSide o = gluing[s][k];
      if (o.square < 0 || o.square >= nSq || o.side < 0 || o.side > 3 || gluing[o.square][o.side].square != s ||
          gluing[o.square][o.side].side != k)
        throw InvalidRequestError("square-tiled surface: the gluing is not an involution of the sides");
      for (int x = 0; x <= m; ++x) uf.unite(along(s, k, x), along(o.square, o.side, m - x));
    }
  std::map<int, int> id;
  for (int p = 0; p < nSq * side * side; ++p)
    if (uf.find(p) == p) id.emplace(p, static_cast<int>(id.size()));
  SquareTiledSurface t;
  t.nVertices = static_cast<int>(id.size());
  t.F.resize(2 * nSq * m * m, 3);
  t.cornerUv.resize(3 * t.F.rows(), 2);
  int f = 0;
  for (int s = 0; s < nSq; ++s)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const int c[2][3][2] = {{{i, j}, {i + 1, j}, {i + 1, j + 1}}, {{i, j}, {i + 1, j + 1}, {i, j + 1}}};
        for (const auto& tri : c) {
          for (int k = 0; k < 3; ++k) {
            t.F(f, k) = id.at(uf.find(point(s, tri[k][0], tri[k][1])));
            t.cornerUv.row(3 * f + k) << double(tri[k][0]) / m, double(tri[k][1]) / m;
          }
          ++f;
        }
      }
  const SurfaceMesh conn(t.F, t.nVertices);
  t.lengths = lengthsFromCornerUv(conn, t.cornerUv, "square-tiled surface");
  return t;
}

}  // namespace conformod
