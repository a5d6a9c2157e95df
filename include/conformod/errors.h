#pragma once
/// \file errors.h
/// Typed exceptions thrown by the conformod library. The library never prints or exits; front ends map each
/// kind to their own form (the CLI: a one-line message and an exit code, cli/exit_codes.h; Python: an exception
/// class). A refusal of one request parameter carries that parameter (field, value, reason), so each front end
/// names it as its users typed it: the CLI as its flag (`--outer-vertex 7`), Python as its keyword
/// (`outer_vertex=7`). The library names a field in snake_case, as the Python keyword and ModuleRequest member.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace conformod {

/// Categories of failure.
enum class ErrorKind {
  InvalidInput,    ///< unreadable, corrupt or geometrically invalid mesh file
  Topology,        ///< mesh topology not supported by the requested computation
  InvalidRequest,  ///< a request parameter that is out of range for the mesh or does not fit it
  InvalidValue,    ///< a request parameter's value that the parameter never takes, whatever the mesh: text that
                   ///< cannot be read (a malformed list, an unknown choice) or a count below its minimum
  Numerical,       ///< a solver failed or did not converge
};

/// The request parameter an error is about: its library name (snake_case) and the value given ("" if none).
struct RequestField {
  std::string name;
  std::string value;
};

/// How a front end names a field: "--outer-vertex 7", "outer_vertex=7".
using FieldNamer = std::string (*)(const RequestField& field);

/// The library's own name of a field, as in what(): "outer_vertex 7", "refine_to".
std::string libraryFieldName(const RequestField& field);

/// A sentence that names request fields, for a front end to render in its own words: `text` holds "{}" where
/// each of `fields` goes, in order ("refine ({}) or raise {}" with refine_to, tolerance).
struct FieldText {
  std::string text;
  std::vector<RequestField> fields;
  bool empty() const { return text.empty(); }
  std::string render(FieldNamer name = &libraryFieldName) const;
};

/// Base class of every conformod exception.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind), reason_(message) {}
  /// A message followed by a hint that names request fields: what() is "<message>; <hint in the library's words>".
  Error(ErrorKind kind, const std::string& message, FieldText hint);
  /// A refusal of one parameter; what() names it in the library's own words ("outer_vertex 7: <reason>").
  Error(ErrorKind kind, RequestField field, const std::string& reason);
  ErrorKind kind() const { return kind_; }
  const std::optional<RequestField>& field() const { return field_; }
  const std::string& reason() const { return reason_; }
  const FieldText& hint() const { return hint_; }
  const std::string& context() const { return context_; }
  /// The message with the field and the hint's fields (if any) named by the front end:
  /// "<context>: <name(field)>: <reason>; <hint>".
  std::string message(FieldNamer name) const;
  /// The same error with "<context>: " before its message, unless it already starts with it.
  Error withContext(const std::string& context) const;

 private:
  ErrorKind kind_;
  std::optional<RequestField> field_;
  std::string reason_;
  FieldText hint_;
  std::string context_;
};

/// File missing, unreadable, truncated, not a mesh, or a mesh with invalid geometry/connectivity.
class InvalidInputError : public Error {
 public:
  explicit InvalidInputError(const std::string& m) : Error(ErrorKind::InvalidInput, m) {}
  InvalidInputError(const std::string& m, FieldText hint) : Error(ErrorKind::InvalidInput, m, std::move(hint)) {}
  explicit InvalidInputError(const Error& e) : Error(e) {}
};

/// Valid mesh whose topology the computation does not accept (closed, genus > 0, several components).
class TopologyError : public Error {
 public:
  explicit TopologyError(const std::string& m) : Error(ErrorKind::Topology, m) {}
  TopologyError(const std::string& m, FieldText hint) : Error(ErrorKind::Topology, m, std::move(hint)) {}
  explicit TopologyError(const Error& e) : Error(e) {}
};

/// A request parameter that the computation cannot use: kind() InvalidRequest (out of range for the mesh, or it
/// does not fit it, e.g. corners not on the boundary) or InvalidValue (a value the parameter never takes).
class InvalidRequestError : public Error {
 public:
  explicit InvalidRequestError(const std::string& m, ErrorKind kind = ErrorKind::InvalidRequest) : Error(kind, m) {}
  InvalidRequestError(RequestField field, const std::string& reason, ErrorKind kind = ErrorKind::InvalidRequest)
      : Error(kind, std::move(field), reason) {}
  explicit InvalidRequestError(const Error& e) : Error(e) {}
};

/// A value the parameter `field` never takes (kind InvalidValue): "weld fuzzy: takes 'none' or 'exact'".
inline InvalidRequestError invalidValue(RequestField field, const std::string& reason) {
  return InvalidRequestError(std::move(field), reason, ErrorKind::InvalidValue);
}

/// Factorization failure, non-convergence, or a non-finite result.
class NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& m) : Error(ErrorKind::Numerical, m) {}
  explicit NumericalError(const Error& e) : Error(e) {}
};

/// Rethrows `e` as the same exception type with "<context>: " before its message, unless the message already
/// starts with it (so a file name is never repeated). Used to make every message name the file it is about.
[[noreturn]] void rethrowWithContext(const Error& e, const std::string& context);

/// `text` with every byte sequence that is not valid UTF-8 replaced by U+FFFD, so that it can go into JSON
/// or the index whatever a file (or a file name) contained.
std::string validUtf8(const std::string& text);

}  // namespace conformod
