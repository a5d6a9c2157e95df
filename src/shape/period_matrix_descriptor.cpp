#include "period_matrix_descriptor.h"

#include <algorithm>
#include <cmath>

#include "conformod/errors.h"

namespace conformod::detail {
namespace {

using nlohmann::json;

json rows(const Eigen::MatrixXd& m) {
  json r = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index k = 0; k < m.cols(); ++k) row.push_back(m(i, k));
    r.push_back(std::move(row));
  }
  return r;
}

/// A square matrix from its rows. \throw json::exception (type_error) unless the rows are square.
Eigen::MatrixXd squareFromRows(const json& r) {
  const auto n = static_cast<Eigen::Index>(r.size());
  Eigen::MatrixXd m(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const json& row = r.at(static_cast<std::size_t>(i));
    if (static_cast<Eigen::Index>(row.size()) != n)
      throw json::type_error::create(302, "reduced_period_matrix is not square", &r);
    for (Eigen::Index k = 0; k < n; ++k) m(i, k) = row.at(static_cast<std::size_t>(k)).get<double>();
  }
  return m;
}

/// An increasing list of positive values, each in its bracket.
void validateBracketedSpectrum(const std::vector<double>& values, const std::vector<Interval>& bounds,
                               const std::string& what) {
  if (bounds.size() != values.size()) throw InvalidRequestError(what + "expected one bracket per energy");
  for (std::size_t i = 0; i < values.size(); ++i) {
    const Interval& b = bounds[i];
    if (!(b.lo > 0) || !(b.lo <= values[i]) || !(values[i] <= b.hi))
      throw InvalidRequestError(what + "the bracket of energy " + std::to_string(i) + " does not contain it");
    if (i > 0 && values[i] < values[i - 1]) throw InvalidRequestError(what + "the energy spectrum is not increasing");
  }
}

json bracketsJson(const std::vector<Interval>& bounds) {
  json out = json::array();
  for (const Interval& b : bounds) out.push_back({b.lo, b.hi});
  return out;
}

std::vector<Interval> bracketsFromJson(const json& j) {
  std::vector<Interval> out;
  for (const json& b : j) out.push_back({b.at(0).get<double>(), b.at(1).get<double>()});
  return out;
}

json complexRows(const Eigen::MatrixXcd& m) { return {{"re", rows(m.real())}, {"im", rows(m.imag())}}; }

Eigen::MatrixXcd complexFromRows(const json& j, const char* name) {
  const Eigen::MatrixXd re = squareFromRows(j.at("re")), im = squareFromRows(j.at("im"));
  if (re.rows() != im.rows()) throw json::type_error::create(302, std::string(name) + ": re and im differ in size", &j);
  return re.cast<std::complex<double>>() + std::complex<double>(0, 1) * im.cast<std::complex<double>>();
}

}  // namespace

void describePeriodMatrixInto(ShapeDescriptor& d, const PeriodMatrixModule& result, const TopologyInfo& topology) {
  d.genus = topology.genus;
  d.invariants.clear();
  d.invariantBounds.clear();
  d.uncertainty.clear();
  d.quality = 0;
  for (const SpectrumValue& v : result.spectrum) {
    d.invariants.push_back(v.energy);
    d.invariantBounds.push_back(v.bounds);
    d.uncertainty.push_back(std::max(v.bounds.hi - v.energy, v.energy - v.bounds.lo));
    d.quality = std::max(d.quality, v.bounds.width() / v.energy);
  }
  d.reducedPeriodMatrix = result.reduced;
  d.uncertaintySource = "bracket";
  d.reflectionSpectrum.clear();
  d.reflectionSpectrumBounds.clear();
  d.reflectionSamplingUncertainty.clear();
  d.canonicalReflectionForm.resize(0, 0);
  if (!result.adapted) return;
  for (const SpectrumValue& v : result.adapted->spectrum) {
    d.reflectionSpectrum.push_back(v.energy);
    d.reflectionSpectrumBounds.push_back(v.bounds);
  }
  d.canonicalReflectionForm = result.adapted->canonical;
}

