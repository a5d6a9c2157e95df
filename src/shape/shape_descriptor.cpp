#include "conformod/shape/shape_descriptor.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain.h"
#include "labelling_json.h"
#include "period_matrix_descriptor.h"
#include "conformod/invariants/sampling_uncertainty.h"
#include "sampling_uncertainty_json.h"

namespace conformod {
namespace {


std::vector<LoopLabel> topologyLoops(const TopologyInfo& topo, const char* firstRole, const char* otherRole) {
  std::vector<LoopLabel> loops;
  for (std::size_t i = 0; i < topo.loops.size(); ++i) {
    const BoundaryLoop& l = topo.loops[i];
    loops.push_back({l.minVertex, static_cast<int>(l.vertices.size()), l.length, i == 0 ? firstRole : otherRole, 0});
  }
  return loops;
}

void describeCircleDomainInto(ShapeDescriptor& d, const CircleDomainResult& result) {
  d.invariants = result.invariants;
  d.loops.clear();
  double roundness = 0;
  for (const CircleDomainCircle& c : result.circles) {
    d.loops.push_back({c.minVertex, c.nVertices, c.length, c.role, c.roundness, c.hyperbolicLength,
                       c.hyperbolicLengthUncertainty});
    roundness = std::max(roundness, c.roundness);
  }
  d.quality = roundness;
  d.uncertaintySource = result.estimate.computed ? "richardson" : "none";
  d.uncertainty.assign(d.invariants.size(), std::numeric_limits<double>::infinity());
  // The error estimate is relative to the smooth surface already (sampling_uncertainty.h): nothing to add.
  if (result.estimate.computed) d.samplingUncertainty.assign(d.invariants.size(), 0.0);
  if (result.estimate.computed)
    for (std::size_t i = 0; i < d.invariants.size() && i < result.uncertainty.size(); ++i)
      if (std::isfinite(result.uncertainty[i])) d.uncertainty[i] = result.uncertainty[i];
}

}  // namespace

std::size_t ShapeDescriptor::expectedSize(ModuleKind kind, int loopCount) {
  switch (kind) {
    case ModuleKind::Quadrilateral:
    case ModuleKind::Annulus: return 1;
    case ModuleKind::CircleDomain: return loopCount >= 3 ? static_cast<std::size_t>(3 * loopCount - 6) : 1;
    case ModuleKind::Torus: return 2;
    case ModuleKind::PeriodMatrix: return kPeriodMatrixSpectrumSize;
  }
  return 0;
}

std::string ShapeDescriptor::classKey() const {
  // Period matrices: "genus<g>/<loops>", as the module JSON's class_key.
  const std::string head = kind == ModuleKind::PeriodMatrix ? "genus" + std::to_string(genus) : toString(kind);
  return head + "/" + std::to_string(loopCount);
}

int ShapeDescriptor::periodMatrixGenus() const {
  if (kind != ModuleKind::PeriodMatrix) return 0;
  return loopCount == 0 ? genus : 2 * genus + loopCount - 1;
}

bool ShapeDescriptor::isRadiusEntry(std::size_t i) const {
  if (kind == ModuleKind::Torus) return false;  // τ is compared in the hyperbolic metric (shape_distance.h)
  if (kind != ModuleKind::CircleDomain || i == 0) return true;
  // r1, c2, r2, then (cx, cy, r) triples.
  if (i == 1) return false;
  if (i == 2) return true;
  return (i - 3) % 3 == 2;
}

ShapeDescriptor describe(const ModuleReport& report) {
  ShapeDescriptor d;
  d.kind = report.kind();
  d.loopCount = static_cast<int>(report.topology.loops.size());
  d.invariants = report.invariants;
  if (d.invariants.empty()) d.invariants = {report.module};
  switch (report.kind()) {
    case ModuleKind::PeriodMatrix:
      if (const PeriodMatrixModule* p = report.periodMatrix()) detail::describePeriodMatrixInto(d, *p, report.topology);
      break;
    case ModuleKind::Quadrilateral:
    case ModuleKind::Annulus: {
      const double m = d.invariants[0];
      const Interval& b = *report.bounds;
      d.bounds = b;
      d.uncertainty = {std::max(b.hi - m, m - b.lo)};
      d.quality = m > 0 ? b.width() / m : std::numeric_limits<double>::infinity();
      if (const QuadrilateralModule* q = report.quadrilateral()) {
        d.loops = topologyLoops(report.topology, "boundary", "boundary");
        d.corners = q->inputCorners;
      } else {
        d.loops = topologyLoops(report.topology, "outer", "inner");
      }
      break;
    }
    case ModuleKind::CircleDomain:
      if (const CircleDomainResult* c = report.circleDomain()) {
        describeCircleDomainInto(d, *c);
      } else {
        // No per-circle data: keep the vector, say honestly that its precision is unknown.
        d.loops = topologyLoops(report.topology, "outer", "unlabelled");
        d.uncertaintySource = "none";
        d.uncertainty.assign(d.invariants.size(), std::numeric_limits<double>::infinity());
        d.quality = std::numeric_limits<double>::infinity();
      }
      break;
    case ModuleKind::Torus:
      // The enclosure box as half-widths about τ (a box that contains the reported one).
      if (const TorusResult* torus = report.torus()) {
        const TorusResult& t = *torus;
        d.invariants = {t.tau.real(), t.tau.imag()};
        d.uncertainty = {std::max(t.re.hi - t.tau.real(), t.tau.real() - t.re.lo),
                         std::max(t.im.hi - t.tau.imag(), t.tau.imag() - t.im.lo)};
        d.quality = std::max(t.re.width(), t.im.width()) / t.tau.imag();
      } else {
        d.uncertainty.assign(d.invariants.size(), std::numeric_limits<double>::infinity());
        d.quality = std::numeric_limits<double>::infinity();
      }
      break;
  }
  validateDescriptor(d);
  return d;
}

ShapeDescriptor describeWithSampling(const ModuleReport& report, const TriangleMesh& mesh, const SurfaceMesh& conn) {
  ShapeDescriptor d = describe(report);
  if (report.kind() != ModuleKind::CircleDomain || report.circleDomain()->estimate.computed) {
    try {
      SamplingUncertainty s = estimateSamplingUncertainty(mesh, conn, report);
      d.samplingUncertainty = std::move(s.uncertainty);
      if (std::any_of(s.side.begin(), s.side.end(), [](int side) { return side != 0; })) d.samplingSide = std::move(s.side);
      if (!d.reflectionSpectrum.empty()) d.reflectionSamplingUncertainty = std::move(s.reflectionUncertainty);
    } catch (const NumericalError&) {  // the second solve failed: unknown, the module stands
      d.samplingUncertainty.assign(d.invariants.size(), std::numeric_limits<double>::quiet_NaN());
      d.samplingSide.clear();
      d.reflectionSamplingUncertainty.assign(d.reflectionSpectrum.size(), std::numeric_limits<double>::quiet_NaN());
    }
  }
  validateDescriptor(d);
  return d;
}

ShapeDescriptor describe(const CircleDomainResult& result, const TopologyInfo& topology) {
  ShapeDescriptor d;
  d.loopCount = static_cast<int>(topology.loops.size());
  d.kind = d.loopCount == 2 ? ModuleKind::Annulus : ModuleKind::CircleDomain;
  describeCircleDomainInto(d, result);
  validateDescriptor(d);
  return d;
}

void validateDescriptor(const ShapeDescriptor& d) {
  const std::string what = "shape descriptor (" + d.classKey() + "): ";
  if (d.kind == ModuleKind::Quadrilateral && d.loopCount != 1)
    throw InvalidRequestError(what + "a quadrilateral has exactly one boundary loop");
  if (d.kind == ModuleKind::Annulus && d.loopCount != 2)
    throw InvalidRequestError(what + "an annulus has exactly two boundary loops");
  if (d.kind == ModuleKind::CircleDomain && d.loopCount < 3)
    throw InvalidRequestError(what + "a circle domain has at least three boundary loops");
  if (d.kind == ModuleKind::Torus && d.loopCount != 0)
    throw InvalidRequestError(what + "a torus has no boundary loops");
  if (d.kind == ModuleKind::PeriodMatrix) detail::validatePeriodMatrixDescriptor(d, what);
  else if (!d.invariantBounds.empty() || d.reducedPeriodMatrix.size() != 0 || !d.reflectionSpectrum.empty())
    throw InvalidRequestError(what + "only period matrices have per-energy brackets and a period matrix");
  const std::size_t n = ShapeDescriptor::expectedSize(d.kind, d.loopCount);
  if (d.invariants.size() != n)
    throw InvalidRequestError(what + "expected " + std::to_string(n) + " invariants, got " +
                              std::to_string(d.invariants.size()));
  if (d.uncertainty.size() != n)
    throw InvalidRequestError(what + "expected " + std::to_string(n) + " uncertainties, got " +
                              std::to_string(d.uncertainty.size()));
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(d.invariants[i])) throw InvalidRequestError(what + "invariant " + std::to_string(i) + " is not finite");
    if (d.isRadiusEntry(i) && !(d.invariants[i] > 0))
      throw InvalidRequestError(what + "radius/module entry " + std::to_string(i) + " is not positive");
    if (!(d.uncertainty[i] >= 0)) throw InvalidRequestError(what + "negative or NaN uncertainty");
  }
  if (!d.samplingUncertainty.empty() && d.samplingUncertainty.size() != n)
    throw InvalidRequestError(what + "expected " + std::to_string(n) + " sampling uncertainties, got " +
                              std::to_string(d.samplingUncertainty.size()));
  for (double s : d.samplingUncertainty)
    if (s < 0 || std::isinf(s)) throw InvalidRequestError(what + "negative or infinite sampling uncertainty");
  if (!d.samplingSide.empty() && d.samplingSide.size() != d.samplingUncertainty.size())
    throw InvalidRequestError(what + "expected one sampling side per sampling uncertainty, got " +
                              std::to_string(d.samplingSide.size()));
  for (int side : d.samplingSide)
    if (side < -1 || side > 1) throw InvalidRequestError(what + "a sampling side is not -1, 0 or 1");
  if (d.kind == ModuleKind::Torus && !(d.invariants[1] > 0))
    throw InvalidRequestError(what + "Im tau is not positive");
  if (d.bounds) {
    if (d.kind == ModuleKind::CircleDomain || d.kind == ModuleKind::Torus)
      throw InvalidRequestError(what + "circle domains and tori have no 1-D bracket");
    if (!(d.bounds->lo > 0) || !(d.bounds->lo <= d.invariants[0]) || !(d.invariants[0] <= d.bounds->hi))
      throw InvalidRequestError(what + "bracket does not contain the module");
  }
}

