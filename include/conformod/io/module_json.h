#pragma once
/// \file module_json.h
/// The one JSON form of a ModuleReport: `conformod module --json` prints it, the Python module's results are
/// built from it (ModuleResult.to_dict() / to_json() return it). Documented field by field in docs/json.md;
/// the fields are a contract (add freely, never rename or remove).
///
/// Adding a field: set it in the typed result (invariants/*.h) and write it in that class's function in
/// src/io/module_json.cpp; the CLI and Python (to_dict(), and attribute access on the typed Python results) follow.

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "conformod/invariants/module.h"
#include "conformod/invariants/sampling_uncertainty.h"
#include "conformod/mesh/load_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

/// What only the front end knows: where the mesh came from, the complete warnings, and the time around the solve.
struct ModuleJsonContext {
  std::optional<std::string> path;    ///< "input.path"; nullopt (JSON null) for a mesh given as arrays
  std::vector<std::string> warnings;  ///< as reported to the user (moduleWarnings() plus the front end's own)
  double readSeconds = 0, cleanSeconds = 0, writeSeconds = 0, totalSeconds = 0;
  /// "sampling_uncertainty" when computed (`module --sampling-uncertainty`): {per_invariant, source, extrapolated,
  /// order, fine_vertices, safety, below_validated_size, seconds}; absent otherwise.
  std::optional<SamplingUncertainty> sampling = std::nullopt;
};

/// The context of a loaded file: its path, and its read and clean times ("clean": everything between the read and
/// the solve, the topology included).
ModuleJsonContext moduleJsonContext(const LoadedMesh& m);

/// The warnings of a module computation: the cleaning's repairs ("repaired: ..."), the mesh's warnings, the front
/// end's notes on the request (e.g. automatic corners used), then the report's own.
std::vector<std::string> moduleWarnings(const TriangleMesh& mesh, const ModuleReport& report,
                                        const std::vector<std::string>& requestNotes = {});

namespace io {
/// The value forms of the three documents below (for front ends that add keys before printing).
nlohmann::json toJson(const ModuleReport& report, const TriangleMesh& mesh, const ModuleJsonContext& context);
nlohmann::json toJson(const BoundaryLoop& loop);
nlohmann::json toJson(const TopologyInfo& info);
}  // namespace io

/// The whole document (compact JSON; doubles round-trip exactly, non-finite numbers are null). `mesh` is the
/// cleaned mesh the report was computed on (its input-id maps name the vertices).
std::string moduleReportToJson(const ModuleReport& report, const TriangleMesh& mesh, const ModuleJsonContext& context);

/// {"min_vertex", "vertices", "length"}.
std::string boundaryLoopToJson(const BoundaryLoop& loop);
/// {"genus", "boundary_loops", "components", "euler_characteristic", "class"}.
std::string topologyToJson(const TopologyInfo& info);

}  // namespace conformod
