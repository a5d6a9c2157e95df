#pragma once
// The shape-analysis subcommands (compare, index ...) and the JSON forms of their library types
// (conformod/io/shape_json.h is the one codec; these are its value forms, for printing).

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "exit_codes.h"
#include "conformod/shape/shape_distance.h"
#include "conformod/shape/shape_index.h"
#include "conformod/io/shape_json.h"

namespace conformod::cli {

void registerCompareCommand(CLI::App& app);
void registerIndexCommand(CLI::App& app);

/// Replaces the process with `python3 -m conformod.dask ARGS...` (distributed_add.cpp); exits 6 if it cannot.
[[noreturn]] void execDistributedAdd(const std::vector<std::string>& args);

inline nlohmann::json descriptorJson(const ShapeDescriptor& d) { return io::toJson(d); }
inline nlohmann::json comparisonJson(const ShapeComparison& c) { return io::toJson(c); }
inline nlohmann::json entryJson(const IndexEntry& e) { return io::toJson(e); }
inline nlohmann::json neighbourJson(const Neighbour& n, int rank) { return io::toJson(n, rank); }

}  // namespace conformod::cli
