#include "conformod/shape/shape_json.h"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "conformod/errors.h"
#include "json_text.h"

namespace conformod {
namespace {

using nlohmann::json;

json finiteOrNull(double x) { return std::isfinite(x) ? json(x) : json(); }
double numberOrInf(const json& j) { return j.is_null() ? std::numeric_limits<double>::infinity() : j.get<double>(); }

json descriptorObject(const ShapeDescriptor& d) {
  json unc = json::array();
  for (double u : d.uncertainty) unc.push_back(finiteOrNull(u));
  json loops = json::array();
  for (const LoopLabel& l : d.loops) {
    json j = {{"min_vertex", l.minVertex}, {"vertices", l.vertices}, {"length", l.length}, {"role", l.role}};
    if (d.kind == ModuleKind::CircleDomain) j["roundness"] = l.roundness;
    loops.push_back(std::move(j));
  }
  json j = {{"class", toString(d.kind)},      {"loops", d.loopCount},
            {"invariants", d.invariants},     {"uncertainty", unc},
            {"quality", finiteOrNull(d.quality)}, {"labelling", loops}};
  j["bounds"] = d.bounds ? json{d.bounds->lo, d.bounds->hi} : json();
  j["corners"] = d.corners ? json(*d.corners) : json();
  return j;
}

ShapeDescriptor descriptorFrom(const json& j) {
  ShapeDescriptor d;
  d.kind = moduleKindFromString(j.at("class").get<std::string>());
  d.loopCount = j.at("loops").get<int>();
  d.invariants = j.at("invariants").get<std::vector<double>>();
  for (const json& u : j.at("uncertainty")) d.uncertainty.push_back(numberOrInf(u));
  d.quality = numberOrInf(j.at("quality"));
  for (const json& l : j.at("labelling"))
    d.loops.push_back({l.at("min_vertex").get<int>(), l.at("vertices").get<int>(), l.at("length").get<double>(),
                       l.at("role").get<std::string>(), l.value("roundness", 0.0)});
  if (const json& b = j.at("bounds"); !b.is_null()) d.bounds = Interval{b.at(0).get<double>(), b.at(1).get<double>()};
  if (const json& c = j.at("corners"); !c.is_null()) d.corners = c.get<std::array<long long, 4>>();
  validateDescriptor(d);
  return d;
}

json equivalenceValue(Equivalence e) {
  switch (e) {
    case Equivalence::Yes: return true;
    case Equivalence::No: return false;
    case Equivalence::Undecided: return nullptr;
  }
  return nullptr;
}

/// The matched metric's loop correspondence, [{"a": min vertex in A, "b": in B, "role": A's role}, ...] (else []).
json correspondenceArray(const ShapeComparison& c) {
  json out = json::array();
  for (const auto& p : c.correspondence) out.push_back({{"a", p.a}, {"b", p.b}, {"role", p.role}});
  return out;
}

json comparisonObject(const ShapeComparison& c) {
  return {{"distance", c.distance},
          {"distance_bounds", {finiteOrNull(c.distanceBounds.lo), finiteOrNull(c.distanceBounds.hi)}},
          {"equivalent", equivalenceValue(c.equivalent)},
          {"verdict", toString(c.equivalent)},
          {"rigorous", c.rigorous},
          {"reason", c.reason},
          {"metric", toString(c.metric)},
          {"correspondence", correspondenceArray(c)},
          {"mirrored", c.mirrored}};
}

template <class F>
auto parsed(const std::string& text, const char* what, F&& f) {
  try {
    return f(json::parse(text));
  } catch (const json::exception& e) {
    throw InvalidInputError(std::string("malformed ") + what + " JSON: " + e.what());
  }
}

}  // namespace

std::string descriptorToJson(const ShapeDescriptor& d) { return detail::jsonText(descriptorObject(d)); }

ShapeDescriptor descriptorFromJson(const std::string& text) {
  return parsed(text, "shape descriptor", [](const json& j) { return descriptorFrom(j); });
}

std::string comparisonToJson(const ShapeComparison& c) { return detail::jsonText(comparisonObject(c)); }

std::string entryToJson(const IndexEntry& e) {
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
  if (e.ok) j["descriptor"] = descriptorObject(e.descriptor);
  else j["error"] = {{"kind", e.errorKind}, {"message", e.errorMessage}};
  return detail::jsonText(j);
}

IndexEntry entryFromJson(const std::string& text) {
  return parsed(text, "index entry", [](const json& j) {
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
  });
}

std::string neighbourToJson(const Neighbour& n, int rank) {
  json j = comparisonObject(n.comparison);
  j["rank"] = rank;
  j["id"] = n.entry.id;
  j["label"] = n.entry.label;
  j["path"] = n.entry.path;
  j["invariants"] = n.entry.descriptor.invariants;
  const auto& b = n.entry.descriptor.bounds;
  j["bounds"] = b ? json{b->lo, b->hi} : json();
  return detail::jsonText(j);
}

std::string statsToJson(const IndexStats& s) {
  return detail::jsonText(json{{"entries", s.entries},         {"ok", s.ok},
              {"errors", s.errors},           {"labelled", s.labelled},
              {"by_class", s.byClass},        {"by_label", s.byLabel},
              {"by_error_kind", s.byErrorKind}, {"by_version", s.byVersion},
              {"compute_s", s.computeSeconds}}
      );
}

std::string addSummaryToJson(const IndexAddSummary& s) {
  json files = json::array();
  for (const auto& o : s.outcomes)
    files.push_back({{"path", o.path}, {"status", toString(o.status)}, {"id", o.id}, {"message", o.message},
                     {"seconds", o.seconds}});
  return detail::jsonText(json{{"files", files},           {"added", s.added},   {"updated", s.updated},
              {"unchanged", s.unchanged}, {"relabelled", s.relabelled}, {"failed", s.failed},
              {"cancelled", s.cancelled}, {"seconds", s.seconds}}
      );
}

}  // namespace conformod
