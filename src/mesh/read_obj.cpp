// Wavefront OBJ: "v x y z" points and "f i j k ..." polygons (1-based or negative, relative indices; the
// "/vt/vn" parts of a corner are skipped); other statements are ignored if OBJ defines them, refused if not.

#include <algorithm>
#include <iterator>

#include "huge_pages.h"
#include "mesh_readers.h"
#include "reader_tokens.h"

namespace conformod::detail {
namespace {

bool isIgnoredObjStatement(std::string_view s) {
  static constexpr std::string_view kIgnored[] = {
      "vt", "vn", "vp", "o", "g", "s", "mg", "usemtl", "mtllib", "l", "p", "cstype", "deg", "bmat", "step",
      "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "bevel", "c_interp",
      "d_interp", "lod", "shadow_obj", "trace_obj", "ctech", "stech", "maplib", "usemap", "call", "csh",
      "bsp", "bzp", "cdc", "cdp", "res"};
  return std::find(std::begin(kIgnored), std::end(kIgnored), s) != std::end(kIgnored);
}

/// The number of "v" statements, so that the points are parsed into place (a copy of a million-vertex
/// scan's coordinates costs as much as parsing them).
Eigen::Index countVertexStatements(std::string_view text) {
  Eigen::Index n = 0;
  for (std::size_t pos = 0; pos < text.size();) {
    while (pos < text.size() && isBlank(text[pos])) ++pos;
    if (pos + 1 < text.size() && text[pos] == 'v' && isBlank(text[pos + 1])) ++n;
    pos = text.find('\n', pos);
    if (pos != std::string_view::npos) ++pos;
  }
  return n;
}

}  // namespace

PolygonSoup readObj(const Failer& fail, std::string_view text) {
  PolygonSoup soup;
  soup.points.resize(0, 3);
  long long nV = 0;
  long long maxIndex = -1, maxIndexLine = 0, maxIndexWritten = 0;
  Lines lines{text};
  std::string_view line, token;
  // The buffers are sized after the first line has parsed (so a file wrong from its first line is refused before
  // the rest of it is read): the points exactly, the faces at about two per vertex (a face line has >= 8 bytes).
  auto sizeBuffers = [&](std::size_t rest) {
    soup.points.conservativeResize(nV + countVertexStatements(text.substr(rest)), 3);
    adviseHugePages(soup.points.data(), sizeof(double) * soup.points.size());
    reserveWithHugePages(soup.indices,
                         std::min<std::size_t>(text.size() / 3, 6 * static_cast<std::size_t>(soup.points.rows())));
    reserveWithHugePages(soup.offsets, text.size() / 45);
  };
  for (std::size_t lineStart = 0; lines.next(line); lineStart = lines.pos) {
    if (lines.number == 2) sizeBuffers(lineStart);
    Tokens t{line};
    if (!t.next(token) || token[0] == '#') continue;
    if (token == "v") {
      if (nV >= kMaxCount) fail("too many vertices");
      if (nV == soup.points.rows()) soup.points.conservativeResize(2 * nV + 1, 3);  // only if the count missed one
      for (int c = 0; c < 3; ++c) {
        double x = 0;
        if (!t.next(token)) fail.at(lines.number, "vertex has fewer than 3 coordinates");
        if (!parseDouble(token, x)) fail.at(lines.number, "vertex coordinate " + quoted(token) + " is not a number");
        soup.points(nV, c) = x;
      }
      ++nV;
    } else if (token == "f") {
      const std::size_t nCorners = soup.indices.size();
      const long long nSoFar = nV;
      while (t.next(token)) {
        long long i = 0;
        if (!parseInteger(token.substr(0, token.find('/')), i))
          fail.at(lines.number, "face index " + quoted(token) + " is not an integer");
        if (i == 0) fail.at(lines.number, "face index 0 is invalid (OBJ indices start at 1)");
        const long long idx = i > 0 ? i - 1 : nSoFar + i;  // negative: relative to the vertices read so far
        if (idx < 0)
          fail.at(lines.number, "relative face index " + str(i) + " points before the first vertex (only " +
                                    str(nSoFar) + " vertices so far)");
        if (idx >= kMaxCount) fail.at(lines.number, "face index " + str(i) + " is out of range");
        if (idx > maxIndex) {
          maxIndex = idx;
          maxIndexLine = lines.number;
          maxIndexWritten = i;
        }
        soup.indices.push_back(static_cast<int>(idx));
      }
      const long long n = static_cast<long long>(soup.indices.size() - nCorners);
      if (n < 3)
        fail.at(lines.number, "face has " + str(n) + (n == 1 ? " vertex" : " vertices") + "; at least 3 are needed");
      soup.offsets.push_back(soup.indices.size());
    } else if (!isIgnoredObjStatement(token)) {
      fail.at(lines.number, "unrecognized OBJ statement " + quoted(token) + " (not an OBJ file?)");
    }
  }
  if (maxIndex >= nV)
    fail.at(maxIndexLine, "face index " + str(maxIndexWritten) + " is out of range: the file has " + str(nV) +
                              " vertices");
  requireNonEmpty(fail, static_cast<std::size_t>(nV), soup.nPolygons());
  if (nV != soup.points.rows()) soup.points.conservativeResize(nV, 3);
  return soup;
}

}  // namespace conformod::detail
