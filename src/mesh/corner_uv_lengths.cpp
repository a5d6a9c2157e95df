#include "conformod/mesh/corner_uv_lengths.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"
#include "reader_tokens.h"

namespace conformod {
namespace {

constexpr double kUvLengthTolerance = 1e-9;

void requirePositiveLength(const std::string& what, int u, int w, double length) {
  if (!(length > 0) || !std::isfinite(length))
    throw InvalidInputError(what + ": edge " + std::to_string(u) + "-" + std::to_string(w) + " has uv length 0");
}

/// `known` (< 0: none yet) and `length` must agree.
void requireSameLength(const std::string& what, int u, int w, double known, double length) {
  if (known < 0 || std::abs(known - length) <= kUvLengthTolerance * std::max(known, length)) return;
  std::ostringstream m;
  m << what << ": edge " << u << "-" << w << " has uv length " << known << " on one side and " << length
    << " on the other";
  throw InvalidInputError(m.str());
}

long long pairKey(int u, int w) { return (static_cast<long long>(std::min(u, w)) << 32) | std::max(u, w); }

}  // namespace

Eigen::VectorXd lengthsFromCornerUv(const SurfaceMesh& conn, const Eigen::MatrixX2d& uv, const std::string& what) {
  if (uv.rows() != conn.nInteriorHalfedges()) throw InvalidInputError(what + ": one uv pair per face corner is needed");
  Eigen::VectorXd l = Eigen::VectorXd::Constant(conn.nEdges(), -1);
  for (int h = 0; h < conn.nInteriorHalfedges(); ++h) {
    const int f = h / 3, k = h % 3;
    const double len = (uv.row(3 * f + (k + 1) % 3) - uv.row(h)).norm();
    const int u = conn.tailVertex(h), w = conn.tipVertex(h);
    requirePositiveLength(what, u, w, len);
    requireSameLength(what, u, w, l[conn.edge(h)], len);
    l[conn.edge(h)] = len;
  }
  return l;
}

void writeCornerUvObj(const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                      const Eigen::MatrixX2d& cornerUv) {
  std::ostringstream s;
  s.precision(17);
  s << "# written by conformod: per-corner texture coordinates define the metric (lengths_from uv)\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) s << "v " << V(i, 0) << ' ' << V(i, 1) << ' ' << V(i, 2) << '\n';
  for (Eigen::Index i = 0; i < cornerUv.rows(); ++i) s << "vt " << cornerUv(i, 0) << ' ' << cornerUv(i, 1) << '\n';
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    s << "f " << F(f, 0) + 1 << '/' << 3 * f + 1 << ' ' << F(f, 1) + 1 << '/' << 3 * f + 2 << ' ' << F(f, 2) + 1 << '/'
      << 3 * f + 3 << '\n';
  writeFileAtomically(path, s.str());
}

Eigen::VectorXd objCornerUvLengths(const std::string& path, const TriangleMesh& mesh, const SurfaceMesh& conn) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InvalidInputError(path + ": cannot open the file for its texture coordinates");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<Eigen::Vector2d> vt;
  long long nV = 0;
  std::unordered_map<long long, double> lengths;  // per pair of internal vertices
  detail::Lines lines{text};
  std::string_view line, token;
  auto fail = [&](const std::string& what) {
    throw InvalidInputError(path + ":" + std::to_string(lines.number) + ": " + what);
  };
  while (lines.next(line)) {
    detail::Tokens t{line};
    if (!t.next(token)) continue;
    if (token == "v") ++nV;
    if (token == "vt") {
      Eigen::Vector2d p;
      for (int c = 0; c < 2; ++c)
        if (!t.next(token) || !detail::parseDouble(token, p[c])) fail("texture coordinate is not two numbers");
      vt.push_back(p);
    }
    if (token != "f") continue;
    std::vector<std::pair<int, Eigen::Vector2d>> corners;  // internal vertex, uv
    while (t.next(token)) {
      const std::size_t slash = token.find('/');
      long long v = 0, k = 0;
      if (slash == std::string_view::npos || !detail::parseInteger(token.substr(0, slash), v) ||
          !detail::parseInteger(token.substr(slash + 1, token.find('/', slash + 1) - slash - 1), k))
        fail("lengths from the texture coordinates need v/vt indices at every face corner");
      v = v < 0 ? nV + v : v - 1;
      k = k < 0 ? static_cast<long long>(vt.size()) + k : k - 1;
      if (k < 0 || k >= static_cast<long long>(vt.size()) || v < 0 || v >= mesh.nInputVertices)
        fail("face corner index out of range");
      const int internal = mesh.internalVertex[static_cast<std::size_t>(v)];
      if (internal >= 0) corners.emplace_back(internal, vt[static_cast<std::size_t>(k)]);
    }
    for (std::size_t i = 0; i < corners.size(); ++i)
      for (std::size_t j = i + 1; j < corners.size(); ++j) {
        const int u = corners[i].first, w = corners[j].first;
        const int inU = mesh.inputVertex[static_cast<std::size_t>(u)], inW = mesh.inputVertex[static_cast<std::size_t>(w)];
        const double len = (corners[i].second - corners[j].second).norm();
        requirePositiveLength(path, inU, inW, len);
        auto [it, fresh] = lengths.emplace(pairKey(u, w), len);
        if (!fresh) requireSameLength(path, inU, inW, it->second, len);
      }
  }
  Eigen::VectorXd l(conn.nEdges());
  for (int e = 0; e < conn.nEdges(); ++e) {
    const int h = conn.edgeHalfedge(e);
    const auto it = lengths.find(pairKey(conn.tailVertex(h), conn.tipVertex(h)));
    if (it == lengths.end())
      throw InvalidInputError(path + ": edge " + std::to_string(mesh.inputVertex[conn.tailVertex(h)]) + "-" +
                              std::to_string(mesh.inputVertex[conn.tipVertex(h)]) + " has no texture coordinates");
    l[e] = it->second;
  }
  return l;
}

}  // namespace conformod
