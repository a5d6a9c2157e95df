#pragma once
// Internal: the bounds-checked tokenizer and number parser every mesh reader shares: the lines of a text and
// the blank-separated tokens of a line (views into the file's bytes, never past their end), whole-token number
// parsing, fixed-endian binary values, and file text made safe to quote in a message.

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>
#include <string_view>

namespace conformod::detail {

/// Text from the file as it may appear in a message (and so in JSON or the index): printable ASCII only
/// (other bytes become '?', so the result is valid UTF-8), at most 24 characters.
std::string printable(std::string_view token);

/// printable(token) in single quotes.
std::string quoted(std::string_view token);

inline bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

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
bool parseDouble(std::string_view token, double& x);

/// Parses a whole token as an integer (an optional '+', no blanks, no trailing characters).
bool parseInteger(std::string_view token, long long& n);

/// A binary value stored in the given byte order.
template <typename T>
T fromEndian(const char* p, std::endian order) {
  char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (order != std::endian::native) std::reverse(b, b + sizeof(T));
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <typename T>
T fromBigEndian(const char* p) {
  return fromEndian<T>(p, std::endian::big);
}

template <typename T>
T fromLittleEndian(const char* p) {
  return fromEndian<T>(p, std::endian::little);
}

}  // namespace conformod::detail
