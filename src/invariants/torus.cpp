#include "conformod/invariants/torus.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include <Eigen/LU>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/cut_forms.h"
#include "conformod/invariants/period_matrix.h"
#include "conformod/mesh/homology_basis.h"
#include "conformod/mesh/refinement.h"
#include "conformod/solve/harmonic.h"

namespace conformod {
namespace {

using Complex = std::complex<double>;

void requireClosedGenusOne(const SurfaceMesh& conn) {
  const int b = static_cast<int>(conn.boundaryLoops().size());
  if (conn.nComponents() != 1)
    throw TopologyError("the torus modulus needs one connected surface; this mesh has " +
                        std::to_string(conn.nComponents()) + " components");
  const int genus = (2 - b - conn.eulerCharacteristic()) / 2;
  if (b != 0)
    throw TopologyError("the torus modulus needs a closed surface; this mesh has genus " + std::to_string(genus) +
                        " and " + std::to_string(b) + " boundary loop" + (b == 1 ? "" : "s"));
  if (genus != 1)
    throw TopologyError("the torus modulus needs a closed genus-1 surface; this mesh has genus " + std::to_string(genus));
}

/// Homology basis of a closed genus-1 surface: the two tree–cotree loops (homology_basis.h).
std::array<std::vector<int>, 2> homologyBasis(const SurfaceMesh& conn, const Eigen::VectorXd& l) {
  TreeCotreeBasis basis = treeCotreeBasis(conn, l);
  return {std::move(basis.loops[0]), std::move(basis.loops[1])};
}

/// The same cycle on the midpoint-subdivided mesh (`fine`): every edge (u, w) becomes u, midpoint, w.
std::vector<int> subdivideLoop(const SurfaceMesh& fine, int nCoarse, const std::vector<int>& loop) {
  std::vector<int> out;
  const std::size_t n = loop.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int u = loop[i], w = loop[(i + 1) % n];
    out.push_back(u);
    int mid = -1;
    for (int h : fine.outgoingHalfedges(u)) {
      const int m = fine.tipVertex(h);
      if (m < nCoarse) continue;
      for (int g : fine.outgoingHalfedges(m))
        if (fine.tipVertex(g) == w) mid = m;
      if (mid >= 0) break;
    }
    if (mid < 0) throw NumericalError("torus: homology loop lost under subdivision");
    out.push_back(mid);
  }
  return out;
}

Complex tauFromForm(double m11, double m12, double m22) {
  // mutant torus-re-tau-sign [^(FlatTorus|TorusOfRevolution)\.]: "Complex(-m12," -> "Complex(m12,"
  return Complex(-m12, std::sqrt(std::max(0.0, m11 * m22 - m12 * m12))) / m22;
}

/// Harmonic 1-forms of one mesh: H_k = dg_k + η_k for the jump forms η_a, η_b of the two cuts, and the
/// coefficients (in H_a, H_b) of the forms F1, F2 with periods (1, 0) and (0, 1) along (a, b).
struct TorusSolve {
  std::array<std::vector<int>, 2> loops;
  std::array<std::vector<char>, 2> shift;
  Eigen::MatrixXd g;                 // #V by 2
  Eigen::MatrixXd formEdge;          // #E by 2: H_a, H_b on edgeHalfedge(e)
  Eigen::VectorXd w;                 // #E cotan weights
  std::array<Eigen::Vector2d, 2> unit;  // coefficients of F1, F2
  FactorizationStats stats;

