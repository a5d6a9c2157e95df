#include "conformod/mesh/generators.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <list>
#include <map>
#include <numbers>
#include <unordered_map>

#include "conformod/errors.h"
#include "conformod/invariants/exact_moduli.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<K>;
using Fb = CGAL::Delaunay_mesh_face_base_2<K>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
constexpr double kPi = std::numbers::pi;

/// Polygon vertices on the circle |z - c| = r, about maxEdge apart, counter-clockwise.
std::vector<Eigen::Vector2d> circlePolygon(const Eigen::Vector2d& c, double r, double maxEdge) {
  const int n = std::max(8, static_cast<int>(std::ceil(2 * kPi * r / maxEdge)));
  std::vector<Eigen::Vector2d> p(n);
  for (int i = 0; i < n; ++i) p[i] = c + r * Eigen::Vector2d(std::cos(2 * kPi * i / n), std::sin(2 * kPi * i / n));
  return p;
}

/// Unit-circle polygon through the given increasing angles, with arcs subdivided to about maxEdge.
/// Returns the polygon and the positions of the marked angles in it.
std::vector<Eigen::Vector2d> markedCirclePolygon(const std::vector<double>& angles, double maxEdge,
                                                 std::vector<int>& markedIdx) {
  if (angles.size() < 2) throw InvalidRequestError("disk generator needs at least two marked angles");
  std::vector<Eigen::Vector2d> p;
  markedIdx.clear();
  for (std::size_t k = 0; k < angles.size(); ++k) {
    const double a0 = angles[k];
    double a1 = k + 1 < angles.size() ? angles[k + 1] : angles[0] + 2 * kPi;
    if (!(a1 > a0)) throw InvalidRequestError("marked angles must be strictly increasing within one turn");
    const int n = std::max(1, static_cast<int>(std::ceil((a1 - a0) / maxEdge)));
    markedIdx.push_back(static_cast<int>(p.size()));
    for (int i = 0; i < n; ++i) {
      const double a = a0 + (a1 - a0) * i / n;
      p.emplace_back(std::cos(a), std::sin(a));
    }
  }
  return p;
}

double signedArea(const std::vector<Eigen::Vector2d>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& u = p[i];
    const auto& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return a / 2;
}

}  // namespace

GeneratedSurface meshPlanarDomain(const PlanarDomain& domain, double maxEdge) {
  if (domain.outer.size() < 3) throw InvalidRequestError("planar domain needs an outer polygon with >= 3 vertices");
  if (!(maxEdge > 0)) throw InvalidRequestError("planar domain mesher needs a positive edge length");
  CDT cdt;
  std::vector<CDT::Vertex_handle> outerHandles;
  auto insertLoop = [&](const std::vector<Eigen::Vector2d>& loop, std::vector<CDT::Vertex_handle>* handles) {
    std::vector<CDT::Vertex_handle> hs;
    for (const auto& q : loop) hs.push_back(cdt.insert(K::Point_2(q.x(), q.y())));
    for (std::size_t i = 0; i < hs.size(); ++i) cdt.insert_constraint(hs[i], hs[(i + 1) % hs.size()]);
    if (handles) *handles = hs;
  };
  insertLoop(domain.outer, &outerHandles);
  std::list<K::Point_2> seeds;
  for (const auto& hole : domain.holes) {
    insertLoop(hole, nullptr);
    // A seed strictly inside the hole: centroid of a fan triangle's inner point for convex holes.
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    for (const auto& q : hole) c += q;
    seeds.emplace_back(c.x() / hole.size(), c.y() / hole.size());
  }
  CGAL::refine_Delaunay_mesh_2(cdt, seeds.begin(), seeds.end(), Criteria(0.125, maxEdge));

  std::map<CDT::Vertex_handle, int> id;
  GeneratedSurface s;
  std::vector<Eigen::Vector3d> pts;
  std::vector<Eigen::Vector3i> tris;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (!f->is_in_domain()) continue;
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      auto v = f->vertex(k);
      auto [it, fresh] = id.emplace(v, static_cast<int>(pts.size()));
      if (fresh) pts.emplace_back(v->point().x(), v->point().y(), 0.0);
      t[k] = it->second;
    }
    tris.push_back(t);
  }
  s.V.resize(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) s.V.row(static_cast<Eigen::Index>(i)) = pts[i];
  s.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (std::size_t i = 0; i < tris.size(); ++i) s.F.row(static_cast<Eigen::Index>(i)) = tris[i];
  for (auto h : outerHandles) s.marked.push_back(id.at(h));
  return s;
}

