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
}

void validatePeriodMatrixDescriptor(const ShapeDescriptor& d, const std::string& what) {
  if (d.genus < 0 || d.loopCount < 0 || d.periodMatrixGenus() < 1 || (d.loopCount == 0 && d.genus < 2))
    throw InvalidRequestError(what + "a period matrix needs closed genus >= 2 or a bordered surface");
  if (d.invariantBounds.size() != d.invariants.size())
    throw InvalidRequestError(what + "expected one bracket per energy");
  for (std::size_t i = 0; i < d.invariants.size(); ++i) {
    const Interval& b = d.invariantBounds[i];
    if (!(b.lo > 0) || !(b.lo <= d.invariants[i]) || !(d.invariants[i] <= b.hi))
      throw InvalidRequestError(what + "the bracket of energy " + std::to_string(i) + " does not contain it");
    if (i > 0 && d.invariants[i] < d.invariants[i - 1])
      throw InvalidRequestError(what + "the energy spectrum is not increasing");
  }
  const Eigen::Index g = d.reducedPeriodMatrix.rows();
  if (g != 0 && (g != d.periodMatrixGenus() || d.reducedPeriodMatrix.cols() != g))
    throw InvalidRequestError(what + "the reduced period matrix is not " + std::to_string(d.periodMatrixGenus()) +
                              " by " + std::to_string(d.periodMatrixGenus()));
}

void addPeriodMatrixFields(const ShapeDescriptor& d, json& j) {
  if (d.kind != ModuleKind::PeriodMatrix) return;
  json bounds = json::array();
  for (const Interval& b : d.invariantBounds) bounds.push_back({b.lo, b.hi});
  j["genus"] = d.genus;
  j["invariant_bounds"] = std::move(bounds);
  j["reduced_period_matrix"] = {{"re", rows(d.reducedPeriodMatrix.real())}, {"im", rows(d.reducedPeriodMatrix.imag())}};
}

void periodMatrixFieldsFromJson(const json& j, ShapeDescriptor& d) {
  if (d.kind != ModuleKind::PeriodMatrix) return;
  d.genus = j.at("genus").get<int>();
  d.invariantBounds.clear();
  for (const json& b : j.at("invariant_bounds")) d.invariantBounds.push_back({b.at(0).get<double>(), b.at(1).get<double>()});
  const json& omega = j.at("reduced_period_matrix");
  const Eigen::MatrixXd re = squareFromRows(omega.at("re")), im = squareFromRows(omega.at("im"));
  if (re.rows() != im.rows()) throw json::type_error::create(302, "reduced_period_matrix: re and im differ in size", &j);
  d.reducedPeriodMatrix = re.cast<std::complex<double>>() + std::complex<double>(0, 1) * im.cast<std::complex<double>>();
}

}  // namespace conformod::detail
