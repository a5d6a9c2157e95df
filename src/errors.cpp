#include "conformod/errors.h"

namespace conformod {

std::string libraryFieldName(const RequestField& field) {
  return field.value.empty() ? field.name : field.name + " " + field.value;
}

std::string FieldText::render(FieldNamer name) const {
  std::string out;
  std::size_t next = 0, from = 0;
  for (std::size_t at = text.find("{}"); at != std::string::npos; at = text.find("{}", from)) {
    out.append(text, from, at - from);
    if (next < fields.size()) out += name(fields[next++]);
    from = at + 2;
  }
  return out.append(text, from);
}

Error::Error(ErrorKind kind, RequestField field, const std::string& reason)
    : std::runtime_error(libraryFieldName(field) + ": " + reason), kind_(kind), field_(std::move(field)), reason_(reason) {}

Error::Error(ErrorKind kind, const std::string& message, FieldText hint)
    : std::runtime_error(message + "; " + hint.render()), kind_(kind), reason_(message), hint_(std::move(hint)) {}

std::string Error::message(FieldNamer name) const {
  const std::string text = field_ ? (context_.empty() ? "" : context_ + ": ") + name(*field_) + ": " + reason_ : reason_;
  return hint_.empty() ? text : text + "; " + hint_.render(name);
}

Error Error::withContext(const std::string& context) const {
  const std::string what = this->what();
  if (what.rfind(context + ":", 0) == 0) return *this;
  Error e(kind_, context + ": " + what);
  e.field_ = field_;
  e.reason_ = field_ ? reason_ : context + ": " + reason_;  // without a field, the context leads the reason
  e.hint_ = hint_;
  e.context_ = context_.empty() ? context : context + ": " + context_;
  return e;
}

void rethrowWithContext(const Error& error, const std::string& context) {
  const Error e = error.withContext(context);
  switch (e.kind()) {
    case ErrorKind::InvalidInput: throw InvalidInputError(e);
    case ErrorKind::Topology: throw TopologyError(e);
    case ErrorKind::InvalidRequest:
    case ErrorKind::InvalidValue: throw InvalidRequestError(e);
    case ErrorKind::Numerical: throw NumericalError(e);
  }
  throw e;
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
