#pragma once
// Exact circle domains for the circle-domain error estimate: a planar circle domain meshed with its vertices on the
// circles, conformal images of it (univalent maps of the plane, stereographic lifts, isometric rolls onto cylinders and
// cones, inversions in spheres), and the exact invariants of the smooth domain in the loop order a run chose. Shared by
// tests/test_circle_domain_estimate.cpp and bench/bench_circle_domain_coverage.cpp (the held-out coverage table).

#include <Eigen/Core>
#include <cmath>
#include <complex>
#include <algorithm>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/mobius.h"
#include "support/surfaces.h"

namespace conformod::test {

/// The unit disk minus round holes (centre, radius), disjoint and inside it.
struct CircleDomainSpec {
  std::vector<Eigen::Vector2d> centers;
  std::vector<double> radii;
};

/// A reference value from three levels x0, x1, x2 (each at half the mesh size of the one before): Richardson with the
/// order observed over the three, clamped to [1, 4]. Returns {value, |value − x2|}.
inline std::pair<double, double> extrapolatedWithObservedOrder(double x0, double x1, double x2) {
  const double d01 = x1 - x0, d12 = x2 - x1;
  const double ratio = std::clamp(d01 / d12, 2.0, 16.0);  // 2^p, p in [1, 4]
  const double extrapolated = x2 + d12 / (ratio - 1);
  return {extrapolated, std::fabs(extrapolated - x2)};
}

/// Target edge length for about nVertices vertices on a unit disk with holes of ~40 % of its area.
inline double circleDomainEdgeFor(int nVertices) { return std::sqrt(M_PI / (0.6 * nVertices)); }

inline GeneratedSurface inscribedCircleDomainMesh(const CircleDomainSpec& d, int nVertices) {
  return circleDomainMesh(d.centers, d.radii, circleDomainEdgeFor(nVertices));
}

using PlaneMap = std::function<Complex(Complex)>;

/// Vertices mapped by f in the plane z = 0.
inline Eigen::MatrixX3d planarImage(const Eigen::MatrixX3d& V, const PlaneMap& f) {
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i) {
    const Complex w = f(Complex(V(i, 0), V(i, 1)));
    W.row(i) << w.real(), w.imag(), 0;
  }
  return W;
}
/// Inverse stereographic projection of `scale` · z onto the unit sphere (conformal).
inline Eigen::MatrixX3d liftToSphere(const Eigen::MatrixX3d& V, double scale) {
  Eigen::MatrixX3d S(V.rows(), 3);
  for (int i = 0; i < V.rows(); ++i) {
    const double x = scale * V(i, 0), y = scale * V(i, 1), q = x * x + y * y;
    S.row(i) << 2 * x / (1 + q), 2 * y / (1 + q), (q - 1) / (1 + q);
  }
  return S;
}
/// Inversion in the sphere of centre c and radius R (conformal; the sphere must miss the surface).
inline Eigen::MatrixX3d invert(const Eigen::MatrixX3d& V, const Eigen::RowVector3d& c, double R) {
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i) {
    const Eigen::RowVector3d d = V.row(i) - c;
    W.row(i) = c + R * R * d / d.squaredNorm();
  }
  return W;
}
/// The plane z = 0 wrapped around a cylinder of the given radius (x along the circumference): an isometry.
inline Eigen::MatrixX3d rollOntoCylinder(const Eigen::MatrixX3d& V, double radius) {
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i)
    W.row(i) << radius * std::sin(V(i, 0) / radius), V(i, 1), radius * std::cos(V(i, 0) / radius);
  return W;
}
/// The plane z = 0 rolled onto a cone with apex over the planar point `apex` and sin(half-angle) = s: polar
/// coordinates (ρ, φ) about the apex go to slant distance ρ and angle φ / s around the axis (an isometry; the
/// domain must subtend less than 2π s from the apex).
inline Eigen::MatrixX3d rollOntoCone(const Eigen::MatrixX3d& V, const Eigen::Vector2d& apex, double s) {
  Eigen::MatrixX3d W = V;
  const double c = std::sqrt(1 - s * s);
  for (int i = 0; i < V.rows(); ++i) {
    const Eigen::Vector2d d = V.row(i).head<2>().transpose() - apex;
    const double rho = d.norm(), theta = std::atan2(d.x(), -d.y()) / s;
    W.row(i) << rho * s * std::sin(theta), rho * s * std::cos(theta), -rho * c;
  }
  return W;
}