std::vector<std::pair<double, double>> ShapeDescriptor::sortedHyperbolicLengths() const {
  std::vector<std::pair<double, double>> out;
  for (const LoopLabel& l : loops) {
    if (!std::isfinite(l.hyperbolicLength)) return {};
    out.emplace_back(l.hyperbolicLength, std::isnan(l.hyperbolicLengthUncertainty)
                                             ? std::numeric_limits<double>::infinity()
                                             : l.hyperbolicLengthUncertainty);
  }
  std::sort(out.begin(), out.end(), std::greater<>());
  return out;
}

bool ShapeDescriptor::hasSamplingUncertainty() const {
  return samplingUncertainty.size() == invariants.size() &&
         std::none_of(samplingUncertainty.begin(), samplingUncertainty.end(), [](double s) { return std::isnan(s); });
}

nlohmann::json samplingUncertaintyJson(const ShapeDescriptor& d) {
  if (d.samplingUncertainty.empty()) return nullptr;
  nlohmann::json j = nlohmann::json::array();
  for (double s : d.samplingUncertainty) j.push_back(std::isfinite(s) ? nlohmann::json(s) : nlohmann::json());
  return j;
}

void samplingUncertaintyFromJson(const nlohmann::json& j, ShapeDescriptor& d) {
  d.samplingUncertainty.clear();
  if (j.is_null()) return;
  for (const auto& s : j)
    d.samplingUncertainty.push_back(s.is_null() ? std::numeric_limits<double>::quiet_NaN() : s.get<double>());
}

