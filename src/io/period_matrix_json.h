#pragma once
// Internal: the JSON fields of a period-matrix result (docs/period-matrices.md "JSON"), added to the module
// document by module_json.cpp.

#include <nlohmann/json.hpp>

#include "conformod/invariants/module.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod::detail {

/// "class_key", "period_matrix", "energy_spectrum" and "double" (null for a closed surface).
nlohmann::json periodMatrixFields(const PeriodMatrixModule& result, const TopologyInfo& topology,
                                  const TriangleMesh& mesh);

}  // namespace conformod::detail
