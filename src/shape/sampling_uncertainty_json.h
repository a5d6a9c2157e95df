#pragma once
// The sampling uncertainty of a descriptor as JSON (an array, null entries for unknown; null when empty), and back
// (null or absent: empty): one form for the index row's labelling, the descriptor JSON and so the Python dict.
// Its sides (ShapeDescriptor::samplingSide) go beside it as "sampling_side" (an array of -1/0/1, absent when empty).

#include <nlohmann/json.hpp>

#include "conformod/shape/shape_descriptor.h"

namespace conformod {

nlohmann::json samplingUncertaintyJson(const ShapeDescriptor& d);
void samplingUncertaintyFromJson(const nlohmann::json& j, ShapeDescriptor& d);

/// Writes "sampling_side" into the object `j` if d has sides; reads it back (absent: empty).
void addSamplingSide(const ShapeDescriptor& d, nlohmann::json& j);
void samplingSideFromJson(const nlohmann::json& j, ShapeDescriptor& d);

}  // namespace conformod
