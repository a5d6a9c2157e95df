#include "conformod/errors.h"

namespace conformod {

void rethrowWithContext(const Error& e, const std::string& context) {
  const std::string what = e.what();
  const std::string msg = what.rfind(context + ":", 0) == 0 ? what : context + ": " + what;
  if (dynamic_cast<const InvalidRequestError*>(&e)) throw InvalidRequestError(msg);
  switch (e.kind()) {
    case ErrorKind::Usage: throw UsageError(msg);
    case ErrorKind::InvalidInput: throw InvalidInputError(msg);
    case ErrorKind::Topology: throw TopologyError(msg);
    case ErrorKind::Numerical: throw NumericalError(msg);
  }
  throw Error(e.kind(), msg);
}

std::string validUtf8(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    std::size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    bool ok = len > 0 && i + len <= n;
    for (std::size_t k = 1; ok && k < len; ++k) ok = (static_cast<unsigned char>(text[i + k]) >> 6) == 2;
    if (ok && len > 1) {  // no overlong forms, surrogates or code points above U+10FFFF
      unsigned cp = c & (0x7F >> len);
      for (std::size_t k = 1; k < len; ++k) cp = (cp << 6) | (static_cast<unsigned char>(text[i + k]) & 0x3F);
      static constexpr unsigned kMin[] = {0, 0, 0x80, 0x800, 0x10000};
      ok = cp >= kMin[len] && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    }
    if (ok) {
      out.append(text, i, len);
      i += len;
    } else {
      out += "\xEF\xBF\xBD";
      ++i;
    }
  }
  return out;
}

}  // namespace conformod
