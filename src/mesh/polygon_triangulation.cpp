#include "polygon_triangulation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>

#include "conformod/errors.h"
#include "edge_set.h"
#include "huge_pages.h"
#include "id_list.h"

namespace conformod::detail {
namespace {

/// Why a polygon was not triangulated. Flat and NoEar are ear clipping's; after the least-fold search they mean that
/// no triangulation can be part of a surface; TwistedTooLarge that the polygon was beyond that search's bounds.
enum class ClipFailure { None, Flat, NoEar, TooIntricate, TwistedTooLarge };

/// A min-heap of 64-bit keys with 8 children per node: a pop reads one or two cache lines per level, and a
/// million keys are 7 levels deep instead of 20 (std::priority_queue spent most of a million-gon's clipping in
/// its sift-down cache misses).
class OctaryMinHeap {
 public:
  OctaryMinHeap() = default;
  explicit OctaryMinHeap(std::vector<std::uint64_t> keys) : a_(std::move(keys)) {  // O(n)
    for (std::size_t i = a_.size() / 8 + 1; i-- > 0;)
      if (i < a_.size()) siftDown(i);
  }
  bool empty() const { return a_.empty(); }
  std::uint64_t top() const { return a_.front(); }
  void pop() {
    a_.front() = a_.back();
    a_.pop_back();
    if (!a_.empty()) siftDown(0);
  }
  void push(std::uint64_t key) {
    std::size_t i = a_.size();
    a_.push_back(key);
    while (i > 0 && a_[(i - 1) / 8] > key) {
      a_[i] = a_[(i - 1) / 8];
      i = (i - 1) / 8;
    }
    a_[i] = key;
  }

 private:
  void siftDown(std::size_t i) {
    const std::uint64_t key = a_[i];
    const std::size_t n = a_.size();
    for (std::size_t first = 8 * i + 1; first < n; first = 8 * i + 1) {
      std::size_t least = first;
      std::uint64_t smallest = a_[first];
      for (std::size_t j = first + 1; j < std::min(first + 8, n); ++j) {  // branch-free: the minimum is random
        const bool less = a_[j] < smallest;
        smallest = less ? a_[j] : smallest;
        least = less ? j : least;
      }
      if (smallest >= key) break;
      a_[i] = smallest;
      i = least;
    }
    a_[i] = key;
  }
  std::vector<std::uint64_t> a_;
};

/// The ears' priority queue: the heap plus a sorted run. A key at or above the run's last one is appended to the run
/// (O(1), sequential), any other goes to the heap; the smallest key is the smaller of the run's front and the heap's
/// top, so the order is exactly a heap's. Clipping a large polygon re-queues its vertices at growing keys in
/// increasing vertex order, so on a (near) regular polygon almost every key takes the run instead of a heap sift.
class EarQueue {
 public:
  EarQueue() = default;
  explicit EarQueue(std::vector<std::uint64_t> keys) {  // O(n): the run if already sorted, else the heap
    if (std::is_sorted(keys.begin(), keys.end())) run_ = std::move(keys);
    else heap_ = OctaryMinHeap(std::move(keys));
  }
  bool empty() const { return head_ == run_.size() && heap_.empty(); }
  void push(std::uint64_t key) {
    if (head_ == run_.size() || key >= run_.back()) {
      if (head_ == run_.size()) run_.clear(), head_ = 0;
      run_.push_back(key);
    } else {
      heap_.push(key);
    }
  }
  std::uint64_t pop() {
    if (heap_.empty() || (head_ < run_.size() && run_[head_] < heap_.top())) {
      const std::uint64_t key = run_[head_++];
      if (head_ > 4096 && 2 * head_ > run_.size()) {  // drop the popped front: amortised O(1), bounded memory
        run_.erase(run_.begin(), run_.begin() + static_cast<std::ptrdiff_t>(head_));
        head_ = 0;
      }
      return key;
    }
    const std::uint64_t key = heap_.top();
    heap_.pop();
    return key;
  }

