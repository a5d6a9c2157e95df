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

/// The circle-preserving 4-point scheme on a boundary edge a→b with loop neighbours a⁻ (before a) and b⁺ (after b):
/// the mean of the arc midpoints of the circles through a⁻, a, b and through a, b, b⁺ (after Sabin and Dodgson 2005:
/// exactly on the circle when the four points are on one; like the 4-point scheme, the mean of two one-sided
/// interpolants whose leading errors cancel on uniform spacing); nothing where the loop is jagged.
std::optional<Point> circleFourPoint(const Point& aPrev, const Point& a, const Point& b, const Point& bNext) {
  const std::optional<Point> before = arcMidpoint(aPrev, a, b), after = arcMidpoint(bNext, b, a);
  if (before && after) return Point(0.5 * (*before + *after));
  return std::nullopt;
}

/// A circle through a and b (or the line through them, where the circle's radius is above 1e4 |ab|) and the
/// coordinates of points near it: the angle from a towards b (on the line: the position along it), the offset from
/// the circle in its plane (radial) and across it. A smooth curve through a and b near the circle is a
/// smooth function offset(angle).
class ReferenceCircle {
 public:
  /// The circle through a, m, b, m on the short arc between a and b; nothing if the points are not in that order.
  static std::optional<ReferenceCircle> through(const Point& a, const Point& m, const Point& b) {
    ReferenceCircle c;
    const Point u = m - a, v = b - a, w = u.cross(v);
    const double chord = v.norm();
    if (!(chord > 0) || !((m - a).dot(v) > 0) || !((b - m).dot(v) > 0)) return std::nullopt;
    if (!(2e4 * w.norm() > u.norm() * (b - m).norm())) {  // radius = |u| |v| |b − m| / (2|w|) above 1e4 |v|
      c.line_ = true;
      c.center_ = a;
      c.e1_ = v / chord;
      c.e2_ = (std::fabs(c.e1_.x()) < 0.9 ? Point::UnitX() : Point::UnitY()).cross(c.e1_).normalized();
      c.n_ = c.e1_.cross(c.e2_);
      c.radius_ = 0;
      return c;
    }
    c.center_ = a + (u.squaredNorm() * v - v.squaredNorm() * u).cross(w) / (2 * w.squaredNorm());
    c.radius_ = (a - c.center_).norm();
    c.e1_ = (a - c.center_) / c.radius_;
    const Point toM = m - c.center_;
    c.e2_ = (toM - toM.dot(c.e1_) * c.e1_).normalized();
    c.n_ = c.e1_.cross(c.e2_);
    if (!c.center_.allFinite() || !c.e2_.allFinite()) return std::nullopt;
    return c;
  }

  /// (angle, radial offset, offset across the plane) of p; on the line (position along it, two offsets).
  Point coordinates(const Point& p) const {
    const Point q = p - center_;
    const double x = q.dot(e1_), y = q.dot(e2_), z = q.dot(n_);
    if (line_) return {x, y, z};
    return {std::atan2(y, x), std::hypot(x, y) - radius_, z};
  }
  /// The point with those coordinates.
  Point point(const Point& c) const {
    if (line_) return center_ + c[0] * e1_ + c[1] * e2_ + c[2] * n_;
    return center_ + (radius_ + c[1]) * (std::cos(c[0]) * e1_ + std::sin(c[0]) * e2_) + c[2] * n_;
  }

 private:
  bool line_ = false;
  Point center_, e1_, e2_, n_;
  double radius_ = 0;
};

