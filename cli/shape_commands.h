#pragma once
// The shape-analysis subcommands (compare, index ...) and the JSON forms of their library types.

#include <CLI/CLI.hpp>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "conformod/shape/shape_distance.h"
#include "conformod/shape/shape_index.h"

namespace conformod::cli {

void registerCompareCommand(CLI::App& app);
void registerIndexCommand(CLI::App& app);

/// A double that JSON can hold (non-finite → null).
inline nlohmann::json finiteOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); }

inline nlohmann::json descriptorJson(const ShapeDescriptor& d) {
  nlohmann::json unc = nlohmann::json::array();
  for (double u : d.uncertainty) unc.push_back(finiteOrNull(u));
  nlohmann::json loops = nlohmann::json::array();
  for (const LoopLabel& l : d.loops) {
    nlohmann::json j = {{"min_vertex", l.minVertex}, {"vertices", l.vertices}, {"length", l.length}, {"role", l.role}};
    if (d.kind == ModuleKind::CircleDomain) j["roundness"] = l.roundness;
    loops.push_back(std::move(j));
  }
  nlohmann::json j = {{"class", toString(d.kind)},       {"loops", d.loopCount},
                      {"invariants", d.invariants},      {"uncertainty", unc},
                      {"quality", finiteOrNull(d.quality)}, {"labelling", loops}};
  j["bounds"] = d.bounds ? nlohmann::json{d.bounds->lo, d.bounds->hi} : nlohmann::json();
  j["corners"] = d.corners ? nlohmann::json(*d.corners) : nlohmann::json();
  return j;
}

/// true / false / null.
inline nlohmann::json equivalenceJson(Equivalence e) {
  switch (e) {
    case Equivalence::Yes: return true;
    case Equivalence::No: return false;
    case Equivalence::Undecided: return nullptr;
  }
  return nullptr;
}

inline nlohmann::json comparisonJson(const ShapeComparison& c) {
  return {{"distance", c.distance},
          {"distance_bounds", {finiteOrNull(c.distanceBounds.lo), finiteOrNull(c.distanceBounds.hi)}},
          {"equivalent", equivalenceJson(c.equivalent)},
          {"verdict", toString(c.equivalent)},
          {"rigorous", c.rigorous},
          {"reason", c.reason}};
}

inline nlohmann::json entryJson(const IndexEntry& e) {
  nlohmann::json j = {{"id", e.id},
                      {"path", e.path},
                      {"content_hash", e.contentHash.empty() ? nlohmann::json() : nlohmann::json(e.contentHash)},
                      {"bytes", e.fileBytes},
                      {"request", e.request},
                      {"label", e.label},
                      {"status", e.ok ? "ok" : "error"},
                      {"vertices", e.vertices},
                      {"faces", e.faces},
                      {"timings_s", {{"read", e.readSeconds}, {"solve", e.solveSeconds}, {"total", e.totalSeconds}}},
                      {"version", e.version},
                      {"added_at", e.addedAt}};
  if (e.ok) j["descriptor"] = descriptorJson(e.descriptor);
  else j["error"] = {{"kind", e.errorKind}, {"message", e.errorMessage}};
  return j;
}

}  // namespace conformod::cli
