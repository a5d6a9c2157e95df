#include "conformod/mesh/polygon_soup.h"

// The four readers are written here rather than taken from CGAL's polygon-soup IO, because on bad input
// CGAL 5.5 (a) resizes to the counts in an OFF header and to every PLY list length before reading, so a
// corrupt header allocates gigabytes; (b) cannot read "nan"/"inf"; (c) answers every problem with a bare
// `false` (no line, no reason) and prints its own lines on std::cerr; (d) welds STL points in a std::map,
// whose ordering NaN breaks (a NaN point silently merges into another one); (e) accepts an OBJ face index
// one past the last vertex. These readers check every size against the bytes actually present before
// allocating, name the line / element of each problem, and parse numbers with std::from_chars (fast enough
// for million-vertex scans).

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string_view>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "conformod/errors.h"

namespace conformod {
namespace {

constexpr long long kMaxCount = INT_MAX;  // PolygonSoup stores int indices

/// A whole regular file, read-only: mapped (and populated in one call, which on small VMs is far cheaper
/// than faulting a buffer page by page), or read into memory where mapping is not possible.
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);  // a FIFO must not block the open
    if (fd < 0) throw InvalidInputError(path + ": cannot open for reading (" + std::strerror(errno) + ")");
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw InvalidInputError(path + ": not a regular file");
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ == 0) {
      ::close(fd);
      throw InvalidInputError(path + ": file is empty");
    }
    const std::size_t size = size_;
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p != MAP_FAILED) {
      mapped_ = static_cast<const char*>(p);
    } else {
      copy_.resize(size);
      std::size_t done = 0;
      while (done < size) {
        const ssize_t n = ::read(fd, copy_.data() + done, size - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
          ::close(fd);
          throw InvalidInputError(path + ": read error");
        }
        done += static_cast<std::size_t>(n);
      }
    }
    ::close(fd);
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes() {
    if (mapped_) ::munmap(const_cast<char*>(mapped_), size_);
  }
  std::string_view view() const { return mapped_ ? std::string_view(mapped_, size_) : std::string_view(copy_); }

 private:
  std::size_t size_ = 0;
  const char* mapped_ = nullptr;
  std::string copy_;
};

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

/// Text from the file as it may appear in a message (and so in JSON or the index): printable ASCII only
/// (other bytes become '?', so the result is valid UTF-8), at most 24 characters.
std::string printable(std::string_view token) {
  std::string s;
  for (std::size_t i = 0; i < token.size() && i < 24; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    s += (c >= 32 && c < 127) ? static_cast<char>(c) : '?';
  }
  if (token.size() > 24) s += "...";
  return s;
}

std::string quoted(std::string_view token) { return "'" + printable(token) + "'"; }

std::string str(long long n) { return std::to_string(n); }

/// Reports a problem in the file: "<path>: <what>".
class Failer {
 public:
  explicit Failer(const std::string& path) : path_(path) {}
  [[noreturn]] void operator()(const std::string& what) const { throw InvalidInputError(path_ + ": " + what); }
  [[noreturn]] void at(long long line, const std::string& what) const { (*this)("line " + str(line) + ": " + what); }

 private:
  const std::string& path_;
};

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

/// Lines of a text (without '\n' and a trailing '\r'), numbered from 1.
struct Lines {
  std::string_view text;
  std::size_t pos = 0;
  long long number = 0;
  bool next(std::string_view& line) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    line = text.substr(pos, end - pos);
    pos = end + 1;
    ++number;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
  }
};

/// Blank-separated tokens of one line.
struct Tokens {
  std::string_view s;
  std::size_t pos = 0;
  bool next(std::string_view& token) {
    while (pos < s.size() && isBlank(s[pos])) ++pos;
    if (pos >= s.size()) return false;
    const std::size_t begin = pos;
    while (pos < s.size() && !isBlank(s[pos])) ++pos;
    token = s.substr(begin, pos - begin);
    return true;
  }
};

