// STL, ASCII or binary (told apart by the size the binary header implies, as binary headers often start with
// "solid" too). STL has no indices: exactly equal corner coordinates are welded here (cleanPolygonSoup re-checks
// that welding with its manifold guard).

#include <cctype>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "mesh_readers.h"
#include "reader_tokens.h"

namespace conformod::detail {
namespace {

/// Welds exactly equal points (ids in order of first appearance). `corners` holds 3 points per triangle.
template <typename Real>
PolygonSoup weldTriangles(const std::vector<Real>& corners) {
  const std::size_t n = corners.size() / 3;
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  auto less = [&](std::size_t a, std::size_t b) {
    for (std::size_t c = 0; c < 3; ++c)
      if (corners[3 * a + c] != corners[3 * b + c]) return corners[3 * a + c] < corners[3 * b + c];
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::uint32_t> first(n);  // the first corner with the same position
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = order[i], p = i > 0 ? order[i - 1] : c;
    const bool same = i > 0 && corners[3 * c] == corners[3 * p] && corners[3 * c + 1] == corners[3 * p + 1] &&
                      corners[3 * c + 2] == corners[3 * p + 2];
    first[c] = same ? first[p] : static_cast<std::uint32_t>(c);
  }
  std::vector<int> id(n, -1);
  std::vector<double> coords;
  for (std::size_t c = 0; c < n; ++c) {
    if (first[c] == c) {
      id[c] = static_cast<int>(coords.size() / 3);
      for (int k = 0; k < 3; ++k) coords.push_back(corners[3 * c + k]);
    } else {
      id[c] = id[first[c]];
    }
  }
  PolygonSoup soup;
  soup.weldedByCoordinates = true;
  soup.indices = std::move(id);
  soup.offsets.reserve(n / 3 + 1);
  for (std::size_t t = 1; t <= n / 3; ++t) soup.offsets.push_back(3 * t);
  return withPoints(std::move(soup), coords);
}

template <typename Real>
void requireFiniteCorner(const Failer& fail, const Real* p, long long triangle) {
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    fail("triangle " + str(triangle) + " has a non-finite coordinate (NaN or Inf)");
}

PolygonSoup readBinaryStl(const Failer& fail, std::string_view data) {
  if (data.size() < 84) fail("too short for a binary STL file (" + str(static_cast<long long>(data.size())) +
                             " bytes, the header alone is 84) and not an ASCII STL file");
  const long long n = fromLittleEndian<std::uint32_t>(data.data() + 80);
  const long long expected = 84 + 50 * n;
  if (expected > static_cast<long long>(data.size()))
    fail("binary STL header claims " + str(n) + " triangles (" + str(expected) + " bytes) but the file has " +
         str(static_cast<long long>(data.size())) + " bytes (truncated or corrupt)");
  if (n > kMaxCount / 3) fail("too many triangles");
  std::vector<float> corners(static_cast<std::size_t>(9 * n));
  for (long long t = 0; t < n; ++t) {
    const char* p = data.data() + 84 + 50 * t + 12;  // skip the normal
    for (int k = 0; k < 9; ++k) corners[static_cast<std::size_t>(9 * t + k)] = fromLittleEndian<float>(p + 4 * k);
    for (int k = 0; k < 3; ++k) requireFiniteCorner(fail, &corners[static_cast<std::size_t>(9 * t + 3 * k)], t);
  }
  if (n == 0) fail("file contains no faces");
  return weldTriangles(corners);
}

PolygonSoup readAsciiStl(const Failer& fail, std::string_view text) {
  Lines lines{text};
  std::string_view line, token;
  std::vector<double> corners;
  enum class State { Outside, Solid, Facet } state = State::Outside;
  int nCorners = 0;
  long long facetLine = 0;
  while (lines.next(line)) {
    Tokens t{line};
    if (!t.next(token)) continue;
    switch (state) {
      case State::Outside:
        if (token != "solid") fail.at(lines.number, "expected 'solid', found " + quoted(token));
        state = State::Solid;
        break;
      case State::Solid:
        if (token == "endsolid") {
          state = State::Outside;
        } else if (token == "facet") {
          state = State::Facet;
          nCorners = 0;
          facetLine = lines.number;
        } else {
          fail.at(lines.number, "expected 'facet' or 'endsolid', found " + quoted(token));
        }
        break;
      case State::Facet:
        if (token == "vertex") {
          if (nCorners == 3) fail.at(lines.number, "facet has more than 3 vertices; only triangles are supported");
          double p[3];
          for (double& x : p)
            if (!t.next(token) || !parseDouble(token, x)) fail.at(lines.number, "vertex needs 3 numeric coordinates");
          const long long triangle = static_cast<long long>(corners.size() / 9);
          requireFiniteCorner(fail, p, triangle);
          corners.insert(corners.end(), p, p + 3);
          ++nCorners;
        } else if (token == "endfacet") {
          if (nCorners != 3)
            fail.at(lines.number, "facet has " + str(nCorners) + " vertices; only triangles are supported");
          state = State::Solid;
        } else if (token != "outer" && token != "endloop") {
          fail.at(lines.number, "unexpected " + quoted(token) + " inside a facet");
        }
        break;
    }
  }
  if (state == State::Facet) fail("file ends inside the facet that starts on line " + str(facetLine) + " (truncated?)");
  if (state == State::Solid) fail("file ends without 'endsolid' (truncated?)");
  if (corners.empty()) fail("file contains no faces");
  if (static_cast<long long>(corners.size() / 3) > kMaxCount) fail("too many triangles");
  return weldTriangles(corners);
}

}  // namespace

PolygonSoup readStl(const Failer& fail, std::string_view data) {
  // Binary if the size matches the triangle count (binary headers often start with "solid" too).
  if (data.size() >= 84) {
    const long long n = fromLittleEndian<std::uint32_t>(data.data() + 80);
    if (84 + 50 * n == static_cast<long long>(data.size())) return readBinaryStl(fail, data);
  }
  std::size_t start = 0;
  while (start < data.size() && std::isspace(static_cast<unsigned char>(data[start]))) ++start;
  const std::string_view head = data.substr(start, 6);
  const bool binaryBytes = data.substr(0, 1024).find('\0') != std::string_view::npos;
  if (head.substr(0, 5) == "solid" && (head.size() == 5 || std::isspace(static_cast<unsigned char>(head[5]))) &&
      !binaryBytes)
    return readAsciiStl(fail, data);
  return readBinaryStl(fail, data);
}

}  // namespace conformod::detail