  /// Value on edge e of the form Σ_k c_k H_k.
  double edgeValue(Eigen::Index e, const Eigen::Vector2d& c) const { return c[0] * formEdge(e, 0) + c[1] * formEdge(e, 1); }
  /// Σ_e w_e x_e y_e for the forms with coefficients x and y, and Σ_e |w_e x_e y_e| (for the rounding margin).
  std::pair<double, double> inner(const Eigen::Vector2d& x, const Eigen::Vector2d& y) const {
    double s = 0, sAbs = 0;
    for (Eigen::Index e = 0; e < w.size(); ++e) {
      const double t = w[e] * edgeValue(e, x) * edgeValue(e, y);
      s += t;
      sAbs += std::abs(t);
    }
    return {s, sAbs};
  }
  /// Energy of Σ_k c_k H_k summed per edge, Σ_e w_e ω_e² (not uᵀLu), and the same sum with |w_e|.
  std::pair<double, double> energy(const Eigen::Vector2d& c) const { return inner(c, c); }
  /// Coefficients of the form with periods (p, q) along (a', b') = reduced basis of matrix (α, β, γ, δ).
  Eigen::Vector2d reducedForm(const std::array<int, 4>& m, double p, double q) const {
    const double pa = m[0] * p - m[2] * q, pb = -m[1] * p + m[3] * q;
    return pa * unit[0] + pb * unit[1];
  }
};

TorusSolve solveTorus(const SurfaceMesh& conn, const Eigen::VectorXd& l, std::array<std::vector<int>, 2> loops) {
  TorusSolve s;
  s.loops = std::move(loops);
  const int nV = conn.nVertices();
  const Eigen::VectorXd halfW = halfedgeCotanWeights(conn, l);
  std::array<Eigen::VectorXd, 2> eta;
  Eigen::MatrixXd C(nV, 2);
  for (int k = 0; k < 2; ++k) {
    s.shift[k] = cutShifts(conn, s.loops[k], /*closed=*/true);
    eta[k] = jumpForm(conn, s.shift[k]);
    C.col(k) = closedFormRhs(conn, halfW, eta[k]);
  }
  HarmonicSolver solver(cotanLaplacian(conn, l));
  std::vector<char> pin(nV, 0);
  pin[0] = 1;  // the potentials are defined up to a constant
  s.g = solver.solve(pin, Eigen::MatrixXd::Zero(nV, 2), C);
  s.stats = solver.stats();
  s.w = cotanWeights(conn, l);
  s.formEdge.resize(conn.nEdges(), 2);
  for (int e = 0; e < conn.nEdges(); ++e) {
    const int h = conn.edgeHalfedge(e);
    for (int k = 0; k < 2; ++k)
      s.formEdge(e, k) = s.g(conn.tipVertex(h), k) - s.g(conn.tailVertex(h), k) + eta[k][h];
  }
  // Periods of the jump forms along the loops (exact small integers: the intersection numbers).
  Eigen::Matrix2d period;
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k) {
      double sum = 0;
      const auto& loop = s.loops[k];
      for (std::size_t j = 0; j < loop.size(); ++j)
        sum += eta[i][halfedgeBetween(conn, loop[j], loop[(j + 1) % loop.size()])];
      period(i, k) = sum;
    }
  if (std::abs(std::abs(period.determinant()) - 1) > 0.5)
    throw NumericalError("torus: the cut loops do not form a homology basis (period determinant " +
                         std::to_string(period.determinant()) + ")");
  const Eigen::Matrix2d inv = period.transpose().inverse();  // Πᵀ c = P
  s.unit = {inv.col(0), inv.col(1)};
  return s;
}

/// Corner values Σ_k c_k (g_k + s_k) of the complex form with coefficients c (per interior halfedge: the corner
/// at its tail in its face).
Complex cornerPotential(const TorusSolve& s, const SurfaceMesh& conn, int h, const Eigen::Vector2cd& c) {
  const int v = conn.tailVertex(h);
  return c[0] * (s.g(v, 0) + s.shift[0][h]) + c[1] * (s.g(v, 1) + s.shift[1][h]);
}

using Box = TauBox;

