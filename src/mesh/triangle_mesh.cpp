#include "conformod/mesh/triangle_mesh.h"
#include "conformod/mesh/load_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <span>

#include "conformod/errors.h"
#include "conformod/mesh/surface_mesh.h"
#include "exact_weld.h"
#include "halfedge_order.h"
#include "huge_pages.h"
#include "id_list.h"
#include "polygon_triangulation.h"
#include "union_find.h"

namespace conformod {
namespace {

std::string count(long long n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

/// Flips faces so that each component is consistently oriented (majority orientation kept).
/// Returns the number of faces flipped. Throws on non-manifold edges and non-orientable components.
/// `names` gives the input id of each vertex and `faceNames` the input face of each triangle (for messages).
/// `order` receives the halfedges of the oriented F sorted by undirected edge (detail::halfedgesByEdge) and `across`
/// each halfedge's twin (-1 on the boundary), which SurfaceMesh then need not find again.
int orientConsistently(Eigen::MatrixX3i& F, int nVertices, const std::vector<int>& names,
                       const std::vector<int>& faceNames, std::vector<int>& order, std::vector<int>& across) {
  const int nF = static_cast<int>(F.rows());
  // Halfedges sorted by undirected edge: the faces sharing an edge become neighbours in this list.
  order = detail::halfedgesByEdge(F, nVertices);
  auto edgeKey = [&](int h) {
    const long long a = F(h / 3, h % 3), b = F(h / 3, (h % 3 + 1) % 3);
    return std::min(a, b) * nVertices + std::max(a, b);
  };
  detail::assignWithHugePages(across, 3 * static_cast<std::size_t>(nF), -1);  // halfedge -> the other face's
  for (std::size_t i = 0; i < order.size();) {
    const long long edge = edgeKey(order[i]);
    std::size_t j = i;
    while (j < order.size() && edgeKey(order[j]) == edge) ++j;
    if (j - i > 2) {
      // The commonest cause in real files is a face listed twice: name it (sorting the k faces, not k² pairs).
      auto sortedFace = [&](int h) {
        std::array<int, 3> t{F(h / 3, 0), F(h / 3, 1), F(h / 3, 2)};
        std::sort(t.begin(), t.end());
        return t;
      };
      std::vector<std::pair<std::array<int, 3>, int>> faces;
      for (std::size_t x = i; x < j; ++x) faces.emplace_back(sortedFace(order[x]), order[x] / 3);
      std::sort(faces.begin(), faces.end());
      for (std::size_t x = 0; x + 1 < faces.size(); ++x)
        if (faces[x].first == faces[x + 1].first) {
          const int f = faces[x].second, g = faces[x + 1].second;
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
    for (int f : component) {
      flip[f] = (flip[f] != 0) != invert;
      if (flip[f]) {
        std::swap(F(f, 1), F(f, 2));
        ++flipped;
      }
    }
  }
  if (flipped > 0) {  // flipping face f turns its halfedge 3f+k into 3f+2-k; an edge's two stay in id order
    auto renamed = [&](int h) { return h >= 0 && flip[h / 3] ? h + 2 - 2 * (h % 3) : h; };
    for (int& h : order) h = renamed(h);
    for (int& h : across) h = renamed(h);
    for (int f = 0; f < nF; ++f)
      if (flip[f]) std::swap(across[3 * f], across[3 * f + 2]);
    for (std::size_t i = 0; i + 1 < order.size(); ++i)
      if (across[order[i]] == order[i + 1] && order[i] > order[i + 1]) std::swap(order[i], order[i + 1]);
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

/// Centre and size of the bounding box of the points in use; the size is the diagonal, computed without
/// overflow or underflow for any finite coordinates.
void boundingBox(const Eigen::MatrixX3d& P, const std::vector<char>& used, Eigen::RowVector3d& centre, double& size) {
  Eigen::RowVector3d lo = Eigen::RowVector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    if (used[static_cast<std::size_t>(i)]) lo = lo.cwiseMin(P.row(i)), hi = hi.cwiseMax(P.row(i));
  centre = lo / 2 + hi / 2;
  const Eigen::RowVector3d extent = hi / 2 - lo / 2;  // half extents: finite for finite coordinates
  const double m = extent.cwiseAbs().maxCoeff();
  size = m > 0 ? 2 * m * (extent / m).norm() : 0;
}

std::string coincide(int a, int b) {
  return "vertex " + std::to_string(a) + " and its exact duplicate " + std::to_string(b) + " are at the same point";
}

}  // namespace

WeldMode weldModeFromString(const std::string& text) {
  if (text == "none") return WeldMode::None;
  if (text == "exact") return WeldMode::Exact;
  throw invalidValue({"weld", text}, "takes 'none' or 'exact'");
}

TriangleMesh normalizedMesh(const TriangleMesh& mesh) {
  TriangleMesh out = mesh;
  Eigen::RowVector3d centre;
  double size = 0;
  boundingBox(mesh.V, std::vector<char>(static_cast<std::size_t>(mesh.V.rows()), 1), centre, size);
  if (!(size > 0) || !std::isfinite(size)) return out;
  out.V = ((mesh.V.rowwise() - centre) / size).eval();
  out.lengthUnit = mesh.lengthUnit * size;
  return out;
}

namespace {

/// Points and polygons as the file has them: finite coordinates, indices in range, no vertex twice in a polygon.
/// Returns which points the polygons use (1) and which they do not (0).
std::vector<char> checkedPolygons(const PolygonSoup& soup) {
  const int nIn = static_cast<int>(soup.points.rows());
  if (nIn == 0 || soup.nPolygons() == 0) throw InvalidInputError("mesh has no vertices or no faces");
  for (int i = 0; i < nIn; ++i)
    if (!soup.points.row(i).allFinite())
      throw InvalidInputError("vertex " + std::to_string(i) + " has a non-finite coordinate (NaN or Inf)");
  std::vector<char> used(nIn, 0);
  for (std::size_t f = 0; f < soup.nPolygons(); ++f) {
    const std::span<const int> poly = soup.polygon(f);
    if (poly.size() < 3) throw InvalidInputError("face " + std::to_string(f) + " has fewer than 3 vertices");
    for (int idx : poly) {
      if (idx < 0 || idx >= nIn)
        throw InvalidInputError("face " + std::to_string(f) + " references vertex " + std::to_string(idx) +
                                " but the mesh has only " + std::to_string(nIn) + " vertices");
      if (used[idx] == 2)
        throw InvalidInputError("face " + std::to_string(f) + " is degenerate: it uses vertex " + std::to_string(idx) +
                                " twice");
      used[idx] = 2;
    }
    for (int idx : poly) used[idx] = 1;
  }
  return used;
}

/// Counts, in a warning, the used points that exactly repeat another one (kept apart: the faces say so).
void noteExactDuplicates(const std::vector<char>& used, const std::vector<int>& position,
                         std::vector<std::string>& warnings) {
  std::vector<int> inUse(used.size(), 0);
  long long duplicates = 0;
  for (std::size_t v = 0; v < used.size(); ++v)
    if (used[v] && inUse[position[v]]++ > 0) ++duplicates;
  if (duplicates > 0)
    warnings.push_back(std::to_string(duplicates) + (duplicates == 1 ? " vertex is an exact duplicate" : " vertices are exact duplicates") +
                       " of another vertex (same coordinates); kept distinct as the faces connect them "
                       "(weld 'exact' merges them where the surface stays a manifold)");
}

/// For each of the file's n points, a representative of its connected piece (by the triangles).
std::vector<int> componentOfPoint(const std::vector<std::array<int, 3>>& triangles, int n) {
  detail::UnionFind uf(n);
  for (const auto& t : triangles) uf.unite(t[0], t[1]), uf.unite(t[1], t[2]);
  std::vector<int> component(n);
  for (int v = 0; v < n; ++v) component[v] = uf.find(v);
  return component;
}

/// The file's points: one internal vertex per class in use (compact[class]; classOf null: every point its own
/// class). Base vertices are input ids here: numbering each class at its smallest member in use orders the
/// internal ids by input id. Returns the number of internal vertices.
int numberPointClasses(const std::vector<char>& used, const std::vector<int>* classOf, std::vector<int>& compact,
                       TriangleMesh& mesh) {
  int nV = 0;
  const int nIn = static_cast<int>(used.size());
  mesh.inputVertex.reserve(nIn);
  for (int v = 0; v < nIn; ++v) {
    if (!used[v]) continue;
    int& c = compact[classOf ? (*classOf)[v] : v];
    if (c < 0) {
      c = nV++;
      mesh.inputVertex.push_back(v);
    }
    mesh.internalVertex[v] = c;
  }
  return nV;
}

/// STL corners: one internal vertex per weld class in use (compact[class]), named by the smallest input id in it,
/// internal ids in increasing input id. A point split by the manifold guard names two classes; ties keep the
/// order of first use. Returns the number of internal vertices.
int numberCornerClasses(const std::vector<std::array<int, 3>>& cornerTriangles, const std::vector<int>& classOf,
                        const std::vector<int>& name, std::vector<int>& compact, TriangleMesh& mesh) {
  int nV = 0;
  for (const auto& t : cornerTriangles)
    for (int b : t) {
      const int c = classOf[b];
      if (compact[c] < 0) {
        compact[c] = nV++;
        mesh.inputVertex.push_back(name[c]);
      }
    }
  for (std::size_t b = 0; b < name.size(); ++b) {
    const int v = compact[classOf[b]];
    if (v < 0) continue;
    mesh.inputVertex[v] = std::min(mesh.inputVertex[v], name[b]);
    if (mesh.internalVertex[name[b]] < 0) mesh.internalVertex[name[b]] = v;
  }
  std::vector<int> order(nV);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return mesh.inputVertex[a] < mesh.inputVertex[b]; });
  std::vector<int> rank(nV);
  for (int i = 0; i < nV; ++i) rank[order[i]] = i;
  std::vector<int> sortedInput(nV);
  for (int i = 0; i < nV; ++i) sortedInput[i] = mesh.inputVertex[order[i]];
  mesh.inputVertex = std::move(sortedInput);
  for (auto& v : mesh.internalVertex)
    if (v >= 0) v = rank[v];
  for (auto& c : compact)
    if (c >= 0) c = rank[c];
  return nV;
}

/// Degenerate (zero-area) triangles make cotan weights undefined: refuses them, naming the input face (not the
/// triangle: polygons were split) and its vertices as the file lists them. corner(f, k): the normalised position
/// of triangle f's corner k (normalised: no underflow).
template <class Corner>
void refuseDegenerateTriangles(const Eigen::MatrixX3i& F, const PolygonSoup& soup, const std::vector<int>& faceOf,
                               const std::vector<int>& position, Corner&& corner) {
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int face = faceOf[static_cast<std::size_t>(f)];
    const std::span<const int> poly = soup.polygon(static_cast<std::size_t>(face));
    if (F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2))
      throw InvalidInputError("face " + std::to_string(face) + " (vertices " + detail::idList(poly) +
                              ") would repeat a vertex after welding");
    const Eigen::Vector3d a = corner(f, 0), b = corner(f, 1), c = corner(f, 2);
    const double twiceArea = (b - a).cross(c - a).norm();
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    if (twiceArea > 1e-14 * longest2) continue;
    for (std::size_t x = 0; x < poly.size(); ++x)
      for (std::size_t y = x + 1; y < poly.size() && poly.size() <= 16; ++y)
        if (position[poly[x]] == position[poly[y]])
          throw InvalidInputError("face " + std::to_string(face) + " is degenerate: " +
                                  coincide(std::min(poly[x], poly[y]), std::max(poly[x], poly[y])));
    throw InvalidInputError("face " + std::to_string(face) + " (vertices " + detail::idList(poly) +
                            ") is degenerate (zero area)" +
                            (poly.size() > 3 ? " or splits into a zero-area triangle" : ""));
  }
}

/// The repairs the cleaning made, as reported (merges of STL corners are the reader's welding, not a repair).
void noteRepairs(int nTriangulated, int nDropped, long long nMerged, int nFlipped, std::vector<std::string>& repairs) {
  if (nTriangulated > 0)
    repairs.push_back("triangulated " + count(nTriangulated, "polygon", "polygons") + " with more than 3 sides");
  if (nDropped > 0) repairs.push_back("dropped " + count(nDropped, "unreferenced vertex", "unreferenced vertices"));
  if (nMerged > 0)
    repairs.push_back("merged " + count(nMerged, "exactly duplicated vertex", "exactly duplicated vertices"));
  if (nFlipped > 0) repairs.push_back("flipped " + count(nFlipped, "face", "faces") + " to orient the surface consistently");
}

/// Orients the faces consistently and builds the connectivity, which checks vertex-manifoldness; returns the
/// number of faces flipped. `face` (each triangle's polygon) is freed once used. When the file's own connectivity
/// is broken and `weldingMightHelp` (it has exact duplicates kept apart), the error says that welding might help.
int orientAndConnect(TriangleMesh& mesh, int nV, std::vector<int>& face, std::optional<SurfaceMesh>* connectivity,
                     bool weldingMightHelp) {
  try {
    std::vector<int> halfedgeOrder, twins;
    const int nFlipped = orientConsistently(mesh.F, nV, mesh.inputVertex, face, halfedgeOrder, twins);
    detail::freeStorage(face);
    SurfaceMesh conn(mesh.F, nV, &mesh.inputVertex, std::move(halfedgeOrder), std::move(twins));
    if (connectivity) connectivity->emplace(std::move(conn));
    return nFlipped;
  } catch (const InvalidInputError& e) {
    if (!weldingMightHelp) throw;
    throw InvalidInputError(std::string(e.what()) + "; the file has exact duplicate vertices, which it does not "
                            "connect", FieldText{"{} merges them where that keeps a manifold", {{"weld", "exact"}}});
  }
}

/// cleanPolygonSoup; with `release` (the same soup), its polygon lists are freed once the triangles are checked and
/// its points are moved into the mesh if every point becomes the mesh vertex of the same id.
TriangleMesh clean(const PolygonSoup& soup, PolygonSoup* release, std::optional<SurfaceMesh>* connectivity,
                   const CleanOptions& options) {
  const int nIn = static_cast<int>(soup.points.rows());
  std::vector<char> used = checkedPolygons(soup);
  TriangleMesh mesh;
  mesh.nInputVertices = nIn;
  mesh.nInputFaces = static_cast<int>(soup.nPolygons());

  // Normalised positions: nothing below depends on the file's units (1e-150 and 1e150 read like 1).
  Eigen::RowVector3d centre;
  double size = 0;
  boundingBox(soup.points, used, centre, size);
  if (!(size > 0)) throw InvalidInputError("all vertices are at one point (zero area)");
  const detail::NormalisedPoints P{soup.points, centre, size};

  detail::SoupTriangles tri = detail::triangulatePolygons(soup, P);
  std::vector<int> position = weldRepresentatives(soup.points);

  // Base vertices: the file's points, or for STL (welded by the reader) each triangle corner, re-glued here
  // with the manifold guard. Without welding a base vertex is its own class and the file's point of the same id,
  // so the arrays mapping them (name, classOf) are only made when needed: a large file is not copied again.
  const bool corners = soup.weldedByCoordinates;
  const bool welding = corners || options.weld == WeldMode::Exact;
  const int nT = static_cast<int>(tri.triangles.size());
  std::vector<std::array<int, 3>> cornerTriangles;
  std::vector<int> name, classOf;
  if (corners) {
    cornerTriangles.resize(nT);
    name.resize(3 * static_cast<std::size_t>(nT));
    for (int t = 0; t < nT; ++t)
      for (int k = 0; k < 3; ++k) {
        name[3 * t + k] = tri.triangles[t][k];
        cornerTriangles[t][k] = 3 * t + k;
      }
  } else if (welding) {
    name.resize(nIn);
    std::iota(name.begin(), name.end(), 0);
  }
  const std::vector<std::array<int, 3>>& baseTriangles = corners ? cornerTriangles : tri.triangles;
  const std::size_t nBase = corners ? name.size() : static_cast<std::size_t>(nIn);
  auto nameOf = [&](int b) { return corners ? name[b] : b; };
  auto classOfBase = [&](int b) { return welding ? classOf[b] : b; };
  long long nMerged = 0;
  if (welding) {
    // The file's own pieces, which welding must not join.
    const std::vector<int> component = corners ? std::vector<int>() : componentOfPoint(tri.triangles, nIn);
    std::vector<int> basePosition(nBase);
    for (std::size_t b = 0; b < nBase; ++b) basePosition[b] = position[nameOf(static_cast<int>(b))];
    detail::WeldResult weld =
        detail::weldAlongEdges(baseTriangles, basePosition, corners ? nullptr : &component, name);
    classOf = std::move(weld.classOf);
    nMerged = weld.merged;
    for (auto& note : weld.notMerged) mesh.warnings.push_back(std::move(note));
  } else {
    noteExactDuplicates(used, position, mesh.warnings);
  }

  // Compact: one internal vertex per class in use, named by the smallest input id in it, internal ids in
  // increasing input id (so that results do not depend on face order).
  std::vector<int> compact(nBase, -1);
  int nV = 0;
  mesh.internalVertex.assign(nIn, -1);
  if (!corners) nV = numberPointClasses(used, welding ? &classOf : nullptr, compact, mesh);
  else nV = numberCornerClasses(baseTriangles, classOf, name, compact, mesh);
  int nDropped = 0;
  for (int v = 0; v < nIn; ++v) nDropped += mesh.internalVertex[v] < 0;
  // Every point a vertex of the same id: the mesh's positions are the soup's (moved below if it may be released).
  const bool samePoints = !corners && nV == nIn;
  if (!(samePoints && release)) {
    mesh.V.resize(nV, 3);
    detail::adviseHugePages(mesh.V.data(), sizeof(double) * mesh.V.size());
    for (std::size_t b = 0; b < nBase; ++b) {
      const int v = compact[classOfBase(static_cast<int>(b))];
      if (v >= 0) mesh.V.row(v) = soup.points.row(nameOf(static_cast<int>(b)));
    }
  }
  mesh.F.resize(nT, 3);
  detail::adviseHugePages(mesh.F.data(), sizeof(int) * mesh.F.size());
  for (int t = 0; t < nT; ++t)
    for (int k = 0; k < 3; ++k) mesh.F(t, k) = compact[classOfBase(baseTriangles[t][k])];
  detail::freeStorage(compact);
  detail::freeStorage(used);

  refuseDegenerateTriangles(mesh.F, soup, tri.face, position,
                            [&](Eigen::Index f, int k) { return P(nameOf(classOfBase(baseTriangles[f][k]))); });

  // What only the checks above needed goes before the connectivity is built (the peak of memory).
  const int nTriangulated = tri.nTriangulated, nFolded = tri.nFolded, firstFolded = tri.firstFolded;
  detail::freeStorage(tri.triangles);
  detail::freeStorage(cornerTriangles);
  detail::freeStorage(position);
  detail::freeStorage(name);
  detail::freeStorage(classOf);
  if (release) {
    detail::freeStorage(release->indices);
    release->offsets = std::vector<std::size_t>{0};  // a new vector: assigning a list would keep the capacity
    if (samePoints) mesh.V = std::move(release->points);
  }

  const bool weldingMightHelp = !(mesh.warnings.empty() || corners || options.weld == WeldMode::Exact);
  const int nFlipped = orientAndConnect(mesh, nV, tri.face, connectivity, weldingMightHelp);

  noteRepairs(nTriangulated, nDropped, corners ? 0 : nMerged, nFlipped, mesh.repairs);
  if (nFolded > 0)
    mesh.warnings.push_back(count(nFolded, "polygon folds against its", "polygons fold against their") + " best-fit plane in every "
                            "triangulation (first: face " + std::to_string(firstFolded) + "); triangulated with the "
                            "least fold");
  return mesh;
}

}  // namespace

TriangleMesh cleanPolygonSoup(const PolygonSoup& soup, std::optional<SurfaceMesh>* connectivity,
                              const CleanOptions& options) {
  return clean(soup, nullptr, connectivity, options);
}

TriangleMesh cleanPolygonSoupReleasing(PolygonSoup& soup, std::optional<SurfaceMesh>* connectivity,
                                       const CleanOptions& options) {
  return clean(soup, &soup, connectivity, options);
}

TriangleMesh loadTriangleMesh(const std::string& path, std::optional<SurfaceMesh>* connectivity,
                              const CleanOptions& options) {
  LoadedMesh m = loadMesh(path, options);
  if (connectivity) *connectivity = std::move(m.conn);
  return std::move(m.mesh);
}

TriangleMesh triangleMeshFromArrays(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  PolygonSoup soup;
  soup.points = V;
  for (Eigen::Index f = 0; f < F.rows(); ++f) soup.addPolygon(std::array<int, 3>{F(f, 0), F(f, 1), F(f, 2)});
  return cleanPolygonSoup(soup);
}

}  // namespace conformod
