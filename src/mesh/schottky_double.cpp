#include "conformod/mesh/schottky_double.h"

#include <array>
#include <cmath>

#include "conformod/errors.h"

namespace conformod {
namespace {

/// Faces with the length of each halfedge k (corner k to corner k + 1).
struct CornerLengthMesh {
  std::vector<std::array<int, 3>> faces;
  std::vector<std::array<double, 3>> lengths;
  std::vector<Eigen::Vector3d> positions;
  int nVertices = 0;

  Eigen::MatrixX3i faceMatrix() const {
    Eigen::MatrixX3i F(static_cast<Eigen::Index>(faces.size()), 3);
    for (std::size_t f = 0; f < faces.size(); ++f)
      for (int k = 0; k < 3; ++k) F(static_cast<Eigen::Index>(f), k) = faces[f][k];
    return F;
  }
  /// Replaces face f (halfedge k = a→b, opposite corner x) by (a, m, x) and (m, b, x).
  void splitFace(int f, int k, int m) {
    const std::array<int, 3> c = faces[f];
    const std::array<double, 3> l = lengths[f];
    const int a = c[k], b = c[(k + 1) % 3], x = c[(k + 2) % 3];
    const double ab = l[k], bx = l[(k + 1) % 3], xa = l[(k + 2) % 3];
    const double mx = std::sqrt(std::max(0.0, (xa * xa + bx * bx) / 2 - ab * ab / 4));  // Apollonius
    faces[f] = {a, m, x};
    lengths[f] = {ab / 2, mx, xa};
    faces.push_back({m, b, x});
    lengths.push_back({ab / 2, bx, mx});
  }
};

/// Splits every interior edge whose two ends are boundary vertices (rounds of edges in distinct faces).
int splitBoundaryChords(CornerLengthMesh& mesh) {
  int split = 0;
  for (;;) {
    const SurfaceMesh conn(mesh.faceMatrix(), mesh.nVertices);
    std::vector<char> touched(mesh.faces.size(), 0);
    int round = 0;
    for (int e = 0; e < conn.nEdges(); ++e) {
      const int h = conn.edgeHalfedge(e), t = conn.twin(h);
      if (conn.isBoundaryEdge(e) || !conn.isBoundaryVertex(conn.tailVertex(h)) ||
          !conn.isBoundaryVertex(conn.tipVertex(h)) || touched[h / 3] || touched[t / 3])
        continue;
      touched[h / 3] = touched[t / 3] = 1;
      const int m = mesh.nVertices++;
      if (!mesh.positions.empty())
        mesh.positions.push_back((mesh.positions[conn.tailVertex(h)] + mesh.positions[conn.tipVertex(h)]) / 2);
      mesh.splitFace(h / 3, h % 3, m);
      mesh.splitFace(t / 3, t % 3, m);
      ++round;
    }
    if (round == 0) return split;
    split += round;
  }
}

}  // namespace

SchottkyDouble schottkyDouble(const SurfaceMesh& conn, const Eigen::VectorXd& lengths, const Eigen::MatrixX3d* V) {
  if (conn.boundaryLoops().empty()) throw TopologyError("the Schottky double needs a surface with boundary");
  if (lengths.size() != conn.nEdges()) throw InvalidRequestError("Schottky double: one length per edge is needed");
  CornerLengthMesh mesh;
  mesh.nVertices = conn.nVertices();
  for (int f = 0; f < conn.nFaces(); ++f) {
    mesh.faces.push_back({conn.faces()(f, 0), conn.faces()(f, 1), conn.faces()(f, 2)});
    mesh.lengths.push_back({lengths[conn.edge(3 * f)], lengths[conn.edge(3 * f + 1)], lengths[conn.edge(3 * f + 2)]});
  }
  if (V)
    for (Eigen::Index v = 0; v < V->rows(); ++v) mesh.positions.push_back(V->row(v).transpose());
  SchottkyDouble d;
  d.loops = static_cast<int>(conn.boundaryLoops().size());
  d.genus = (2 - d.loops - conn.eulerCharacteristic()) / 2;
  d.splitEdges = splitBoundaryChords(mesh);
  const SurfaceMesh split(mesh.faceMatrix(), mesh.nVertices);
  const int nS = split.nVertices();
  d.source.resize(static_cast<std::size_t>(nS));
  std::vector<int> copy(static_cast<std::size_t>(nS));
  for (int v = 0; v < nS; ++v) {
    d.source[v] = v;
    copy[v] = v;
    if (split.isBoundaryVertex(v)) continue;
    copy[v] = static_cast<int>(d.source.size());
    d.source.push_back(v);
  }
  d.nVertices = static_cast<int>(d.source.size());
  d.mirror.resize(d.source.size());
  d.mirrored.assign(d.source.size(), 0);
  for (int v = 0; v < nS; ++v) {
    d.mirror[v] = copy[v];
    d.mirror[copy[v]] = v;
    if (copy[v] != v) d.mirrored[copy[v]] = 1;
  }
  const int nF = split.nFaces();
  d.F.resize(2 * nF, 3);
  std::vector<std::array<double, 3>> cornerLength(2 * static_cast<std::size_t>(nF));
  for (int f = 0; f < nF; ++f) {
    const auto& c = mesh.faces[f];
    const auto& l = mesh.lengths[f];
    d.F.row(f) << c[0], c[1], c[2];
    d.F.row(nF + f) << copy[c[0]], copy[c[2]], copy[c[1]];  // reversed: halfedges c0→c2, c2→c1, c1→c0
    cornerLength[f] = l;
    cornerLength[nF + f] = {l[2], l[1], l[0]};
  }
  const SurfaceMesh doubled(d.F, d.nVertices);
  d.lengths.resize(doubled.nEdges());
  for (int h = 0; h < doubled.nInteriorHalfedges(); ++h) d.lengths[doubled.edge(h)] = cornerLength[h / 3][h % 3];
  if (V) {
    d.sourcePositions.resize(nS, 3);
    for (int v = 0; v < nS; ++v) d.sourcePositions.row(v) = mesh.positions[v].transpose();
  }
  return d;
}

}  // namespace conformod