/// The plane z = 0 wrapped around an elliptic cylinder with semi-axes (a, b) (x along the ellipse's arc length from
/// its vertex (0, b), y along the axis): an isometry, through a table of the arc length (Simpson on 200 000 steps of
/// the angle, then Newton; arc-length error ~1e-12, far below the errors measured).
inline Eigen::MatrixX3d rollOntoEllipticCylinder(const Eigen::MatrixX3d& V, double a, double b) {
  constexpr int kSamples = 200000;
  std::vector<double> arc(kSamples + 1, 0.0);  // arc length from angle −π to −π + 2π i / kSamples
  auto at = [&](double t) { return Eigen::Vector2d(a * std::sin(t), b * std::cos(t)); };
  const double dt = 2 * M_PI / kSamples;
  for (int i = 1; i <= kSamples; ++i) {  // Simpson on each step
    auto speed = [&](double t) { return std::hypot(a * std::cos(t), b * std::sin(t)); };
    const double t0 = -M_PI + (i - 1) * dt;
    arc[i] = arc[i - 1] + dt / 6 * (speed(t0) + 4 * speed(t0 + dt / 2) + speed(t0 + dt));
  }
  const double half = arc[kSamples / 2];  // arc length at angle 0
  Eigen::MatrixX3d W = V;
  for (int i = 0; i < V.rows(); ++i) {
    const double s = V(i, 0) + half;
    const int j = std::clamp(static_cast<int>(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin()) - 1, 0, kSamples - 1);
    // Newton on the angle from the table's bracket (arc' = speed)
    double t = -M_PI + (j + (s - arc[j]) / (arc[j + 1] - arc[j])) * dt;
    for (int it = 0; it < 3; ++it) {
      const double t0 = -M_PI + j * dt, mid = 0.5 * (t0 + t);
      const double speedMid = std::hypot(a * std::cos(mid), b * std::sin(mid));
      const double speedT = std::hypot(a * std::cos(t), b * std::sin(t));
      const double sT = arc[j] + (t - t0) / 6 * (std::hypot(a * std::cos(t0), b * std::sin(t0)) + 4 * speedMid + speedT);
      t -= (sT - s) / speedT;
    }
    const Eigen::Vector2d p = at(t);
    W.row(i) << p.x(), V(i, 1), p.y();
  }
  return W;
}

/// The circle of `d` a loop of a mesh of it (generated as `s`, vertices in `mesh` order) lies on: −1 the unit circle, k
/// hole k (the circle nearest to its first vertex: a chord point or a subdivision's midpoint is off it by a sagitta).
inline int originalCircleOfLoop(const std::vector<int>& loop, const TriangleMesh& mesh, const GeneratedSurface& s,
                                const CircleDomainSpec& d) {
  const Eigen::Vector2d z = s.V.row(mesh.inputVertex[loop.front()]).head<2>().transpose();
  int nearest = -1;
  double off = std::fabs(z.norm() - 1);
  for (std::size_t k = 0; k < d.centers.size(); ++k)
    if (const double o = std::fabs((z - d.centers[k]).norm() - d.radii[k]); o < off) off = o, nearest = static_cast<int>(k);
  return nearest;
}