 private:
  std::vector<std::uint64_t> run_;  ///< sorted; run_[head_..] still queued
  std::size_t head_ = 0;
  OctaryMinHeap heap_;
};

/// Ear clipping of one polygon (see the header). Appends the triangles and the diagonals it adds to `edges`.
/// Candidate ears wait in a heap keyed by (squared diagonal length as float bits, vertex): 8-byte entries, built
/// in O(n), one entry per vertex (a vertex whose key grew is re-queued when its old entry comes up). The reflex vertices that may block an ear sit in a kd-tree over
/// the polygon's plane whose nodes count their vertices still reflex, so an ear test visits only the live nodes
/// that meet the ear.
class EarClipper {
 public:
  /// `shared[v]`: point v is used by more than one polygon of the file.
  EarClipper(std::span<const int> poly, const NormalisedPoints& P, EdgeSet& edges, const std::vector<char>& shared)
      : poly_(poly), P_(P), edges_(edges), shared_(shared), n_(static_cast<int>(poly.size())),
        work_(kWorkPerVertex * static_cast<long long>(poly.size()) + kWorkBase) {}

  ClipFailure run(std::vector<std::array<int, 3>>& out) {
    if (!project()) return ClipFailure::Flat;
    resizeWithHugePages(prev_, n_);
    resizeWithHugePages(next_, n_);
    for (int i = 0; i < n_; ++i) prev_[i] = (i + n_ - 1) % n_, next_[i] = (i + 1) % n_;
    removed_.assign(n_, 0);
    reflex_.assign(n_, 0);
    late_.assign(n_, 0);
    for (int i = 0; i < n_; ++i) reflex_[i] = !convex(i);
    buildTree();
    assignWithHugePages(queued_, n_, kNotQueued);
    std::vector<std::uint64_t> keys;
    reserveWithHugePages(keys, n_);
    for (int i = 0; i < n_; ++i)
      if (!reflex_[i]) keys.push_back(queued_[i] = key(i));
    queue_ = EarQueue(std::move(keys));
    int left = n_;
    while (left > 3) {
      if (queue_.empty()) {  // ears blocked earlier may have been freed by far-away clips: look again, once
        if (rescanned_) return ClipFailure::NoEar;
        if ((work_ -= n_) < 0) return ClipFailure::TooIntricate;
        for (int i = 0; i < n_; ++i)
          if (!removed_[i] && !reflex_[i]) enqueue(i);
        if (queue_.empty()) return ClipFailure::NoEar;
        rescanned_ = true;
      }
      const std::uint64_t k = queue_.pop();
      const int i = static_cast<int>(k & 0xFFFFFFFFu);
      if (queued_[i] != k) continue;  // superseded by a smaller key of the same vertex
      queued_[i] = kNotQueued;
      if (removed_[i] || reflex_[i]) continue;  // clipped or no longer convex
      if (key(i) != k) {  // its diagonal grew meanwhile: queued now, at the key it has, no clip was out of order
        enqueue(i);
        continue;
      }
      const bool ear = isEar(i);
      if (work_ < 0) return ClipFailure::TooIntricate;
      if (!ear) continue;
      const int p = prev_[i], q = next_[i];
      out.push_back({poly_[p], poly_[i], poly_[q]});
      if (mayBeShared(p, q)) edges_.insert(poly_[p], poly_[q]), inserted_.push_back({poly_[p], poly_[q]});
      removed_[i] = 1;
      next_[p] = q;
      prev_[q] = p;
      --left;
      rescanned_ = false;  // a clip may free other ears
      for (int v : {p, q}) {
        classify(v);
        if (!reflex_[v] && (queued_[v] == kNotQueued || key(v) < queued_[v])) enqueue(v);
      }
    }
    int i = 0;
    while (removed_[i]) ++i;
    if (!convex(i)) return ClipFailure::NoEar;  // the last triangle is folded or has no area
    out.push_back({poly_[prev_[i]], poly_[i], poly_[next_[i]]});
    return ClipFailure::None;
  }

  int reflexCount() const { return nReflex_; }

  /// Takes back the diagonals a failed run added to the edge set.
  void forgetDiagonals() {
    for (const auto& [a, b] : inserted_) edges_.erase(a, b);
    inserted_.clear();
  }

 private:
  static constexpr long long kWorkPerVertex = 64, kWorkBase = 1 << 22;
  static constexpr int kLeafSize = 8;

  Eigen::Vector3d point(int i) const { return P_(poly_[i]); }

  /// Queues vertex i at its current key. A vertex whose key grew is not queued again until its old entry comes
  /// up (then at the key it has), so that each clip costs about one pop instead of three.
  void enqueue(int i) { queue_.push(queued_[i] = key(i)); }

