#pragma once
// Internal: the four format readers behind readPolygonSoupFromBytes, one file each, and what they share.
//
// The four readers (read_obj.cpp, read_off.cpp, read_ply.cpp, read_stl.cpp) are written here rather than taken from CGAL's polygon-soup IO, because on bad input
// CGAL 5.5 (a) resizes to the counts in an OFF header and to every PLY list length before reading, so a
// corrupt header allocates gigabytes; (b) cannot read "nan"/"inf"; (c) answers every problem with a bare
// `false` (no line, no reason) and prints its own lines on std::cerr; (d) welds STL points in a std::map,
// whose ordering NaN breaks (a NaN point silently merges into another one); (e) accepts an OBJ face index
// one past the last vertex. These readers check every size against the bytes actually present before
// allocating, name the line / element of each problem, and parse numbers with std::from_chars (fast enough
// for million-vertex scans).

#include <climits>
#include <string>
#include <string_view>
#include <vector>

#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"

namespace conformod::detail {

constexpr long long kMaxCount = INT_MAX;  // PolygonSoup stores int indices

inline std::string str(long long n) { return std::to_string(n); }

/// Reports a problem in the file: "<path>: <what>".
class Failer {
 public:
  explicit Failer(const std::string& path) : path_(path) {}
  [[noreturn]] void operator()(const std::string& what) const { throw InvalidInputError(path_ + ": " + what); }
  [[noreturn]] void at(long long line, const std::string& what) const { (*this)("line " + str(line) + ": " + what); }

 private:
  const std::string& path_;
};

/// `soup` with its points set from interleaved coordinates.
PolygonSoup withPoints(PolygonSoup&& soup, const std::vector<double>& coords);

/// Refuses a file without faces (naming what is missing).
void requireNonEmpty(const Failer& fail, std::size_t nVertices, std::size_t nPolygons);

/// Each reader takes the whole file (a UTF-8 byte-order mark removed) and names the file through `fail`.
/// \throw InvalidInputError naming the line or element of the problem.
PolygonSoup readObj(const Failer& fail, std::string_view text);
PolygonSoup readOff(const Failer& fail, std::string_view text);
PolygonSoup readPly(const Failer& fail, std::string_view text);
PolygonSoup readStl(const Failer& fail, std::string_view data);

}  // namespace conformod::detail
