// PLY, ASCII or binary (either byte order): the vertex element's x, y, z and the index lists of the face
// element and/or of triangle strips ("tristrips", -1 restarting a strip); every other element and property is
// read past. Element counts and list lengths are checked against the bytes that follow before allocating.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "mesh_readers.h"
#include "reader_tokens.h"

namespace conformod::detail {
namespace {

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
    const std::endian order = format_ == PlyFormat::BinaryBig ? std::endian::big : std::endian::little;
    switch (t) {
      case PlyType::Int8: return static_cast<std::int8_t>(*p);
      case PlyType::UInt8: return static_cast<std::uint8_t>(*p);
      case PlyType::Int16: return fromEndian<std::int16_t>(p, order);
      case PlyType::UInt16: return fromEndian<std::uint16_t>(p, order);
      case PlyType::Int32: return fromEndian<std::int32_t>(p, order);
      case PlyType::UInt32: return fromEndian<std::uint32_t>(p, order);
      case PlyType::Float32: return fromEndian<float>(p, order);
      case PlyType::Float64: return fromEndian<double>(p, order);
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

struct PlyHeader {
  PlyFormat format = PlyFormat::Ascii;
  std::vector<PlyElement> elements;
};

/// One "property" line (after the keyword): a scalar "TYPE NAME" or a list "list COUNT_TYPE TYPE NAME".
PlyProperty parsePlyProperty(const Failer& fail, Tokens& t, std::string_view line, long long lineNumber) {
  PlyProperty p;
  std::string_view a, b, c, name;
  if (!t.next(a) || !t.next(b)) fail.at(lineNumber, "malformed PLY property line " + quoted(line));
  if (a == "list") {
    p.isList = true;
    if (!t.next(c) || !plyType(b, p.countType) || !plyType(c, p.type) || !plyIsInteger(p.countType) || !t.next(name))
      fail.at(lineNumber, "malformed PLY list property " + quoted(line));
    p.name = name;
  } else {
    if (!plyType(a, p.type)) fail.at(lineNumber, "unknown PLY property type " + quoted(a));
    p.name = b;
  }
  return p;
}

/// The header from "ply" to "end_header"; `lines` is left at the first line of the body.
PlyHeader readPlyHeader(const Failer& fail, Lines& lines) {
  std::string_view line, token;
  Tokens magic;
  if (!lines.next(line) || (magic = Tokens{line}, !magic.next(token)) || token != "ply" || magic.next(token))
    fail("not a PLY file (it does not start with 'ply')");
  PlyHeader header;
  bool haveFormat = false, ended = false;
  while (!ended && lines.next(line)) {
    Tokens t{line};
    if (!t.next(token)) continue;
    if (token == "comment" || token == "obj_info") continue;
    if (token == "end_header") {
      ended = true;
    } else if (token == "format") {
      t.next(token);
      if (token == "ascii") header.format = PlyFormat::Ascii;
      else if (token == "binary_little_endian") header.format = PlyFormat::BinaryLittle;
      else if (token == "binary_big_endian") header.format = PlyFormat::BinaryBig;
      else fail.at(lines.number, "unknown PLY format " + quoted(token));
      haveFormat = true;
    } else if (token == "element") {
      PlyElement e;
      std::string_view countText;
      if (!t.next(token) || !t.next(countText) || !parseInteger(countText, e.count) || e.count < 0)
        fail.at(lines.number, "malformed PLY element line " + quoted(line));
      e.name = token;
      e.label = printable(token);
      header.elements.push_back(std::move(e));
    } else if (token == "property") {
      if (header.elements.empty()) fail.at(lines.number, "PLY property before any element");
      header.elements.back().properties.push_back(parsePlyProperty(fail, t, line, lines.number));
    } else {
      fail.at(lines.number, "unrecognized PLY header line " + quoted(line));
    }
  }
  if (!ended) fail("PLY header has no 'end_header' (truncated or not a PLY file)");
  if (!haveFormat) fail("PLY header has no 'format' line");
  return header;
}

/// Refuses element counts that the bytes after the header cannot hold (so nothing is allocated for them).
void checkPlySizes(const Failer& fail, const std::vector<PlyElement>& elements, const PlyBody& in, std::size_t bodySize) {
  const long long size = static_cast<long long>(bodySize);
  long long minTotal = 0;
  for (const auto& e : elements) {
    long long perItem = 0;
    for (const auto& p : e.properties) perItem += in.minBytes(1, p.isList ? p.countType : p.type) + in.ascii();
    if (perItem > 0 && e.count > size / perItem + 1)
      fail("PLY header declares " + str(e.count) + " '" + e.label + "' elements, but only " + str(size) +
           " bytes follow (truncated or corrupt)");
    minTotal += e.count * perItem;
    if (minTotal > size + 1)
      fail("PLY header declares more elements than the " + str(size) + " bytes that follow can hold (truncated or corrupt)");
  }
}

/// Where the mesh is among the elements: the vertices and their x, y, z; the faces and/or triangle strips and
/// their index lists (-1: none).
struct PlyLayout {
  const PlyElement* vertex = nullptr;
  const PlyElement* face = nullptr;
  const PlyElement* strip = nullptr;
  int xyz[3] = {-1, -1, -1};
  int faceList = -1, stripList = -1;
};

PlyLayout locatePlyMesh(const Failer& fail, const std::vector<PlyElement>& elements) {
  PlyLayout m;
  for (const auto& e : elements) {
    if (e.name == "vertex" || e.name == "vertices") m.vertex = &e;
    if (e.name == "face" || e.name == "faces") m.face = &e;
    if (e.name == "tristrips") m.strip = &e;
  }
  if (!m.vertex) fail("PLY file has no 'vertex' element");
  if (!m.face && !m.strip) fail("PLY file has no 'face' (or 'tristrips') element");
  if (m.vertex->count > kMaxCount || (m.face && m.face->count > kMaxCount)) fail("too many vertices or faces");
  for (std::size_t k = 0; k < m.vertex->properties.size(); ++k) {
    const auto& p = m.vertex->properties[k];
    for (int c = 0; c < 3; ++c)
      if (!p.isList && p.name == std::string(1, static_cast<char>('x' + c))) m.xyz[c] = static_cast<int>(k);
  }
  if (m.xyz[0] < 0 || m.xyz[1] < 0 || m.xyz[2] < 0) fail("PLY vertex element lacks an x, y or z property");
  auto indexListOf = [&](const PlyElement* e) {
    if (!e) return -1;
    for (std::size_t k = 0; k < e->properties.size(); ++k) {
      const auto& p = e->properties[k];
      if (p.isList && (p.name == "vertex_indices" || p.name == "vertex_index")) return static_cast<int>(k);
    }
    fail("PLY " + e->label + " element has no 'vertex_indices' list");
  };
  m.faceList = indexListOf(m.face);
  m.stripList = indexListOf(m.strip);
  return m;
}

/// Reads the body element by element into coordinates and polygons, as the layout says.
class PlyMeshReader {
 public:
  PlyMeshReader(const Failer& fail, PlyBody& in, const PlyLayout& layout) : fail_(fail), in_(in), m_(layout) {}

  void readElement(const PlyElement& e) {
    if (&e == m_.vertex) coords_.resize(static_cast<std::size_t>(3 * e.count));
    if (&e == m_.face) soup_.offsets.reserve(static_cast<std::size_t>(e.count + 1));
    if (e.properties.empty()) return;
    for (long long i = 0; i < e.count; ++i) {
      const PlyWhere where{e.label, i};
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        if (p.isList) {
          readList(e, p, static_cast<int>(k), i, where);
        } else {
          const double x = in_.real(p.type, where);
          if (&e == m_.vertex)
            for (int c = 0; c < 3; ++c)
              if (m_.xyz[c] == static_cast<int>(k)) coords_[static_cast<std::size_t>(3 * i + c)] = x;
        }
      }
    }
  }

  PolygonSoup soup() && {
    requireNonEmpty(fail_, coords_.size(), soup_.nPolygons());
    return withPoints(std::move(soup_), coords_);
  }

 private:
  /// List property k of item i of element e: a face's corners, a strip's indices, or values read past.
  void readList(const PlyElement& e, const PlyProperty& p, int k, long long i, const PlyWhere& where) {
    const long long n = in_.integer(p.countType, where);
    if (n < 0 || n > static_cast<long long>(in_.remaining()) ||
        in_.minBytes(n, p.type) > static_cast<long long>(in_.remaining()))
      in_.failAt(where.str() + " claims a list of " + str(n) + " values, more than the rest of the file holds (truncated or corrupt)");
    const bool faceIndices = &e == m_.face && k == m_.faceList;
    const bool stripIndices = &e == m_.strip && k == m_.stripList;
    if (faceIndices && n < 3) in_.failAt("face " + str(i) + " has " + str(n) + " vertices; at least 3 are needed");
    strip_.clear();
    for (long long j = 0; j < n; ++j) {
      if (!faceIndices && !stripIndices) {
        if (plyIsInteger(p.type)) in_.integer(p.type, where);
        else in_.real(p.type, where);
        continue;
      }
      const long long idx = in_.integer(p.type, where);
      if (stripIndices && idx == -1) {  // restart
        addStripTriangles(strip_, soup_);
        strip_.clear();
        continue;
      }
      if (idx < 0 || idx >= m_.vertex->count)
        in_.failAt(where.str() + " refers to vertex " + str(idx) + " but the file has " + str(m_.vertex->count) +
                   " vertices");
      (faceIndices ? soup_.indices : strip_).push_back(static_cast<int>(idx));
    }
    if (faceIndices) soup_.offsets.push_back(soup_.indices.size());
    if (stripIndices) addStripTriangles(strip_, soup_);
    if (soup_.offsets.size() > static_cast<std::size_t>(kMaxCount)) fail_("too many faces");
  }

  const Failer& fail_;
  PlyBody& in_;
  const PlyLayout& m_;
  std::vector<double> coords_;
  PolygonSoup soup_;
  std::vector<int> strip_;
};

}  // namespace

PolygonSoup readPly(const Failer& fail, std::string_view text) {
  Lines lines{text};
  const PlyHeader header = readPlyHeader(fail, lines);
  const std::string_view body = text.substr(std::min(lines.pos, text.size()));
  PlyBody in(fail, body, header.format, lines.number + 1);
  checkPlySizes(fail, header.elements, in, body.size());
  const PlyLayout layout = locatePlyMesh(fail, header.elements);
  PlyMeshReader reader(fail, in, layout);
  for (const auto& e : header.elements) reader.readElement(e);
  return std::move(reader).soup();
}

}  // namespace conformod::detail
