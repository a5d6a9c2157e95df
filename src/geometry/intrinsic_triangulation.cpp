#include "conformod/geometry/intrinsic_triangulation.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"

namespace conformod {

IntrinsicTriangulation::IntrinsicTriangulation(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths)
    : nVertices_(mesh.nVertices()), lambda_(lengths) {
  const int nH = mesh.nInteriorHalfedges();
  tail_.resize(nH);
  twin_.resize(nH);
  edge_.resize(nH);
  edgeHalfedge_.assign(mesh.nEdges(), -1);
  for (int h = 0; h < nH; ++h) {
    tail_[h] = mesh.tailVertex(h);
    const int t = mesh.twin(h);
    twin_[h] = mesh.isBoundaryHalfedge(t) ? -1 : t;
    edge_[h] = mesh.edge(h);
    if (edgeHalfedge_[edge_[h]] < 0) edgeHalfedge_[edge_[h]] = h;
  }
}

double IntrinsicTriangulation::length(int e, const Eigen::VectorXd& u) const {
  const int h = edgeHalfedge_[e];
  return std::exp(0.5 * (u[tail_[h]] + u[tipVertex(h)])) * lambda_[e];
}

Eigen::VectorXd IntrinsicTriangulation::lengths(const Eigen::VectorXd& u) const {
  const Eigen::VectorXd scale = (0.5 * u.array()).exp();
  Eigen::VectorXd l(nEdges());
  for (int e = 0; e < nEdges(); ++e) {
    const int h = edgeHalfedge_[e];
    l[e] = scale[tail_[h]] * scale[tipVertex(h)] * lambda_[e];
  }
  return l;
}

bool IntrinsicTriangulation::flip(int e) { return flipImpl(e, false); }

bool IntrinsicTriangulation::flipImpl(int e, bool euclidean) {
  const int h = edgeHalfedge_[e];
  const int t = twin_[h];
  if (t < 0) return false;
  // Before: face f0 = (a→b, b→c, c→a) with h = a→b; face f1 = (b→a, a→d, d→b) with t = b→a.
  // After:  face f0 = (d→c, c→a, a→d); face f1 = (c→d, d→b, b→c).
  const int f0 = h / 3, f1 = t / 3;
  const int hBC = next(h), hCA = prev(h), hAD = next(t), hDB = prev(t);
  const int a = tail_[h], b = tail_[t], c = tail_[hCA], d = tail_[hDB];
  struct Side { int edge, twin; };
  const Side ca{edge_[hCA], twin_[hCA]}, ad{edge_[hAD], twin_[hAD]}, db{edge_[hDB], twin_[hDB]},
      bc{edge_[hBC], twin_[hBC]};
  double lambdaNew =
      (lambda_[ca.edge] * lambda_[db.edge] + lambda_[bc.edge] * lambda_[ad.edge]) / lambda_[e];
  if (euclidean) {
    // Lay the two triangles out on either side of a→b and measure c–d: the metric is unchanged.
    // d is laid out on the other side of a→b: reflect its (left-hand) position.
    const Eigen::Vector2d pc = layoutThirdCorner(lambda_[e], lambda_[bc.edge], lambda_[ca.edge]);
    const Eigen::Vector2d pd = layoutThirdCorner(lambda_[e], lambda_[db.edge], lambda_[ad.edge]);
    lambdaNew = std::hypot(pc.x() - pd.x(), pc.y() + pd.y());
  }

  auto set = [&](int slot, int tail, const Side& s) {
    tail_[slot] = tail;
    edge_[slot] = s.edge;
    twin_[slot] = s.twin;
    if (s.twin >= 0) twin_[s.twin] = slot;
    edgeHalfedge_[s.edge] = slot;
  };
  const int g0 = 3 * f0, g1 = 3 * f1;
  tail_[g0] = d; edge_[g0] = e; twin_[g0] = g1;
  tail_[g1] = c; edge_[g1] = e; twin_[g1] = g0;
  edgeHalfedge_[e] = g0;
  set(g0 + 1, c, ca);
  set(g0 + 2, a, ad);
  set(g1 + 1, d, db);
  set(g1 + 2, b, bc);
  lambda_[e] = lambdaNew;
  ++version_;
  return true;
}

int IntrinsicTriangulation::makeDelaunay(const Eigen::VectorXd& u, long long maxFlips) {
  return makeDelaunayImpl(u, maxFlips, false);
}

int IntrinsicTriangulation::makeDelaunayIsometric(long long maxFlips) {
  return makeDelaunayImpl(Eigen::VectorXd::Zero(nVertices_), maxFlips, true);
}

int IntrinsicTriangulation::makeDelaunayImpl(const Eigen::VectorXd& u, long long maxFlips, bool euclidean) {
  if (maxFlips < 0) maxFlips = 100LL * nEdges() + 1000;
  // Stack of candidate edges; inStack avoids duplicates.
  std::vector<int> stack;
  std::vector<char> inStack(nEdges(), 1);
  stack.reserve(nEdges());
  for (int e = nEdges() - 1; e >= 0; --e) stack.push_back(e);
  int flips = 0;
  const Eigen::VectorXd scale = (0.5 * u.array()).exp();  // exp((u_i + u_j)/2) = scale_i · scale_j
  auto len = [&](int h) { return scale[tail_[h]] * scale[tipVertex(h)] * lambda_[edge_[h]]; };
  while (!stack.empty()) {
    const int e = stack.back();
    stack.pop_back();
    inStack[e] = 0;
    const int h = edgeHalfedge_[e];
    const int t = twin_[h];
    if (t < 0) continue;
    const double le = len(h);
    const double a = len(next(h)), b = len(prev(h)), c = len(next(t)), d = len(prev(t));
    if (delaunayCosineSum(le, a, b, c, d) >= -1e-12) continue;
    const int quad[4] = {edge_[next(h)], edge_[prev(h)], edge_[next(t)], edge_[prev(t)]};
    flipImpl(e, euclidean);
    if (++flips > maxFlips)
      throw NumericalError("intrinsic Delaunay flips did not terminate after " + std::to_string(maxFlips) + " flips");
    for (int q : quad)
      if (!inStack[q]) {
        inStack[q] = 1;
        stack.push_back(q);
      }
  }
  return flips;
}

Eigen::MatrixX3i IntrinsicTriangulation::faces() const {
  Eigen::MatrixX3i F(nFaces(), 3);
  for (int f = 0; f < nFaces(); ++f)
    for (int k = 0; k < 3; ++k) F(f, k) = tail_[3 * f + k];
  return F;
}

}  // namespace conformod
