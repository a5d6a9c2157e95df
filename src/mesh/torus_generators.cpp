#include "conformod/mesh/torus_generators.h"

#include <cmath>
#include <numbers>

#include "conformod/errors.h"
#include "conformod/invariants/exact_moduli.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

/// Grid torus connectivity: vertex (i, j) = i + j·n, cells (i, j)–(i+1, j)–(i+1, j+1)–(i, j+1), where row m wraps
/// to row 0 shifted by `wrapShift` columns. `firstDiagonal(i, j)` picks the diagonal (i, j)–(i+1, j+1).
template <class Diagonal>
Eigen::MatrixX3i gridTorusFaces(int n, int m, int wrapShift, Diagonal firstDiagonal) {
  auto id = [&](int i, int j) {
    if (j == m) i += wrapShift, j = 0;
    return ((i % n) + n) % n + j * n;
  };
  Eigen::MatrixX3i F(2 * n * m, 3);
  int f = 0;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (firstDiagonal(i, j)) {
        F.row(f++) << a, b, c;
        F.row(f++) << a, c, d;
      } else {
        F.row(f++) << a, b, d;
        F.row(f++) << b, c, d;
      }
    }
  return F;
}

}  // namespace

GeneratedSurface torusOfRevolutionMesh(double R, double r, int nAround, int nTube, int twist) {
  if (!(r > 0 && R > r)) throw InvalidRequestError("torus of revolution needs radii 0 < r < R");
  if (nAround < 3 || nTube < 3) throw InvalidRequestError("torus of revolution needs at least 3 vertices along the ring and around the tube");
  GeneratedSurface s;
  s.V.resize(nAround * nTube, 3);
  for (int j = 0; j < nTube; ++j)
    for (int i = 0; i < nAround; ++i) {
      const double u = kTwoPi * (i + double(twist) * j / nTube) / nAround, v = kTwoPi * j / nTube;
      s.V.row(i + j * nAround) << (R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
          r * std::sin(v);
    }
  // (u, v) increasing is counter-clockwise seen from outside; wrapping the tube shifts by `twist` columns.
  s.F = gridTorusFaces(nAround, nTube, twist, [](int i, int j) { return (i + j) % 2 == 0; });
  s.exactModule = exactTorusOfRevolution(R, r).imag();
  return s;
}

IntrinsicSurface flatTorusMesh(std::complex<double> tau0, int n, int m) {
  if (!(tau0.imag() > 0)) throw InvalidRequestError("flat torus needs Im tau0 > 0");
  if (n < 3 || m < 3) throw InvalidRequestError("flat torus needs a grid of at least 3 by 3 cells");
  const std::complex<double> du = 1.0 / n, dv = tau0 / double(m);
  const bool first = std::abs(du + dv) <= std::abs(du - dv);  // the shorter diagonal of every cell
  IntrinsicSurface t;
  t.nVertices = n * m;
  t.F = gridTorusFaces(n, m, 0, [first](int, int) { return first; });
  t.developed.resize(n * m, 2);
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const std::complex<double> z = double(i) * du + double(j) * dv;
      t.developed.row(i + j * n) << z.real(), z.imag();
    }
  // Lengths from the cell offsets, not from the wrapped positions.
  const SurfaceMesh conn(t.F, t.nVertices);
  t.lengths.resize(conn.nEdges());
  const std::complex<double> offset[4] = {0.0, du, du + dv, dv};  // a, b, c, d of a cell
  const int corners[2][2][3] = {{{0, 1, 3}, {1, 2, 3}}, {{0, 1, 2}, {0, 2, 3}}};
  for (int f = 0; f < conn.nFaces(); ++f) {
    const int* c = corners[first ? 1 : 0][f % 2];
    for (int k = 0; k < 3; ++k) t.lengths[conn.edge(3 * f + k)] = std::abs(offset[c[(k + 1) % 3]] - offset[c[k]]);
  }
  return t;
}

}  // namespace conformod
