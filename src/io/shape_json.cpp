#include "conformod/io/shape_json.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "../shape/labelling_json.h"
#include "../shape/period_matrix_descriptor.h"
#include "../shape/sampling_uncertainty_json.h"
#include "conformod/errors.h"
#include "json_text.h"

namespace conformod {
namespace {

using nlohmann::json;

json finiteOrNull(double x) { return std::isfinite(x) ? json(x) : json(); }
double numberOrInf(const json& j) { return j.is_null() ? std::numeric_limits<double>::infinity() : j.get<double>(); }

/// The source a descriptor JSON without "uncertainty_source" (written before the field existed) had.
std::string impliedUncertaintySource(const ShapeDescriptor& d) {
  if (d.kind != ModuleKind::CircleDomain) return "bracket";
  for (double u : d.uncertainty)
    if (std::isfinite(u)) return "richardson";
  return "none";
}

ShapeDescriptor descriptorFrom(const json& j) {
  ShapeDescriptor d;
  d.kind = moduleKindFromString(j.at("class").get<std::string>());
  d.loopCount = j.at("loops").get<int>();
  d.invariants = j.at("invariants").get<std::vector<double>>();
  for (const json& u : j.at("uncertainty")) d.uncertainty.push_back(numberOrInf(u));
  d.quality = numberOrInf(j.at("quality"));
  detail::loopLabelsFromJson(j.at("labelling"), d);
  if (const json& b = j.at("bounds"); !b.is_null()) d.bounds = Interval{b.at(0).get<double>(), b.at(1).get<double>()};
  if (const json& c = j.at("corners"); !c.is_null()) d.corners = c.get<std::array<long long, 4>>();
  samplingUncertaintyFromJson(j.value("sampling_uncertainty", json()), d);
  samplingSideFromJson(j, d);
  detail::periodMatrixFieldsFromJson(j, d);
  d.uncertaintySource = j.contains("uncertainty_source") ? j.at("uncertainty_source").get<std::string>()
                                                         : impliedUncertaintySource(d);
  validateDescriptor(d);
  return d;
}

IndexEntry entryFrom(const json& j) {
  IndexEntry e;
  e.id = j.value("id", -1LL);
  e.path = j.at("path").get<std::string>();
  if (const json& h = j.at("content_hash"); !h.is_null()) e.contentHash = h.get<std::string>();
  e.fileBytes = j.at("bytes").get<long long>();
  e.request = j.at("request").get<std::string>();
  e.label = j.value("label", std::string());
  e.ok = j.at("status").get<std::string>() == "ok";
  e.vertices = j.at("vertices").get<long long>();
  e.faces = j.at("faces").get<long long>();
  const json& t = j.at("timings_s");
  e.readSeconds = t.at("read").get<double>();
  e.solveSeconds = t.at("solve").get<double>();
  e.totalSeconds = t.at("total").get<double>();
  e.version = j.at("version").get<std::string>();
  e.addedAt = j.at("added_at").get<std::string>();
  if (e.ok) {
    e.descriptor = descriptorFrom(j.at("descriptor"));
  } else {
    e.errorKind = j.at("error").at("kind").get<std::string>();
    e.errorMessage = j.at("error").at("message").get<std::string>();
  }
  return e;
}

json equivalenceValue(Equivalence e) {
  switch (e) {
    case Equivalence::Yes: return true;
    case Equivalence::No: return false;
    case Equivalence::Undecided: return nullptr;
  }
  return nullptr;
}

/// f(j), with the JSON library's errors (missing field, wrong type) as InvalidInputError about `what`.
template <class F>
auto decoded(const char* what, F&& f) {
  try {
    return f();
  } catch (const json::exception& e) {
    throw InvalidInputError(std::string("malformed ") + what + " JSON: " + e.what());
  }
}

/// The matched metric's loop correspondence, [{"a": min vertex in A, "b": in B, "role": A's role}, ...] (else []).
json correspondenceArray(const ShapeComparison& c) {
  json out = json::array();
  for (const auto& p : c.correspondence) out.push_back({{"a", p.a}, {"b", p.b}, {"role", p.role}});
  return out;
}

}  // namespace

namespace io {

json toJson(const ShapeDescriptor& d) {
  json unc = json::array();
  for (double u : d.uncertainty) unc.push_back(finiteOrNull(u));
  json j = {{"class", toString(d.kind)},
          {"class_key", d.classKey()},
          {"loops", d.loopCount},
          {"invariants", d.invariants},
          {"uncertainty", unc},
          {"uncertainty_source", d.uncertaintySource},
          {"quality", finiteOrNull(d.quality)},
          {"labelling", detail::loopLabelsToJson(d)},
          {"bounds", d.bounds ? json{d.bounds->lo, d.bounds->hi} : json()},
          {"corners", d.corners ? json(*d.corners) : json()},
          {"sampling_uncertainty", samplingUncertaintyJson(d)}};
  addSamplingSide(d, j);
  detail::addPeriodMatrixFields(d, j);
  return j;
}

ShapeDescriptor descriptorFromJson(const json& j) {
  return decoded("shape descriptor", [&] { return descriptorFrom(j); });
}

json toJson(const ShapeComparison& c, FieldNamer name) {
  return {{"distance", c.distance},
          {"distance_bounds", {finiteOrNull(c.distanceBounds.lo), finiteOrNull(c.distanceBounds.hi)}},
          {"equivalent", equivalenceValue(c.equivalent)},
          {"verdict", toString(c.equivalent)},
          {"rigorous", c.rigorous},
          {"of", toString(c.of)},
          {"reason", explanation(c, name)},
          {"metric", toString(c.metric)},
          {"correspondence", correspondenceArray(c)},
          {"mirrored", c.mirrored}};
}

json toJson(const IndexEntry& e) {
  json j = {{"id", e.id},
            {"path", e.path},
            {"content_hash", e.contentHash.empty() ? json() : json(e.contentHash)},
            {"bytes", e.fileBytes},
            {"request", e.request},
            {"label", e.label},
            {"status", e.ok ? "ok" : "error"},
            {"vertices", e.vertices},
            {"faces", e.faces},
            {"timings_s", {{"read", e.readSeconds}, {"solve", e.solveSeconds}, {"total", e.totalSeconds}}},
            {"version", e.version},
            {"added_at", e.addedAt}};
  if (e.ok) j["descriptor"] = toJson(e.descriptor);
  else j["error"] = {{"kind", e.errorKind}, {"message", e.errorMessage}};
  return j;
}

IndexEntry entryFromJson(const json& j) {
  return decoded("index entry", [&] { return entryFrom(j); });
}

json toJson(const Neighbour& n, int rank, FieldNamer name) {
  json j = toJson(n.comparison, name);
  j["rank"] = rank;
  j["id"] = n.entry.id;
  j["label"] = n.entry.label;
  j["path"] = n.entry.path;
  j["invariants"] = n.entry.descriptor.invariants;
  const auto& b = n.entry.descriptor.bounds;
  j["bounds"] = b ? json{b->lo, b->hi} : json();
  return j;
}

json toJson(const IndexStats& s) {
  return {{"entries", s.entries},         {"ok", s.ok},
          {"errors", s.errors},           {"labelled", s.labelled},
          {"by_class", s.byClass},        {"by_label", s.byLabel},
          {"by_error_kind", s.byErrorKind}, {"by_version", s.byVersion},
          {"compute_s", s.computeSeconds}};
}

json toJson(const IndexAddSummary& s) {
  json files = json::array();
  for (const auto& o : s.outcomes)
    files.push_back({{"path", o.path}, {"status", toString(o.status)}, {"id", o.id}, {"message", o.message},
                     {"seconds", o.seconds}});
  return {{"files", files},           {"added", s.added},           {"updated", s.updated},
          {"unchanged", s.unchanged}, {"relabelled", s.relabelled}, {"failed", s.failed},
          {"cancelled", s.cancelled}, {"seconds", s.seconds}};
}

}  // namespace io

std::string descriptorToJson(const ShapeDescriptor& d) { return detail::jsonText(io::toJson(d)); }
std::string comparisonToJson(const ShapeComparison& c, FieldNamer name) {
  return detail::jsonText(io::toJson(c, name));
}
std::string entryToJson(const IndexEntry& e) { return detail::jsonText(io::toJson(e)); }
std::string neighbourToJson(const Neighbour& n, int rank, FieldNamer name) {
  return detail::jsonText(io::toJson(n, rank, name));
}
std::string statsToJson(const IndexStats& s) { return detail::jsonText(io::toJson(s)); }
std::string addSummaryToJson(const IndexAddSummary& s) { return detail::jsonText(io::toJson(s)); }

ShapeDescriptor descriptorFromJson(const std::string& text) {
  return decoded("shape descriptor", [&] { return descriptorFrom(nlohmann::json::parse(text)); });
}

IndexEntry entryFromJson(const std::string& text) {
  return decoded("index entry", [&] { return entryFrom(nlohmann::json::parse(text)); });
}

}  // namespace conformod
