#pragma once
/// \file errors.h
/// Typed exceptions thrown by the conformod library. The library never prints or exits;
/// the CLI maps each type to a one-line message and a documented exit code (see exitCode()).

#include <stdexcept>
#include <string>

namespace conformod {

/// Categories of failure, each with a stable CLI exit code.
enum class ErrorKind {
  Usage,        ///< bad command-line usage (exit 2)
  InvalidInput, ///< unreadable, corrupt or geometrically invalid mesh file (exit 3)
  Topology,     ///< mesh topology not supported by the requested computation, or invalid request (exit 4)
  Numerical,    ///< a solver failed or did not converge (exit 5)
};

/// Exit code the CLI uses for each kind of failure.
constexpr int exitCode(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::Usage: return 2;
    case ErrorKind::InvalidInput: return 3;
    case ErrorKind::Topology: return 4;
    case ErrorKind::Numerical: return 5;
  }
  return 1;
}

/// Base class of every conformod exception.
class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

/// File missing, unreadable, truncated, not a mesh, or a mesh with invalid geometry/connectivity.
class InvalidInputError : public Error {
 public:
  explicit InvalidInputError(const std::string& m) : Error(ErrorKind::InvalidInput, m) {}
};

/// Valid mesh whose topology the computation does not accept (closed, genus > 0, several components),
/// or a request that does not fit the mesh (e.g. corners not on the boundary).
class TopologyError : public Error {
 public:
  explicit TopologyError(const std::string& m) : Error(ErrorKind::Topology, m) {}
};

/// Invalid request parameters for a valid mesh (same exit code as TopologyError).
class InvalidRequestError : public Error {
 public:
  explicit InvalidRequestError(const std::string& m) : Error(ErrorKind::Topology, m) {}
};

/// Factorization failure, non-convergence, or a non-finite result.
class NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& m) : Error(ErrorKind::Numerical, m) {}
};

/// Command-line usage errors raised by front ends built on the library.
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& m) : Error(ErrorKind::Usage, m) {}
};

/// Rethrows `e` as the same exception type with "<context>: " before its message, unless the message already
/// starts with it (so a file name is never repeated). Used to make every message name the file it is about.
[[noreturn]] void rethrowWithContext(const Error& e, const std::string& context);

/// `text` with every byte sequence that is not valid UTF-8 replaced by U+FFFD, so that it can go into JSON
/// or the index whatever a file (or a file name) contained.
std::string validUtf8(const std::string& text);

}  // namespace conformod