void addSamplingSide(const ShapeDescriptor& d, nlohmann::json& j) {
  if (!d.samplingSide.empty()) j["sampling_side"] = d.samplingSide;
}

void samplingSideFromJson(const nlohmann::json& j, ShapeDescriptor& d) {
  d.samplingSide = j.contains("sampling_side") ? j.at("sampling_side").get<std::vector<int>>() : std::vector<int>{};
}

namespace detail {

nlohmann::json loopLabelsToJson(const ShapeDescriptor& d) {
  nlohmann::json loops = nlohmann::json::array();
  for (const LoopLabel& l : d.loops) {
    nlohmann::json j = {{"min_vertex", l.minVertex}, {"vertices", l.vertices}, {"length", l.length}, {"role", l.role}};
    if (d.kind == ModuleKind::CircleDomain || l.roundness != 0) j["roundness"] = l.roundness;
    if (std::isfinite(l.hyperbolicLength)) j["hyperbolic_length"] = l.hyperbolicLength;
    if (std::isfinite(l.hyperbolicLengthUncertainty)) j["hyperbolic_length_uncertainty"] = l.hyperbolicLengthUncertainty;
    loops.push_back(std::move(j));
  }
  return loops;
}

void loopLabelsFromJson(const nlohmann::json& loops, ShapeDescriptor& d) {
  constexpr double unknown = std::numeric_limits<double>::quiet_NaN();
  d.loops.clear();
  for (const auto& l : loops) {
    LoopLabel label;
    label.minVertex = l.at("min_vertex").get<int>();
    label.vertices = l.at("vertices").get<int>();
    label.length = l.at("length").get<double>();
    label.role = l.at("role").get<std::string>();
    label.roundness = l.value("roundness", 0.0);
    label.hyperbolicLength = l.value("hyperbolic_length", unknown);
    label.hyperbolicLengthUncertainty = l.value("hyperbolic_length_uncertainty", unknown);
    d.loops.push_back(std::move(label));
  }
}

}  // namespace detail