void validatePeriodMatrixDescriptor(const ShapeDescriptor& d, const std::string& what) {
  if (d.genus < 0 || d.loopCount < 0 || d.periodMatrixGenus() < 1 || (d.loopCount == 0 && d.genus < 2))
    throw InvalidRequestError(what + "a period matrix needs closed genus >= 2 or a bordered surface");
  validateBracketedSpectrum(d.invariants, d.invariantBounds, what);
  validateBracketedSpectrum(d.reflectionSpectrum, d.reflectionSpectrumBounds, what + "reflection spectrum: ");
  if (!d.reflectionSpectrum.empty() && d.loopCount == 0)
    throw InvalidRequestError(what + "a closed surface has no reflection spectrum");
  if (!d.reflectionSamplingUncertainty.empty() && d.reflectionSamplingUncertainty.size() != d.reflectionSpectrum.size())
    throw InvalidRequestError(what + "expected one sampling uncertainty per reflection energy");
  for (double s : d.reflectionSamplingUncertainty)
    if (s < 0 || std::isinf(s)) throw InvalidRequestError(what + "negative or infinite sampling uncertainty");
  const Eigen::Index c = d.canonicalReflectionForm.rows();
  if (c != 0 && (c != d.periodMatrixGenus() || d.canonicalReflectionForm.cols() != c))
    throw InvalidRequestError(what + "the canonical reflection form is not " + std::to_string(d.periodMatrixGenus()) +
                              " by " + std::to_string(d.periodMatrixGenus()));
  const Eigen::Index g = d.reducedPeriodMatrix.rows();
  if (g != 0 && (g != d.periodMatrixGenus() || d.reducedPeriodMatrix.cols() != g))
    throw InvalidRequestError(what + "the reduced period matrix is not " + std::to_string(d.periodMatrixGenus()) +
                              " by " + std::to_string(d.periodMatrixGenus()));
}

void addPeriodMatrixFields(const ShapeDescriptor& d, json& j) {
  if (d.kind != ModuleKind::PeriodMatrix) return;
  j["genus"] = d.genus;
  j["invariant_bounds"] = bracketsJson(d.invariantBounds);
  j["reduced_period_matrix"] = complexRows(d.reducedPeriodMatrix);
  if (d.reflectionSpectrum.empty()) return;
  json sampling = json::array();
  for (double s : d.reflectionSamplingUncertainty) sampling.push_back(std::isfinite(s) ? json(s) : json());
  j["reflection_spectrum"] = d.reflectionSpectrum;
  j["reflection_spectrum_bounds"] = bracketsJson(d.reflectionSpectrumBounds);
  j["reflection_sampling_uncertainty"] = d.reflectionSamplingUncertainty.empty() ? json() : sampling;
  j["canonical_reflection_form"] = complexRows(d.canonicalReflectionForm);
}

void periodMatrixFieldsFromJson(const json& j, ShapeDescriptor& d) {
  if (d.kind != ModuleKind::PeriodMatrix) return;
  d.genus = j.at("genus").get<int>();
  d.invariantBounds = bracketsFromJson(j.at("invariant_bounds"));
  d.reducedPeriodMatrix = complexFromRows(j.at("reduced_period_matrix"), "reduced_period_matrix");
  d.reflectionSpectrum.clear();
  d.reflectionSpectrumBounds.clear();
  d.reflectionSamplingUncertainty.clear();
  d.canonicalReflectionForm.resize(0, 0);
  if (!j.contains("reflection_spectrum")) return;  // written before it: unknown
  d.reflectionSpectrum = j.at("reflection_spectrum").get<std::vector<double>>();
  d.reflectionSpectrumBounds = bracketsFromJson(j.at("reflection_spectrum_bounds"));
  if (const json& s = j.at("reflection_sampling_uncertainty"); !s.is_null())
    for (const json& u : s) d.reflectionSamplingUncertainty.push_back(u.is_null() ? std::nan("") : u.get<double>());
  d.canonicalReflectionForm = complexFromRows(j.at("canonical_reflection_form"), "canonical_reflection_form");
}

}  // namespace conformod::detail