/// The exact invariants of the smooth domain for the loop roles of `r` (computed on a conformal image of the circle
/// domain `d` meshed as `s`): each loop is named by the circle its generated vertices lie on, and the exact circles
/// are normalized in the same order (mobius.h), with a hole made the outer circle where r's outer loop is one.
inline std::vector<double> exactCircleDomainInvariants(const CircleDomainResult& r, const TriangleMesh& mesh,
                                                       const SurfaceMesh& conn, const GeneratedSurface& s,
                                                       const CircleDomainSpec& d) {
  auto originalCircle = [&](const CircleDomainCircle& c) {
    return originalCircleOfLoop(conn.boundaryLoops()[c.loop], mesh, s, d);
  };
  std::vector<Circle> inner;
  for (std::size_t k = 0; k < d.centers.size(); ++k) inner.push_back({Complex(d.centers[k].x(), d.centers[k].y()), d.radii[k]});
  const int outer = originalCircle(r.circles[0]);
  if (outer >= 0) inner = withInnerCircleAsOuter(inner, outer);  // entry `outer` is now the old unit circle
  std::vector<int> order;
  for (std::size_t k = 1; k < r.circles.size(); ++k) {
    const int c = originalCircle(r.circles[k]);
    order.push_back(c < 0 ? outer : c);
  }
  return normalizeCircleDomainInOrder(inner, order).invariants;
}

/// A conformal image of a meshed circle domain: new positions for the vertices of the mesh of `d`.
using ExactDomainMaker = std::function<Eigen::MatrixX3d(const Eigen::MatrixX3d&, const CircleDomainSpec&)>;
struct ExactDomainKind {
  std::string family;  ///< the planar map
  std::string surface; ///< what is done to its image in space
  ExactDomainMaker make;
};

inline Complex holePoint(const CircleDomainSpec& d, std::size_t k) {  // a point inside hole k
  return Complex(d.centers[k].x(), d.centers[k].y()) + 0.3 * d.radii[k];
}

inline std::vector<CircleDomainSpec> exactTestDomains() {
  return {{{{0.3, 0.1}, {-0.4, 0.2}}, {0.2, 0.15}}, {{{0.3, 0.1}, {-0.4, 0.2}, {0.0, -0.5}}, {0.2, 0.15, 0.25}}};
}
/// The domains and kinds tests/test_circle_domain_estimate.cpp designed the estimate on (sizes 150, 300, 600): the Möbius
/// class (identity, disk automorphism, 1/(z − p) with p in hole 1, an inverted stereographic lift), solved exactly by
/// the discrete flow, and the univalent image z + 0.35 z² with what is made of it (lifted, rolled, inverted).
inline std::vector<ExactDomainKind> exactTestKinds() {
  const PlaneMap u = [](Complex z) { return z + 0.35 * z * z; };
  auto img = [u](const Eigen::MatrixX3d& V) { return planarImage(V, u); };
  return {
      {"identity", "planar", [](const auto& V, const auto&) { return V; }},
      {"disk automorphism", "planar",
       [](const auto& V, const auto&) {
         return planarImage(V, [](Complex z) {
           const Complex a(0.25, -0.3);
           return (z - a) / (1.0 - std::conj(a) * z);
         });
       }},
      {"1/(z - p), p in hole 1", "planar",
       [](const auto& V, const auto& d) {
         const Complex p = holePoint(d, 0);
         return planarImage(V, [p](Complex z) { return 1.0 / (z - p); });
       }},
      {"identity", "lift 0.9, inverted at (0.3,0.2,1.6) R 1.3",
       [](const auto& V, const auto&) { return invert(liftToSphere(V, 0.9), {0.3, 0.2, 1.6}, 1.3); }},
      {"z + 0.35z^2", "planar", [img](const auto& V, const auto&) { return img(V); }},
      {"z + 0.35z^2", "lift 0.8", [img](const auto& V, const auto&) { return liftToSphere(img(V), 0.8); }},
      {"z + 0.35z^2", "cylinder 0.9", [img](const auto& V, const auto&) { return rollOntoCylinder(img(V), 0.9); }},
      {"z + 0.35z^2", "cylinder 0.9, inverted at (0.4,2.2,0.1) R 1.5",
       [img](const auto& V, const auto&) { return invert(rollOntoCylinder(img(V), 0.9), {0.4, 2.2, 0.1}, 1.5); }},
  };
}

