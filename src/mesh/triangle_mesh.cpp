#include "conformod/mesh/triangle_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <span>

#include "conformod/errors.h"
#include "conformod/mesh/surface_mesh.h"
#include "halfedge_order.h"

namespace conformod {
namespace {

std::string count(long long n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

/// Flips faces so that each component is consistently oriented (majority orientation kept).
/// Returns the number of faces flipped. Throws on non-manifold edges and non-orientable components.
/// `names` gives the input id of each vertex and `faceNames` the input face of each triangle (for messages).
int orientConsistently(Eigen::MatrixX3i& F, int nVertices, const std::vector<int>& names,
                       const std::vector<int>& faceNames) {
  const int nF = static_cast<int>(F.rows());
  // Halfedges sorted by undirected edge: the faces sharing an edge become neighbours in this list.
  const std::vector<int> order = detail::halfedgesByEdge(F, nVertices);
  auto edgeKey = [&](int h) {
    const long long a = F(h / 3, h % 3), b = F(h / 3, (h % 3 + 1) % 3);
    return std::min(a, b) * nVertices + std::max(a, b);
  };
  std::vector<int> across(3 * static_cast<std::size_t>(nF), -1);  // halfedge -> halfedge of the other face
  for (std::size_t i = 0; i < order.size();) {
    const long long edge = edgeKey(order[i]);
    std::size_t j = i;
    while (j < order.size() && edgeKey(order[j]) == edge) ++j;
    if (j - i > 2) {
      // The commonest cause in real files is a face listed twice: name it.
      auto sortedFace = [&](int h) {
        std::array<int, 3> t{F(h / 3, 0), F(h / 3, 1), F(h / 3, 2)};
        std::sort(t.begin(), t.end());
        return t;
      };
      for (std::size_t x = i; x < j; ++x)
        for (std::size_t y = x + 1; y < j; ++y)
          if (sortedFace(order[x]) == sortedFace(order[y])) {
            const int f = order[x] / 3, g = order[y] / 3;
            throw InvalidInputError("faces " + std::to_string(faceNames[std::min(f, g)]) + " and " +
                                    std::to_string(faceNames[std::max(f, g)]) + " are the same triangle (vertices " +
                                    std::to_string(names[F(f, 0)]) + ", " + std::to_string(names[F(f, 1)]) + ", " +
                                    std::to_string(names[F(f, 2)]) + "): duplicate face");
          }
      const long long a = edge / nVertices, b = edge % nVertices;
      throw InvalidInputError("non-manifold edge (" + std::to_string(names[a]) + ", " + std::to_string(names[b]) +
                              ") is shared by " + std::to_string(j - i) + " faces");
    }
    if (j - i == 2) {
      across[order[i]] = order[i + 1];
      across[order[i + 1]] = order[i];
    }
    i = j;
  }
  std::vector<signed char> flip(nF, -1);
  int flipped = 0;
  std::vector<int> component, queue;
  for (int seed = 0; seed < nF; ++seed) {
    if (flip[seed] >= 0) continue;
    component.clear();
    queue.assign(1, seed);
    flip[seed] = 0;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int f = queue[q];
      component.push_back(f);
      for (int k = 0; k < 3; ++k) {
        const int hk = across[3 * f + k];
        if (hk < 0) continue;
        const int g = hk / 3, a = F(f, k);
        // The same direction in both faces means exactly one of them must flip.
        const bool sameDirection = F(g, hk % 3) == a;
        const signed char want = static_cast<signed char>(flip[f] ^ (sameDirection ? 1 : 0));
        if (flip[g] < 0) {
          flip[g] = want;
          queue.push_back(g);
        } else if (flip[g] != want) {
          throw InvalidInputError("surface is not orientable (Moebius-like) near edge (" + std::to_string(names[a]) +
                                  ", " + std::to_string(names[F(f, (k + 1) % 3)]) + ")");
        }
      }
    }
    long long nFlip = 0;
    for (int f : component) nFlip += flip[f];
    const bool invert = 2 * nFlip > static_cast<long long>(component.size());
    for (int f : component)
      if ((flip[f] != 0) != invert) {
        std::swap(F(f, 1), F(f, 2));
        ++flipped;
      }
  }
  return flipped;
}

}  // namespace

int TriangleMesh::internalFromInput(long long id) const {
  if (id < 0 || id >= nInputVertices)
    throw InvalidRequestError("vertex " + std::to_string(id) + " does not exist (the mesh has " +
                              std::to_string(nInputVertices) + " vertices, ids 0.." +
                              std::to_string(nInputVertices - 1) + ")");
  const int v = internalVertex[static_cast<std::size_t>(id)];
  if (v < 0) throw InvalidRequestError("vertex " + std::to_string(id) + " is not used by any face");
  return v;
}

namespace {

/// For each point, the smallest id of a point with exactly the same coordinates (itself if none):
/// an open-addressing hash on the coordinates' bits, +0.0 and -0.0 being the same value.
std::vector<int> weldRepresentatives(const Eigen::MatrixX3d& P) {
  const int n = static_cast<int>(P.rows());
  auto bits = [&](int i, int c) {
    const double x = P(i, c) == 0.0 ? 0.0 : P(i, c);
    std::uint64_t b;
    std::memcpy(&b, &x, sizeof b);
    return b;
  };
  auto hash = [&](int i) {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (int c = 0; c < 3; ++c) h = (h ^ bits(i, c)) * 0xFF51AFD7ED558CCDull, h ^= h >> 32;
    return h;
  };
  std::size_t capacity = 16;
  while (capacity < 2 * static_cast<std::size_t>(n)) capacity *= 2;
  std::vector<int> slot(capacity, -1);
  std::vector<int> representative(n);
  for (int i = 0; i < n; ++i) {  // ascending ids: the first point seen at a position is the smallest
    std::size_t s = hash(i) & (capacity - 1);
    while (slot[s] >= 0 && P.row(slot[s]) != P.row(i)) s = (s + 1) & (capacity - 1);
    if (slot[s] < 0) slot[s] = i;
    representative[i] = slot[s];
  }
  return representative;
}

}  // namespace

TriangleMesh cleanPolygonSoup(const PolygonSoup& soup, std::optional<SurfaceMesh>* connectivity) {
  const int nIn = static_cast<int>(soup.points.rows());
  if (nIn == 0 || soup.nPolygons() == 0) throw InvalidInputError("mesh has no vertices or no faces");
  for (int i = 0; i < nIn; ++i)
    if (!soup.points.row(i).allFinite())
      throw InvalidInputError("vertex " + std::to_string(i) + " has a non-finite coordinate (NaN or Inf)");

  TriangleMesh mesh;
  mesh.nInputVertices = nIn;
  mesh.nInputFaces = static_cast<int>(soup.nPolygons());

  // Weld exactly coincident points onto the smallest input id.
  const std::vector<int> representative = weldRepresentatives(soup.points);

  // Triangulate (fan), validating each polygon.
  std::vector<std::array<int, 3>> tris;
  std::vector<int> triFace;  // input face of each triangle, for messages
  tris.reserve(soup.nPolygons());
  triFace.reserve(soup.nPolygons());
  int nPolygons = 0;
  std::vector<int> reps;
  for (std::size_t f = 0; f < soup.nPolygons(); ++f) {
    const std::span<const int> poly = soup.polygon(f);
    if (poly.size() < 3) throw InvalidInputError("face " + std::to_string(f) + " has fewer than 3 vertices");
    for (int idx : poly)
      if (idx < 0 || idx >= nIn)
        throw InvalidInputError("face " + std::to_string(f) + " references vertex " + std::to_string(idx) +
                                " but the mesh has only " + std::to_string(nIn) + " vertices");
    reps.clear();
    for (int idx : poly) reps.push_back(representative[idx]);
    for (std::size_t i = 0; i < poly.size(); ++i)
      for (std::size_t j = i + 1; j < poly.size(); ++j)
        if (reps[i] == reps[j]) {
          const bool merged = poly[i] != poly[j];
          throw InvalidInputError("face " + std::to_string(f) + " is degenerate: it uses vertex " +
                                  std::to_string(poly[i]) + (merged ? " and its exact duplicate " + std::to_string(poly[j])
                                                                    : std::string(" twice")));
        }
    if (poly.size() > 3) ++nPolygons;
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      tris.push_back({reps[0], reps[k], reps[k + 1]});
      triFace.push_back(static_cast<int>(f));
    }
  }

