// Interpolatory subdivision (mesh/interpolatory_subdivision.h): the connectivity of midpoint subdivision, old
// vertices kept; exact on planes, spheres and circles (a planar circle domain and its stereographic lift stay on
// their circles, plane and sphere); O(h³) from a quadratic graph and O(h⁴)-ish from its boundary curves on an
// irregular mesh (midpoints: O(h²)).
#include <vector>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <complex>
#include <cstdio>
#include <cmath>

#include "conformod/mesh/generators.h"
#include "conformod/mesh/interpolatory_subdivision.h"
#include "conformod/mesh/surface_mesh.h"
#include "support/surfaces.h"

using namespace conformod;

namespace {

const std::vector<Eigen::Vector2d> kCenters = {{0.3, 0.1}, {-0.4, 0.2}};
const std::vector<double> kRadii = {0.2, 0.15};

GeneratedSurface domain(double maxEdge) { return circleDomainMesh(kCenters, kRadii, maxEdge); }

Eigen::MatrixX3d onUnitSphere(const Eigen::MatrixX3d& V) {  // inverse stereographic projection, scale 0.8
  Eigen::MatrixX3d S(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) {
    const double x = 0.8 * V(i, 0), y = 0.8 * V(i, 1), q = x * x + y * y;
    S.row(i) << 2 * x / (1 + q), 2 * y / (1 + q), (q - 1) / (1 + q);
  }
  return S;
}

struct Deviation {
  double interior = 0, boundary = 0;  ///< max distance of the new interior / boundary vertices from the surface
};

/// Distance of the new vertices of the subdivision of `V` (on the unit sphere) from the sphere; for the boundary
/// ones also from the plane of their loop's lift (the lift of a circle is the sphere ∩ a plane).
Deviation sphereDeviation(double maxEdge, bool interpolatory) {
  const GeneratedSurface s = domain(maxEdge);
  Eigen::MatrixX3d V = onUnitSphere(s.V);
  Eigen::MatrixX3i F = s.F;
  const Eigen::MatrixX3d oldV = V;
  if (interpolatory) subdivideInterpolatory(V, F);
  else subdivideMidpoint(V, F);
  const SurfaceMesh fine(F, static_cast<int>(V.rows()));
  Deviation d;
  for (const auto& loop : fine.boundaryLoops()) {
    std::vector<int> old;  // the loop's old vertices (the loop may start at a new one)
    for (int v : loop)
      if (v < oldV.rows()) old.push_back(v);
    const Eigen::Vector3d p0 = oldV.row(old[0]), p1 = oldV.row(old[old.size() / 3]),
                          p2 = oldV.row(old[2 * old.size() / 3]);
    const Eigen::Vector3d n = (p1 - p0).cross(p2 - p0).normalized();
    for (int v : loop)
      if (v >= oldV.rows())
        d.boundary = std::max({d.boundary, std::fabs(V.row(v).norm() - 1), std::fabs(n.dot(V.row(v).transpose() - p0))});
  }
  for (Eigen::Index v = oldV.rows(); v < V.rows(); ++v)
    if (!fine.isBoundaryVertex(static_cast<int>(v))) d.interior = std::max(d.interior, std::fabs(V.row(v).norm() - 1));
  return d;
}

/// Distance of the new vertices from the graph of a quadratic polynomial over the domain (a surface with two
/// different principal curvatures: no sphere fits it): vertical for the interior ones; for the boundary ones, the
/// larger of the vertical one and the planar distance of their (x, y) from the domain's circles.
Deviation graphDeviation(double maxEdge, bool interpolatory) {
  auto height = [](double x, double y) { return 0.7 * x * x - 0.4 * x * y - 0.5 * y * y + 0.3 * x - 0.2 * y; };
  const GeneratedSurface s = domain(maxEdge);
  Eigen::MatrixX3d V = s.V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) V(v, 2) = height(V(v, 0), V(v, 1));
  Eigen::MatrixX3i F = s.F;
  if (interpolatory) subdivideInterpolatory(V, F);
  else subdivideMidpoint(V, F);
  const SurfaceMesh fine(F, static_cast<int>(V.rows()));
  Deviation d;
  for (Eigen::Index v = s.V.rows(); v < V.rows(); ++v) {
    const double vertical = std::fabs(V(v, 2) - height(V(v, 0), V(v, 1)));
    if (!fine.isBoundaryVertex(static_cast<int>(v))) {
      d.interior = std::max(d.interior, vertical);
      continue;
    }
    const Eigen::Vector2d z = V.row(v).head<2>().transpose();
    double off = std::fabs(z.norm() - 1);
    for (std::size_t k = 0; k < kCenters.size(); ++k) off = std::min(off, std::fabs((z - kCenters[k]).norm() - kRadii[k]));
    d.boundary = std::max({d.boundary, vertical, off});
  }
  return d;
}

}  // namespace

