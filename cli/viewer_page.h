#pragma once
// The interactive viewer page (viewer/): one self-contained HTML file with three.js bundled in at build time
// and the mesh + results embedded as JSON with base64 typed arrays. Shared by `view` (file) and `serve` (live).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_common.h"
#include "conformod/invariants/module.h"

namespace conformod::cli {

/// Whether this executable was built with the viewer (-DCONFORMOD_VIEWER=ON, the default).
bool viewerAvailable();
/// A subcommand's help line, saying so when the viewer is not in this build.
std::string viewerHelp(const std::string& help);
/// \throw UsageError (exit 2) naming the build option when the viewer was left out of this build.
void requireViewer(const std::string& command);

/// Default of --display-triangles: above this many triangles the page draws a vertex-clustered display mesh (it
/// says so); all vertices stay in the page, so ids, positions and picking stay exact.
constexpr int kMaxDisplayTriangles = 400'000;

/// Adds --display-triangles N to view / serve.
void addDisplayTrianglesOption(CLI::App& cmd, int& maxTriangles);

/// The surface part of the page data: positions, input ids, display faces, boundary loops.
nlohmann::json viewerMeshJson(const LoadedMesh& m, int maxDisplayTriangles);
/// The results part: method, module, bracket, invariants, warnings, corners, per-vertex map, loop roles.
nlohmann::json viewerResultJson(const LoadedMesh& m, const ModuleReport& report, const std::vector<std::string>& warnings);
/// The whole page for data {"mesh": ..., "result": ..., "live": bool, "title": ...}.
std::string viewerPage(const nlohmann::json& data);

}  // namespace conformod::cli
