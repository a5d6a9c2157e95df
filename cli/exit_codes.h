#pragma once
// The CLI's exit codes (a documented contract), its usage error, and how its messages name a request field: as
// the flag a user typed.

#include <string>

#include "conformod/errors.h"

namespace conformod::cli {

/// Exit code of a command line the CLI cannot use, and of a value a flag never takes.
constexpr int kExitUsage = 2;

/// Exit code of each kind of failure: 2 usage, 3 invalid input, 4 topology or request, 5 numerical.
constexpr int exitCode(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::InvalidValue: return kExitUsage;
    case ErrorKind::InvalidInput: return 3;
    case ErrorKind::Topology:
    case ErrorKind::InvalidRequest: return 4;
    case ErrorKind::Numerical: return 5;
  }
  return 1;
}

/// Exit code when the Dask scheduler cannot be reached (or Dask is not installed): `index add --scheduler`.
constexpr int kExitCluster = 6;

/// A command line the CLI cannot use: a malformed or missing flag, flags that exclude each other (exit 2).
class UsageError : public InvalidRequestError {
 public:
  explicit UsageError(const std::string& m) : InvalidRequestError(m, ErrorKind::InvalidValue) {}
  UsageError(RequestField field, const std::string& reason)
      : InvalidRequestError(std::move(field), reason, ErrorKind::InvalidValue) {}
};

/// A library field as its flag: "outer_vertex" → "--outer-vertex", "k" → "-k"; the value after a space. The
/// error estimate, on by default, is switched by `--no-error-estimate`: "error_estimate true" is "drop
/// --no-error-estimate".
inline std::string flagName(const RequestField& field) {
  if (field.name == "error_estimate")
    return field.value == "false" ? "--no-error-estimate" : "drop --no-error-estimate";
  std::string flag = field.name.size() == 1 ? "-" + field.name : "--" + field.name;
  for (char& c : flag)
    if (c == '_') c = '-';
  return field.value.empty() ? flag : flag + " " + field.value;
}

/// The one-line message of an error as the CLI prints it (fields named as flags).
inline std::string cliMessage(const Error& e) { return e.message(&flagName); }

}  // namespace conformod::cli