  // Compact: referenced representatives only.
  mesh.internalVertex.assign(nIn, -1);
  std::vector<int> compact(nIn, -1);
  for (const auto& t : tris)
    for (int v : t)
      if (compact[v] < 0) compact[v] = 0;
  int nV = 0;
  for (int v = 0; v < nIn; ++v)
    if (compact[v] == 0) {
      compact[v] = nV++;
      mesh.inputVertex.push_back(v);
    }
  int nMerged = 0, nDropped = 0;
  for (int v = 0; v < nIn; ++v) {
    const int r = representative[v];
    mesh.internalVertex[v] = compact[r];
    if (compact[r] < 0) ++nDropped;
    else if (r != v) ++nMerged;
  }
  mesh.V.resize(nV, 3);
  for (int i = 0; i < nV; ++i) mesh.V.row(i) = soup.points.row(mesh.inputVertex[i]);
  mesh.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t f = 0; f < tris.size(); ++f)
    for (int k = 0; k < 3; ++k) mesh.F(static_cast<Eigen::Index>(f), k) = compact[tris[f][k]];

  // Degenerate (zero-area) triangles make cotan weights undefined: refuse them.
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const double twiceArea = (b - a).cross(c - a).norm();
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    if (!(twiceArea > 1e-14 * longest2)) {
      // Name the input face (not the triangle: polygons were split) and the vertices as the file lists them.
      const int face = triFace[static_cast<std::size_t>(f)];
      const std::span<const int> poly = soup.polygon(static_cast<std::size_t>(face));
      std::string ids;
      for (std::size_t k = 0; k < poly.size(); ++k) ids += (k ? ", " : "") + std::to_string(poly[k]);
      throw InvalidInputError("face " + std::to_string(face) + " (vertices " + ids + ") is degenerate (zero area)" +
                              (poly.size() > 3 ? " or splits into a zero-area triangle" : ""));
    }
  }

  const int nFlipped = orientConsistently(mesh.F, nV, mesh.inputVertex, triFace);
  SurfaceMesh conn(mesh.F, nV, &mesh.inputVertex);  // also checks vertex-manifoldness
  if (connectivity) connectivity->emplace(std::move(conn));

  if (nPolygons > 0) mesh.repairs.push_back("triangulated " + count(nPolygons, "polygon", "polygons") + " with more than 3 sides");
  if (nDropped > 0) mesh.repairs.push_back("dropped " + count(nDropped, "unreferenced vertex", "unreferenced vertices"));
  if (nMerged > 0) mesh.repairs.push_back("merged " + count(nMerged, "exactly duplicated vertex", "exactly duplicated vertices"));
  if (nFlipped > 0) mesh.repairs.push_back("flipped " + count(nFlipped, "face", "faces") + " to orient the surface consistently");
  return mesh;
}

TriangleMesh loadTriangleMesh(const std::string& path, std::optional<SurfaceMesh>* connectivity) {
  return cleanPolygonSoup(readPolygonSoup(path), connectivity);
}

TriangleMesh triangleMeshFromArrays(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  PolygonSoup soup;
  soup.points = V;
  for (Eigen::Index f = 0; f < F.rows(); ++f) soup.addPolygon(std::array<int, 3>{F(f, 0), F(f, 1), F(f, 2)});
  return cleanPolygonSoup(soup);
}

}  // namespace conformod
