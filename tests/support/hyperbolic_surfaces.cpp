#include "support/hyperbolic_surfaces.h"

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

namespace conformod {

PillowcasePants pillowcasePants(double a, double b, double c, int m) {
  auto opposite = [](double x, double y, double z) {  // side opposite x: cosh x′ = (cosh y cosh z + cosh x)/(sinh y sinh z)
    return std::acosh((std::cosh(y) * std::cosh(z) + std::cosh(x)) / (std::sinh(y) * std::sinh(z)));
  };
  const double a1 = opposite(a, b, c), b1 = opposite(b, c, a), c1 = opposite(c, a, b);
  const double sides[6] = {a, c1, b, a1, c, b1};
  // Walk on the hyperboloid w² − x² − y² = 1 (coordinates (x, y, w)): frame M, position M·(0,0,1).
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  Eigen::Vector2d klein[6];
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector3d p = M * Eigen::Vector3d(0, 0, 1);
    klein[k] = Eigen::Vector2d(p.x() / p.z(), p.y() / p.z());
    Eigen::Matrix3d boost;
    boost << std::cosh(sides[k]), 0, std::sinh(sides[k]), 0, 1, 0, std::sinh(sides[k]), 0, std::cosh(sides[k]);
    Eigen::Matrix3d turn;  // 90° left: x → y
    turn << 0, -1, 0, 1, 0, 0, 0, 0, 1;
    M = M * boost * turn;
  }
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& k : klein) centre += k / 6.0;

  // Vertices of copy 1 keyed by (sector, row i, column j < i), the centre by (-1, 0, 0).
  std::map<std::tuple<int, int, int>, int> id;
  std::vector<Eigen::Vector2d> pos;  // Klein coordinates
  std::vector<char> onSeam;
  auto key = [&](int k, int i, int j) {
    if (i == 0) return std::make_tuple(-1, 0, 0);
    if (j == i) return std::make_tuple((k + 1) % 6, i, 0);
    return std::make_tuple(k, i, j);
  };
  auto vertex = [&](int k, int i, int j) {
    const auto kk = key(k, i, j);
    auto it = id.find(kk);
    if (it != id.end()) return it->second;
    const auto [s, row, col] = kk;
    Eigen::Vector2d p = centre;
    if (s >= 0) p += (double(row - col) / m) * (klein[s] - centre) + (double(col) / m) * (klein[(s + 1) % 6] - centre);
    const int v = static_cast<int>(pos.size());
    pos.push_back(p);
    // Seam sides are the odd ones (c′, a′, b′); every corner ends one.
    onSeam.push_back(s >= 0 && row == m && (s % 2 == 1 || col == 0));
    id.emplace(kk, v);
    return v;
  };
  std::vector<Eigen::Vector3i> faces;
  auto addFace = [&](int p, int q, int r) {
    const Eigen::Vector2d e1 = pos[q] - pos[p], e2 = pos[r] - pos[p];
    if (e1.x() * e2.y() - e1.y() * e2.x() > 0) faces.emplace_back(p, q, r);
    else faces.emplace_back(p, r, q);
  };
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j <= i; ++j) addFace(vertex(k, i, j), vertex(k, i + 1, j), vertex(k, i + 1, j + 1));
      for (int j = 0; j < i; ++j) addFace(vertex(k, i, j), vertex(k, i + 1, j + 1), vertex(k, i, j + 1));
    }
  const int n1 = static_cast<int>(pos.size());
  // Copy 2: the mirror image (reversed faces), sharing the seam vertices.
  std::vector<int> twin(n1);
  int next = n1;
  for (int v = 0; v < n1; ++v) twin[v] = onSeam[v] ? v : next++;
  const int nF1 = static_cast<int>(faces.size());
  Eigen::MatrixX3i F(2 * nF1, 3);
  for (int f = 0; f < nF1; ++f) {
    F.row(f) = faces[f].transpose();
    F.row(nF1 + f) << twin[faces[f][0]], twin[faces[f][2]], twin[faces[f][1]];
  }
  // Poincaré-disk positions z = k / (1 + √(1 − |k|²)); copy 2 coincides with copy 1.
  std::vector<Eigen::Vector2d> z(next);
  for (int v = 0; v < n1; ++v) {
    z[v] = pos[v] / (1 + std::sqrt(1 - pos[v].squaredNorm()));
    z[twin[v]] = z[v];
  }
  PillowcasePants out{SurfaceMesh(F, next), {}, {}, {2 * a, 2 * b, 2 * c}, a1};
  out.lengths.resize(out.conn.nEdges());
  for (int e = 0; e < out.conn.nEdges(); ++e) {
    const int h = out.conn.edgeHalfedge(e);
    out.lengths[e] = (z[out.conn.tailVertex(h)] - z[out.conn.tipVertex(h)]).norm();
  }
  // Side a is sector 0's outer row, b sector 2's, c sector 4's: name each loop by an interior vertex of its side.
  for (int s = 0; s < 3; ++s) out.loopOfSide[s] = out.conn.boundaryLoopOf(id.at(std::make_tuple(2 * s, m, 1)));
  return out;
}

}  // namespace conformod