std::string labellingToJson(const ShapeDescriptor& d) {
  nlohmann::json j = {{"loops", detail::loopLabelsToJson(d)}, {"uncertainty_source", d.uncertaintySource}};
  if (d.corners) j["corners"] = *d.corners;
  if (!d.samplingUncertainty.empty()) j["sampling_uncertainty"] = samplingUncertaintyJson(d);
  addSamplingSide(d, j);
  detail::addPeriodMatrixFields(d, j);
  return j.dump();
}

void labellingFromJson(const std::string& text, ShapeDescriptor& d) {
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    detail::loopLabelsFromJson(j.at("loops"), d);
    if (j.contains("corners")) d.corners = j.at("corners").get<std::array<long long, 4>>();
    else d.corners.reset();
    // Rows written before the circle-domain error estimate carry no source: their circle-domain uncertainty was
    // the loop roundness, which bounds nothing, so it is unknown (+inf) here.
    d.uncertaintySource = j.value("uncertainty_source", d.kind == ModuleKind::CircleDomain ? "roundness" : "bracket");
    // Absent in rows written before the sampling uncertainty: unknown.
    samplingUncertaintyFromJson(j.value("sampling_uncertainty", nlohmann::json()), d);
    samplingSideFromJson(j, d);
    detail::periodMatrixFieldsFromJson(j, d);
    if (d.uncertaintySource == "roundness")
      d.uncertainty.assign(d.uncertainty.size(), std::numeric_limits<double>::infinity());
  } catch (const nlohmann::json::exception& e) {
    throw InvalidInputError(std::string("malformed labelling in the shape index: ") + e.what());
  }
}

ModuleKind moduleKindFromString(const std::string& name) {
  if (name == "quadrilateral") return ModuleKind::Quadrilateral;
  if (name == "annulus") return ModuleKind::Annulus;
  if (name == "circle_domain") return ModuleKind::CircleDomain;
  if (name == "torus") return ModuleKind::Torus;
  if (name == "period_matrix") return ModuleKind::PeriodMatrix;
  throw InvalidInputError("unknown shape class '" + name +
                          "' (expected quadrilateral, annulus, circle_domain, torus or period_matrix)");
}

}  // namespace conformod
