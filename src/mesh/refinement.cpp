#include "conformod/mesh/refinement.h"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>

#include "conformod/mesh/generators.h"

namespace conformod {
namespace {

long long edgeKey(int a, int b, long long n) { return static_cast<long long>(std::min(a, b)) * n + std::max(a, b); }

}  // namespace

int refineRedGreen(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F, const std::vector<char>& marked) {
  const long long nV = V.rows();
  const Eigen::Index nF = F.rows();
  std::unordered_set<long long> split;
  for (Eigen::Index f = 0; f < nF; ++f)
    if (marked[f])
      for (int k = 0; k < 3; ++k) split.insert(edgeKey(F(f, k), F(f, (k + 1) % 3), nV));
  // Closure: a face with two split edges gets its third split too (then it is red).
  for (bool changed = true; changed;) {
    changed = false;
    for (Eigen::Index f = 0; f < nF; ++f) {
      int count = 0;
      for (int k = 0; k < 3; ++k) count += split.count(edgeKey(F(f, k), F(f, (k + 1) % 3), nV)) > 0;
      if (count == 2) {
        for (int k = 0; k < 3; ++k) split.insert(edgeKey(F(f, k), F(f, (k + 1) % 3), nV));
        changed = true;
      }
    }
  }
  std::unordered_map<long long, int> mid;
  std::vector<Eigen::Vector3d> extra;
  auto midpoint = [&](int a, int b) {
    auto [it, fresh] = mid.emplace(edgeKey(a, b, nV), static_cast<int>(nV + extra.size()));
    if (fresh) extra.push_back(0.5 * (V.row(a) + V.row(b)).transpose());
    return it->second;
  };
  std::vector<Eigen::Vector3i> out;
  out.reserve(static_cast<std::size_t>(nF) * 2);
  for (Eigen::Index f = 0; f < nF; ++f) {
    int splitLocal = -1, count = 0;
    for (int k = 0; k < 3; ++k)
      if (split.count(edgeKey(F(f, k), F(f, (k + 1) % 3), nV))) {
        ++count;
        splitLocal = k;
      }
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (count == 0) {
      out.emplace_back(a, b, c);
    } else if (count == 3) {
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      out.emplace_back(a, ab, ca);
      out.emplace_back(ab, b, bc);
      out.emplace_back(ca, bc, c);
      out.emplace_back(ab, bc, ca);
    } else {  // green: bisect the split edge from the opposite vertex
      const int p = F(f, splitLocal), q = F(f, (splitLocal + 1) % 3), o = F(f, (splitLocal + 2) % 3);
      const int m = midpoint(p, q);
      out.emplace_back(p, m, o);
      out.emplace_back(m, q, o);
    }
  }
  V.conservativeResize(nV + static_cast<Eigen::Index>(extra.size()), 3);
  for (std::size_t i = 0; i < extra.size(); ++i) V.row(nV + static_cast<Eigen::Index>(i)) = extra[i];
  F.resize(static_cast<Eigen::Index>(out.size()), 3);
  for (std::size_t i = 0; i < out.size(); ++i) F.row(static_cast<Eigen::Index>(i)) = out[i];
  return static_cast<int>(extra.size());
}

std::vector<char> dorflerMarking(const Eigen::VectorXd& indicator, double theta) {
  const Eigen::Index n = indicator.size();
  std::vector<int> order(n);
  for (Eigen::Index f = 0; f < n; ++f) order[f] = static_cast<int>(f);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return indicator[a] > indicator[b]; });
  const double target = theta * indicator.cwiseMax(0.0).sum();
  std::vector<char> marked(n, 0);
  double sum = 0;
  for (int f : order) {
    if (sum >= target) break;
    marked[f] = 1;
    sum += std::max(indicator[f], 0.0);
  }
  return marked;
}

CornerRefiner::CornerRefiner(Eigen::MatrixX3d V, Eigen::MatrixX3i F, std::vector<int> focus)
    : V_(std::move(V)), F_(std::move(F)), focus_(std::move(focus)) {}

bool CornerRefiner::refine(int maxVertices) {
  Eigen::MatrixX3d V = V_;
  Eigen::MatrixX3i F = F_;
  if (rounds_ % 3 == 2) {
    subdivideMidpoint(V, F);
  } else {
    // Local size at each focus vertex: its longest incident edge.
    std::vector<double> h(focus_.size(), 0.0);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (int k = 0; k < 3; ++k)
        for (std::size_t c = 0; c < focus_.size(); ++c)
          if (F(f, k) == focus_[c]) {
            h[c] = std::max({h[c], (V.row(F(f, 0)) - V.row(F(f, 1))).norm(), (V.row(F(f, 1)) - V.row(F(f, 2))).norm(),
                             (V.row(F(f, 2)) - V.row(F(f, 0))).norm()});
          }
    constexpr double kRings = 4.0;  // refine the disc of about four rings around each corner
    std::vector<char> marked(F.rows(), 0);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (std::size_t c = 0; c < focus_.size() && !marked[f]; ++c)
        for (int k = 0; k < 3; ++k)
          if ((V.row(F(f, k)) - V.row(focus_[c])).norm() <= kRings * h[c]) {
            marked[f] = 1;
            break;
          }
    refineRedGreen(V, F, marked);
  }
  if (V.rows() > maxVertices) return false;
  V_ = std::move(V);
  F_ = std::move(F);
  ++rounds_;
  return true;
}

}  // namespace conformod
