#include "conformod/mesh/refinement.h"

#include <algorithm>


namespace conformod {
namespace {

/// Edge ids of the faces' sides: side[3f + k] for the side F(f, k) → F(f, k + 1), the same for the two faces of an
/// edge, numbered by smaller vertex, then larger (sides bucketed by their smaller vertex; each bucket sorted, so a
/// hub vertex costs d log d).
std::vector<int> sideEdges(const Eigen::MatrixX3i& F, int nV) {
  const int nSides = 3 * static_cast<int>(F.rows());
  auto ends = [&](int s) {
    const int a = F(s / 3, s % 3), b = F(s / 3, (s % 3 + 1) % 3);
    return std::pair{std::min(a, b), std::max(a, b)};
  };
  std::vector<int> begin(nV + 1, 0), bySmaller(nSides);
  for (int s = 0; s < nSides; ++s) ++begin[ends(s).first + 1];
  for (int v = 0; v < nV; ++v) begin[v + 1] += begin[v];
  {
    std::vector<int> fill(begin.begin(), begin.end() - 1);
    for (int s = 0; s < nSides; ++s) bySmaller[fill[ends(s).first]++] = s;
  }
  std::vector<int> side(nSides);
  std::vector<std::pair<int, int>> bucket;  // (larger vertex, side)
  int edges = 0;
  for (int v = 0; v < nV; ++v) {
    bucket.clear();
    for (int i = begin[v]; i < begin[v + 1]; ++i) bucket.emplace_back(ends(bySmaller[i]).second, bySmaller[i]);
    std::sort(bucket.begin(), bucket.end());
    for (std::size_t i = 0; i < bucket.size(); ++i)
      side[bucket[i].second] = i > 0 && bucket[i].first == bucket[i - 1].first ? side[bucket[i - 1].second] : edges++;
  }
  return side;
}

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
  const int nV = static_cast<int>(V.rows());
  const Eigen::Index nF = F.rows();
  const std::vector<int> side = sideEdges(F, nV);
  const int nEdges = side.empty() ? 0 : *std::max_element(side.begin(), side.end()) + 1;
  std::vector<char> split(nEdges, 0);
  for (Eigen::Index f = 0; f < nF; ++f)
    if (marked[f])
      for (int k = 0; k < 3; ++k) split[side[3 * f + k]] = 1;
  // Closure: a face with two split edges gets its third split too (then it is red).
  for (bool changed = true; changed;) {
    changed = false;
    for (Eigen::Index f = 0; f < nF; ++f) {
      const int count = split[side[3 * f]] + split[side[3 * f + 1]] + split[side[3 * f + 2]];
      if (count == 2) {
        for (int k = 0; k < 3; ++k) split[side[3 * f + k]] = 1;
        changed = true;
      }
    }
  }
  // New vertices numbered in the order the faces first ask for them.
  std::vector<int> mid(nEdges, -1);
  std::vector<Eigen::Vector3d> extra;
  auto midpoint = [&](Eigen::Index f, int k) {
    int& m = mid[side[3 * f + k]];
    if (m < 0) {
      m = nV + static_cast<int>(extra.size());
      extra.push_back(0.5 * (V.row(F(f, k)) + V.row(F(f, (k + 1) % 3))).transpose());
    }
    return m;
  };
  std::size_t children = 0;
  for (Eigen::Index f = 0; f < nF; ++f) {
    const int count = split[side[3 * f]] + split[side[3 * f + 1]] + split[side[3 * f + 2]];
    children += count == 0 ? 1 : count == 3 ? 4 : 2;
  }
  std::vector<Eigen::Vector3i> out;
  out.reserve(children);
  FaceOrigin next, nextStep;
  for (auto [from, to] : {std::pair{origin, &next}, std::pair{step, &nextStep}})
    if (from) to->face.reserve(children), to->bary.reserve(children);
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
      if (split[side[3 * f + k]]) {
        ++count;
        splitLocal = k;
      }
    const int a = F(f, 0), b = F(f, 1), c = F(f, 2);
    if (count == 0) {
      emit(f, a, b, c, {0, 1, 2});
    } else if (count == 3) {
      const int ab = midpoint(f, 0), bc = midpoint(f, 1), ca = midpoint(f, 2);
      emit(f, a, ab, ca, {0, 3, 5});
      emit(f, ab, b, bc, {3, 1, 4});
      emit(f, ca, bc, c, {5, 4, 2});
      emit(f, ab, bc, ca, {3, 4, 5});
    } else {  // green: bisect the split edge from the opposite vertex
      const int k = splitLocal, k1 = (splitLocal + 1) % 3, k2 = (splitLocal + 2) % 3;
      const int p = F(f, k), q = F(f, k1), o = F(f, k2);
      const int m = midpoint(f, k);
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