/// Domains and kinds the estimate was not designed on (bench/RESULTS.md, sizes 200, 400, 800).
inline std::vector<CircleDomainSpec> heldOutExactDomains() {
  return {
      {{{0.35, -0.2}, {-0.45, 0.35}}, {0.3, 0.1}},                                       // 3 loops, large + small
      {{{0.4, 0.35}, {-0.35, 0.4}, {-0.15, -0.5}}, {0.22, 0.18, 0.12}},                  // 4 loops
      {{{0.5, 0.05}, {-0.05, 0.55}, {-0.5, -0.15}, {0.15, -0.5}}, {0.2, 0.15, 0.28, 0.06}},  // 5 loops, one tiny
  };
}
inline std::vector<ExactDomainKind> heldOutExactKinds() {
  // Univalent on the closed unit disk: z + c z³ for |c| <= 1/3 (|f′| = 0.1 at ±i for c = 0.3); the others have
  // Re f′ > 0 there (Noshiro–Warschawski): 1 + 0.4z + 0.45z² (>= 0.15), e^{0.8z} (|Im 0.8z| < π/2),
  // 1 + 0.5z − 0.3z² (>= 0.2); z/(1 − az)² is the Koebe function k(az)/a, univalent for |az| < 1.
  const PlaneMap cubic = [](Complex z) { return z + 0.3 * z * z * z; };
  const PlaneMap poly = [](Complex z) { return z + 0.2 * z * z + 0.15 * z * z * z; };
  const PlaneMap expMap = [](Complex z) { return (std::exp(0.8 * z) - 1.0) / 0.8; };
  const PlaneMap koebe = [](Complex z) {
    const Complex a = 0.5 * std::polar(1.0, 0.7);
    return z / ((1.0 - a * z) * (1.0 - a * z));
  };
  const PlaneMap mobiusComposed = [](Complex z) {
    const Complex a(-0.2, 0.25);
    const Complex h = (z - a) / (1.0 - std::conj(a) * z);  // disk automorphism
    const Complex f = h + 0.25 * h * h - 0.1 * h * h * h;  // univalent (Re f′ >= 0.2), |f| <= 1.35
    return (f + Complex(0, 0.2)) / (1.0 - 0.35 * f);        // Möbius, pole at 2.86 outside f's image
  };
  auto on = [](PlaneMap f) { return [f](const Eigen::MatrixX3d& V, const CircleDomainSpec&) { return planarImage(V, f); }; };
  return {
      {"z + 0.3z^3", "planar", on(cubic)},
      {"z + 0.2z^2 + 0.15z^3", "planar", on(poly)},
      {"(e^{0.8z} - 1)/0.8", "planar", on(expMap)},
      {"Koebe z/(1 - 0.5e^{0.7i}z)^2", "planar", on(koebe)},
      {"Mobius o (z + 0.25z^2 - 0.1z^3) o disk automorphism", "planar", on(mobiusComposed)},
      {"1/(f(z) - f(p)), f the exp map, p in hole 1", "planar",
       [expMap](const auto& V, const auto& d) {
         const Complex fp = expMap(holePoint(d, 0));
         return planarImage(V, [expMap, fp](Complex z) { return 1.0 / (expMap(z) - fp); });
       }},
      {"(e^{0.8z} - 1)/0.8", "lift 0.5", [expMap](const auto& V, const auto&) { return liftToSphere(planarImage(V, expMap), 0.5); }},
      {"z + 0.2z^2 + 0.15z^3", "lift 1.6", [poly](const auto& V, const auto&) { return liftToSphere(planarImage(V, poly), 1.6); }},
      {"z + 0.3z^3", "cylinder 0.6", [cubic](const auto& V, const auto&) { return rollOntoCylinder(planarImage(V, cubic), 0.6); }},
      {"(e^{0.8z} - 1)/0.8", "cylinder 0.9", [expMap](const auto& V, const auto&) { return rollOntoCylinder(planarImage(V, expMap), 0.9); }},
      {"z + 0.2z^2 + 0.15z^3", "cone apex (0,2.2) sin 0.45",
       [poly](const auto& V, const auto&) { return rollOntoCone(planarImage(V, poly), {0, 2.2}, 0.45); }},
      {"Mobius o (z + 0.25z^2 - 0.1z^3) o disk automorphism", "inverted at (0.2,-0.1,0.3) R 0.5",
       [mobiusComposed](const auto& V, const auto&) { return invert(planarImage(V, mobiusComposed), {0.2, -0.1, 0.3}, 0.5); }},
      {"(e^{0.8z} - 1)/0.8", "cylinder 0.8, inverted at (0,0,4) R 3",
       [expMap](const auto& V, const auto&) { return invert(rollOntoCylinder(planarImage(V, expMap), 0.8), {0, 0, 4}, 3); }},
      {"Koebe z/(1 - 0.5e^{0.7i}z)^2", "lift 0.7, inverted at (0.1,0.2,1.15) R 0.6",
       [koebe](const auto& V, const auto&) { return invert(liftToSphere(planarImage(V, koebe), 0.7), {0.1, 0.2, 1.15}, 0.6); }},
  };
}

