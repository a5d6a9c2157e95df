#include "conformod/io/input_ids.h"

#include <limits>
#include <vector>

namespace conformod {

Eigen::MatrixX2d inputUv(const TriangleMesh& mesh, const ModuleReport& report) {
  const PlanarMap& map = report.map();
  Eigen::MatrixX2d uv = Eigen::MatrixX2d::Constant(mesh.nInputVertices, 2, std::numeric_limits<double>::quiet_NaN());
  if (map.uv.rows() == 0) return uv;  // a period matrix has no planar image
  std::vector<int> row(map.uv.rows());
  for (Eigen::Index i = 0; i < map.uv.rows(); ++i) row[i] = static_cast<int>(i);
  if (const TorusResult* t = report.torus()) {
    row.assign(mesh.V.rows(), -1);
    for (std::size_t i = t->cutVertex.size(); i-- > 0;)
      if (t->cutVertex[i] < mesh.V.rows()) row[t->cutVertex[i]] = static_cast<int>(i);
  }
  for (int i = 0; i < mesh.nInputVertices; ++i)
    if (const int v = mesh.internalVertex[i]; v >= 0 && row[v] >= 0) uv.row(i) = map.uv.row(row[v]);
  return uv;
}

Eigen::MatrixX3i inputFaces(const TriangleMesh& mesh) {
  Eigen::MatrixX3i F(mesh.F.rows(), 3);
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k) F(f, k) = mesh.inputVertex[mesh.F(f, k)];
  return F;
}

}  // namespace conformod
