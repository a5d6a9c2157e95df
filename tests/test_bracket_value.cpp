// The reported module beats its own bracket: on surfaces whose module is known (the Schwarz–Christoffel
// quadrilaterals of docs/math.md, and piecewise-linear annuli whose module is fixed by refining the same surface),
// the reported value's error is a small fraction of the bracket's width. Each bound is one discrete energy, above
// the exact one by its energy error (relative a for one function, b for the other); the value is their geometric
// mean, off by about |a − b|/2 where the width is a + b, and the two errors are of one order and similar size (the
// functions are conjugate). A one-sided value (E(f2) alone, or exp(−2π E(g))) sits near an end of the bracket, at
// a/(a + b) of the width from the module: about half.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "conformod/invariants/annulus.h"
#include "conformod/invariants/quadrilateral.h"
#include "support/surfaces.h"

using namespace conformod;
using conformod::test::makeSurface;

namespace {

/// The error of the reported value as a fraction of the bracket's width.
double errorOverWidth(double value, const Interval& bounds, double exact) {
  return std::abs(value - exact) / bounds.width();
}

}  // namespace

// Measured error/width: 9.6e-3, 3.7e-2 (h = 1.1734 at mesh sizes 0.3, 0.15), 4.1e-3, 4.8e-2 (h = 0.7185).
TEST(BracketValue, QuadrilateralValueIsNearTheSchwarzChristoffelModule) {
  struct Case {
    Eigen::Vector2d A, B;
    double h;
  };
  for (const Case& c : {Case{{7, 5}, {-1, 2}, 1.17336589158553}, Case{{8, 3}, {-1, 1}, 0.71853428024898}}) {
    for (double size : {0.3, 0.15}) {
      const GeneratedSurface g = polygonQuadrilateralMesh(c.A, c.B, size);
      const auto s = makeSurface(g);
      const auto r = computeQuadrilateralModule(
          s.mesh, *s.conn, resolveCorners(s.mesh, *s.conn, {g.marked[0], g.marked[1], g.marked[2], g.marked[3]}));
      ASSERT_TRUE(r.bounds.contains(c.h));
      const double ratio = errorOverWidth(r.module, r.bounds, c.h);
      std::printf("quadrilateral h=%.4f size %.2f: %ld vertices, width/h %.2e, error/width %.3e\n", c.h, size,
                  static_cast<long>(g.V.rows()), r.bounds.width() / c.h, ratio);
      EXPECT_LE(ratio, 0.1);
    }
  }
}

// The module of each piecewise-linear surface is fixed by refining it (refinement keeps the surface) to a bracket
// a hundred times narrower: |value − r| <= |value − fine value| + fine width. Planar (the eccentric annulus): the
// value is within a tenth of the width, measured 9.1e-3 (this bound, the fine width included). On the polyhedral
// surfaces of revolution the energy errors of f (across the rings) and g (around them) differ more, and less of
// them cancels: measured 0.150 (frustum, 24 around; 0.107 and 0.138 with 12 and 48) and 0.121 (catenoid), hence
// 0.2 there, still far from the ~0.4–0.6 of a one-sided value.
TEST(BracketValue, AnnulusValueIsNearTheModuleOfItsPiecewiseLinearSurface) {
  struct Case {
    const char* name;
    GeneratedSurface g;
    double bound;  // on |value − r| / width
  };
  for (const Case& c : {Case{"frustum", coneFrustumMesh(0.5, 1.0, 1.0, 24), 0.2},
                        Case{"catenoid", catenoidMesh(1.0, 1.0, 24), 0.2},
                        Case{"eccentric", circlePolygonDomainMesh({{0.35, 0.0}}, {0.3}, 0.08), 0.1}}) {
    const auto s = makeSurface(c.g);
    const AnnulusResult coarse = computeAnnulusModule(s.mesh, *s.conn);
    AnnulusOptions tight;
    tight.refineTolerance = 1e-2 * coarse.bounds.width() / coarse.module;
    const AnnulusResult fine = computeAnnulusModule(s.mesh, *s.conn, tight);
    ASSERT_FALSE(fine.refinementLimited);
    // Refinement keeps the surface: the fine bracket lies in the coarse one and holds the module.
    ASSERT_TRUE(coarse.bounds.contains(fine.bounds.lo) && coarse.bounds.contains(fine.bounds.hi));
    const double ratio = (std::abs(coarse.module - fine.module) + fine.bounds.width()) / coarse.bounds.width();
    std::printf("annulus %s: %ld vertices, width/r %.2e, error/width <= %.3e (fine %d vertices)\n", c.name,
                static_cast<long>(c.g.V.rows()), coarse.bounds.width() / coarse.module, ratio,
                fine.refinementHistory.back().vertices);
    EXPECT_LE(ratio, c.bound) << c.name;
  }
}
