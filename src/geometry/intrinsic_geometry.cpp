#include "conformod/geometry/intrinsic_geometry.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

namespace conformod {

Eigen::VectorXd edgeLengths(const SurfaceMesh& mesh, const Eigen::MatrixX3d& V) {
  Eigen::VectorXd l(mesh.nEdges());
  for (int e = 0; e < mesh.nEdges(); ++e) {
    const int h = mesh.edgeHalfedge(e);
    l[e] = (V.row(mesh.tipVertex(h)) - V.row(mesh.tailVertex(h))).norm();
  }
  return l;
}

Eigen::VectorXd faceAreas(const SurfaceMesh& mesh, const Eigen::VectorXd& l) {
  Eigen::VectorXd A(mesh.nFaces());
  for (int f = 0; f < mesh.nFaces(); ++f)
    A[f] = triangleArea(l[mesh.edge(3 * f)], l[mesh.edge(3 * f + 1)], l[mesh.edge(3 * f + 2)]);
  return A;
}

Eigen::VectorXd cornerAnglesOpposite(const SurfaceMesh& mesh, const Eigen::VectorXd& l) {
  Eigen::VectorXd angle(mesh.nInteriorHalfedges());
  for (int h = 0; h < mesh.nInteriorHalfedges(); ++h) {
    angle[h] = cornerAngle(l[mesh.edge(mesh.next(h))], l[mesh.edge(mesh.prev(h))], l[mesh.edge(h)]);
  }
  return angle;
}

Eigen::VectorXd cotanOpposite(const SurfaceMesh& mesh, const Eigen::VectorXd& l) {
  Eigen::VectorXd cot(mesh.nInteriorHalfedges());
  for (int f = 0; f < mesh.nFaces(); ++f) faceCotangents(mesh, l, f, &cot[3 * f]);
  return cot;
}

Eigen::VectorXd cotanWeights(const SurfaceMesh& mesh, const Eigen::VectorXd& l) {
  const Eigen::VectorXd cot = cotanOpposite(mesh, l);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(mesh.nEdges());
  // mutant cotangent-of-the-wrong-angle [^(FlatTorus|TorusOfRevolution)\.]: "0.5 * cot[h]" -> "0.5 * cot[mesh.next(h)]"
  for (int h = 0; h < mesh.nInteriorHalfedges(); ++h) w[mesh.edge(h)] += 0.5 * cot[h];
  return w;
}

Eigen::SparseMatrix<double> cotanLaplacian(const SurfaceMesh& mesh, const Eigen::VectorXd& l) {
  const Eigen::VectorXd w = cotanWeights(mesh, l);
  const int n = mesh.nVertices();
  // Compressed columns written directly (no triplets): column v holds v's diagonal and its neighbours.
  Eigen::SparseMatrix<double> L(n, n);
  std::vector<int> count(n, 1);
  for (int e = 0; e < mesh.nEdges(); ++e) {
    const int h = mesh.edgeHalfedge(e);
    ++count[mesh.tailVertex(h)];
    ++count[mesh.tipVertex(h)];
  }
  int* outer = L.outerIndexPtr();
  outer[0] = 0;
  for (int v = 0; v < n; ++v) outer[v + 1] = outer[v] + count[v];
  L.resizeNonZeros(outer[n]);
  int* row = L.innerIndexPtr();
  double* value = L.valuePtr();
  std::vector<int> fill(outer, outer + n);
  for (int v = 0; v < n; ++v) {
    row[fill[v]] = v;
    value[fill[v]++] = 0.0;
  }
  for (int e = 0; e < mesh.nEdges(); ++e) {
    const int h = mesh.edgeHalfedge(e);
    const int i = mesh.tailVertex(h), j = mesh.tipVertex(h);
    row[fill[j]] = i;
    value[fill[j]++] = -w[e];
    row[fill[i]] = j;
    value[fill[i]++] = -w[e];
    value[outer[i]] += w[e];
    value[outer[j]] += w[e];
  }
  // Rows ascending within each column.
  std::vector<std::pair<int, double>> column;
  for (int v = 0; v < n; ++v) {
    column.clear();
    for (int k = outer[v]; k < outer[v + 1]; ++k) column.emplace_back(row[k], value[k]);
    std::sort(column.begin(), column.end());
    for (int k = outer[v]; k < outer[v + 1]; ++k) std::tie(row[k], value[k]) = column[k - outer[v]];
  }
  return L;
}

}  // namespace conformod
