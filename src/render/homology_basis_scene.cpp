#include <map>

#include "conformod/errors.h"
#include "conformod/render/scene_builders.h"

namespace conformod {
namespace {

constexpr Rgb kACycleColors[] = {{0.10, 0.30, 0.85}, {0.05, 0.60, 0.25}, {0.45, 0.20, 0.75}, {0.00, 0.55, 0.65}};
constexpr Rgb kBCycleColors[] = {{0.85, 0.10, 0.10}, {0.95, 0.55, 0.05}, {0.75, 0.15, 0.50}, {0.55, 0.35, 0.10}};

/// The 1-chain Σ_k c_k γ_k of one cycle (a row of `cycles`) as undirected edges of non-zero net multiplicity.
std::vector<std::array<int, 2>> cycleChain(const std::vector<std::vector<int>>& loops, const Eigen::MatrixXi& cycles,
                                           Eigen::Index row) {
  std::map<std::array<int, 2>, int> net;  // (min, max) -> traversals min → max minus max → min
  for (Eigen::Index k = 0; k < cycles.cols(); ++k) {
    const int c = cycles(row, k);
    const std::vector<int>& loop = loops[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; c != 0 && i < loop.size(); ++i) {
      const int u = loop[i], v = loop[(i + 1) % loop.size()];
      net[{std::min(u, v), std::max(u, v)}] += u < v ? c : -c;
    }
  }
  std::vector<std::array<int, 2>> edges;
  for (const auto& [edge, count] : net)
    if (count != 0) edges.push_back(edge);
  return edges;
}

std::string periodMatrixCaption(const PeriodMatrixModule& r) {
  std::string diagonal;
  for (Eigen::Index i = 0; i < r.reduced.rows(); ++i)
    diagonal += (i ? ", " : "") + formatNumber(r.reduced(i, i).real(), 4) + (r.reduced(i, i).imag() < 0 ? "" : "+") +
                formatNumber(r.reduced(i, i).imag(), 4) + "i";
  std::string caption = r.classKey + "   E1 = " + formatNumber(r.spectrum.front().energy) + " [" +
                        formatNumber(r.spectrum.front().bounds.lo) + ", " + formatNumber(r.spectrum.front().bounds.hi) +
                        "]   reduced Omega diagonal " + diagonal;
  return caption + "\n" + std::to_string(r.vertices) + " vertices" +
         (r.loops.empty() ? "; the basis lives on the Schottky double (not drawn)" : "; canonical basis a_i . b_j = delta_ij");
}

}  // namespace

SurfaceScene periodMatrixSurfaceScene(const PeriodMatrixModule& result, const Eigen::MatrixX3d& V,
                                      const Eigen::MatrixX3i& F, const std::string& title) {
  SurfaceScene scene;
  scene.V = V;
  scene.F = F;
  scene.isoLines = 0;
  for (const auto& loop : result.loops)
    for (int v : loop)
      if (v < 0 || v >= V.rows()) throw InvalidInputError("period-matrix picture: a loop vertex is not on the mesh");
  const int g = result.genus;
  if (!result.loops.empty())
    for (int m = 0; m < 2 * g; ++m) {
      const bool isA = m < g;
      const int i = isA ? m : m - g;
      const Rgb color = (isA ? kACycleColors : kBCycleColors)[i % 4];
      scene.paths.push_back({cycleChain(result.loops, result.cycles, m), color,
                             std::string(isA ? "a" : "b") + std::to_string(i + 1)});
    }
  scene.caption = (title.empty() ? "" : title + "\n") + periodMatrixCaption(result);
  return scene;
}

}  // namespace conformod
