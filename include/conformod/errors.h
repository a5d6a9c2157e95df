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

namespace conformod {

/// Categories of failure.
enum class ErrorKind {
  Usage,           ///< an option's text cannot be parsed (a malformed list, an unknown choice)
  InvalidInput,    ///< unreadable, corrupt or geometrically invalid mesh file
  Topology,        ///< mesh topology not supported by the requested computation
  InvalidRequest,  ///< a request parameter that is out of range or does not fit the mesh
  Numerical,       ///< a solver failed or did not converge
};

/// The request parameter an error is about: its library name (snake_case) and the value given ("" if none).
struct RequestField {
  std::string name;
  std::string value;
};

/// How a front end names a field: "--outer-vertex 7", "outer_vertex=7".
using FieldNamer = std::string (*)(const RequestField& field);

/// Base class of every conformod exception.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind), reason_(message) {}
  /// A refusal of one parameter; what() names it in the library's own words ("outer_vertex 7: <reason>").
  Error(ErrorKind kind, RequestField field, const std::string& reason);
  ErrorKind kind() const { return kind_; }
  const std::optional<RequestField>& field() const { return field_; }
  const std::string& reason() const { return reason_; }
  const std::string& context() const { return context_; }
  /// The message with the field (if any) named by the front end: "<context>: <name(field)>: <reason>".
  std::string message(FieldNamer name) const;
  /// The same error with "<context>: " before its message, unless it already starts with it.
  Error withContext(const std::string& context) const;

 private:
  ErrorKind kind_;
  std::optional<RequestField> field_;
  std::string reason_;
  std::string context_;
};

/// File missing, unreadable, truncated, not a mesh, or a mesh with invalid geometry/connectivity.
class InvalidInputError : public Error {
 public:
  explicit InvalidInputError(const std::string& m) : Error(ErrorKind::InvalidInput, m) {}
  explicit InvalidInputError(const Error& e) : Error(e) {}
};

/// Valid mesh whose topology the computation does not accept (closed, genus > 0, several components).
class TopologyError : public Error {
 public:
  explicit TopologyError(const std::string& m) : Error(ErrorKind::Topology, m) {}
  explicit TopologyError(const Error& e) : Error(e) {}
};

/// A request parameter out of range, or one that does not fit the mesh (e.g. corners not on the boundary).
class InvalidRequestError : public Error {
 public:
  explicit InvalidRequestError(const std::string& m) : Error(ErrorKind::InvalidRequest, m) {}
  InvalidRequestError(RequestField field, const std::string& reason)
      : Error(ErrorKind::InvalidRequest, std::move(field), reason) {}
  explicit InvalidRequestError(const Error& e) : Error(e) {}
};

/// Factorization failure, non-convergence, or a non-finite result.
class NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& m) : Error(ErrorKind::Numerical, m) {}
  explicit NumericalError(const Error& e) : Error(e) {}
};

/// An option's text that cannot be parsed (a malformed id list, an unknown choice).
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& m) : Error(ErrorKind::Usage, m) {}
  UsageError(RequestField field, const std::string& reason) : Error(ErrorKind::Usage, std::move(field), reason) {}
  explicit UsageError(const Error& e) : Error(e) {}
};

/// Rethrows `e` as the same exception type with "<context>: " before its message, unless the message already
/// starts with it (so a file name is never repeated). Used to make every message name the file it is about.
[[noreturn]] void rethrowWithContext(const Error& e, const std::string& context);

/// `text` with every byte sequence that is not valid UTF-8 replaced by U+FFFD, so that it can go into JSON
/// or the index whatever a file (or a file name) contained.
std::string validUtf8(const std::string& text);

}  // namespace conformod