  /// Whether the segment (i, j) can be an edge of another face or another polygon's diagonal: only if both
  /// points belong to other faces too (one ear clipping never adds the same diagonal twice).
  bool mayBeShared(int i, int j) const { return shared_[poly_[i]] && shared_[poly_[j]]; }

  /// Coordinates in the best-fit plane (Newell normal); false if the polygon has no area.
  bool project() {
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    const Eigen::Vector3d c = P_(poly_[0]);
    for (int i = 0; i < n_; ++i) normal += (point(i) - c).cross(point((i + 1) % n_) - c);
    if (!(normal.norm() > 0) || !normal.allFinite()) return false;
    normal.normalize();
    const Eigen::Vector3d u = normal.unitOrthogonal(), w = normal.cross(u);
    resizeWithHugePages(uv_, n_);
    for (int i = 0; i < n_; ++i) uv_[i] = {point(i).dot(u), point(i).dot(w)};
    return true;
  }

  /// Heap key of vertex i's ear: squared 3D length of the diagonal it would add (a non-negative float's bits
  /// order like the float), then the vertex.
  std::uint64_t key(int i) const {
    const float length2 = static_cast<float>((point(prev_[i]) - point(next_[i])).squaredNorm());
    return (static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(length2)) << 32) | static_cast<std::uint32_t>(i);
  }

  /// Smallest twice-area a triangle with squared longest side `longest2` must have to count as non-degenerate:
  /// relative to its size, plus the rounding of coordinates of magnitude <= 1 (the positions are normalised), so
  /// that exactly collinear points of a tilted plane do not pass as a sliver.
  static double flatArea2(double longest2) { return 1e-14 * longest2 + 4e-15 * std::sqrt(longest2); }

  /// Whether (a, b, c) turns clearly left in the plane.
  static bool positive(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    const double area2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    return area2 > flatArea2(longest2);
  }
  bool convex(int i) const { return positive(uv_[prev_[i]], uv_[i], uv_[next_[i]]); }

  /// Re-tests vertex i after a neighbour was clipped: a tree vertex updates its nodes' live counts, another vertex
  /// turning reflex (or flat) joins the late list.
  void classify(int i) {
    const bool was = reflex_[i];
    reflex_[i] = !convex(i);
    if (was == reflex_[i]) return;
    if (!leaf_.empty() && leaf_[i] >= 0) {
      for (int k = leaf_[i]; k >= 0; k = nodes_[k].parent) nodes_[k].live += reflex_[i] ? 1 : -1;
    } else if (reflex_[i] && !late_[i]) {
      lateList_.push_back(i);
      late_[i] = 1;
    }
  }

  /// kd-tree over the initial reflex vertices: each node splits its vertices at the median of its longer side.
  struct Node {
    Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();
    int begin = 0, end = 0, left = -1, right = -1, parent = -1, live = 0;
  };
  void buildTree() {
    for (int i = 0; i < n_; ++i)
      if (reflex_[i]) items_.push_back(i);
    nReflex_ = static_cast<int>(items_.size());
    if (items_.empty()) return;  // leaf_ stays empty: no vertex is in the tree
    leaf_.assign(n_, -1);
    build(0, static_cast<int>(items_.size()), -1);
  }
  int build(int begin, int end, int parent) {
    const int k = static_cast<int>(nodes_.size());
    nodes_.push_back({});
    Node node;
    node.begin = begin, node.end = end, node.parent = parent, node.live = end - begin;
    node.lo = node.hi = uv_[items_[begin]];
    for (int j = begin; j < end; ++j) node.lo = node.lo.cwiseMin(uv_[items_[j]]), node.hi = node.hi.cwiseMax(uv_[items_[j]]);
    if (end - begin <= kLeafSize) {
      for (int j = begin; j < end; ++j) leaf_[items_[j]] = k;
    } else {
      const int axis = (node.hi - node.lo).x() >= (node.hi - node.lo).y() ? 0 : 1, mid = (begin + end) / 2;
      std::nth_element(items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
                       [&](int a, int b) { return uv_[a][axis] < uv_[b][axis]; });
      node.left = build(begin, mid, k);
      node.right = build(mid, end, k);
    }
    nodes_[k] = node;
    return k;
  }

