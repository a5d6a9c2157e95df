// One big polygon per file, as scanners and CAD exports write them (issue #11): the triangulation must tile the
// polygon exactly (every triangle positively oriented in the polygon's plane, areas summing to the shoelace
// area, so nothing folds or overlaps), give a manifold disk, and stay fast for non-convex shapes too (reflex
// vertices are looked up in a kd-tree; a quadratic search would take minutes at these sizes).

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <fstream>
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
#include "support/test_support.h"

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

namespace {

/// Unit Newell normal of the polygon 0..n-1 of `x`, computed here independently of the library.
Eigen::Vector3d newellNormalOf(const std::vector<Eigen::Vector3d>& x) {
  Eigen::Vector3d N = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const Eigen::Vector3d& p = x[i];
    const Eigen::Vector3d& q = x[(i + 1) % x.size()];
    N += Eigen::Vector3d((p.y() - q.y()) * (p.z() + q.z()), (p.z() - q.z()) * (p.x() + q.x()),
                         (p.x() - q.x()) * (p.y() + q.y()));  // Newell's formula
  }
  return N.normalized();
}

double agreement(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& N, int a, int b, int c) {
  return (x[b] - x[a]).cross(x[c] - x[a]).normalized().dot(N);
}

/// The largest smallest agreement over every triangulation of the polygon i..j closed by the chord (i, j),
/// by enumerating them all (Catalan many): the reference for the library's dynamic programming.
double bestByEnumeration(const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& N, int i, int j) {
  if (j - i < 2) return INFINITY;
  double best = -INFINITY;
  for (int k = i + 1; k < j; ++k)
    best = std::max(best, std::min({agreement(x, N, i, k, j), bestByEnumeration(x, N, i, k), bestByEnumeration(x, N, k, j)}));
  return best;
}

TriangleMesh cleanOnePolygon(const std::vector<Eigen::Vector3d>& x) {
  PolygonSoup soup;
  soup.points.resize(static_cast<Eigen::Index>(x.size()), 3);
  std::vector<int> face(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) soup.points.row(static_cast<Eigen::Index>(i)) = x[i].transpose(), face[i] = static_cast<int>(i);
  soup.addPolygon(face);
  return cleanPolygonSoup(soup);
}

double smallestAgreement(const TriangleMesh& m, const std::vector<Eigen::Vector3d>& x, const Eigen::Vector3d& N) {
  double smallest = INFINITY;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) smallest = std::min(smallest, agreement(x, N, m.F(f, 0), m.F(f, 1), m.F(f, 2)));
  return smallest;
}

bool warnsOfFold(const TriangleMesh& m) {
  return std::any_of(m.warnings.begin(), m.warnings.end(),
                     [](const std::string& w) { return w.find("least fold") != std::string::npos; });
}

}  // namespace

TEST(PolygonTriangulation, SharplyBentQuadGetsTheDiagonalWithTheLeastFold) {
  // A quad bent over itself: on its best-fit plane (z) it projects to a bow tie, so both diagonals leave one
  // triangle facing against the plane (agreements -0.707 with diagonal 0-2, -0.667 with 1-3), while every
  // triangle has area and the file is a valid surface.
  const std::vector<Eigen::Vector3d> x = {{0, 0, 0}, {2, 1, 1}, {2, 0, 0}, {0, 2, 1}};
  const Eigen::Vector3d N = newellNormalOf(x);
  const double viaDiagonal02 = std::min(agreement(x, N, 0, 1, 2), agreement(x, N, 0, 2, 3));
  const double viaDiagonal13 = std::min(agreement(x, N, 0, 1, 3), agreement(x, N, 1, 2, 3));
  ASSERT_LT(viaDiagonal02, 0);
  ASSERT_LT(viaDiagonal13, 0);
  const TriangleMesh m = cleanOnePolygon(x);
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_NEAR(smallestAgreement(m, x, N), std::max(viaDiagonal02, viaDiagonal13), 1e-15);
  bool uses13 = false;
  for (Eigen::Index f = 0; f < 2; ++f)
    uses13 = uses13 || ((m.F.row(f).array() == 1).any() && (m.F.row(f).array() == 3).any() && !(m.F.row(f).array() == 0).all());
  EXPECT_TRUE(uses13);
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_NE(m.warnings[0].find("1 polygon folds"), std::string::npos) << m.warnings[0];
  EXPECT_NE(m.warnings[0].find("face 0"), std::string::npos) << m.warnings[0];
  EXPECT_LE(m.warnings[0].size(), 200u);
  const TriangleMesh again = cleanOnePolygon(x);
  EXPECT_EQ(again.F, m.F);  // deterministic
}

