#pragma once
// The sampling uncertainty of a descriptor as JSON (an array, null entries for unknown; null when empty), and back
// (null or absent: empty): one form for the index row's labelling, the descriptor JSON and so the Python dict.

#include <nlohmann/json.hpp>

#include "conformod/shape/shape_descriptor.h"

namespace conformod {

nlohmann::json samplingUncertaintyJson(const ShapeDescriptor& d);
void samplingUncertaintyFromJson(const nlohmann::json& j, ShapeDescriptor& d);

}  // namespace conformod
