#pragma once
// Internal: the JSON form of a descriptor's loops, the one writer and reader of LoopLabel. The index stores it (its
// labelling column, labellingToJson) and the io layer's descriptor codec embeds it (conformod/io/shape_json.h).

#include <nlohmann/json.hpp>
#include <string>

#include "conformod/shape/shape_descriptor.h"

namespace conformod::detail {

/// [{min_vertex, vertices, length, role[, roundness][, hyperbolic_length][, hyperbolic_length_uncertainty]}]:
/// roundness for circle domains (and wherever it is non-zero), the hyperbolic fields where they are finite.
nlohmann::json loopLabelsToJson(const ShapeDescriptor& d);
/// Replaces d.loops; absent hyperbolic fields are NaN (unknown). \throw nlohmann::json::exception if malformed.
void loopLabelsFromJson(const nlohmann::json& loops, ShapeDescriptor& d);

}  // namespace conformod::detail
