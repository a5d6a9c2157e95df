#include "period_matrix_json.h"

namespace conformod::detail {
namespace {

using nlohmann::json;

json matrixRows(const Eigen::MatrixXd& m) {
  json r = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    r.push_back(row);
  }
  return r;
}
json matrixRows(const Eigen::MatrixXi& m) { return matrixRows(Eigen::MatrixXd(m.cast<double>())); }

json spectrumJson(const std::vector<SpectrumValue>& values) {
  json spectrum = json::array();
  for (const SpectrumValue& v : values) {
    json periods = json::array();
    for (Eigen::Index k = 0; k < v.periods.size(); ++k) periods.push_back(v.periods[k]);
    spectrum.push_back({{"energy", v.energy}, {"bounds", {v.bounds.lo, v.bounds.hi}}, {"periods", periods}});
  }
  return spectrum;
}

json matrixBoxJson(const MatrixBox& re, const MatrixBox& im) {
  return {{"re", {{"lo", matrixRows(re.lo)}, {"hi", matrixRows(re.hi)}}}, {"im", {{"lo", matrixRows(im.lo)}, {"hi", matrixRows(im.hi)}}}};
}

}  // namespace

json periodMatrixFields(const PeriodMatrixModule& r, const TopologyInfo& topology, const TriangleMesh& mesh) {
  json loops = json::array();
  for (const auto& loop : r.loops) {
    json ids = json::array();
    for (int v : loop) ids.push_back(mesh.inputVertex[static_cast<std::size_t>(v)]);
    loops.push_back(ids);
  }
  json j;
  j["class_key"] = r.classKey;
  j["period_matrix"] = {
      {"genus", r.genus},
      {"re", matrixRows(Eigen::MatrixXd(r.omega.real()))},
      {"im", matrixRows(Eigen::MatrixXd(r.omega.imag()))},
      {"box", matrixBoxJson(r.re, r.im)},
      {"estimate", "geometric_mean_of_primal_and_dual_gram"},
      {"asymmetry", r.asymmetry},
      {"convention", "integral over a_i of phi_j = delta_ij, Omega_ij = integral over b_i of phi_j, a_i . b_j = "
                     "delta_ij, faces counter-clockwise"},
      {"reduced", {{"re", matrixRows(Eigen::MatrixXd(r.reduced.real()))},
                   {"im", matrixRows(Eigen::MatrixXd(r.reduced.imag()))},
                   {"box", matrixBoxJson(r.reducedRe, r.reducedIm)},
                   {"reduction", "Siegel: Minkowski-reduced Im for genus <= 3 (LLL beyond), |Re| <= 1/2, |Omega_11| >= 1"}}},
      {"transform", matrixRows(r.transform)},
      {"gram", {{"upper", matrixRows(r.gram)}, {"lower", matrixRows(r.gramLower)}}},
      {"homology_basis", {{"loops", loops}, {"cycles", matrixRows(r.cycles)}}},
      {"vertices", r.vertices}};
  j["period_matrix"]["order"] = r.order;
  j["period_matrix"]["refinement_rounds"] = r.refinementRounds;
  j["period_matrix"]["refinement_limited"] = r.refinementLimited;
  j["period_matrix"]["reflection_adapted"] = json();
  if (r.adapted) {
    const ReflectionAdaptedPeriods& a = *r.adapted;
    j["period_matrix"]["reflection_adapted"] = {
        {"re", matrixRows(Eigen::MatrixXd(a.omega.real()))},
        {"im", matrixRows(Eigen::MatrixXd(a.omega.imag()))},
        {"box", matrixBoxJson(a.re, a.im)},
        {"twice_re", matrixRows(a.basis.realPart2)},
        {"reflection", matrixRows(a.basis.reflection)},
        {"transform", matrixRows(a.transform)},
        {"boundary_cycles", a.basis.boundaryCycles},
        {"convention", "a_1..a_k = boundary loops 1..k of topology.loops (k = loops - 1), every a-cycle fixed by the "
                       "reflection, sigma(b) = -b + H a: Omega = H/2 + iT"},
        {"canonical", {{"re", matrixRows(Eigen::MatrixXd(a.canonical.real()))},
                       {"im", matrixRows(Eigen::MatrixXd(a.canonical.imag()))},
                       {"box", matrixBoxJson(a.canonicalRe, a.canonicalIm)},
                       {"twice_re", matrixRows(a.canonicalForm.realPart2)},
                       {"change", matrixRows(a.canonicalForm.change)},
                       {"transform", matrixRows(a.canonicalTransform)},
                       {"reduction", "T Minkowski-reduced under GL(g, Z) (LLL beyond genus 3), T_{i,i+1} >= 0, "
                                     "H = V H V^T mod 2"}}},
        {"spectrum", spectrumJson(a.spectrum)}};
  }
  j["energy_spectrum"] = spectrumJson(r.spectrum);
  j["double"] = r.schottkyDouble ? json{{"genus", r.genus},
                                        {"loops", topology.loops.size()},
                                        {"surface_genus", topology.genus},
                                        {"split_edges", r.splitEdges}}
                                 : json();
  return j;
}

}  // namespace conformod::detail