GeneratedSurface rectangleMesh(double a, double b, int nx, int ny) {
  if (!(a > 0 && b > 0) || nx < 1 || ny < 1) throw InvalidRequestError("rectangle needs positive sizes and counts");
  GeneratedSurface s;
  s.V.resize((nx + 1) * (ny + 1), 3);
  auto id = [nx](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) s.V.row(id(i, j)) << a * i / nx, b * j / ny, 0.0;
  s.F.resize(2 * nx * ny, 3);
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int v00 = id(i, j), v10 = id(i + 1, j), v01 = id(i, j + 1), v11 = id(i + 1, j + 1);
      if ((i + j) % 2 == 0) {
        s.F.row(f++) << v00, v10, v11;
        s.F.row(f++) << v00, v11, v01;
      } else {
        s.F.row(f++) << v00, v10, v01;
        s.F.row(f++) << v10, v11, v01;
      }
    }
  s.marked = {id(0, 0), id(nx, 0), id(nx, ny), id(0, ny)};
  s.exactModule = b / a;
  return s;
}

GeneratedSurface bentRectangleMesh(double a, double b, double radius, int nx, int ny) {
  if (!(a < 2 * kPi * radius)) throw InvalidRequestError("bent rectangle must be narrower than the cylinder's circumference");
  GeneratedSurface s = rectangleMesh(a, b, nx, ny);
  for (Eigen::Index i = 0; i < s.V.rows(); ++i) {
    const double x = s.V(i, 0), y = s.V(i, 1);
    s.V.row(i) << radius * std::sin(x / radius), y, radius * (1 - std::cos(x / radius));
  }
  return s;
}

GeneratedSurface polygonQuadrilateralMesh(const Eigen::Vector2d& A, const Eigen::Vector2d& B, double maxEdge) {
  PlanarDomain d;
  d.outer = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), A, B};
  if (signedArea(d.outer) <= 0) throw InvalidRequestError("quadrilateral 0, 1, A, B must be counter-clockwise");
  return meshPlanarDomain(d, maxEdge);
}

GeneratedSurface diskMesh(const std::vector<double>& markedAngles, double maxEdge) {
  std::vector<int> markedIdx;
  PlanarDomain d;
  d.outer = markedCirclePolygon(markedAngles, maxEdge, markedIdx);
  GeneratedSurface s = meshPlanarDomain(d, maxEdge);
  std::vector<int> marked;
  for (int k : markedIdx) marked.push_back(s.marked[k]);
  s.marked = marked;
  if (markedAngles.size() == 4) s.exactModule = quadrilateralModuleOfCircle(markedAngles);
  return s;
}

GeneratedSurface sphericalCapMesh(const std::vector<double>& markedAngles, double zCut, double maxEdge) {
  if (!(zCut > -1 && zCut < 1)) throw InvalidRequestError("spherical cap needs -1 < zCut < 1");
  const double rho = std::sqrt((1 - zCut) / (1 + zCut));  // stereographic radius of the rim
  GeneratedSurface s = diskMesh(markedAngles, maxEdge / rho);
  for (Eigen::Index i = 0; i < s.V.rows(); ++i) {
    const double x = rho * s.V(i, 0), y = rho * s.V(i, 1), q = x * x + y * y;
    s.V.row(i) << 2 * x / (1 + q), 2 * y / (1 + q), (1 - q) / (1 + q);
  }
  return s;
}

namespace {

/// Surface of revolution sampled on a grid that is square in the conformal coordinates (θ, t),
/// t = ∫ ds / ρ. `profile(t)` returns (ρ, z). The first ring (t = 0) is the smaller-radius end.
template <class Profile>
GeneratedSurface revolutionMesh(double T, int nAround, Profile profile) {
  if (nAround < 3) throw InvalidRequestError("surface of revolution needs >= 3 vertices around");
  const int m = std::max(1, static_cast<int>(std::lround(T / (2 * kPi / nAround))));
  GeneratedSurface s;
  s.V.resize((m + 1) * nAround, 3);
  for (int j = 0; j <= m; ++j) {
    const auto [rho, z] = profile(T * j / m);
    for (int i = 0; i < nAround; ++i) {
      const double th = 2 * kPi * i / nAround;
      s.V.row(j * nAround + i) << rho * std::cos(th), rho * std::sin(th), z;
    }
  }
  s.F.resize(2 * m * nAround, 3);
  int f = 0;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < nAround; ++i) {
      const int a = j * nAround + i, b = j * nAround + (i + 1) % nAround;
      const int c = (j + 1) * nAround + (i + 1) % nAround, d = (j + 1) * nAround + i;
      if ((i + j) % 2 == 0) {
        s.F.row(f++) << a, b, c;
        s.F.row(f++) << a, c, d;
      } else {
        s.F.row(f++) << a, b, d;
        s.F.row(f++) << b, c, d;
      }
    }
  s.exactModule = revolutionAnnulusModule(T);
  return s;
}

}  // namespace

