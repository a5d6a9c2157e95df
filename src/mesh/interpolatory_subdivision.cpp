#include "conformod/mesh/interpolatory_subdivision.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <initializer_list>
#include <cmath>
#include <optional>
#include <vector>

#include "conformod/mesh/refinement.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {
namespace {

using Point = Eigen::Vector3d;

/// Midpoint of the arc from a to b of the circle through `p`, a, b that does not contain p (the circle's side of the
/// chord opposite p), or nothing if the three points do not bound such a short arc (p not behind a along the chord,
/// or the arc longer than a half circle): a jagged loop.
std::optional<Point> arcMidpoint(const Point& p, const Point& a, const Point& b) {
  const Point m = 0.5 * (a + b), t = (b - a).normalized();
  const double halfChord = 0.5 * (b - a).norm();
  if (!((p - m).dot(t) < -halfChord)) return std::nullopt;
  const Point across = (p - m) - (p - m).dot(t) * t;  // in the circle's plane, perpendicular to the chord
  const double twiceArea = (a - p).cross(b - p).norm();
  if (twiceArea == 0 || across.norm() == 0) return m;  // collinear: the circle is the line
  // curvature 1/R = 4·area / (|pa| |ab| |bp|); inscribed angle at p obtuse ⇔ the arc is longer than a half circle
  const double curvature = 2 * twiceArea / ((a - p).norm() * (b - a).norm() * (b - p).norm());
  if ((a - p).dot(b - p) <= 0 || !(curvature * halfChord < 1)) return std::nullopt;
  const double sagitta = curvature * halfChord * halfChord /
                         (1 + std::sqrt((1 - curvature * halfChord) * (1 + curvature * halfChord)));
  return Point(m - sagitta * across.normalized());
}

/// New vertex of a boundary edge a→b with loop neighbours a⁻ (before a) and b⁺ (after b): the mean of the arc
/// midpoints of the circles through a⁻, a, b and through a, b, b⁺ (a circle-preserving variant of the 4-point scheme,
/// after Sabin and Dodgson 2005: exactly on the circle when the four points are on one; like the 4-point scheme, the
/// mean of two one-sided interpolants whose leading errors cancel on uniform spacing); one of them, or the linear 4-point scheme (−1, 9, 9, −1)/16, where the loop is jagged.
Point boundaryEdgePoint(const Point& aPrev, const Point& a, const Point& b, const Point& bNext) {
  const std::optional<Point> before = arcMidpoint(aPrev, a, b), after = arcMidpoint(bNext, b, a);
  if (before && after) return 0.5 * (*before + *after);
  if (before) return *before;
  if (after) return *after;
  return (9 * (a + b) - aPrev - bNext) / 16;
}

/// The surface near an edge a–b: over the tangent plane at the edge midpoint m (z along `normal`), the patch is fitted
/// by the sphere-or-plane z = c0 + c1 x + c2 y + (k/2)(x² + y² + z²), then the residual of that fit by a quadric
/// height field q(x, y); the surface is z = c0 + c1 x + c2 y + (k/2)(x² + y² + z²) + q(x, y). Exact on spheres and
/// planes (so a mesh on a sphere, such as an inversion or stereographic lift of a planar mesh, stays on it), O(h³)
/// from any smooth surface. Coordinates are scaled by the edge length, where a patch of a few rings is well
/// conditioned.
class EdgeSurfaceFit {
 public:
  /// Nothing if the frame or a fit is rank deficient.
  static std::optional<EdgeSurfaceFit> fit(const Eigen::MatrixX3d& V, int a, int b, const Point& normal,
                                           const std::vector<int>& patch) {
    EdgeSurfaceFit s;
    const Point pa = V.row(a).transpose(), pb = V.row(b).transpose();
    s.m_ = 0.5 * (pa + pb);
    s.length_ = (pb - pa).norm();
    s.n_ = normal.normalized();
    if (!s.n_.allFinite() || !(s.length_ > 0)) return std::nullopt;
    s.t1_ = ((pb - pa) - (pb - pa).dot(s.n_) * s.n_).normalized();
    s.t2_ = s.n_.cross(s.t1_);
    // Normal equations of both least-squares fits (fixed size: this runs once per edge).
    Eigen::Matrix4d sphereNormal = Eigen::Matrix4d::Zero();
    Eigen::Matrix<double, 6, 6> quadricNormal = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 4> cross = Eigen::Matrix<double, 6, 4>::Zero();  // quadric rows · sphere rows
    Eigen::Vector4d sphereRhs = Eigen::Vector4d::Zero();
    Vector6d quadricRhs = Vector6d::Zero();
    for (int v : patch) {
      const Point d = (V.row(v).transpose() - s.m_) / s.length_;
      const double x = d.dot(s.t1_), y = d.dot(s.t2_), z = d.dot(s.n_);
      const Eigen::Vector4d sphereRow(1, x, y, 0.5 * d.squaredNorm());
      const Vector6d quadricRow = quadricTerms(x, y);
      sphereNormal += sphereRow * sphereRow.transpose();
      quadricNormal += quadricRow * quadricRow.transpose();
      cross += quadricRow * sphereRow.transpose();
      sphereRhs += z * sphereRow;
      quadricRhs += z * quadricRow;
    }
    const Eigen::LDLT<Eigen::Matrix4d> sphereFit(sphereNormal);
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> quadricFit(quadricNormal);
    auto fullRank = [](const auto& ldlt) {
      const auto D = ldlt.vectorD();
      return ldlt.info() == Eigen::Success && D.minCoeff() > 1e-12 * D.maxCoeff();
    };
    if (!fullRank(sphereFit) || !fullRank(quadricFit)) return std::nullopt;
    s.sphere_ = sphereFit.solve(sphereRhs);
    if (!(std::fabs(s.sphere_[3]) < 1)) s.sphere_.setZero();  // radius below the edge length: noise, quadric alone
    s.quadric_ = quadricFit.solve(quadricRhs - cross * s.sphere_);  // the quadric fit of the residual
    return s;
  }