/// Parses a whole token as a double; "nan" and "inf" are accepted (refused later, with the vertex id),
/// and a value too large for a double becomes +-inf.
bool parseDouble(std::string_view token, double& x) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, x);
  if (p != e || b == e) return false;
  if (ec == std::errc::result_out_of_range) {
    x = std::strtod(std::string(token).c_str(), nullptr);
    return true;
  }
  return ec == std::errc();
}

bool parseInteger(std::string_view token, long long& n) {
  const char* b = token.data();
  const char* e = b + token.size();
  if (b != e && *b == '+') ++b;
  const auto [p, ec] = std::from_chars(b, e, n);
  return ec == std::errc() && p == e && b != e;
}

/// `soup` with its points set from interleaved coordinates.
PolygonSoup withPoints(PolygonSoup&& soup, const std::vector<double>& coords) {
  const Eigen::Index n = static_cast<Eigen::Index>(coords.size() / 3);
  soup.points = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(coords.data(), n, 3);
  return std::move(soup);
}

void requireNonEmpty(const Failer& fail, std::size_t nVertices, std::size_t nPolygons) {
  if (nVertices == 0 && nPolygons == 0) fail("file contains no vertices and no faces (not a mesh?)");
  if (nPolygons == 0) fail("file contains no faces");
}

// ---- OBJ ---------------------------------------------------------------------------------------------

bool isIgnoredObjStatement(std::string_view s) {
  static constexpr std::string_view kIgnored[] = {
      "vt", "vn", "vp", "o", "g", "s", "mg", "usemtl", "mtllib", "l", "p", "cstype", "deg", "bmat", "step",
      "curv", "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "bevel", "c_interp",
      "d_interp", "lod", "shadow_obj", "trace_obj", "ctech", "stech", "maplib", "usemap", "call", "csh",
      "bsp", "bzp", "cdc", "cdp", "res"};
  return std::find(std::begin(kIgnored), std::end(kIgnored), s) != std::end(kIgnored);
}

