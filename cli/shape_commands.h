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

/// The --metric values of compare and index query/classify/matrix, and their help.
inline const std::vector<std::string> kMetricNames = {"auto", "matched", "log", "l2", "hyperbolic"};
inline constexpr const char* kMetricHelp =
    "'auto' (default): 'matched' for circle domains with >= 3 loops, else 'log'; 'matched': the log distance "
    "minimised over every correspondence of the loops and the mirror image (labelling-free); 'log': |log m1 - log "
    "m2|, log on every radius, in the stored labelling; 'l2': the paper's Euclidean distance; 'hyperbolic': the "
    "sorted hyperbolic boundary lengths";

/// Replaces the process with `python3 -m conformod.dask ARGS...` (distributed_add.cpp); exits 6 if it cannot.
[[noreturn]] void execDistributedAdd(const std::vector<std::string>& args);

/// `--of smooth|mesh` (default smooth): what the verdicts are about (shape_distance.h VerdictOf).
inline void addVerdictOfOption(CLI::App& cmd, std::string& of) {
  cmd.add_option("--of", of,
                 "verdict about the 'smooth' surfaces the meshes sample (default: brackets widened by the sampling "
                 "uncertainty) or the 'mesh' itself (rigorous for quadrilaterals, annuli, tori)")
      ->check(CLI::IsMember({"smooth", "mesh"}));
}
/// "of the smooth surfaces" / "of the meshes", for the human-readable verdict.
inline std::string verdictSubject(VerdictOf of) {
  return of == VerdictOf::Smooth ? "of the smooth surfaces" : "of the meshes";
}

inline nlohmann::json descriptorJson(const ShapeDescriptor& d) { return io::toJson(d); }
inline nlohmann::json comparisonJson(const ShapeComparison& c) { return io::toJson(c, &flagName); }
inline nlohmann::json entryJson(const IndexEntry& e) { return io::toJson(e); }
inline nlohmann::json neighbourJson(const Neighbour& n, int rank) { return io::toJson(n, rank, &flagName); }

}  // namespace conformod::cli
