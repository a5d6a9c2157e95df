// One big polygon per file, as scanners and CAD exports write them (issue #11): the triangulation must tile the
// polygon exactly (every triangle positively oriented in the polygon's plane, areas summing to the shoelace
// area, so nothing folds or overlaps), give a manifold disk, and stay fast for non-convex shapes too (reflex
// vertices are looked up in a kd-tree; a quadratic search would take minutes at these sizes).

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>

#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"

using namespace conformod;

namespace {

using Shape = std::function<Eigen::Vector2d(int k, int n)>;

/// The polygon (shape(k, n), k = 0..n-1) in the plane z = 0, rotated into a tilted plane (the triangulation works
/// on the best-fit plane, not on z), read as one face.
PolygonSoup polygonSoup(const Shape& shape, int n) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  PolygonSoup soup;
  soup.points.resize(n, 3);
  std::vector<int> face(n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d p = shape(k, n);
    soup.points.row(k) = (R * Eigen::Vector3d(p.x(), p.y(), 0)).transpose();
    face[k] = k;
  }
  soup.addPolygon(face);
  return soup;
}

double shoelaceArea(const Shape& shape, int n) {
  double a = 0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d p = shape(k, n), q = shape((k + 1) % n, n);
    a += p.x() * q.y() - p.y() * q.x();
  }
  return a / 2;
}

void expectTiles(const Shape& shape, int n) {
  const PolygonSoup soup = polygonSoup(shape, n);
  std::optional<SurfaceMesh> conn;
  const TriangleMesh m = cleanPolygonSoup(soup, &conn);
  ASSERT_EQ(m.F.rows(), n - 2);
  const TopologyInfo t = analyzeTopology(m, *conn);
  EXPECT_EQ(t.topologyClass, TopologyClass::Disk);
  // Oriented areas along the polygon's normal (the file's orientation: no face needed flipping).
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  const Eigen::Vector3d normal = R.col(2);
  const double exact = shoelaceArea(shape, n);  // negative for a clockwise polygon, and so is every triangle then
  const double sign = exact < 0 ? -1 : 1;
  double sum = 0, smallest = INFINITY;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    const double area = (b - a).cross(c - a).dot(normal) / 2;
    sum += area;
    smallest = std::min(smallest, sign * area);
  }
  EXPECT_GT(smallest, 1e-9 * std::abs(exact) / n) << "a folded or flat triangle";
  EXPECT_NEAR(sum, exact, 1e-11 * std::abs(exact) * std::sqrt(n));
  EXPECT_TRUE(m.repairs.size() == 1 && m.repairs[0].find("triangulated 1 polygon") != std::string::npos);
}

const double kPi = std::acos(-1.0);

}  // namespace

TEST(PolygonTriangulation, ConvexPolygon) {
  expectTiles([](int k, int n) { return Eigen::Vector2d(std::cos(2 * kPi * k / n), std::sin(2 * kPi * k / n)); },
              20000);
}

TEST(PolygonTriangulation, StarWithHalfItsVerticesReflex) {
  expectTiles(
      [](int k, int n) {
        const double r = k % 2 ? 0.5 : 1, t = 2 * kPi * k / n;
        return Eigen::Vector2d(r * std::cos(t), r * std::sin(t));
      },
      20000);
}

TEST(PolygonTriangulation, CombWhoseTriangulationIsTwoFans) {
  // A straight bottom edge and n - 2 teeth: every triangle reaches one of the two bottom corners, so the ears
  // are long and thin and cross the whole row of reflex valleys.
  expectTiles(
      [](int k, int n) {
        if (k == 0) return Eigen::Vector2d(0, -1);
        if (k == 1) return Eigen::Vector2d(n, -1);
        return Eigen::Vector2d(n - (k - 2) * (double(n) / (n - 3)), k % 2 ? 0.5 : 0);
      },
      20001);
}

TEST(PolygonTriangulation, SpiralCorridor) {
  // A corridor of width 0.5 wound three times around the origin: most ears are blocked by the next turn.
  const int m = 3000;  // vertices per side
  auto spiral = [](double s, double offset) {
    const double t = 6 * kPi * s, r = 1 + t / (2 * kPi) + offset;
    return Eigen::Vector2d(r * std::cos(t), r * std::sin(t));
  };
  expectTiles([&](int k, int) { return k < m ? spiral(double(k) / (m - 1), 0) : spiral(double(2 * m - 1 - k) / (m - 1), 0.5); },
              2 * m);
}

