#include "conformod/mesh/homology_basis.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <queue>
#include <string>

#include "conformod/errors.h"

namespace conformod {
namespace {

struct VertexTree {
  std::vector<int> parent, parentEdge;  // -1 at the root
};

/// Shortest-path tree from vertex 0 (Dijkstra on the edge lengths).
VertexTree shortestPathTree(const SurfaceMesh& conn, const Eigen::VectorXd& l) {
  const int nV = conn.nVertices();
  std::vector<double> dist(nV, std::numeric_limits<double>::infinity());
  VertexTree t{std::vector<int>(nV, -1), std::vector<int>(nV, -1)};
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[0] = 0;
  queue.emplace(0.0, 0);
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (int h : conn.outgoingHalfedges(v)) {
      const int w = conn.tipVertex(h);
      const double nd = d + l[conn.edge(h)];
      if (nd < dist[w]) {
        dist[w] = nd;
        t.parent[w] = v;
        t.parentEdge[w] = conn.edge(h);
        queue.emplace(nd, w);
      }
    }
  }
  return t;
}

/// Spanning tree of the faces across edges not in the vertex tree, depth first from face 0: the faces in discovery
/// order and, per face, the edge through which it was reached (-1 at face 0). `used` marks tree and cotree edges.
struct FaceTree {
  std::vector<int> order, parentEdge;
};

FaceTree faceCotree(const SurfaceMesh& conn, std::vector<char>& used) {
  FaceTree t{{}, std::vector<int>(conn.nFaces(), -1)};
  std::vector<char> seen(conn.nFaces(), 0);
  std::vector<int> stack{0};
  seen[0] = 1;
  while (!stack.empty()) {
    const int f = stack.back();
    stack.pop_back();
    t.order.push_back(f);
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * f + k, e = conn.edge(h), g = conn.face(conn.twin(h));
      if (used[e] || seen[g]) continue;
      used[e] = 1;
      seen[g] = 1;
      t.parentEdge[g] = e;
      stack.push_back(g);
    }
  }
  return t;
}

/// The loop of generator edge e: lowest common ancestor → tail(e) down the tree, e, tip(e) → up to the ancestor.
std::vector<int> generatorLoop(const SurfaceMesh& conn, const VertexTree& tree, int e) {
  auto chainToRoot = [&](int v) {
    std::vector<int> c;
    for (; v >= 0; v = tree.parent[v]) c.push_back(v);
    std::reverse(c.begin(), c.end());
    return c;
  };
  const int h = conn.edgeHalfedge(e);
  const std::vector<int> ru = chainToRoot(conn.tailVertex(h)), rv = chainToRoot(conn.tipVertex(h));
  std::size_t k = 0;
  while (k < ru.size() && k < rv.size() && ru[k] == rv[k]) ++k;
  std::vector<int> loop(ru.begin() + static_cast<long>(k) - 1, ru.end());
  loop.insert(loop.end(), rv.rbegin(), rv.rend() - static_cast<long>(k));
  return loop;
}

/// +1 if halfedge h runs along its edge's orientation (edgeHalfedge), −1 otherwise.
double alongEdge(const SurfaceMesh& conn, int h) { return conn.edgeHalfedge(conn.edge(h)) == h ? 1.0 : -1.0; }

/// Cocycles of the generators: faces in reverse discovery order fix the value on the edge to their parent face.
Eigen::MatrixXd generatorCocycles(const SurfaceMesh& conn, const FaceTree& faces, const std::vector<int>& generators) {
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(conn.nEdges(), static_cast<Eigen::Index>(generators.size()));
  for (std::size_t k = 0; k < generators.size(); ++k) w(generators[k], static_cast<Eigen::Index>(k)) = 1;
  for (auto it = faces.order.rbegin(); it != faces.order.rend(); ++it) {
    const int f = *it, parent = faces.parentEdge[f];
    if (parent < 0) continue;
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(w.cols());
    double parentSign = 0;
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * f + k;
      if (conn.edge(h) == parent) parentSign = alongEdge(conn, h);
      else sum += alongEdge(conn, h) * w.row(conn.edge(h));
    }
    w.row(parent) = -parentSign * sum;  // the form sums to zero around f
  }
  return w;
}

/// W_jk = Σ_T ½(α01 β02 − α02 β01), accumulated in halves (exact for integer cocycles).
Eigen::MatrixXi wedgeMatrix(const SurfaceMesh& conn, const Eigen::MatrixXd& w) {
  const Eigen::Index n = w.cols();
  Eigen::MatrixXd twice = Eigen::MatrixXd::Zero(n, n);
  for (int f = 0; f < conn.nFaces(); ++f) {
    const Eigen::RowVectorXd a01 = alongEdge(conn, 3 * f) * w.row(conn.edge(3 * f));
    const Eigen::RowVectorXd a02 = -alongEdge(conn, 3 * f + 2) * w.row(conn.edge(3 * f + 2));  // v0 → v2
    twice += a01.transpose() * a02 - a02.transpose() * a01;
  }
  Eigen::MatrixXi W(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      const double v = twice(i, j) / 2;
      if (std::abs(v - std::round(v)) > 1e-9)
        throw NumericalError("homology basis: the wedge pairing of integer cocycles is not an integer (a bug)");
      W(i, j) = static_cast<int>(std::lround(v));
    }
  return W;
}

}  // namespace