TEST(InterpolatorySubdivision, MidpointConnectivityOldVerticesKept) {
  const GeneratedSurface s = domain(0.2);
  Eigen::MatrixX3d V = onUnitSphere(s.V), Vm = V;
  Eigen::MatrixX3i F = s.F, Fm = s.F;
  subdivideInterpolatory(V, F);
  subdivideMidpoint(Vm, Fm);
  EXPECT_EQ(F, Fm);
  ASSERT_EQ(V.rows(), Vm.rows());
  EXPECT_EQ(V.topRows(s.V.rows()), onUnitSphere(s.V));
  EXPECT_GT((V - Vm).norm(), 0);  // new vertices moved off the chords
}

TEST(InterpolatorySubdivision, PlanarStaysPlanarWithInteriorMidpoints) {
  const GeneratedSurface s = domain(0.15);
  Eigen::MatrixX3d V = s.V, Vm = s.V;
  Eigen::MatrixX3i F = s.F, Fm = s.F;
  subdivideInterpolatory(V, F);
  subdivideMidpoint(Vm, Fm);
  const SurfaceMesh fine(F, static_cast<int>(V.rows()));
  double maxZ = 0, interiorShift = 0, boundaryOff = 0;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    maxZ = std::max(maxZ, std::fabs(V(v, 2)));
    if (!fine.isBoundaryVertex(static_cast<int>(v))) {
      interiorShift = std::max(interiorShift, (V.row(v) - Vm.row(v)).norm());
      continue;
    }
    // Boundary vertices on their circle: the unit circle or a hole's.
    const Eigen::Vector2d z = V.row(v).head<2>().transpose();
    double off = std::fabs(z.norm() - 1);
    for (std::size_t k = 0; k < kCenters.size(); ++k) off = std::min(off, std::fabs((z - kCenters[k]).norm() - kRadii[k]));
    boundaryOff = std::max(boundaryOff, off);
  }
  EXPECT_EQ(maxZ, 0);
  EXPECT_LT(interiorShift, 1e-15);
  EXPECT_LT(boundaryOff, 1e-14);  // on the circles (the chords' midpoints miss by the sagitta, h²/(8ρ) ≈ 2e-2)
}

TEST(InterpolatorySubdivision, ExactOnTheSphereAndOnTheLiftedCircles) {
  const Deviation mid = sphereDeviation(0.2, false), interpolatory = sphereDeviation(0.2, true);
  EXPECT_GT(mid.interior, 1e-3);  // what the chords miss
  EXPECT_LT(interpolatory.interior, 1e-14);
  EXPECT_LT(interpolatory.boundary, 1e-14);
}

TEST(InterpolatorySubdivision, NewVerticesConvergeToAGraphAtOrderThree) {
  // Halving the edge: midpoint subdivision's distance from the surface shrinks by ~4, the interpolatory one's by
  // ~8 inside and ~5.6 on the boundary (measured orders printed; midpoints' boundary error is the sagitta on
  // non-uniform spacing).
  const Deviation mid0 = graphDeviation(0.2, false), mid1 = graphDeviation(0.1, false);
  const Deviation int0 = graphDeviation(0.2, true), int1 = graphDeviation(0.1, true);
  const double midOrder = std::log2(mid0.interior / mid1.interior);
  const double interiorOrder = std::log2(int0.interior / int1.interior);
  const double boundaryOrder = std::log2(int0.boundary / int1.boundary);
  std::printf("  graph: midpoint interior %.3g -> %.3g (order %.2f), boundary %.3g -> %.3g; interpolatory interior "
              "%.3g -> %.3g (order %.2f), boundary %.3g -> %.3g (order %.2f)\n",
              mid0.interior, mid1.interior, midOrder, mid0.boundary, mid1.boundary, int0.interior, int1.interior,
              interiorOrder, int0.boundary, int1.boundary, boundaryOrder);
  EXPECT_NEAR(midOrder, 2, 0.3);
  EXPECT_GT(interiorOrder, 2.7);
  EXPECT_GT(boundaryOrder, 2.2);  // measured 2.48 (the mesher's boundary spacing is not uniform)
  EXPECT_LT(int1.boundary, 0.2 * mid1.boundary);  // measured 0.11
  EXPECT_LT(int1.interior, 0.3 * mid1.interior);  // measured 0.15
}