GeneratedSurface cylinderMesh(double R, double H, int nAround) {
  return revolutionMesh(H / R, nAround, [R](double t) { return std::pair{R, R * t}; });
}

GeneratedSurface coneFrustumMesh(double R1, double R2, double L, int nAround) {
  if (!(R2 > R1 && R1 > 0 && L > R2 - R1)) throw InvalidRequestError("frustum needs 0 < R1 < R2 and L > R2 - R1");
  const double k = (R2 - R1) / L;  // dρ/ds
  const double T = std::log(R2 / R1) / k;
  const double height = std::sqrt(1 - k * k);
  return revolutionMesh(T, nAround, [=](double t) {
    const double rho = R1 * std::exp(k * t);
    return std::pair{rho, height * (rho - R1) / k};
  });
}

GeneratedSurface catenoidMesh(double c, double H, int nAround) {
  return revolutionMesh(2 * H / c, nAround, [=](double t) {
    const double z = c * t - H;
    return std::pair{c * std::cosh(z / c), z};
  });
}

namespace {

/// The unit circle's and the holes' centres and radii, in that order.
std::pair<std::vector<Eigen::Vector2d>, std::vector<double>> withUnitCircle(const std::vector<Eigen::Vector2d>& centers,
                                                                            const std::vector<double>& radii) {
  std::pair<std::vector<Eigen::Vector2d>, std::vector<double>> all{{Eigen::Vector2d::Zero()}, {1.0}};
  all.first.insert(all.first.end(), centers.begin(), centers.end());
  all.second.insert(all.second.end(), radii.begin(), radii.end());
  return all;
}

}  // namespace

void moveBoundaryOntoCircles(GeneratedSurface& s, const std::vector<Eigen::Vector2d>& centers,
                             const std::vector<double>& radii) {
  const SurfaceMesh conn(s.F, static_cast<int>(s.V.rows()));
  for (int v = 0; v < s.V.rows(); ++v) {
    if (!conn.isBoundaryVertex(v)) continue;
    const Eigen::Vector2d z = s.V.row(v).head<2>().transpose();
    std::size_t nearest = 0;
    for (std::size_t k = 1; k < centers.size(); ++k)
      if (std::fabs((z - centers[k]).norm() - radii[k]) < std::fabs((z - centers[nearest]).norm() - radii[nearest]))
        nearest = k;
    const Eigen::Vector2d w = centers[nearest] + radii[nearest] * (z - centers[nearest]).normalized();
    s.V.row(v).head<2>() = w.transpose();
  }
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d a = s.V.row(s.F(f, 0)), b = s.V.row(s.F(f, 1)), c = s.V.row(s.F(f, 2));
    if (!((b - a).cross(c - a).z() > 0))
      throw NumericalError("moving the boundary onto its circles folds triangle " + std::to_string(f) +
                           "; use a smaller edge length");
  }
}

GeneratedSurface circlePolygonDomainMesh(const std::vector<Eigen::Vector2d>& centers, const std::vector<double>& radii,
                                         double maxEdge) {
  if (centers.size() != radii.size()) throw InvalidRequestError("circle domain: one radius per centre");
  PlanarDomain d;
  d.outer = circlePolygon(Eigen::Vector2d::Zero(), 1.0, maxEdge);
  for (std::size_t k = 0; k < centers.size(); ++k) {
    if (!(radii[k] > 0) || centers[k].norm() + radii[k] >= 1)
      throw InvalidRequestError("circle domain: every hole must lie inside the unit disk");
    d.holes.push_back(circlePolygon(centers[k], radii[k], maxEdge));
  }
  GeneratedSurface s = meshPlanarDomain(d, maxEdge);
  s.marked.clear();
  return s;
}

GeneratedSurface circleDomainMesh(const std::vector<Eigen::Vector2d>& centers, const std::vector<double>& radii,
                                  double maxEdge) {
  GeneratedSurface s = circlePolygonDomainMesh(centers, radii, maxEdge);
  const auto [allCenters, allRadii] = withUnitCircle(centers, radii);
  // mutant generator-chord-points-kept [^SamplingUncertainty\.]: "moveBoundaryOntoCircles(s, allCenters, allRadii);" -> ";"
  moveBoundaryOntoCircles(s, allCenters, allRadii);
  return s;
}

}  // namespace conformod