/// The enclosure of τ (reduced frame): the exact feasible set {τ : Q(τ) ≤ Q_h} of the Gram matrix Q_h of the
/// forms with periods (1, 0) and (0, 1) along the reduced basis, a disk (period_matrix.h).
Box enclosureBox(const TorusSolve& s, const std::array<int, 4>& reduction) {
  const Eigen::Vector2d a = s.reducedForm(reduction, 1, 0), b = s.reducedForm(reduction, 0, 1);
  Eigen::Matrix2d gram, absolute;
  const Eigen::Vector2d* forms[2] = {&a, &b};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) std::tie(gram(i, j), absolute(i, j)) = s.inner(*forms[i], *forms[j]);
  gram += kEnergyRoundingMargin * absolute.trace() * Eigen::Matrix2d::Identity();
  const auto [re, im] = periodMatrixEnclosure(gram);
  return {{re.lo(0, 0), re.hi(0, 0)}, {std::max(0.0, im.lo(0, 0)), im.hi(0, 0)}};
}

/// One mesh level of the computation: all of TorusResult but the map and the refinement bookkeeping.
struct TorusLevel {
  TorusSolve solve;
  std::array<int, 4> reduction{1, 0, 0, 1};
  Complex tauUnreduced, tauOriented;
  Box box;  // oriented frame
  std::array<double, 4> energies{};
  double relativeWidth() const { return std::max(box.re.width(), box.im.width()) / tauOriented.imag(); }
};

TorusLevel computeLevel(const SurfaceMesh& conn, const Eigen::VectorXd& l, std::array<std::vector<int>, 2> loops) {
  TorusLevel t;
  t.solve = solveTorus(conn, l, std::move(loops));
  TorusSolve& s = t.solve;
  auto quadratic = [&](const Eigen::Vector2d& x, const Eigen::Vector2d& y) { return s.inner(x, y).first; };
  Complex tau = tauFromForm(quadratic(s.unit[0], s.unit[0]), quadratic(s.unit[0], s.unit[1]),
                            quadratic(s.unit[1], s.unit[1]));
  // Orientation: the map z = ∫ (F1 + τ F2) must keep the faces counter-clockwise; otherwise b is reversed.
  double area = 0;
  const Eigen::Vector2cd phi = s.unit[0].cast<Complex>() + tau * s.unit[1].cast<Complex>();
  for (int f = 0; f < conn.nFaces(); ++f) {
    const Complex z0 = cornerPotential(s, conn, 3 * f, phi), z1 = cornerPotential(s, conn, 3 * f + 1, phi),
                  z2 = cornerPotential(s, conn, 3 * f + 2, phi);
    area += std::imag(std::conj(z1 - z0) * (z2 - z0));
  }
  if (area < 0) {
    s.unit[1] = -s.unit[1];
    std::reverse(s.loops[1].begin(), s.loops[1].end());
    tau = -std::conj(tau);
  }
  t.tauUnreduced = tau;
  reduceModulus(tau, false, &t.reduction);
  const std::array<std::array<double, 2>, 4> pq{{{0, 1}, {1, 0}, {1, 1}, {1, -1}}};
  for (int pass = 0; pass < 2; ++pass) {
    std::array<double, 4> raw{};
    for (int k = 0; k < 4; ++k) {
      const auto [e, eAbs] = s.energy(s.reducedForm(t.reduction, pq[k][0], pq[k][1]));
      raw[k] = e;
      t.energies[k] = e + kEnergyRoundingMargin * eAbs;
    }
    if (!std::all_of(raw.begin(), raw.end(), [](double e) { return e > 0 && std::isfinite(e); }))
      throw NumericalError("torus: harmonic energies are not positive and finite");
    t.tauOriented = tauFromForm(raw[1], (raw[2] - raw[3]) / 4, raw[0]);
    std::array<int, 4> again{};
    const Complex reduced = reduceModulus(t.tauOriented, false, &again);
    if (again == std::array<int, 4>{1, 0, 0, 1}) break;
    // Rounding put the estimate just outside the domain: compose and evaluate the energies in the new basis.
    const auto& m = t.reduction;
    t.reduction = {again[0] * m[0] + again[1] * m[2], again[0] * m[1] + again[1] * m[3],
                   again[2] * m[0] + again[3] * m[2], again[2] * m[1] + again[3] * m[3]};
    t.tauOriented = reduced;
  }
  t.box = enclosureBox(s, t.reduction);
  return t;
}