  /// Whether reflex vertex r (not an ear corner) lies inside or on the ear (p, i, q).
  bool blocks(int r, int p, int i, int q) const {
    if (r == p || r == i || r == q) return false;
    const Eigen::Vector2d& x = uv_[r];
    return side(uv_[p], uv_[i], x) >= 0 && side(uv_[i], uv_[q], x) >= 0 && side(uv_[q], uv_[p], x) >= 0;
  }
  static double side(const Eigen::Vector2d& s, const Eigen::Vector2d& t, const Eigen::Vector2d& x) {
    return (t - s).x() * (x - s).y() - (t - s).y() * (x - s).x();
  }
  /// False only if the box [lo, hi] certainly misses the ear: apart from its bounding box, or all four corners
  /// strictly outside one side.
  bool mayMeet(const Node& node, int p, int i, int q) const {
    const Eigen::Vector2d a = uv_[p], b = uv_[i], c = uv_[q];
    if ((node.hi.array() < a.cwiseMin(b).cwiseMin(c).array()).any() ||
        (node.lo.array() > a.cwiseMax(b).cwiseMax(c).array()).any())
      return false;
    const Eigen::Vector2d corners[4] = {node.lo, {node.hi.x(), node.lo.y()}, node.hi, {node.lo.x(), node.hi.y()}};
    for (const auto& [s, t] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      bool allOutside = true;
      for (const auto& x : corners) allOutside = allOutside && side(s, t, x) < 0;
      if (allOutside) return false;
    }
    return true;
  }
  /// A live reflex vertex of the tree inside or on the ear; every node visited and vertex tested costs a unit of work.
  bool treeBlocks(int p, int i, int q) {
    if (nodes_.empty()) return false;
    stack_.assign(1, 0);
    while (!stack_.empty()) {
      const Node& node = nodes_[stack_.back()];
      stack_.pop_back();
      --work_;
      if (node.live == 0 || !mayMeet(node, p, i, q)) continue;
      if (node.left < 0) {
        for (int j = node.begin; j < node.end; ++j) {
          const int r = items_[j];
          --work_;
          if (reflex_[r] && blocks(r, p, i, q)) return true;
        }
      } else {
        stack_.push_back(node.left);
        stack_.push_back(node.right);
      }
    }
    return false;
  }
  /// A late reflex vertex inside or on the ear; vertices no longer reflex leave the list.
  bool lateBlocks(int p, int i, int q) {
    std::size_t kept = 0;
    bool blocked = false;
    for (int r : lateList_) {
      if (removed_[r] || !reflex_[r]) {
        late_[r] = 0;
        continue;
      }
      lateList_[kept++] = r;
      --work_;
      blocked = blocked || blocks(r, p, i, q);
    }
    lateList_.resize(kept);
    return blocked;
  }

  /// Convex, non-degenerate in 3D, a new diagonal, and no reflex (or flat) vertex inside or on it.
  bool isEar(int i) {
    const int p = prev_[i], q = next_[i];
    if (!convex(i) || (mayBeShared(p, q) && edges_.contains(poly_[p], poly_[q]))) return false;
    const Eigen::Vector3d a = point(p), b = point(i), c = point(q);
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    if (!((b - a).cross(c - a).norm() > flatArea2(longest2))) return false;
    return !lateBlocks(p, i, q) && !treeBlocks(p, i, q);
  }

