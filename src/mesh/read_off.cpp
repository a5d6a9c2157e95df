// OFF (Geomview): ASCII with the optional ST/C/N/4/n prefixes (extra per-vertex values skipped), or "OFF BINARY"
// (big-endian). Every count in the header is checked against the bytes that follow before anything is allocated.

#include <algorithm>

#include "mesh_readers.h"
#include "reader_tokens.h"

namespace conformod::detail {
namespace {

void checkCounts(const Failer& fail, long long nV, long long nF, const std::string& format) {
  if (nV < 0 || nF < 0 || nV > kMaxCount || nF > kMaxCount)
    fail(format + " header has invalid counts (" + str(nV) + " vertices, " + str(nF) + " faces)");
}

/// Geomview binary OFF ("OFF BINARY"): big-endian int32 counts, float32 coordinates, int32 face lists.
PolygonSoup readBinaryOff(const Failer& fail, std::string_view data) {
  std::size_t pos = 0;
  auto need = [&](std::size_t bytes, const std::string& what) {
    if (data.size() - pos < bytes) fail("file ends inside " + what + " (truncated?)");
  };
  need(12, "the header");
  const long long nV = fromBigEndian<std::int32_t>(data.data());
  const long long nF = fromBigEndian<std::int32_t>(data.data() + 4);
  pos = 12;
  checkCounts(fail, nV, nF, "binary OFF");
  if (nV * 12 + nF * 16 > static_cast<long long>(data.size() - pos))
    fail("binary OFF header claims " + str(nV) + " vertices and " + str(nF) + " faces, but only " +
         str(static_cast<long long>(data.size() - pos)) + " bytes follow (truncated or corrupt)");
  std::vector<double> coords(static_cast<std::size_t>(3 * nV));
  for (std::size_t i = 0; i < coords.size(); ++i, pos += 4) coords[i] = fromBigEndian<float>(data.data() + pos);
  PolygonSoup soup;
  soup.offsets.reserve(static_cast<std::size_t>(nF + 1));
  for (long long f = 0; f < nF; ++f) {
    need(4, "face " + str(f));
    const long long n = fromBigEndian<std::int32_t>(data.data() + pos);
    pos += 4;
    if (n < 3) fail("face " + str(f) + " has " + str(n) + " vertices; at least 3 are needed");
    need(static_cast<std::size_t>(4 * (n + 1)), "face " + str(f));
    for (long long k = 0; k < n; ++k, pos += 4) {
      const long long idx = fromBigEndian<std::int32_t>(data.data() + pos);
      if (idx < 0 || idx >= nV)
        fail("face " + str(f) + " refers to vertex " + str(idx) + " but the file has " + str(nV) + " vertices");
      soup.indices.push_back(static_cast<int>(idx));
    }
    soup.offsets.push_back(soup.indices.size());
    const long long nColor = fromBigEndian<std::int32_t>(data.data() + pos);
    pos += 4;
    if (nColor < 0 || nColor > 4) fail("face " + str(f) + " has an invalid colour count " + str(nColor));
    need(static_cast<std::size_t>(4 * nColor), "face " + str(f));
    pos += static_cast<std::size_t>(4 * nColor);
  }
  requireNonEmpty(fail, coords.size(), soup.nPolygons());
  return withPoints(std::move(soup), coords);
}

}  // namespace

PolygonSoup readOff(const Failer& fail, std::string_view text) {
  Lines lines{text};
  // Next line with content; '#' starts a comment.
  auto nextContent = [&](std::string_view& line) {
    while (lines.next(line)) {
      const std::size_t hash = line.find('#');
      if (hash != std::string_view::npos) line = line.substr(0, hash);
      Tokens t{line};
      std::string_view token;
      if (t.next(token)) return true;
    }
    return false;
  };
  std::string_view line, token;
  if (!nextContent(line)) fail("file contains no OFF header");
  Tokens header{line};
  header.next(token);
  bool homogeneous = false, normals = false, colors = false, textures = false;
  std::vector<long long> counts;
  if (token.size() >= 3 && token.substr(token.size() - 3) == "OFF") {
    std::string_view prefix = token.substr(0, token.size() - 3);
    if (prefix.substr(0, 2) == "ST") textures = true, prefix.remove_prefix(2);
    if (!prefix.empty() && prefix[0] == 'C') colors = true, prefix.remove_prefix(1);
    if (!prefix.empty() && prefix[0] == 'N') normals = true, prefix.remove_prefix(1);
    if (!prefix.empty() && prefix[0] == '4') homogeneous = true, prefix.remove_prefix(1);
    bool keywordAlone = false;  // nOFF's dimension on a line of its own, as Geomview's OFF spec lays it out
    if (prefix == "n") {
      long long dim = 0;
      if (!header.next(token)) {
        if (!nextContent(line)) fail("file ends after the OFF keyword (truncated?)");
        header = Tokens{line};
        header.next(token);
        keywordAlone = true;
      }
      if (!parseInteger(token, dim) || dim != 3) fail("only 3-dimensional OFF files are supported");
    } else if (!prefix.empty()) {
      fail("unrecognized OFF header " + quoted(line) + " (not an OFF file?)");
    }
    if (header.next(token)) {
      if (token == "BINARY") {
        if (homogeneous || normals || colors || textures)
          fail("binary OFF with normals, colours, textures or 4D points is not supported");
        return readBinaryOff(fail, text.substr(lines.pos <= text.size() ? lines.pos : text.size()));
      }
      header = Tokens{line};
      if (!keywordAlone) header.next(token);  // counts on the header line
      if (prefix == "n") header.next(token);  // ... after the dimension
    }
  } else {
    long long n = 0;
    if (!parseInteger(token, n)) fail("not an OFF file (it does not start with 'OFF')");
    header = Tokens{line};  // no keyword: the counts come first
  }
  (void)normals, (void)colors, (void)textures;  // extra per-vertex values are skipped line by line
  while (header.next(token)) {
    long long n = 0;
    if (!parseInteger(token, n)) fail.at(lines.number, "OFF header count " + quoted(token) + " is not an integer");
    counts.push_back(n);
  }
  if (counts.empty()) {
    if (!nextContent(line)) fail("file ends after the OFF keyword (truncated?)");
    Tokens t{line};
    while (t.next(token)) {
      long long n = 0;
      if (!parseInteger(token, n)) fail.at(lines.number, "OFF header count " + quoted(token) + " is not an integer");
      counts.push_back(n);
    }
  }
  if (counts.size() < 2) fail.at(lines.number, "OFF header needs vertex and face counts");
  const long long nV = counts[0], nF = counts[1];
  checkCounts(fail, nV, nF, "OFF");
  // Every vertex line holds at least "0 0 0\n" (6 bytes) and every face line "3 0 1 2\n" (8 bytes).
  const long long remaining = static_cast<long long>(text.size() - std::min(lines.pos, text.size()));
  if (6 * nV + 8 * nF > remaining + 1)
    fail("OFF header claims " + str(nV) + " vertices and " + str(nF) + " faces, but only " + str(remaining) +
         " bytes follow (truncated or corrupt)");

  const int nCoords = homogeneous ? 4 : 3;
  std::vector<double> coords(static_cast<std::size_t>(3 * nV));
  for (long long i = 0; i < nV; ++i) {
    if (!nextContent(line))
      fail("file ends after " + str(i) + " of " + str(nV) + " vertices (truncated?)");
    Tokens t{line};
    double xyzw[4] = {0, 0, 0, 1};
    for (int c = 0; c < nCoords; ++c) {
      if (!t.next(token)) fail.at(lines.number, "vertex " + str(i) + " has fewer than " + str(nCoords) + " coordinates");
      if (!parseDouble(token, xyzw[c]))
        fail.at(lines.number, "vertex " + str(i) + " coordinate " + quoted(token) + " is not a number");
    }
    for (int c = 0; c < 3; ++c) coords[static_cast<std::size_t>(3 * i + c)] = xyzw[c] / xyzw[3];
  }
  PolygonSoup soup;
  soup.offsets.reserve(static_cast<std::size_t>(nF + 1));
  soup.indices.reserve(static_cast<std::size_t>(3 * nF));
  for (long long f = 0; f < nF; ++f) {
    if (!nextContent(line)) fail("file ends after " + str(f) + " of " + str(nF) + " faces (truncated?)");
    Tokens t{line};
    long long n = 0;
    t.next(token);
    if (!parseInteger(token, n)) fail.at(lines.number, "face " + str(f) + " size " + quoted(token) + " is not an integer");
    if (n < 3) fail.at(lines.number, "face " + str(f) + " has " + str(n) + " vertices; at least 3 are needed");
    if (n > static_cast<long long>(line.size()))
      fail.at(lines.number, "face " + str(f) + " claims " + str(n) + " vertices but the line is too short");
    for (long long k = 0; k < n; ++k) {
      long long idx = 0;
      if (!t.next(token))
        fail.at(lines.number, "face " + str(f) + " lists " + str(n) + " vertices but only " + str(k) +
                                  " indices follow (truncated?)");
      if (!parseInteger(token, idx))
        fail.at(lines.number, "face " + str(f) + " index " + quoted(token) + " is not an integer");
      if (idx < 0 || idx >= nV)
        fail.at(lines.number, "face " + str(f) + " refers to vertex " + str(idx) + " but the file has " + str(nV) +
                                  " vertices (ids 0.." + str(nV - 1) + ")");
      soup.indices.push_back(static_cast<int>(idx));
    }
    soup.offsets.push_back(soup.indices.size());
  }
  requireNonEmpty(fail, coords.size(), soup.nPolygons());
  return withPoints(std::move(soup), coords);
}

}  // namespace conformod::detail
