#include "reader_tokens.h"

#include <charconv>
#include <cstdlib>
#include <system_error>

namespace conformod::detail {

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

}  // namespace conformod::detail
