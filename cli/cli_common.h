#pragma once
// Shared pieces of the conformod subcommands: JSON fragments, options, output helpers (loading: mesh/load_mesh.h).

#include <CLI/CLI.hpp>
#include <chrono>
#include <array>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <string>

#include "exit_codes.h"
#include "conformod/elapsed.h"
#include "conformod/errors.h"
#include "conformod/mesh/load_mesh.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod::cli {

using Clock = std::chrono::steady_clock;

/// Help of the --no-error-estimate flag (module, compare, index add/query/classify).
inline constexpr const char* kNoErrorEstimateHelp =
    "circle domains: skip the second solve on the subdivided mesh that estimates each invariant's error "
    "(faster; uncertainties are then unknown and equivalence verdicts undecided)";

/// Runs f(); a conformod error it throws is rethrown with "<path>: " in front (if not already there), so
/// that every error line names the file it is about.
template <typename F>
auto aboutFile(const std::string& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const Error& e) {
    rethrowWithContext(e, path);
  }
}

/// Adds `--weld none|exact` (how exactly coincident points of OBJ/OFF/PLY files are treated).
CLI::Option* addWeldOption(CLI::App& cmd, std::string& weld);

nlohmann::json loopJson(const BoundaryLoop& loop);
nlohmann::json topologyJson(const TopologyInfo& info);
nlohmann::json inputJson(const LoadedMesh& m);

/// `--corners P1,P2,P3,P4` (input ids) or "auto"/not given (nullopt): parseCornerList.
/// \throw UsageError on a malformed list.
std::optional<std::array<long long, 4>> parseCornersOption(const std::string& text);

/// Adds a corners option (`--corners` or a variant) to a subcommand; an explicitly empty value is refused
/// (it would otherwise read as "not given", i.e. auto).
CLI::Option* addCornersOption(CLI::App& cmd, const std::string& name, std::string& corners, const std::string& help);

/// Prints a JSON document (one object, one line per key) to stdout.
void printJson(const nlohmann::json& j);

/// Subcommand registration (each in its own source file).
void registerInfoCommand(CLI::App& app);
void registerModuleCommand(CLI::App& app);
void registerGenerateCommand(CLI::App& app);

}  // namespace conformod::cli
