#pragma once
// Builds library meshes from generated surfaces, and small transformations used by invariance tests.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <vector>
#include <numeric>

#include "conformod/mesh/generators.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/torus_generators.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod::test {

struct Surface {
  TriangleMesh mesh;
  std::unique_ptr<SurfaceMesh> conn;
};

inline Surface makeSurface(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  Surface s{triangleMeshFromArrays(V, F), nullptr};
  s.conn = std::make_unique<SurfaceMesh>(s.mesh.F, static_cast<int>(s.mesh.V.rows()));
  return s;
}
inline Surface makeSurface(const GeneratedSurface& g) { return makeSurface(g.V, g.F); }

/// A fixed rotation (about a generic axis), scale and translation.
inline Eigen::MatrixX3d rigidMotion(const Eigen::MatrixX3d& V, double scale) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::MatrixX3d W = (scale * V * R.transpose()).rowwise() + Eigen::RowVector3d(3.0, -1.5, 2.25);
  return W;
}

/// A deterministic vertex permutation (perm[old] = new) and faces renumbered accordingly.
struct Reindexed {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
  std::vector<int> newId;
};
inline Reindexed reindex(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  const int n = static_cast<int>(V.rows());
  Reindexed r;
  r.newId.resize(n);
  // Multiplicative permutation by a unit modulo n (n and 7919 coprime unless n is a multiple of 7919).
  long long step = 7919 % n == 0 ? 1 : 7919;
  while (std::gcd(step, static_cast<long long>(n)) != 1) ++step;
  for (int i = 0; i < n; ++i) r.newId[i] = static_cast<int>((i * step + 3) % n);
  r.V.resize(n, 3);
  for (int i = 0; i < n; ++i) r.V.row(r.newId[i]) = V.row(i);
  r.F = F;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) r.F(f, k) = r.newId[F(f, k)];
  // Rotate each face's starting corner too.
  for (Eigen::Index f = 0; f < F.rows(); f += 2) {
    const Eigen::RowVector3i t = r.F.row(f);
    r.F.row(f) << t[1], t[2], t[0];
  }
  return r;
}

/// The torus of revolution (R = 2, r = 1, 24 by 12) with holes: the faces around each given vertex dropped, unused
/// vertices removed.
inline Surface holedTorus(const std::vector<int>& centres) {
  const GeneratedSurface t = torusOfRevolutionMesh(2, 1, 24, 12);
  std::vector<int> keep, id(static_cast<std::size_t>(t.V.rows()), -1);
  for (Eigen::Index f = 0; f < t.F.rows(); ++f) {
    bool touches = false;
    for (int c : centres) touches = touches || (t.F.row(f).array() == c).any();
    if (!touches) keep.push_back(static_cast<int>(f));
  }
  Eigen::MatrixX3i F(static_cast<Eigen::Index>(keep.size()), 3);
  std::vector<int> used;
  for (std::size_t i = 0; i < keep.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      int& v = id[static_cast<std::size_t>(t.F(keep[i], k))];
      if (v < 0) v = static_cast<int>(used.size()), used.push_back(t.F(keep[i], k));
      F(static_cast<Eigen::Index>(i), k) = v;
    }
  Eigen::MatrixX3d V(static_cast<Eigen::Index>(used.size()), 3);
  for (std::size_t v = 0; v < used.size(); ++v) V.row(static_cast<Eigen::Index>(v)) = t.V.row(used[v]);
  return makeSurface(V, F);
}

}  // namespace conformod::test