TEST(PolygonTriangulation, TwistedHexagonsGetTheBestTriangulationOfAll) {
  // Random hexagons with large out-of-plane twists: where the library reports a fold, its triangulation must have
  // the largest smallest agreement of all 14 triangulations (enumerated here); where it does not, some
  // triangulation agrees everywhere with the plane. Both cases occur.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-1, 1);
  int folded = 0, plain = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<Eigen::Vector3d> x(6);
    for (int k = 0; k < 6; ++k)
      x[k] = Eigen::Vector3d(std::cos(2 * kPi * k / 6) + 0.9 * jitter(rng), std::sin(2 * kPi * k / 6) + 0.9 * jitter(rng),
                             1.5 * jitter(rng));
    const Eigen::Vector3d N = newellNormalOf(x);
    const double best = bestByEnumeration(x, N, 0, 5);
    TriangleMesh m;
    try {
      m = cleanOnePolygon(x);
    } catch (const InvalidInputError& e) {
      ADD_FAILURE() << "trial " << trial << ": " << e.what();  // every triangle of a random hexagon has area
      continue;
    }
    ASSERT_EQ(m.F.rows(), 4);
    if (warnsOfFold(m)) {
      ++folded;
      EXPECT_NEAR(smallestAgreement(m, x, N), best, 1e-12) << "trial " << trial;
    } else {
      ++plain;
      EXPECT_GT(smallestAgreement(m, x, N), 0) << "trial " << trial;
      EXPECT_GT(best, 0) << "trial " << trial;
    }
  }
  EXPECT_GT(folded, 20);
  EXPECT_GT(plain, 20);
}

TEST(PolygonTriangulation, TwistedQuadInsideAGridKeepsTheSurfaceManifold) {
  // A 3 x 3 grid of quads whose middle quad is bent over itself like the quad above: its vertices are shared with
  // the neighbours, so the diagonals ear clipping tried before giving up must be taken back and the chosen one
  // must be new. The result is the grid's disk: 18 triangles, every interior edge in exactly two of them.
  PolygonSoup soup;
  soup.points.resize(16, 3);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) soup.points.row(4 * r + c) << 2.0 * c, 2.0 * r, 0.0;
  // The middle quad 5, 6, 10, 9 becomes the bent quad above moved by (2, 2): (2,2,0) (4,3,1) (4,2,0) (2,4,1).
  soup.points.row(6) << 4.0, 3.0, 1.0;
  soup.points.row(10) << 4.0, 2.0, 0.0;
  soup.points.row(9) << 2.0, 4.0, 1.0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) soup.addPolygon(std::vector<int>{4 * r + c, 4 * r + c + 1, 4 * r + c + 5, 4 * r + c + 4});
  std::optional<SurfaceMesh> conn;
  const TriangleMesh m = cleanPolygonSoup(soup, &conn);
  EXPECT_EQ(m.F.rows(), 18);
  EXPECT_EQ(analyzeTopology(m, *conn).topologyClass, TopologyClass::Disk);
  EXPECT_TRUE(warnsOfFold(m));
}

TEST(PolygonTriangulation, FileWithATwistedQuadIsComputedWithAWarning) {
  // The bent quad above (face 0) with a flat quad beside it (face 1) sharing its edge 0-3: a file every mesh tool
  // accepts. `module` must compute it (exit 0, a disk) and name the folding polygon in its warnings.
  const std::string path = conformod::test::scratchDir("twisted") + "/bent.obj";
  std::ofstream(path) << "v 0 0 0\nv 2 1 1\nv 2 0 0\nv 0 2 1\nv -2 2 1\nv -2 0 0\nf 1 2 3 4\nf 1 4 5 6\n";
  const auto r = conformod::test::runCli({"module", path, "--corners", "auto", "--order", "1", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("\"class\": \"disk\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 polygon folds against its best-fit plane in every triangulation (first: face 0)"),
            std::string::npos) << r.out;
}

TEST(PolygonTriangulation, QuadWhoseBothDiagonalsAreTakenIsRefused) {
  // A square whose two diagonals are edges of other faces (triangles 0-2-4 and 1-3-5 standing out of its plane):
  // either triangulation would give an edge a third face, so no triangulation of it is part of a surface.
  PolygonSoup soup;
  soup.points.resize(6, 3);
  soup.points << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 1, 0.5, 0.5, -1;
  soup.addPolygon(std::vector<int>{0, 1, 2, 3});
  soup.addPolygon(std::vector<int>{0, 2, 4});
  soup.addPolygon(std::vector<int>{1, 3, 5});
  try {
    cleanPolygonSoup(soup);
    FAIL() << "a quad whose diagonals are both taken was accepted";
  } catch (const InvalidInputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("face 0 (4 vertices"), std::string::npos) << what;
    EXPECT_NE(what.find("cannot be part of a surface"), std::string::npos) << what;
    EXPECT_LE(what.size(), 200u) << what;
  }
}

TEST(PolygonTriangulation, CollinearQuadIsRefusedAsDegenerate) {
  // Zero vector area, and every triangle of every triangulation has zero area: not a surface.
  const std::vector<Eigen::Vector3d> x = {{0, 0, 0}, {1, 1, 1}, {3, 3, 3}, {2, 2, 2}};
  try {
    cleanOnePolygon(x);
    FAIL() << "a collinear quad was accepted";
  } catch (const InvalidInputError& e) {
    EXPECT_NE(std::string(e.what()).find("face 0 (4 vertices: 0, 1, 2, 3) is degenerate (zero area)"), std::string::npos)
        << e.what();
  }
}