/// A fresh held-out family (session 6), used for nothing before its table was made (bench/RESULTS.md): other domains
/// (a 4-loop and a 3-loop one), other sizes (250, 500, 1000), other maps and surfaces (an elliptic cylinder, a
/// wider cone, a sphere at another scale inverted far away). Univalent on the closed unit disk: z + 0.2z⁴ (Re f′ >=
/// 0.2) and sin(0.9z)/0.9 (Re f′ = cos(0.9x) cosh(0.9y) >= cos 0.9 = 0.62), then w/(1 + 0.3w) is Möbius.
inline std::vector<CircleDomainSpec> freshExactDomains() {
  return {
      {{{0.45, 0.3}, {-0.3, -0.45}, {-0.45, 0.35}}, {0.16, 0.22, 0.1}},  // 4 loops
      {{{0.05, 0.45}, {0.15, -0.4}}, {0.25, 0.18}},                      // 3 loops, large holes
  };
}
inline std::vector<ExactDomainKind> freshExactKinds() {
  const PlaneMap quartic = [](Complex z) { return z + 0.2 * z * z * z * z; };
  const PlaneMap sine = [](Complex z) { return std::sin(0.9 * z) / 0.9; };
  const PlaneMap quarticMobius = [quartic](Complex z) {
    const Complex w = quartic(z);
    return w / (1.0 + 0.3 * w);  // pole at −3.33, outside the image (|w| <= 1.2)
  };
  auto on = [](PlaneMap f) { return [f](const Eigen::MatrixX3d& V, const CircleDomainSpec&) { return planarImage(V, f); }; };
  return {
      {"z + 0.2z^4", "planar", on(quartic)},
      {"sin(0.9z)/0.9", "planar", on(sine)},
      {"Mobius o (z + 0.2z^4)", "planar", on(quarticMobius)},
      {"z + 0.2z^4", "elliptic cylinder 0.7 x 1.1",
       [quartic](const auto& V, const auto&) { return rollOntoEllipticCylinder(planarImage(V, quartic), 0.7, 1.1); }},
      {"sin(0.9z)/0.9", "cone apex (1.8,-1.2) sin 0.7",
       [sine](const auto& V, const auto&) { return rollOntoCone(planarImage(V, sine), {1.8, -1.2}, 0.7); }},
      {"sin(0.9z)/0.9", "lift 1.2, inverted at (2,1,0.5) R 1.8",
       [sine](const auto& V, const auto&) { return invert(liftToSphere(planarImage(V, sine), 1.2), {2, 1, 0.5}, 1.8); }},
      {"Mobius o (z + 0.2z^4)", "elliptic cylinder 1.0 x 0.6, inverted at (0.3,-2,0.4) R 1.7",
       [quarticMobius](const auto& V, const auto&) {
         return invert(rollOntoEllipticCylinder(planarImage(V, quarticMobius), 1.0, 0.6), {0.3, -2, 0.4}, 1.7);
       }},
  };
}

}  // namespace conformod::test
