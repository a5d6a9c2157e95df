#include "conformod/invariants/cut_forms.h"

#include <algorithm>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"

namespace conformod {

int halfedgeBetween(const SurfaceMesh& conn, int v, int w) {
  for (int h : conn.outgoingHalfedges(v))
    if (conn.tipVertex(h) == w) return h;
  throw NumericalError("cut path is not an edge path");
}

std::vector<char> cutShifts(const SurfaceMesh& conn, const std::vector<int>& path, bool closed) {
  std::vector<char> shift(conn.nInteriorHalfedges(), 0);
  const int n = static_cast<int>(path.size());
  const int k = n - 1;
  for (int i = 0; i <= k; ++i) {
    const int v = path[i];
    const bool inner = closed || (i > 0 && i < k);
    std::vector<int> out = conn.outgoingHalfedges(v);
    const int forward = closed ? halfedgeBetween(conn, v, path[(i + 1) % n]) : i < k ? halfedgeBetween(conn, v, path[i + 1]) : -1;
    const int backward = closed ? halfedgeBetween(conn, v, path[(i + n - 1) % n]) : i > 0 ? halfedgeBetween(conn, v, path[i - 1]) : -1;
    if (inner)  // a vertex inside the path: start the full turn at the forward edge
      std::rotate(out.begin(), std::find(out.begin(), out.end(), forward), out.end());
    // Faces counter-clockwise from the forward edge up to (not including) the backward edge lie on the left.
    bool inside = !closed && i == k;  // at an open path's last vertex the left faces run from the fan's start
    for (int h : out) {
      if (h == forward) inside = true;
      if (h == backward) inside = false;
      if (inside && !conn.isBoundaryHalfedge(h)) shift[h] = 1;
    }
  }
  return shift;
}

Eigen::VectorXd jumpForm(const SurfaceMesh& conn, const std::vector<char>& shift) {
  Eigen::VectorXd eta(conn.nInteriorHalfedges());
  for (int h = 0; h < conn.nInteriorHalfedges(); ++h) eta[h] = double(shift[conn.next(h)]) - double(shift[h]);
  return eta;
}

Eigen::VectorXd halfedgeCotanWeights(const SurfaceMesh& conn, const Eigen::VectorXd& l) {
  return 0.5 * cotanOpposite(conn, l);
}

Eigen::VectorXd closedFormRhs(const SurfaceMesh& conn, const Eigen::VectorXd& halfW, const Eigen::VectorXd& omega) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(conn.nVertices());
  for (int h = 0; h < conn.nInteriorHalfedges(); ++h) {
    const double wo = halfW[h] * omega[h];
    c[conn.tipVertex(h)] += wo;
    c[conn.tailVertex(h)] -= wo;
  }
  return c;
}

}  // namespace conformod