PolygonSoup readObj(const Failer& fail, std::string_view text) {
  std::vector<double> coords;
  PolygonSoup soup;
  // A typical scan line is ~30 bytes and there are about two faces per vertex.
  coords.reserve(text.size() / 30);
  soup.indices.reserve(text.size() / 15);
  soup.offsets.reserve(text.size() / 45);
  long long maxIndex = -1, maxIndexLine = 0, maxIndexWritten = 0;
  Lines lines{text};
  std::string_view line, token;
  while (lines.next(line)) {
    Tokens t{line};
    if (!t.next(token) || token[0] == '#') continue;
    if (token == "v") {
      for (int c = 0; c < 3; ++c) {
        double x = 0;
        if (!t.next(token)) fail.at(lines.number, "vertex has fewer than 3 coordinates");
        if (!parseDouble(token, x)) fail.at(lines.number, "vertex coordinate " + quoted(token) + " is not a number");
        coords.push_back(x);
      }
      if (static_cast<long long>(coords.size() / 3) > kMaxCount) fail("too many vertices");
    } else if (token == "f") {
      const std::size_t nCorners = soup.indices.size();
      const long long nSoFar = static_cast<long long>(coords.size() / 3);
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
  const long long nV = static_cast<long long>(coords.size() / 3);
  if (maxIndex >= nV)
    fail.at(maxIndexLine, "face index " + str(maxIndexWritten) + " is out of range: the file has " + str(nV) +
                              " vertices");
  requireNonEmpty(fail, coords.size(), soup.nPolygons());
  return withPoints(std::move(soup), coords);
}

// ---- OFF ---------------------------------------------------------------------------------------------

template <typename T>
T fromBigEndian(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::little) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

template <typename T>
T fromLittleEndian(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    std::reverse(b, b + sizeof(T));
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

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
    if (prefix == "n") {
      long long dim = 0;
      if (!header.next(token) || !parseInteger(token, dim) || dim != 3)
        fail("only 3-dimensional OFF files are supported");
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
      header.next(token);  // counts on the header line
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

// ---- PLY ---------------------------------------------------------------------------------------------

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool plyType(std::string_view s, PlyType& t) {
  if (s == "char" || s == "int8") t = PlyType::Int8;
  else if (s == "uchar" || s == "uint8") t = PlyType::UInt8;
  else if (s == "short" || s == "int16") t = PlyType::Int16;
  else if (s == "ushort" || s == "uint16") t = PlyType::UInt16;
  else if (s == "int" || s == "int32") t = PlyType::Int32;
  else if (s == "uint" || s == "uint32") t = PlyType::UInt32;
  else if (s == "float" || s == "float32") t = PlyType::Float32;
  else if (s == "double" || s == "float64") t = PlyType::Float64;
  else return false;
  return true;
}

int plySize(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8: return 1;
    case PlyType::Int16:
    case PlyType::UInt16: return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 1;
}

bool plyIsInteger(PlyType t) { return t != PlyType::Float32 && t != PlyType::Float64; }

struct PlyProperty {
  std::string name;
  bool isList = false;
  PlyType countType = PlyType::UInt8;
  PlyType type = PlyType::Float32;
};

struct PlyElement {
  std::string name;   ///< as in the file (compared, never printed)
  std::string label;  ///< the name as it may appear in a message (printable ASCII)
  long long count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat { Ascii, BinaryLittle, BinaryBig };

/// Names the item being read ("vertex 12"); the string is only built for a message.
struct PlyWhere {
  const std::string& element;
  long long item;
  std::string str() const { return element + " " + std::to_string(item); }
};

/// Reads the values of a PLY body one scalar at a time, checking every read against the end of the file.
class PlyBody {
 public:
  PlyBody(const Failer& fail, std::string_view data, PlyFormat format, long long firstLine)
      : fail_(fail), data_(data), format_(format), line_(firstLine) {}

  std::size_t remaining() const { return data_.size() - pos_; }
  bool ascii() const { return format_ == PlyFormat::Ascii; }

  /// Smallest number of bytes `n` more values can occupy.
  long long minBytes(long long n, PlyType t) const { return ascii() ? n * 2 - 1 : n * plySize(t); }

  double real(PlyType t, const PlyWhere& where) {
    if (ascii()) {
      const std::string_view token = next(where);
      double x = 0;
      if (!parseDouble(token, x)) failAt(where.str() + ": " + quoted(token) + " is not a number");
      return x;
    }
    return binary(t, where);
  }

  long long integer(PlyType t, const PlyWhere& where) {
    if (ascii()) {
      const std::string_view token = next(where);
      long long n = 0;
      if (!parseInteger(token, n)) failAt(where.str() + ": " + quoted(token) + " is not an integer");
      return n;
    }
    const double x = binary(t, where);
    if (!plyIsInteger(t)) {
      if (!(std::abs(x) < 9e15) || x != std::floor(x)) failAt(where.str() + ": index " + std::to_string(x) + " is not an integer");
    }
    return static_cast<long long>(x);
  }

  [[noreturn]] void failAt(const std::string& what) const {
    if (ascii()) fail_.at(line_, what);
    fail_(what);
  }

 private:
  std::string_view next(const PlyWhere& where) {
    while (pos_ < data_.size() && (isBlank(data_[pos_]) || data_[pos_] == '\n')) line_ += data_[pos_++] == '\n';
    if (pos_ >= data_.size()) fail_("file ends inside " + where.str() + " (truncated?)");
    const std::size_t begin = pos_;
    while (pos_ < data_.size() && !isBlank(data_[pos_]) && data_[pos_] != '\n') ++pos_;
    return data_.substr(begin, pos_ - begin);
  }

  double binary(PlyType t, const PlyWhere& where) {
    const std::size_t n = static_cast<std::size_t>(plySize(t));
    if (remaining() < n) fail_("file ends inside " + where.str() + " (truncated?)");
    const char* p = data_.data() + pos_;
    pos_ += n;
    const bool big = format_ == PlyFormat::BinaryBig;
    switch (t) {
      case PlyType::Int8: return static_cast<std::int8_t>(*p);
      case PlyType::UInt8: return static_cast<std::uint8_t>(*p);
      case PlyType::Int16: return big ? fromBigEndian<std::int16_t>(p) : fromLittleEndian<std::int16_t>(p);
      case PlyType::UInt16: return big ? fromBigEndian<std::uint16_t>(p) : fromLittleEndian<std::uint16_t>(p);
      case PlyType::Int32: return big ? fromBigEndian<std::int32_t>(p) : fromLittleEndian<std::int32_t>(p);
      case PlyType::UInt32: return big ? fromBigEndian<std::uint32_t>(p) : fromLittleEndian<std::uint32_t>(p);
      case PlyType::Float32: return big ? fromBigEndian<float>(p) : fromLittleEndian<float>(p);
      case PlyType::Float64: return big ? fromBigEndian<double>(p) : fromLittleEndian<double>(p);
    }
    return 0;
  }

  const Failer& fail_;
  std::string_view data_;
  PlyFormat format_;
  std::size_t pos_ = 0;
  long long line_;
};

/// Appends the triangles of one triangle strip: (s0,s1,s2), (s2,s1,s3), (s2,s3,s4), ... so that consecutive
/// triangles keep one orientation; triangles repeating an index (the strip's turns) are skipped.
void addStripTriangles(const std::vector<int>& s, PolygonSoup& soup) {
  for (std::size_t k = 2; k < s.size(); ++k) {
    const bool even = k % 2 == 0;
    const std::array<int, 3> t = even ? std::array<int, 3>{s[k - 2], s[k - 1], s[k]}
                                      : std::array<int, 3>{s[k - 1], s[k - 2], s[k]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    soup.addPolygon(t);
  }
}

PolygonSoup readPly(const Failer& fail, std::string_view text) {
  Lines lines{text};
  std::string_view line, token;
  Tokens magic;
  if (!lines.next(line) || (magic = Tokens{line}, !magic.next(token)) || token != "ply" || magic.next(token))
    fail("not a PLY file (it does not start with 'ply')");
  PlyFormat format = PlyFormat::Ascii;
  bool haveFormat = false, ended = false;
  std::vector<PlyElement> elements;
  while (!ended && lines.next(line)) {
    Tokens t{line};
    if (!t.next(token)) continue;
    if (token == "comment" || token == "obj_info") continue;
    if (token == "end_header") {
      ended = true;
    } else if (token == "format") {
      t.next(token);
      if (token == "ascii") format = PlyFormat::Ascii;
      else if (token == "binary_little_endian") format = PlyFormat::BinaryLittle;
      else if (token == "binary_big_endian") format = PlyFormat::BinaryBig;
      else fail.at(lines.number, "unknown PLY format " + quoted(token));
      haveFormat = true;
    } else if (token == "element") {
      PlyElement e;
      std::string_view countText;
      if (!t.next(token) || !t.next(countText) || !parseInteger(countText, e.count) || e.count < 0)
        fail.at(lines.number, "malformed PLY element line " + quoted(line));
      e.name = token;
      e.label = printable(token);
      elements.push_back(std::move(e));
    } else if (token == "property") {
      if (elements.empty()) fail.at(lines.number, "PLY property before any element");
      PlyProperty p;
      std::string_view a, b, c;
      if (!t.next(a) || !t.next(b)) fail.at(lines.number, "malformed PLY property line " + quoted(line));
      if (a == "list") {
        p.isList = true;
        if (!t.next(c) || !plyType(b, p.countType) || !plyType(c, p.type) || !plyIsInteger(p.countType) ||
            !t.next(token))
          fail.at(lines.number, "malformed PLY list property " + quoted(line));
        p.name = token;
      } else {
        if (!plyType(a, p.type)) fail.at(lines.number, "unknown PLY property type " + quoted(a));
        p.name = b;
      }
      elements.back().properties.push_back(std::move(p));
    } else {
      fail.at(lines.number, "unrecognized PLY header line " + quoted(line));
    }
  }
  if (!ended) fail("PLY header has no 'end_header' (truncated or not a PLY file)");
  if (!haveFormat) fail("PLY header has no 'format' line");

  const std::string_view body = text.substr(std::min(lines.pos, text.size()));
  PlyBody in(fail, body, format, lines.number + 1);

  // Locate x, y, z and the index lists (faces, triangle strips); check that the declared sizes fit in the file.
  const PlyElement* vertexElement = nullptr;
  const PlyElement* faceElement = nullptr;
  const PlyElement* stripElement = nullptr;
  long long minTotal = 0;
  for (const auto& e : elements) {
    if (e.name == "vertex" || e.name == "vertices") vertexElement = &e;
    if (e.name == "face" || e.name == "faces") faceElement = &e;
    if (e.name == "tristrips") stripElement = &e;
    long long perItem = 0;
    for (const auto& p : e.properties) perItem += in.minBytes(1, p.isList ? p.countType : p.type) + in.ascii();
    if (perItem > 0 && e.count > static_cast<long long>(body.size()) / perItem + 1)
      fail("PLY header declares " + str(e.count) + " '" + e.label + "' elements, but only " +
           str(static_cast<long long>(body.size())) + " bytes follow (truncated or corrupt)");
    minTotal += e.count * perItem;
    if (minTotal > static_cast<long long>(body.size()) + 1)
      fail("PLY header declares more elements than the " + str(static_cast<long long>(body.size())) +
           " bytes that follow can hold (truncated or corrupt)");
  }
  if (!vertexElement) fail("PLY file has no 'vertex' element");
  if (!faceElement && !stripElement) fail("PLY file has no 'face' (or 'tristrips') element");
  if (vertexElement->count > kMaxCount || (faceElement && faceElement->count > kMaxCount))
    fail("too many vertices or faces");
  int xyz[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < vertexElement->properties.size(); ++k) {
    const auto& p = vertexElement->properties[k];
    for (int c = 0; c < 3; ++c)
      if (!p.isList && p.name == std::string(1, static_cast<char>('x' + c))) xyz[c] = static_cast<int>(k);
  }
  if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) fail("PLY vertex element lacks an x, y or z property");
  auto indexListOf = [&](const PlyElement* e) {
    if (!e) return -1;
    for (std::size_t k = 0; k < e->properties.size(); ++k) {
      const auto& p = e->properties[k];
      if (p.isList && (p.name == "vertex_indices" || p.name == "vertex_index")) return static_cast<int>(k);
    }
    fail("PLY " + e->label + " element has no 'vertex_indices' list");
  };
  const int faceList = indexListOf(faceElement), stripList = indexListOf(stripElement);

  std::vector<double> coords;
  PolygonSoup soup;
  std::vector<int> strip;
  for (const auto& e : elements) {
    const bool isVertex = &e == vertexElement, isFace = &e == faceElement, isStrip = &e == stripElement;
    if (isVertex) coords.resize(static_cast<std::size_t>(3 * e.count));
    if (isFace) soup.offsets.reserve(static_cast<std::size_t>(e.count + 1));
    if (e.properties.empty()) continue;
    for (long long i = 0; i < e.count; ++i) {
      const PlyWhere where{e.label, i};
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        if (!p.isList) {
          const double x = in.real(p.type, where);
          if (isVertex)
            for (int c = 0; c < 3; ++c)
              if (xyz[c] == static_cast<int>(k)) coords[static_cast<std::size_t>(3 * i + c)] = x;
          continue;
        }
        const long long n = in.integer(p.countType, where);
        if (n < 0 || n > static_cast<long long>(in.remaining()) ||
            in.minBytes(n, p.type) > static_cast<long long>(in.remaining()))
          in.failAt(where.str() + " claims a list of " + str(n) + " values, more than the rest of the file holds (truncated or corrupt)");
        const bool indices = isFace && static_cast<int>(k) == faceList;
        const bool stripIndices = isStrip && static_cast<int>(k) == stripList;
        if (indices && n < 3) in.failAt("face " + str(i) + " has " + str(n) + " vertices; at least 3 are needed");
        strip.clear();
        for (long long j = 0; j < n; ++j) {
          if (!plyIsInteger(p.type) && !indices && !stripIndices) {
            in.real(p.type, where);
            continue;
          }
          const long long idx = in.integer(p.type, where);
          if (!indices && !stripIndices) continue;
          if (stripIndices && idx == -1) {  // restart
            addStripTriangles(strip, soup);
            strip.clear();
            continue;
          }
          if (idx < 0 || idx >= vertexElement->count)
            in.failAt(where.str() + " refers to vertex " + str(idx) + " but the file has " +
                      str(vertexElement->count) + " vertices");
          (indices ? soup.indices : strip).push_back(static_cast<int>(idx));
        }
        if (indices) soup.offsets.push_back(soup.indices.size());
        if (stripIndices) addStripTriangles(strip, soup);
        if (soup.offsets.size() > static_cast<std::size_t>(kMaxCount)) fail("too many faces");
      }
    }
  }
  requireNonEmpty(fail, coords.size(), soup.nPolygons());
  return withPoints(std::move(soup), coords);
}

// ---- STL ---------------------------------------------------------------------------------------------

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

}  // namespace

PolygonSoup readPolygonSoup(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InvalidInputError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw InvalidInputError(path + ": is a directory, not a mesh file");
  const std::string ext = lowerExtension(path);
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".stl")
    throw InvalidInputError(path + ": unsupported file extension '" + ext + "' (expected .obj, .off, .ply or .stl)");
  const FileBytes data(path);  // refuses non-regular and empty files
  return readPolygonSoupFromBytes(data.view(), ext, path);
}

PolygonSoup readPolygonSoupFromBytes(std::string_view bytes, const std::string& extension, const std::string& name) {
  std::string ext = extension;
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  std::string_view text = bytes;
  if (ext != ".stl" && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);  // UTF-8 byte-order mark
  const Failer fail(name);
  if (text.empty()) fail("file is empty");
  if (ext == ".obj") return readObj(fail, text);
  if (ext == ".off") return readOff(fail, text);
  if (ext == ".ply") return readPly(fail, text);
  if (ext == ".stl") return readStl(fail, text);
  fail("unsupported file extension '" + printable(ext) + "' (expected .obj, .off, .ply or .stl)");
}

void writeFileAtomically(const std::string& path, const std::string& contents) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path tmp = target.parent_path() / (".~" + target.filename().string() + "." + std::to_string(getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InvalidInputError(path + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InvalidInputError(path + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InvalidInputError(path + ": cannot write (" + ec.message() + ")");
  }
}

void writeObj(const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
              const Eigen::MatrixX2d* uv, const std::string& mtlLib, const std::string& material) {
  std::ostringstream s;
  s.precision(17);
  s << "# written by conformod\n";
  if (!mtlLib.empty()) s << "mtllib " << mtlLib << "\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) s << "v " << V(i, 0) << ' ' << V(i, 1) << ' ' << V(i, 2) << '\n';
  if (uv)
    for (Eigen::Index i = 0; i < uv->rows(); ++i) s << "vt " << (*uv)(i, 0) << ' ' << (*uv)(i, 1) << '\n';
  if (!material.empty()) s << "usemtl " << material << "\n";
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    s << 'f';
    for (int k = 0; k < 3; ++k) {
      s << ' ' << F(f, k) + 1;
      if (uv) s << '/' << F(f, k) + 1;
    }
    s << '\n';
  }
  writeFileAtomically(path, s.str());
}

}  // namespace conformod
