#include "polygon_triangulation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <queue>
#include <span>
#include <string>
#include <tuple>

#include "conformod/errors.h"
#include "edge_set.h"
#include "id_list.h"

namespace conformod::detail {
namespace {

/// Ear clipping of one polygon (see the header). Appends the triangles and the diagonals it adds to `edges`.
class EarClipper {
 public:
  EarClipper(std::span<const int> poly, const Eigen::MatrixX3d& P, EdgeSet& edges)
      : poly_(poly), P_(P), edges_(edges), n_(static_cast<int>(poly.size())) {}

  /// False if the polygon has no area (its Newell normal vanishes) or an ear could not be found.
  bool run(std::vector<std::array<int, 3>>& out, bool& flat) {
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    const Eigen::Vector3d c = P_.row(poly_[0]);
    for (int i = 0; i < n_; ++i)
      normal += (point(i) - c).cross(point((i + 1) % n_) - c);
    flat = !(normal.norm() > 0) || !normal.allFinite();
    if (flat) return false;
    normal.normalize();
    const Eigen::Vector3d u = normal.unitOrthogonal(), w = normal.cross(u);
    uv_.resize(n_);
    for (int i = 0; i < n_; ++i) uv_[i] = {point(i).dot(u), point(i).dot(w)};
    prev_.resize(n_);
    next_.resize(n_);
    for (int i = 0; i < n_; ++i) prev_[i] = (i + n_ - 1) % n_, next_[i] = (i + 1) % n_;
    removed_.assign(n_, 0);
    stamp_.assign(n_, 0);
    reflex_.assign(n_, 0);
    reflexList_.clear();
    for (int i = 0; i < n_; ++i) classify(i);
    for (int i = 0; i < n_; ++i) push(i);
    int left = n_;
    while (left > 3) {
      if (heap_.empty()) {  // ears blocked earlier may have been freed by far-away clips: look again once
        for (int i = 0; i < n_; ++i)
          if (!removed_[i]) push(i);
        if (heap_.empty()) return false;
      }
      const auto [length2, i, stamp] = heap_.top();
      heap_.pop();
      if (removed_[i] || stamp != stamp_[i] || !isEar(i)) continue;
      const int p = prev_[i], q = next_[i];
      out.push_back({poly_[p], poly_[i], poly_[q]});
      edges_.insert(poly_[p], poly_[q]);
      removed_[i] = 1;
      next_[p] = q;
      prev_[q] = p;
      --left;
      for (int v : {p, q}) {
        ++stamp_[v];
        classify(v);
        push(v);
      }
    }
    int i = 0;
    while (removed_[i]) ++i;
    if (!convex(i)) return false;  // the last triangle is folded or has no area
    out.push_back({poly_[prev_[i]], poly_[i], poly_[next_[i]]});
    return true;
  }

 private:
  Eigen::Vector3d point(int i) const { return P_.row(poly_[i]); }

  /// Twice the signed area of (a, b, c) in the plane, and whether it is clearly positive.
  bool positive(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) const {
    const double area2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    return area2 > 1e-14 * longest2;
  }
  bool convex(int i) const { return positive(uv_[prev_[i]], uv_[i], uv_[next_[i]]); }
  void classify(int i) {
    const bool r = !convex(i);
    if (r && !reflex_[i]) reflexList_.push_back(i);
    reflex_[i] = r;
  }
  /// Convex, non-degenerate in 3D, a new diagonal, and no reflex (or flat) vertex inside or on it.
  bool isEar(int i) {
    const int p = prev_[i], q = next_[i];
    if (!convex(i) || edges_.contains(poly_[p], poly_[q])) return false;
    const Eigen::Vector3d a = point(p), b = point(i), c = point(q);
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    if (!((b - a).cross(c - a).norm() > 1e-14 * longest2)) return false;
    std::size_t kept = 0;
    bool blocked = false;
    for (int r : reflexList_) {
      if (removed_[r] || !reflex_[r]) continue;
      reflexList_[kept++] = r;
      if (blocked || r == p || r == i || r == q) continue;
      const Eigen::Vector2d& x = uv_[r];
      // Inside or on the boundary: not strictly outside any edge.
      auto side = [&](const Eigen::Vector2d& s, const Eigen::Vector2d& t) {
        return (t - s).x() * (x - s).y() - (t - s).y() * (x - s).x();
      };
      if (side(uv_[p], uv_[i]) >= 0 && side(uv_[i], uv_[q]) >= 0 && side(uv_[q], uv_[p]) >= 0) blocked = true;
    }
    reflexList_.resize(kept);
    return !blocked;
  }
  void push(int i) {
    if (!isEar(i)) return;
    heap_.emplace((point(prev_[i]) - point(next_[i])).squaredNorm(), i, stamp_[i]);
  }

  std::span<const int> poly_;
  const Eigen::MatrixX3d& P_;
  EdgeSet& edges_;
  int n_;
  std::vector<Eigen::Vector2d> uv_;
  std::vector<int> prev_, next_, stamp_, reflexList_;
  std::vector<char> removed_, reflex_;
  using Entry = std::tuple<double, int, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
};

}  // namespace

SoupTriangles triangulatePolygons(const PolygonSoup& soup, const Eigen::MatrixX3d& P) {
  SoupTriangles out;
  out.triangles.reserve(soup.indices.size() - 2 * soup.nPolygons());
  out.face.reserve(out.triangles.capacity());
  bool anyPolygon = false;
  for (std::size_t f = 0; f < soup.nPolygons() && !anyPolygon; ++f) anyPolygon = soup.polygon(f).size() > 3;
  if (!anyPolygon) {
    for (std::size_t f = 0; f < soup.nPolygons(); ++f) {
      const auto t = soup.polygon(f);
      out.triangles.push_back({t[0], t[1], t[2]});
      out.face.push_back(static_cast<int>(f));
    }
    return out;
  }
  EdgeSet edges(soup.indices.size());
  for (std::size_t f = 0; f < soup.nPolygons(); ++f) {
    const auto poly = soup.polygon(f);
    for (std::size_t k = 0; k < poly.size(); ++k) edges.insert(poly[k], poly[(k + 1) % poly.size()]);
  }
  for (std::size_t f = 0; f < soup.nPolygons(); ++f) {
    const auto poly = soup.polygon(f);
    if (poly.size() == 3) {
      out.triangles.push_back({poly[0], poly[1], poly[2]});
    } else {
      ++out.nTriangulated;
      EarClipper clipper(poly, P, edges);
      bool flat = false;
      if (!clipper.run(out.triangles, flat)) {
        const std::string what = "face " + std::to_string(f) + " (" + std::to_string(poly.size()) + " vertices: " +
                                 idList(poly) + ")";
        if (flat) throw InvalidInputError(what + " is degenerate (zero area)");
        throw InvalidInputError(what + " cannot be triangulated without a fold, a zero-area triangle or an edge "
                                       "that another face already has");
      }
    }
    out.face.resize(out.triangles.size(), static_cast<int>(f));
  }
  return out;
}

}  // namespace conformod::detail
