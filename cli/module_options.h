#pragma once
// The module command's request options (--corners, --refine-to, --cut-vertex, --outer-vertex, ...) for the
// commands that compute a module on the way to something else (view, serve): same names, help and checks.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "cli_common.h"
#include "conformod/invariants/module.h"

namespace conformod::cli {

struct ModuleRequestOptions {
  /// The parsed request (call after parsing). \throw UsageError like `module` on a bad value.
  std::function<ModuleRequest()> request;
  /// The warnings `module` prints for this request and report (repairs, automatic corners, the report's own).
  std::function<std::vector<std::string>(const ModuleRequest&, const LoadedMesh&, const ModuleReport&)> warnings;
};

/// Adds the options to a subcommand (defined in module_command.cpp, beside `module`'s own use of them).
ModuleRequestOptions addModuleRequestOptions(CLI::App& cmd);

}  // namespace conformod::cli