TorusResult assemble(TorusLevel& t, const SurfaceMesh& conn, const Eigen::MatrixX3d* V) {
  TorusResult r;
  r.tauOriented = t.tauOriented;
  r.tauUnreduced = t.tauUnreduced;
  r.reduction = t.reduction;
  r.energies = t.energies;
  r.reOriented = t.box.re;
  r.im = t.box.im;
  const bool mirrored = t.tauOriented.real() < 0;
  r.tau = mirrored ? -std::conj(t.tauOriented) : t.tauOriented;
  r.re = mirrored ? Interval{-t.box.re.hi, -t.box.re.lo} : t.box.re;
  r.vertices = conn.nVertices();
  const TorusSolve& s = t.solve;
  // Flat coordinates: X with periods (1, Re τ) and Y with (0, Im τ) along the reduced basis.
  const Eigen::Vector2d x = s.reducedForm(t.reduction, 1, t.tauOriented.real()),
                        y = s.reducedForm(t.reduction, 0, t.tauOriented.imag());
  const Eigen::Vector2cd c = x.cast<Complex>() + Complex(0, 1) * y.cast<Complex>();
  // Cut-open mesh: one vertex per (vertex, side of a, side of b).
  std::vector<int> id(4 * static_cast<std::size_t>(conn.nVertices()), -1);
  std::vector<Complex> z;
  r.map.F.resize(conn.nFaces(), 3);
  for (int h = 0; h < conn.nInteriorHalfedges(); ++h) {
    const int v = conn.tailVertex(h);
    int& slot = id[4 * static_cast<std::size_t>(v) + 2 * s.shift[0][h] + s.shift[1][h]];
    if (slot < 0) {
      slot = static_cast<int>(z.size());
      z.push_back(cornerPotential(s, conn, h, c));
      r.cutVertex.push_back(v);
    }
    r.map.F(h / 3, h % 3) = slot;
  }
  r.map.uv.resize(static_cast<Eigen::Index>(z.size()), 2);
  r.map.V = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(z.size()), 3);
  for (std::size_t i = 0; i < z.size(); ++i) {
    r.map.uv.row(static_cast<Eigen::Index>(i)) << z[i].real(), z[i].imag();
    if (V) r.map.V.row(static_cast<Eigen::Index>(i)) = V->row(r.cutVertex[i]);
    else r.map.V.row(static_cast<Eigen::Index>(i)) << z[i].real(), z[i].imag(), 0.0;
  }
  return r;
}

