#pragma once
// Cyclic covers of planar n-loop domains: bordered surfaces of genus >= 1 whose smooth hyperbolic boundary lengths
// are known from the planar domain's (a loop covering its base loop d:1 has d times its length), meshed
// independently on every sheet (each cover vertex jittered on its own), so the cover's mesh is not the lift of a
// planar mesh. Shared by tests/test_bordered_hyperbolic_lengths.cpp and bench/bench_bordered_hyperbolic_coverage.cpp.

#include <Eigen/Core>
#include <numeric>
#include <queue>
#include <random>
#include <vector>

#include "conformod/errors.h"
#include "conformod/invariants/cut_forms.h"
#include "conformod/mesh/surface_mesh.h"
#include "support/coarse_loop_domains.h"

namespace conformod::test {

/// A breadth-first vertex path from loop `from` through interior vertices to a vertex of loop `to`.
inline std::vector<int> interiorPathBetweenLoops(const SurfaceMesh& conn, int from, int to) {
  std::vector<int> previous(static_cast<std::size_t>(conn.nVertices()), -2);
  std::queue<int> front;
  for (int v : conn.boundaryLoops()[from]) previous[v] = -1, front.push(v);
  while (!front.empty()) {
    const int v = front.front();
    front.pop();
    for (int h : conn.outgoingHalfedges(v)) {
      const int w = conn.tipVertex(h);
      if (previous[w] != -2 || (conn.isBoundaryVertex(w) && conn.boundaryLoopOf(w) != to)) continue;
      if (conn.isBoundaryVertex(w)) {
        std::vector<int> path{w};
        for (int x = v; x >= 0; x = previous[x]) path.push_back(x);
        return path;
      }
      previous[w] = v;
      front.push(w);
    }
  }
  throw NumericalError("planar cover: no interior path between two loops");
}

struct CoverMesh {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
  std::vector<int> baseVertex;  ///< per cover vertex: the base vertex it lies over
  std::vector<int> curveOf;     ///< per cover vertex: the base's curve label (DomainMesh::curveOf)
};

/// The K-sheeted cyclic cover of the planar domain mesh `m` with monodromy `monodromy[j]` around SurfaceMesh loop j
/// (j < n − 1; the last loop gets −Σ): cuts from the last loop to each other loop, face copy k of a corner shifted
/// by the cuts lies on sheet k + Σ_j monodromy[j] · shift_j. Every cover vertex is then moved on its own: interior
/// ones by up to `jitter` of the mesh's shortest incident edge in the plane, boundary ones along their exact curve.
inline CoverMesh planarCover(const DomainMesh& m, const Domain& d, const std::vector<int>& monodromy, int K,
                             double jitter, unsigned seed) {
  const SurfaceMesh conn(m.s.F, static_cast<int>(m.s.V.rows()));
  const int n = static_cast<int>(conn.boundaryLoops().size()), nV = conn.nVertices(), nF = conn.nFaces();
  std::vector<std::vector<char>> shifts;
  for (int j = 0; j + 1 < n; ++j) shifts.push_back(cutShifts(conn, interiorPathBetweenLoops(conn, n - 1, j), false));
  CoverMesh c;
  c.F.resize(K * nF, 3);
  for (int k = 0; k < K; ++k)
    for (int f = 0; f < nF; ++f)
      for (int i = 0; i < 3; ++i) {
        int sheet = k;
        for (int j = 0; j + 1 < n; ++j) sheet += monodromy[j] * shifts[j][3 * f + i];
        c.F(k * nF + f, i) = ((sheet % K + K) % K) * nV + m.s.F(f, i);
      }
  c.V.resize(K * nV, 3);
  std::vector<double> shortest(nV, 1e300);
  for (int h = 0; h < conn.nInteriorHalfedges(); ++h) {
    const int a = conn.tailVertex(h), b = conn.tipVertex(h);
    const double l = (m.s.V.row(a) - m.s.V.row(b)).norm();
    shortest[a] = std::min(shortest[a], l), shortest[b] = std::min(shortest[b], l);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int k = 0; k < K; ++k)
    for (int v = 0; v < nV; ++v) {
      const int cv = k * nV + v;
      c.baseVertex.push_back(v);
      c.curveOf.push_back(m.curveOf[v]);
      Eigen::Vector2d z = m.s.V.row(v).head<2>().transpose();
      const Eigen::Vector2d step(U(rng), U(rng));
      z += jitter * shortest[v] * step / std::sqrt(2.0);
      if (m.curveOf[v] != -2) z = m.curveOf[v] < 0 ? d.outer.project(z) : d.holes[m.curveOf[v]].project(z);
      c.V.row(cv) << z.x(), z.y(), 0;
    }
  return c;
}

/// Per SurfaceMesh loop of the cover: how many times it winds over its base loop (its vertices / the base loop's).
inline std::vector<int> coveringDegrees(const SurfaceMesh& cover, const CoverMesh& c, const SurfaceMesh& base) {
  std::vector<int> degree;
  for (const auto& loop : cover.boundaryLoops())
    degree.push_back(static_cast<int>(loop.size() /
                                      base.boundaryLoops()[base.boundaryLoopOf(c.baseVertex[loop.front()])].size()));
  return degree;
}

}  // namespace conformod::test