TEST(PolygonTriangulation, RandomStarShapedPolygon) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> radius(0.2, 1.0);
  std::vector<double> r(5000);
  for (double& x : r) x = radius(rng);
  expectTiles(
      [&](int k, int n) { return Eigen::Vector2d(r[k] * std::cos(2 * kPi * k / n), r[k] * std::sin(2 * kPi * k / n)); },
      5000);
}

TEST(PolygonTriangulation, CollinearPointsOnTheSides) {
  // An L shape with 50 points on every side: the flat vertices cannot be ears, their neighbours must be.
  const std::vector<Eigen::Vector2d> corners = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  const int perSide = 50;
  expectTiles(
      [&](int k, int) {
        const int side = k / perSide;
        const double s = double(k % perSide) / perSide;
        return Eigen::Vector2d((1 - s) * corners[side] + s * corners[(side + 1) % corners.size()]);
      },
      perSide * static_cast<int>(corners.size()));
}

TEST(PolygonTriangulation, AllCollinearIsRefusedWithABoundedMessage) {
  const PolygonSoup soup = polygonSoup([](int k, int) { return Eigen::Vector2d(k, 0); }, 20000);
  try {
    cleanPolygonSoup(soup);
    FAIL() << "a zero-area polygon was accepted";
  } catch (const InvalidInputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("face 0"), std::string::npos) << what;
    EXPECT_LT(what.size(), 300u) << what;
  }
}

TEST(PolygonTriangulation, ClipsTheShortestDiagonalFirstLikeAQuadraticReference) {
  // The ear queue (an 8-ary heap, a vertex whose diagonal grew re-queued only when its old entry comes up) must
  // clip in exactly the greedy order: always the valid ear with the shortest new diagonal. The reference
  // rescans every vertex at every step (O(n^3)) on a random star-shaped polygon, whose ears are often blocked.
  const int n = 300;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> radius(0.3, 1.0);
  std::vector<Eigen::Vector2d> p(n);
  for (int k = 0; k < n; ++k) p[k] = radius(rng) * Eigen::Vector2d(std::cos(2 * kPi * k / n), std::sin(2 * kPi * k / n));
  auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  };
  std::vector<int> alive(n);
  std::iota(alive.begin(), alive.end(), 0);
  std::vector<std::array<int, 3>> expected;
  while (alive.size() > 3) {
    const int m = static_cast<int>(alive.size());
    int best = -1;
    double bestLength = INFINITY;
    for (int j = 0; j < m; ++j) {
      const int a = alive[(j + m - 1) % m], b = alive[j], c = alive[(j + 1) % m];
      if (cross(p[a], p[b], p[c]) <= 0) continue;
      bool blocked = false;
      for (int r : alive)
        if (r != a && r != b && r != c && cross(p[a], p[b], p[r]) >= 0 && cross(p[b], p[c], p[r]) >= 0 &&
            cross(p[c], p[a], p[r]) >= 0)
          blocked = true;
      const double length = (p[a] - p[c]).squaredNorm();
      if (!blocked && length < bestLength) best = j, bestLength = length;
    }
    ASSERT_GE(best, 0);
    expected.push_back({alive[(best + m - 1) % m], alive[best], alive[(best + 1) % m]});
    alive.erase(alive.begin() + best);
  }
  expected.push_back({alive[0], alive[1], alive[2]});

  const PolygonSoup soup = polygonSoup([&](int k, int) { return p[k]; }, n);
  const TriangleMesh mesh = cleanPolygonSoup(soup);
  ASSERT_EQ(mesh.F.rows(), n - 2);
  int differing = 0;
  for (int t = 0; t < n - 2; ++t) {
    std::array<int, 3> got{mesh.F(t, 0), mesh.F(t, 1), mesh.F(t, 2)}, want = expected[t];
    std::rotate(got.begin(), std::min_element(got.begin(), got.end()), got.end());  // the last one starts anywhere
    std::rotate(want.begin(), std::min_element(want.begin(), want.end()), want.end());
    differing += got != want;
  }
  EXPECT_EQ(differing, 0);
}
