#pragma once
// The shape-analysis subcommands (compare, index ...) and the JSON forms of their library types
// (shape_json.h is the one serializer; these wrap its text as nlohmann::json values for printing).

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "conformod/shape/shape_distance.h"
#include "conformod/shape/shape_index.h"
#include "conformod/shape/shape_json.h"

namespace conformod::cli {

void registerCompareCommand(CLI::App& app);
void registerIndexCommand(CLI::App& app);

/// The --metric values of compare and index query/classify/matrix, and their help.
inline const std::vector<std::string> kMetricNames = {"auto", "matched", "log", "l2", "hyperbolic"};
inline constexpr const char* kMetricHelp =
    "'auto' (default): 'matched' for circle domains with >= 3 loops, else 'log'; 'matched': the log distance "
    "minimised over every correspondence of the loops and the mirror image (labelling-free); 'log': |log m1 - log "
    "m2|, log on every radius, in the stored labelling; 'l2': the paper's Euclidean distance; 'hyperbolic': the "
    "sorted hyperbolic boundary lengths";

/// Exit code when the Dask scheduler cannot be reached (or Dask is not installed): `index add --scheduler`.
constexpr int kExitCluster = 6;
/// Replaces the process with `python3 -m conformod.dask ARGS...` (distributed_add.cpp); exits 6 if it cannot.
[[noreturn]] void execDistributedAdd(const std::vector<std::string>& args);

inline nlohmann::json descriptorJson(const ShapeDescriptor& d) { return nlohmann::json::parse(descriptorToJson(d)); }
inline nlohmann::json comparisonJson(const ShapeComparison& c) { return nlohmann::json::parse(comparisonToJson(c)); }
inline nlohmann::json entryJson(const IndexEntry& e) { return nlohmann::json::parse(entryToJson(e)); }
inline nlohmann::json neighbourJson(const Neighbour& n, int rank) {
  return nlohmann::json::parse(neighbourToJson(n, rank));
}

}  // namespace conformod::cli