  std::span<const int> poly_;
  const NormalisedPoints& P_;
  EdgeSet& edges_;
  const std::vector<char>& shared_;
  int n_;
  long long work_;  ///< containment tests, cells and rescans left before the polygon counts as too intricate
  bool rescanned_ = false;
  int nReflex_ = 0;
  std::vector<Eigen::Vector2d> uv_;
  std::vector<int> prev_, next_;
  std::vector<char> removed_, reflex_, late_;  ///< late: in lateList_ (turned reflex after the start)
  std::vector<Node> nodes_;
  std::vector<std::pair<int, int>> inserted_;  ///< diagonals this run added to edges_
  std::vector<int> items_, leaf_, lateList_, stack_;  ///< tree vertices by node; each tree vertex's leaf (-1: none)
  static constexpr std::uint64_t kNotQueued = ~std::uint64_t{0};
  std::vector<std::uint64_t> queued_;  ///< the smallest key of each vertex in the heap, or kNotQueued
  EarQueue queue_;
};

/// The unit Newell normal of a polygon (zero if its vector area vanishes).
Eigen::Vector3d newellNormal(std::span<const int> poly, const NormalisedPoints& P) {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  const Eigen::Vector3d c = P(poly[0]);
  const std::size_t n = poly.size();
  for (std::size_t i = 0; i < n; ++i) normal += (P(poly[i]) - c).cross(P(poly[(i + 1) % n]) - c);
  return normal.norm() > 0 && normal.allFinite() ? Eigen::Vector3d(normal.normalized()) : Eigen::Vector3d::Zero();
}

/// The triangulation with the least fold of a polygon that ear clipping on its best-fit plane could not cut
/// (every triangulation folds against that plane, or the polygon has no vector area). Among all triangulations
/// of the polygon as a disk whose triangles are non-degenerate in 3D and whose diagonals no other face has, it
/// maximises the smallest agreement n_T · N of a triangle's unit normal with the unit Newell normal N (1: in the
/// plane and facing its way, negative: folded over; 0 for every triangle when N = 0). Bottleneck dynamic
/// programming over the polygon's vertex intervals: O(n³) time, O(n²) memory; ties go to the smallest apex.
/// `work` is decremented by the triangles evaluated. Returns false (and appends nothing) if no triangulation
/// exists, i.e. the polygon cannot be a piece of a surface.
bool triangulateWithLeastFold(std::span<const int> poly, const NormalisedPoints& P, EdgeSet& edges,
                              const std::vector<char>& shared, std::vector<std::array<int, 3>>& out,
                              long long& work) {
  const int n = static_cast<int>(poly.size());
  const Eigen::Vector3d N = newellNormal(poly, P);
  std::vector<Eigen::Vector3d> x(n);
  for (int i = 0; i < n; ++i) x[i] = P(poly[i]);
  auto at = [n](int i, int j) { return static_cast<std::size_t>(i) * n + j; };
  std::vector<char> chordFree(static_cast<std::size_t>(n) * n, 1);  // (i, j) may become a diagonal
  for (int i = 0; i < n; ++i)
    for (int j = i + 2; j < n; ++j)
      chordFree[at(i, j)] = !(shared[poly[i]] && shared[poly[j]] && edges.contains(poly[i], poly[j]));
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  // best[i, j]: the largest smallest agreement of a triangulation of vertices i..j closed by the chord (i, j).
  std::vector<double> best(static_cast<std::size_t>(n) * n, kNone);
  std::vector<int> apex(static_cast<std::size_t>(n) * n, -1);
  for (int i = 0; i + 1 < n; ++i) best[at(i, i + 1)] = std::numeric_limits<double>::infinity();
  for (int span = 2; span < n; ++span) {
    work -= static_cast<long long>(n - span) * (span - 1);
    for (int i = 0; i + span < n; ++i) {
      const int j = i + span;
      if (span < n - 1 && !chordFree[at(i, j)]) continue;
      for (int k = i + 1; k < j; ++k) {
        const double inner = std::min(best[at(i, k)], best[at(k, j)]);
        if (!(inner > best[at(i, j)])) continue;
        const Eigen::Vector3d area = (x[k] - x[i]).cross(x[j] - x[i]);
        const double longest2 = std::max({(x[k] - x[i]).squaredNorm(), (x[j] - x[k]).squaredNorm(),
                                          (x[i] - x[j]).squaredNorm()});
        if (!(area.norm() > 1e-14 * longest2 + 4e-15 * std::sqrt(longest2))) continue;  // as EarClipper::flatArea2
        const double value = std::min(inner, area.normalized().dot(N));
        if (value > best[at(i, j)]) best[at(i, j)] = value, apex[at(i, j)] = k;
      }
    }
  }
  if (apex[at(0, n - 1)] < 0) return false;
  std::vector<std::pair<int, int>> stack = {{0, n - 1}};
  while (!stack.empty()) {
    const auto [i, j] = stack.back();
    stack.pop_back();
    const int k = apex[at(i, j)];
    out.push_back({poly[i], poly[k], poly[j]});
    for (const auto& [a, b] : {std::pair{i, k}, std::pair{k, j}})
      if (b - a >= 2) {
        if (shared[poly[a]] && shared[poly[b]]) edges.insert(poly[a], poly[b]);
        stack.push_back({a, b});
      }
  }
  return true;
}

/// Polygons up to this size that ear clipping cannot cut get the least-fold triangulation, within a file-wide
/// budget of triangle evaluations (a file of many large twisted polygons is refused rather than a cubic wait).
constexpr int kLeastFoldMaxVertices = 256;
constexpr long long kLeastFoldWork = 1LL << 27;

/// Triangulates polygon `f` (more than 3 sides) into `out`: by ear clipping, and where that cannot cut it, by the
/// least-fold triangulation (counted in out.nFolded). `reflexCount` is set for the refusal message.
ClipFailure triangulatePolygon(std::span<const int> poly, int f, const NormalisedPoints& P, EdgeSet& edges,
                               const std::vector<char>& shared, SoupTriangles& out, long long& leastFoldWork,
                               int& reflexCount) {
  EarClipper clipper(poly, P, edges, shared);
  const std::size_t before = out.triangles.size();
  const ClipFailure failure = clipper.run(out.triangles);
  reflexCount = clipper.reflexCount();
  if (failure != ClipFailure::Flat && failure != ClipFailure::NoEar) return failure;
  out.triangles.resize(before);  // the partial triangulation's ears and diagonals are taken back
  clipper.forgetDiagonals();
  if (static_cast<int>(poly.size()) > kLeastFoldMaxVertices || leastFoldWork <= 0)
    return failure == ClipFailure::Flat ? failure : ClipFailure::TwistedTooLarge;
  if (!triangulateWithLeastFold(poly, P, edges, shared, out.triangles, leastFoldWork)) return failure;
  if (out.nFolded++ == 0) out.firstFolded = f;
  return ClipFailure::None;
}

/// The one-line refusal of polygon `f`.
[[noreturn]] void refusePolygon(std::size_t f, std::span<const int> poly, ClipFailure failure, int reflexCount) {
  const std::string what = "face " + std::to_string(f) + " (" + std::to_string(poly.size()) + " vertices: " +
                           idList(poly) + ")";
  switch (failure) {
    case ClipFailure::Flat: throw InvalidInputError(what + " is degenerate (zero area)");
    case ClipFailure::TooIntricate:
      throw InvalidInputError(what + " is too intricate to triangulate in bounded time (" + std::to_string(reflexCount) +
                              " reflex vertices crowding its ears): split it into smaller polygons");
    case ClipFailure::TwistedTooLarge:
      throw InvalidInputError(what + " folds against its best-fit plane and is too large to search for the least "
                                     "fold: split it into smaller polygons");
    case ClipFailure::NoEar:
    case ClipFailure::None: break;
  }
  throw InvalidInputError(what + " cannot be part of a surface: each triangulation has a zero-area triangle or an "
                                 "edge another face already has");
}

}  // namespace