/// New vertex of the boundary edge p[k−1] → p[k] (k = p.size() / 2) from the loop points p around it (4 or 6: a⁻, a,
/// b, b⁺ or a⁻², a⁻, a, b, b⁺, b⁺²). The circle-preserving 4-point scheme's point m is O(h⁴) from a smooth curve;
/// the curve's offsets from the circle through a, m, b, as functions of its angle, are smooth and vanish on a
/// circle: their Lagrange interpolant through the p at the angle halfway between a and b, added to that circle,
/// is exact on circles (all offsets 0: the arc midpoint) and O(hᵖ) from a smooth curve, p = #points. Where the
/// points are not in angular order around that circle, the interpolation weights are large or the correction exceeds
/// a fifth of m's sagitta (a jagged loop, or one the stencil does not resolve), m;
/// where even that does not exist, one of its arc midpoints or the linear 4-point scheme (−1, 9, 9, −1)/16.
Point boundaryEdgePoint(const std::vector<Point>& p) {
  const std::size_t k = p.size() / 2;
  const Point &aPrev = p[k - 2], &a = p[k - 1], &b = p[k], &bNext = p[k + 1];
  const std::optional<Point> m = circleFourPoint(aPrev, a, b, bNext);
  if (!m) {
    if (const auto before = arcMidpoint(aPrev, a, b)) return *before;
    if (const auto after = arcMidpoint(bNext, b, a)) return *after;
    return (9 * (a + b) - aPrev - bNext) / 16;
  }
  const std::optional<ReferenceCircle> circle = ReferenceCircle::through(a, *m, b);
  if (!circle) return *m;
  std::array<Point, 6> c;
  for (std::size_t i = 0; i < p.size(); ++i) c[i] = circle->coordinates(p[i]);
  for (std::size_t i = 1; i < p.size(); ++i)
    if (!(c[i][0] > c[i - 1][0])) return *m;
  const double t = 0.5 * (c[k - 1][0] + c[k][0]);
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  double weights = 0;  // Σ |Lagrange weight|: 1.22 on uniform spacing (6 points)
  for (std::size_t i = 0; i < p.size(); ++i) {
    double w = 1;
    for (std::size_t j = 0; j < p.size(); ++j)
      if (j != i) w *= (t - c[j][0]) / (c[i][0] - c[j][0]);
    offset += w * Eigen::Vector2d(c[i][1], c[i][2]);
    weights += std::fabs(w);
  }
  if (!(weights < 3)) return *m;
  const Point q = circle->point({t, offset.x(), offset.y()});
  // A correction above a fifth of m's sagitta: the loop is not resolved by the stencil (hκ of order 1, curvature
  // changing within it), where a wide interpolant errs more than m does.
  if (!q.allFinite() || (q - *m).norm() > 0.2 * (*m - 0.5 * (a + b)).norm()) return *m;
  return q;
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

void subdivideInterpolatory(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F) { subdivideInterpolatory(V, F, {}); }

void subdivideInterpolatory(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F, const std::vector<int>& corners) {
  const SurfaceMesh conn(F, static_cast<int>(V.rows()));
  std::vector<char> isCorner(static_cast<std::size_t>(V.rows()), 0);
  for (int v : corners)
    if (v >= 0 && v < V.rows()) isCorner[v] = 1;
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
  std::vector<Point> curve;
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
      auto loopVertex = [&](int i) { return loop[(loopPosition[a] + i + size) % size]; };
      // The stencil does not reach past a corner: 6 loop points around the edge, 4 on short loops or next to a
      // corner, the one-sided arc (a straight side: the midpoint) on an edge that ends at one.
      int reach = size >= 7 ? 3 : 2;
      for (int i = 0; i < reach - 1; ++i)
        if (isCorner[loopVertex(-i)] || isCorner[loopVertex(1 + i)]) reach = std::min(reach, i + 1);
      Point onCurve = m;
      if (reach >= 2) {
        curve.clear();
        for (int i = 1 - reach; i <= reach; ++i) curve.push_back(point(loopVertex(i)));
        onCurve = boundaryEdgePoint(curve);
      } else if (!isCorner[a] && size >= 3) {
        onCurve = arcMidpoint(point(loopVertex(-1)), point(a), point(b)).value_or(m);
      } else if (!isCorner[b] && size >= 3) {
        onCurve = arcMidpoint(point(loopVertex(2)), point(b), point(a)).value_or(m);
      }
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

namespace conformod {

std::vector<int> boundaryKinks(const Eigen::MatrixX3d& V, const SurfaceMesh& conn) {
  std::vector<int> kinks;
  for (const auto& loop : conn.boundaryLoops()) {
    const int n = static_cast<int>(loop.size());
    if (n < 3) continue;
    std::vector<double> turning(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Point p = V.row(loop[(i + n - 1) % n]).transpose(), q = V.row(loop[i]).transpose(),
                  r = V.row(loop[(i + 1) % n]).transpose();
      const Point u = q - p, w = r - q;
      turning[i] = std::atan2(u.cross(w).norm(), u.dot(w));
    }
    for (int i = 0; i < n; ++i) {
      const double before = turning[(i + n - 1) % n], after = turning[(i + 1) % n];
      if (turning[i] > 0.35 && turning[i] > 3 * std::max(before, after)) kinks.push_back(loop[i]);
    }
  }
  return kinks;
}

}  // namespace conformod