TreeCotreeBasis treeCotreeBasis(const SurfaceMesh& conn, const Eigen::VectorXd& lengths) {
  if (!conn.boundaryLoops().empty()) throw TopologyError("a homology basis by tree-cotree needs a closed surface");
  const VertexTree tree = shortestPathTree(conn, lengths);
  std::vector<char> used(conn.nEdges(), 0);  // in the vertex tree or crossed by the cotree
  for (int v = 0; v < conn.nVertices(); ++v)
    if (tree.parentEdge[v] >= 0) used[tree.parentEdge[v]] = 1;
  const FaceTree faces = faceCotree(conn, used);
  TreeCotreeBasis b;
  for (int e = 0; e < conn.nEdges(); ++e)
    if (!used[e]) b.generators.push_back(e);
  const int genus = (2 - conn.eulerCharacteristic()) / 2;
  if (static_cast<int>(b.generators.size()) != 2 * genus || static_cast<int>(faces.order.size()) != conn.nFaces())
    throw NumericalError("tree-cotree found " + std::to_string(b.generators.size()) +
                         " homology generators on a surface of genus " + std::to_string(genus) + " (a bug)");
  for (int e : b.generators) b.loops.push_back(generatorLoop(conn, tree, e));
  b.cocycles = generatorCocycles(conn, faces, b.generators);
  b.wedge = wedgeMatrix(conn, b.cocycles);
  return b;
}

Eigen::MatrixXi standardSymplectic(int genus) {
  Eigen::MatrixXi J = Eigen::MatrixXi::Zero(2 * genus, 2 * genus);
  J.topRightCorner(genus, genus).setIdentity();
  J.bottomLeftCorner(genus, genus) = -Eigen::MatrixXi::Identity(genus, genus);
  return J;
}

Eigen::MatrixXi symplecticChange(const Eigen::MatrixXi& W) {
  using Mat = Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic>;
  const Eigen::Index n = W.rows();
  if (n % 2 != 0 || W.cols() != n || W.transpose() != -W)
    throw NumericalError("homology basis: the wedge pairing is not antisymmetric of even size (a bug)");
  const Mat Wl = W.cast<std::int64_t>();
  auto pair = [&](const Mat& B, Eigen::Index i, Eigen::Index j) { return (B.col(i).transpose() * Wl * B.col(j))(0, 0); };
  Mat B = Mat::Identity(n, n);  // columns: the basis being made symplectic
  std::vector<Eigen::Index> rest(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) rest[static_cast<std::size_t>(i)] = i;
  std::vector<Eigen::Index> as, bs;
  const std::string bug = "homology basis: the wedge pairing is not unimodular, no symplectic basis (a bug)";
  while (!rest.empty()) {
    const Eigen::Index u = rest.front();
    rest.erase(rest.begin());
    // Euclid on the pairings <u, r>: integer column operations among the rest until one pairing is left.
    for (;;) {
      Eigen::Index best = -1;
      std::int64_t bestValue = 0;
      int nonzero = 0;
      for (Eigen::Index r : rest) {
        const std::int64_t c = pair(B, u, r);
        if (c == 0) continue;
        ++nonzero;
        if (best < 0 || std::llabs(c) < std::llabs(bestValue)) best = r, bestValue = c;
      }
      if (best < 0) throw NumericalError(bug);
      if (nonzero == 1) break;
      for (Eigen::Index r : rest)
        if (r != best) B.col(r) -= (pair(B, u, r) / bestValue) * B.col(best);
    }
    Eigen::Index v = -1;
    for (Eigen::Index r : rest)
      if (pair(B, u, r) != 0) v = r;
    const std::int64_t c = pair(B, u, v);
    if (std::llabs(c) != 1) throw NumericalError(bug);
    if (c < 0) B.col(v) = -B.col(v);
    rest.erase(std::find(rest.begin(), rest.end(), v));
    for (Eigen::Index r : rest) {  // project onto the symplectic complement of (u, v)
      const std::int64_t cu = pair(B, u, r), cv = pair(B, v, r);
      B.col(r) += -cu * B.col(v) + cv * B.col(u);
    }
    as.push_back(u);
    bs.push_back(v);
  }
  Mat C(n, n);
  const Eigen::Index g = n / 2;
  for (Eigen::Index i = 0; i < g; ++i) {
    C.col(i) = B.col(as[static_cast<std::size_t>(i)]);
    C.col(g + i) = B.col(bs[static_cast<std::size_t>(i)]);
  }
  if (C.cwiseAbs().maxCoeff() > std::numeric_limits<int>::max() / 4) throw NumericalError(bug);
  const Eigen::MatrixXi Ci = C.cast<int>();
  if (Ci.transpose() * W * Ci != standardSymplectic(static_cast<int>(g))) throw NumericalError(bug);
  return Ci;
}

}  // namespace conformod
