#include "conformod/invariants/planar_map.h"

namespace conformod {

int countFlippedTriangles(const Eigen::MatrixX2d& uv, const Eigen::MatrixX3i& F) {
  int flipped = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::RowVector2d a = uv.row(F(f, 0)), b = uv.row(F(f, 1)), c = uv.row(F(f, 2));
    const double twiceArea = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (twiceArea < 0) ++flipped;
  }
  return flipped;
}

}  // namespace conformod