namespace {

/// Mean distance of the subdivision's new boundary vertices from the exact boundary curves of the planar image of a
/// circle domain (meshed with its vertices on the circles) under f(z) = z + 0.35z²: the closest point of f(circle)
/// by a ternary search in the circle's angle between the edge's end points.
double planarCurveDeviation(double maxEdge) {
  auto f = [](std::complex<double> z) { return z + 0.35 * z * z; };
  const GeneratedSurface s = domain(maxEdge);
  Eigen::MatrixX3d V = s.V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    const std::complex<double> w = f({s.V(v, 0), s.V(v, 1)});
    V.row(v) << w.real(), w.imag(), 0;
  }
  Eigen::MatrixX3i F = s.F;
  subdivideInterpolatory(V, F);
  const SurfaceMesh fine(F, static_cast<int>(V.rows()));
  double sum = 0;
  int count = 0;
  for (const auto& loop : fine.boundaryLoops())
    for (std::size_t i = 0; i < loop.size(); ++i) {
      if (loop[i] < s.V.rows()) continue;
      const int a = loop[(i + loop.size() - 1) % loop.size()], b = loop[(i + 1) % loop.size()];
      const Eigen::Vector2d za = s.V.row(a).head<2>().transpose(), zb = s.V.row(b).head<2>().transpose();
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      double r = 1;
      for (std::size_t k = 0; k < kCenters.size(); ++k)
        if (std::fabs((za - kCenters[k]).norm() - kRadii[k]) < 1e-9) c = kCenters[k], r = kRadii[k];
      const double ta = std::atan2(za.y() - c.y(), za.x() - c.x());
      double tb = std::atan2(zb.y() - c.y(), zb.x() - c.x());
      if (tb - ta > M_PI) tb -= 2 * M_PI;
      if (ta - tb > M_PI) tb += 2 * M_PI;
      const std::complex<double> q(V(loop[i], 0), V(loop[i], 1));
      auto distance = [&](double t) { return std::abs(f({c.x() + r * std::cos(t), c.y() + r * std::sin(t)}) - q); };
      double lo = std::min(ta, tb), hi = std::max(ta, tb);
      for (int it = 0; it < 80; ++it) {
        const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
        (distance(m1) < distance(m2) ? hi : lo) = distance(m1) < distance(m2) ? m2 : m1;
      }
      sum += distance(0.5 * (lo + hi));
      ++count;
    }
  return sum / count;
}

}  // namespace

TEST(InterpolatorySubdivision, NewBoundaryVerticesConvergeToAPlanarCurveAtOrderSix) {
  // The boundary scheme (circle-preserving 4-point point, corrected by the 6-point interpolant of the loop's offsets
  // from a circle) is O(h⁶) from a smooth curve. Measured mean distances at edge lengths 0.2 / 0.1 / 0.05 / 0.025:
  // 1.8e-5, 7.5e-7, 1.25e-8, 9.9e-11 (orders 4.6, 5.9, 7.0: asymptotic from 0.1 on, where the holes have 10+
  // vertices); the 4-point point alone: 3.9e-5, 3.2e-6, 2.6e-7, 2.4e-8 (orders 3.6, 3.6, 3.4).
  const double coarse = planarCurveDeviation(0.1), fine = planarCurveDeviation(0.05);
  const double order = std::log2(coarse / fine);
  std::printf("  planar image z + 0.35z^2: new boundary vertices' mean distance %.3g -> %.3g (order %.2f)\n", coarse,
              fine, order);
  EXPECT_GT(order, 5.2);
  EXPECT_LT(fine, 4e-8);  // the 4-point point alone: 2.6e-7
}