SoupTriangles triangulatePolygons(const PolygonSoup& soup, const NormalisedPoints& P) {
  SoupTriangles out;
  reserveWithHugePages(out.triangles, soup.indices.size() - 2 * soup.nPolygons());
  reserveWithHugePages(out.face, out.triangles.capacity());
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
  // Points used by several faces, and the edges between them (the file's and the diagonals to come): the only
  // segments a new diagonal could duplicate.
  std::vector<char> uses(static_cast<std::size_t>(soup.points.rows()), 0);
  for (int v : soup.indices) uses[v] = static_cast<char>(std::min(uses[v] + 1, 2));
  std::vector<char> shared(uses.size());
  for (std::size_t v = 0; v < uses.size(); ++v) shared[v] = uses[v] > 1;
  auto forEachSharedEdge = [&](auto&& f) {
    for (std::size_t p = 0; p < soup.nPolygons(); ++p) {
      const auto poly = soup.polygon(p);
      for (std::size_t k = 0; k < poly.size(); ++k)
        if (shared[poly[k]] && shared[poly[(k + 1) % poly.size()]]) f(poly[k], poly[(k + 1) % poly.size()]);
    }
  };
  std::size_t nShared = 0;
  forEachSharedEdge([&](int, int) { ++nShared; });
  EdgeSet edges(2 * nShared);  // room for as many diagonals
  forEachSharedEdge([&](int a, int b) { edges.insert(a, b); });
  long long leastFoldWork = kLeastFoldWork;
  for (std::size_t f = 0; f < soup.nPolygons(); ++f) {
    const auto poly = soup.polygon(f);
    if (poly.size() == 3) {
      out.triangles.push_back({poly[0], poly[1], poly[2]});
    } else {
      ++out.nTriangulated;
      int reflexCount = 0;
      const ClipFailure failure =
          triangulatePolygon(poly, static_cast<int>(f), P, edges, shared, out, leastFoldWork, reflexCount);
      if (failure != ClipFailure::None) refusePolygon(f, poly, failure, reflexCount);
    }
    out.face.resize(out.triangles.size(), static_cast<int>(f));
  }
  return out;
}

}  // namespace conformod::detail