/// The refinement loop shared by both entry points; V (may be empty: intrinsic) is subdivided alongside.
TorusResult computeTorus(const SurfaceMesh& conn0, const Eigen::VectorXd& l0, Eigen::MatrixX3d V,
                         const TorusOptions& options) {
  requireClosedGenusOne(conn0);
  const bool embedded = V.rows() > 0;
  TorusLevel level = computeLevel(conn0, l0, homologyBasis(conn0, l0));
  const std::array<std::vector<int>, 2> basis = level.solve.loops;  // b oriented as the computation uses it
  FactorizationStats stats = level.solve.stats;
  std::unique_ptr<SurfaceMesh> fine;
  Eigen::VectorXd l = l0;
  int rounds = 0;
  bool limited = false;
  std::array<std::vector<int>, 2> loops = basis;  // the same cycles on the refined meshes
  while (options.refineTolerance > 0 && level.relativeWidth() > options.refineTolerance) {
    const SurfaceMesh& coarse = fine ? *fine : conn0;
    if (coarse.nVertices() + coarse.nEdges() > options.maxVertices) {
      limited = true;
      break;
    }
    std::unique_ptr<SurfaceMesh> next;
    auto [F2, l2] = subdivideIntrinsic(coarse, l, next);
    if (embedded) {
      Eigen::MatrixX3i F = coarse.faces();
      subdivideMidpoint(V, F);
      l2 = edgeLengths(*next, V);
    }
    for (auto& loop : loops) loop = subdivideLoop(*next, coarse.nVertices(), loop);
    fine = std::move(next);
    l = std::move(l2);
    level = computeLevel(*fine, l, loops);
    stats += level.solve.stats;
    loops = level.solve.loops;
    ++rounds;
  }
  const SurfaceMesh& finalConn = fine ? *fine : conn0;
  TorusResult r = assemble(level, finalConn, embedded ? &V : nullptr);
  r.loopA = basis[0];
  r.loopB = basis[1];
  r.refinementRounds = rounds;
  r.refinementLimited = limited;
  r.solver = stats;
  return r;
}

}  // namespace

std::complex<double> reduceModulus(std::complex<double> tau, bool mirror, std::array<int, 4>* matrix) {
  if (!(tau.imag() > 0) || !std::isfinite(tau.real()) || !std::isfinite(tau.imag()))
    throw InvalidRequestError("a torus modulus needs Im tau > 0 and finite");
  std::array<int, 4> m{1, 0, 0, 1};  // (α, β, γ, δ)
  for (int iter = 0; iter < 10000; ++iter) {
    const double n = std::floor(tau.real() + 0.5);  // Re τ − n ∈ [−½, ½)
    if (n != 0) {
      tau -= n;
      const int k = static_cast<int>(n);
      m = {m[0] - k * m[2], m[1] - k * m[3], m[2], m[3]};
    }
    const double r2 = std::norm(tau);
    if (r2 < 1 || (r2 == 1 && tau.real() > 0)) {
      tau = -1.0 / tau;
      m = {-m[2], -m[3], m[0], m[1]};
      continue;
    }
    break;
  }
  if (matrix) *matrix = m;
  if (mirror && tau.real() < 0) tau = -std::conj(tau);
  return tau;
}

double moduliDistance(std::complex<double> tau1, std::complex<double> tau2, bool mirror) {
  const Complex a = reduceModulus(tau1, mirror), b = reduceModulus(tau2, mirror);
  auto hyperbolic = [](Complex z, Complex w) {
    return std::acosh(1 + std::norm(z - w) / (2 * z.imag() * w.imag()));
  };
  // Both points lie in the fundamental domain, so the nearest images of b are those under the elements of
  // SL(2, Z) with small entries (the domain's neighbours); |entries| <= 2 covers them.
  double best = std::numeric_limits<double>::infinity();
  for (int al = -2; al <= 2; ++al)
    for (int be = -2; be <= 2; ++be)
      for (int ga = -2; ga <= 2; ++ga)
        for (int de = -2; de <= 2; ++de) {
          if (al * de - be * ga != 1) continue;
          const Complex img = (double(al) * b + double(be)) / (double(ga) * b + double(de));
          best = std::min(best, hyperbolic(a, img));
          if (mirror) best = std::min(best, hyperbolic(a, -std::conj(img)));
        }
  return best;
}

TorusResult computeTorusModule(const TriangleMesh& mesh, const SurfaceMesh& conn, const TorusOptions& options) {
  return computeTorus(conn, edgeLengths(conn, mesh.V), mesh.V, options);
}

TorusResult computeTorusModule(const SurfaceMesh& conn, const Eigen::VectorXd& lengths, const TorusOptions& options) {
  if (lengths.size() != conn.nEdges()) throw InvalidRequestError("torus: one length per edge is needed");
  return computeTorus(conn, lengths, Eigen::MatrixX3d(), options);
}

}  // namespace conformod
