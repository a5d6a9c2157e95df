#include "conformod/mesh/refinement.h"

#include <algorithm>
#include <unordered_map>
#include <unordered_set>


namespace conformod {
namespace {

long long edgeKey(int a, int b, long long n) { return static_cast<long long>(std::min(a, b)) * n + std::max(a, b); }

}  // namespace

FaceOrigin FaceOrigin::identity(int nFaces) {
  FaceOrigin o;
  o.face.resize(nFaces);
  o.bary.assign(nFaces, {1, 0, 0, 0, 1, 0, 0, 0, 1});
  for (int f = 0; f < nFaces; ++f) o.face[f] = f;
  return o;
}

int refineRedGreen(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F, const std::vector<char>& marked, FaceOrigin* origin,
                   FaceOrigin* step) {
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
  FaceOrigin next, nextStep;
  // A child face with corners given by local positions 0..5 of the parent (corners 0-2, midpoints of 01, 12, 20).
  auto emit = [&](Eigen::Index f, int a, int b, int c, std::array<int, 3> local) {
    out.emplace_back(a, b, c);
    for (auto [from, to] : {std::pair{origin, &next}, std::pair{step, &nextStep}}) {
      if (!from) continue;
      const auto& p = from->bary[f];
      std::array<double, 9> child{};
      for (int k = 0; k < 3; ++k) {
        const int l = local[k];
        for (int j = 0; j < 3; ++j)
          child[3 * k + j] = l < 3 ? p[3 * l + j] : 0.5 * (p[3 * (l - 3) + j] + p[3 * ((l - 2) % 3) + j]);
      }
      to->face.push_back(from->face[f]);
      to->bary.push_back(child);
    }
  };
  for (Eigen::Index f = 0; f < nF; ++f) {
    int splitLocal = -1, count = 0;
    for (int k = 0; k < 3; ++k)
      if (split.count(edgeKey(F(f, k), F(f, (k + 1) % 3), nV))) {
        ++count;
        splitLocal = k;
      }
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (count == 0) {
      emit(f, a, b, c, {0, 1, 2});
    } else if (count == 3) {
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      emit(f, a, ab, ca, {0, 3, 5});
      emit(f, ab, b, bc, {3, 1, 4});
      emit(f, ca, bc, c, {5, 4, 2});
      emit(f, ab, bc, ca, {3, 4, 5});
    } else {  // green: bisect the split edge from the opposite vertex
      const int k = splitLocal, k1 = (splitLocal + 1) % 3, k2 = (splitLocal + 2) % 3;
      const int p = F(f, k), q = F(f, k1), o = F(f, k2);
      const int m = midpoint(p, q);
      emit(f, p, m, o, {k, 3 + k, k2});
      emit(f, m, q, o, {3 + k, k1, k2});
    }
  }
  V.conservativeResize(nV + static_cast<Eigen::Index>(extra.size()), 3);
  for (std::size_t i = 0; i < extra.size(); ++i) V.row(nV + static_cast<Eigen::Index>(i)) = extra[i];
  F.resize(static_cast<Eigen::Index>(out.size()), 3);
  for (std::size_t i = 0; i < out.size(); ++i) F.row(static_cast<Eigen::Index>(i)) = out[i];
  if (origin) *origin = std::move(next);
  if (step) *step = std::move(nextStep);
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

void subdivideMidpoint(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F) {
  refineRedGreen(V, F, std::vector<char>(F.rows(), 1));
}

AdaptiveMesh::AdaptiveMesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const SurfaceMesh& input)
    : inputV_(&V), inputF_(&F), input_(&input) {}

bool AdaptiveMesh::refine(const std::vector<char>& marked, const std::vector<GradedVertex>& graded, int maxVertices) {
  Eigen::MatrixX3d V = this->V();
  Eigen::MatrixX3i F = this->F();
  FaceOrigin origin = refined_ ? origin_ : FaceOrigin::identity(static_cast<int>(F.rows()));
  FaceOrigin step = FaceOrigin::identity(static_cast<int>(F.rows()));
  if (std::find(marked.begin(), marked.end(), 1) != marked.end()) refineRedGreen(V, F, marked, &origin, &step);
  int maxLevels = 0;
  for (const GradedVertex& g : graded) maxLevels = std::max(maxLevels, g.levels);
  for (int level = 0; level < maxLevels && V.rows() <= maxVertices; ++level) {
    std::vector<double> radius(graded.size(), 0.0);  // kGradingRadius × the longest edge at each graded vertex
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (std::size_t g = 0; g < graded.size(); ++g)
        for (int k = 0; k < 3; ++k)
          if (F(f, k) == graded[g].vertex)
            for (int j = 1; j < 3; ++j)
              radius[g] = std::max(radius[g], kGradingRadius * (V.row(F(f, (k + j) % 3)) - V.row(F(f, k))).norm());
    std::vector<char> near(F.rows(), 0);
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      for (std::size_t g = 0; g < graded.size() && !near[f]; ++g)
        if (level < graded[g].levels)
          for (int k = 0; k < 3 && !near[f]; ++k)
            near[f] = (V.row(F(f, k)) - V.row(graded[g].vertex)).norm() <= radius[g];
    refineRedGreen(V, F, near, &origin, &step);
  }
  if (V.rows() > maxVertices) return false;
  V_ = std::move(V);
  F_ = std::move(F);
  origin_ = std::move(origin);
  step_ = std::move(step);
  refined_ = std::make_unique<SurfaceMesh>(F_, static_cast<int>(V_.rows()));
  ++rounds_;
  return true;
}

std::pair<Eigen::MatrixX3i, Eigen::VectorXd> subdivideIntrinsic(const SurfaceMesh& conn, const Eigen::VectorXd& l,
                                                                 std::unique_ptr<SurfaceMesh>& fine) {
  Eigen::MatrixX3d dummy = Eigen::MatrixX3d::Zero(conn.nVertices(), 3);
  Eigen::MatrixX3i F = conn.faces();
  subdivideMidpoint(dummy, F);
  fine = std::make_unique<SurfaceMesh>(F, static_cast<int>(dummy.rows()));
  Eigen::VectorXd l2(fine->nEdges());
  for (int f = 0; f < conn.nFaces(); ++f) {
    // Halfedges a→b, b→c, c→a of the coarse face; children as in subdivideMidpoint.
    const double ab = l[conn.edge(3 * f)] / 2, bc = l[conn.edge(3 * f + 1)] / 2, ca = l[conn.edge(3 * f + 2)] / 2;
    const double child[4][3] = {{ab, bc, ca}, {ab, bc, ca}, {ab, bc, ca}, {ca, ab, bc}};
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 3; ++k) l2[fine->edge(3 * (4 * f + c) + k)] = child[c][k];
  }
  return {F, l2};
}

}  // namespace conformod
