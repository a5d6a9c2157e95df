#pragma once
// Internal: the period-matrix part of a shape descriptor (shape_descriptor.h): built from a module report, checked,
// and its JSON fields, one form for the index row's labelling and the descriptor codec (conformod/io/shape_json.h).

#include <nlohmann/json.hpp>
#include <string>

#include "conformod/shape/shape_descriptor.h"

namespace conformod::detail {

/// Fills genus, invariants (the energy spectrum), invariantBounds, uncertainty, quality and the reduced Ω.
void describePeriodMatrixInto(ShapeDescriptor& d, const PeriodMatrixModule& result, const TopologyInfo& topology);
/// \throw InvalidRequestError (message starting with `what`) unless the period-matrix fields are consistent.
void validatePeriodMatrixDescriptor(const ShapeDescriptor& d, const std::string& what);

/// Adds "genus", "invariant_bounds": [[lo, hi], ...] and "reduced_period_matrix": {"re", "im"} (g rows each) of a
/// period-matrix descriptor to j; nothing for the other kinds.
void addPeriodMatrixFields(const ShapeDescriptor& d, nlohmann::json& j);
/// Reads them back (the other kinds: nothing). \throw nlohmann::json::exception if missing or malformed.
void periodMatrixFieldsFromJson(const nlohmann::json& j, ShapeDescriptor& d);

}  // namespace conformod::detail
