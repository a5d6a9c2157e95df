#pragma once
/// \file shape_json.h
/// The one JSON codec of the shape layer's types, used by every writer and reader: the CLI (`compare --json`,
/// `index ... --json`), the Python module (`Descriptor.to_dict()`, `Index.list()`, pickling, ...) and the
/// distributed indexer (entries computed on a Dask worker travel to the client as this JSON). The index's stored
/// labelling column is the same loop codec (labellingToJson, shape_descriptor.h).
/// Doubles are written with 17 significant digits, so descriptor -> JSON -> descriptor is exact; non-finite
/// numbers (an unknown uncertainty) are written as null and read back as +inf.
///
/// Descriptor: {"class", "loops", "invariants", "uncertainty", "uncertainty_source", "quality", "labelling":
/// [{min_vertex, vertices, length, role[, roundness][, hyperbolic_length, hyperbolic_length_uncertainty]}],
/// "bounds": [lo, hi] | null, "corners": [p1..p4] | null,
/// "sampling_uncertainty": [per invariant, null: unknown] | null, "class_key": "quadrilateral/1" ... "genus2/0"}, and
/// for period matrices "genus", "invariant_bounds": [[lo, hi] per energy], "reduced_period_matrix": {"re", "im"}.
/// Comparison: {"distance", "distance_bounds", "equivalent": true|false|null, "verdict", "rigorous", "of":
/// "smooth"|"mesh", "reason"}.
///
/// Each type has a value form (conformod::io, nlohmann::json: for front ends that add their own keys) and a text
/// form (compact JSON).

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "conformod/shape/shape_distance.h"
#include "conformod/shape/shape_index.h"

namespace conformod {

namespace io {

nlohmann::json toJson(const ShapeDescriptor& d);
/// \throw InvalidInputError on missing or mistyped fields; InvalidRequestError if it is inconsistent
/// (validateDescriptor).
ShapeDescriptor descriptorFromJson(const nlohmann::json& j);
/// "reason" is explanation(c, name): the hint's fields named by the front end.
nlohmann::json toJson(const ShapeComparison& c, FieldNamer name = &libraryFieldName);
nlohmann::json toJson(const IndexEntry& e);
/// \throw InvalidInputError on missing or mistyped fields.
IndexEntry entryFromJson(const nlohmann::json& j);
nlohmann::json toJson(const Neighbour& n, int rank, FieldNamer name = &libraryFieldName);
nlohmann::json toJson(const IndexStats& s);
nlohmann::json toJson(const IndexAddSummary& s);

}  // namespace io

std::string descriptorToJson(const ShapeDescriptor& d);
/// \throw InvalidInputError on malformed JSON or missing fields; InvalidRequestError if it is inconsistent
/// (validateDescriptor).
ShapeDescriptor descriptorFromJson(const std::string& json);

/// true (Yes) / false (No) / null (Undecided) inside the comparison JSON.
std::string comparisonToJson(const ShapeComparison& c, FieldNamer name = &libraryFieldName);

/// One index row: {"id", "path", "content_hash", "bytes", "request", "label", "status", "vertices", "faces",
/// "timings_s": {read, solve, total}, "version", "added_at"} plus "descriptor" (ok) or "error": {kind, message}.
std::string entryToJson(const IndexEntry& e);
/// \throw InvalidInputError on malformed JSON.
IndexEntry entryFromJson(const std::string& json);

/// A neighbour of a query: the comparison fields plus "rank", "id", "label", "path", "invariants", "bounds".
std::string neighbourToJson(const Neighbour& n, int rank, FieldNamer name = &libraryFieldName);

/// {"entries", "ok", "errors", "labelled", "by_class", "by_label", "by_error_kind", "by_version", "compute_s"}.
std::string statsToJson(const IndexStats& s);

/// {"files": [{path, status, id, message, seconds}], "added", "updated", "unchanged", "relabelled", "failed",
/// "cancelled", "seconds"}.
std::string addSummaryToJson(const IndexAddSummary& s);

}  // namespace conformod