  /// The point of the fitted surface over the tangent-plane position of p (its projection along the normal).
  Point pointOver(const Point& p) const {
    const double x = (p - m_).dot(t1_) / length_, y = (p - m_).dot(t2_) / length_;
    // z = A + (k/2) z², A = c0 + c1 x + c2 y + (k/2)(x² + y²) + q(x, y): the root near 0, without cancellation
    const double k = sphere_[3];
    const double A = sphere_[0] + sphere_[1] * x + sphere_[2] * y + 0.5 * k * (x * x + y * y) + quadricTerms(x, y).dot(quadric_);
    const double disc = 1 - 2 * k * A;
    const double z = disc > 0 ? 2 * A / (1 + std::sqrt(disc)) : A;
    const Point q = m_ + length_ * (x * t1_ + y * t2_ + z * n_);
    return q.allFinite() ? q : p;
  }

 private:
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  static Vector6d quadricTerms(double x, double y) { return (Vector6d() << 1, x, y, x * x, x * y, y * y).finished(); }
  Point m_, t1_, t2_, n_;
  double length_ = 0;
  Eigen::Vector4d sphere_;
  Vector6d quadric_;
};

/// The patch of edge a–b: the vertices of the faces around a, b and the opposite vertices c (and d, if interior).
void edgePatch(const std::vector<std::vector<int>>& ring, std::initializer_list<int> vertices, std::vector<int>& patch) {
  patch.clear();
  for (int v : vertices) patch.insert(patch.end(), ring[v].begin(), ring[v].end());
  std::sort(patch.begin(), patch.end());
  patch.erase(std::unique(patch.begin(), patch.end()), patch.end());
}

}  // namespace

void subdivideInterpolatory(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F) {
  const SurfaceMesh conn(F, static_cast<int>(V.rows()));
  const Eigen::MatrixX3d coarse = V;
  const Eigen::MatrixX3i coarseF = F;
  subdivideMidpoint(V, F);  // the connectivity, and the midpoints as the starting positions

  // The new vertex of interior halfedge 3f+k (from corner k to corner k+1 of face f), by subdivideMidpoint's layout.
  auto newVertex = [&](int h) {
    const int f = h / 3, k = h % 3;
    return k == 0 ? F(4 * f, 1) : k == 1 ? F(4 * f + 1, 2) : F(4 * f, 2);
  };
  auto point = [&](int v) -> Point { return coarse.row(v).transpose(); };
  auto faceNormal = [&](int f) -> Point {
    const Point p0 = point(coarseF(f, 0)), p1 = point(coarseF(f, 1)), p2 = point(coarseF(f, 2));
    return (p1 - p0).cross(p2 - p0);
  };

  std::vector<std::vector<int>> ring(static_cast<std::size_t>(conn.nVertices()));
  for (int v = 0; v < conn.nVertices(); ++v)
    if (conn.vertexHalfedge(v) >= 0)
      for (int h : conn.outgoingHalfedges(v)) ring[v].push_back(conn.tipVertex(h));

  std::vector<int> loopPosition(static_cast<std::size_t>(conn.nVertices()), -1);
  for (const auto& loop : conn.boundaryLoops())
    for (std::size_t i = 0; i < loop.size(); ++i) loopPosition[loop[i]] = static_cast<int>(i);

  std::vector<int> patch;
  for (int e = 0; e < conn.nEdges(); ++e) {
    const int h = conn.edgeHalfedge(e), a = conn.tailVertex(h), b = conn.tipVertex(h);
    const int c = conn.tipVertex(conn.next(h));
    const Point m = 0.5 * (point(a) + point(b));
    if (conn.isBoundaryEdge(e)) {
      // h runs along its loop (the loops follow the interior halfedges). The curve scheme places the point along
      // the loop; its height over the surface comes from the fit of the one-sided patch, so that the new point is
      // on the surface too (a loop on a curved surface: the circles through three loop points cut inside it).
      const auto& loop = conn.boundaryLoops()[conn.boundaryLoopOf(a)];
      const int size = static_cast<int>(loop.size());
      const int aPrev = loop[(loopPosition[a] + size - 1) % size], bNext = loop[(loopPosition[b] + 1) % size];
      const Point onCurve = boundaryEdgePoint(point(aPrev), point(a), point(b), point(bNext));
      edgePatch(ring, {a, b, c}, patch);
      const auto surface = EdgeSurfaceFit::fit(coarse, a, b, faceNormal(conn.face(h)), patch);
      V.row(newVertex(h)) = (surface ? surface->pointOver(onCurve) : onCurve).transpose();
      continue;
    }
    const int d = conn.tipVertex(conn.next(conn.twin(h)));
    edgePatch(ring, {a, b, c, d}, patch);
    const Point normal = faceNormal(conn.face(h)) + faceNormal(conn.face(conn.twin(h)));
    const auto surface = EdgeSurfaceFit::fit(coarse, a, b, normal, patch);
    V.row(newVertex(h)) = (surface ? surface->pointOver(m) : m).transpose();
  }
}

}  // namespace conformod
