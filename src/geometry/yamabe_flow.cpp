#include "conformod/geometry/yamabe_flow.h"

#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "conformod/errors.h"
#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/solve/sparse_cholesky.h"
#include "conformod/solve/symmetric_indefinite.h"
#include "../elapsed.h"
#include "format_number.h"

namespace conformod {
namespace {

/// The Armijo test on Φ_A is meaningful only while the predicted decrease exceeds the rounding error of the energy
/// sum, taken as this many units of roundoff of Σ |terms| (a sum of ~10⁵ terms loses up to ~√10⁵ ulps).
constexpr double kEnergyRoundingUlps = 1e4;

/// The line search's first step bound, in units of FlowOptions::maxStep (see CircleFlowSolver::lineSearch).
constexpr double kInitialStepBound = 4;

/// A Newton direction longer than the step bound at no more than this many vertices per thousand is first tried
/// with those components clamped (CircleFlowSolver::clampedTrial).
constexpr int kClampedVerticesPerMille = 1;

/// Flips allowed per edge in the evaluation of a line-search trial beyond FlowOptions::maxStep.
constexpr long long kExtendedStepFlipsPerEdge = 4;

/// Stage B factors its sparse part with the outer loop's rank-one term τ b_o b_oᵀ moved into it (a clique on the
/// outer loop, NewtonSystem::ExactFactor) only while the outer loop has at most this many vertices...
constexpr int kOuterCliqueMaxVertices = 512;
/// ...with τ = this / c_o (the loop's own term is b_o b_oᵀ / c_o).
constexpr double kOuterCliqueWeight = 3;

using detail::secondsSince;

using detail::fmt;

/// One boundary loop: vertices in order (surface on the left) and edge e_k from v_k to v_{k+1}.
struct LoopData {
  std::vector<int> vertices;
  std::vector<int> edges;
  double sign = -1;  ///< +1 outer (turning +2π), −1 inner (−2π)
};

/// The boundary loops of `mesh` with their edges; loop `outerLoop` is the outer one.
std::vector<LoopData> circleLoops(const SurfaceMesh& mesh, int outerLoop) {
  // Boundary edge of each boundary vertex in loop direction: interior halfedge twin of a boundary halfedge.
  std::vector<int> outEdge(mesh.nVertices(), -1), outTip(mesh.nVertices(), -1);
  for (int bh = mesh.nInteriorHalfedges(); bh < mesh.nHalfedges(); ++bh) {
    const int ih = mesh.twin(bh);
    outEdge[mesh.tailVertex(ih)] = mesh.edge(ih);
    outTip[mesh.tailVertex(ih)] = mesh.tipVertex(ih);
  }
  std::vector<LoopData> loops;
  const auto& boundary = mesh.boundaryLoops();
  for (int li = 0; li < static_cast<int>(boundary.size()); ++li) {
    LoopData d;
    d.vertices = boundary[li];
    d.sign = li == outerLoop ? 1.0 : -1.0;
    const int m = static_cast<int>(d.vertices.size());
    for (int k = 0; k < m; ++k) {
      const int v = d.vertices[k];
      if (outTip[v] != d.vertices[(k + 1) % m])
        throw NumericalError("circle-domain flow: boundary loop " + std::to_string(li) + " is not a simple cycle");
      d.edges.push_back(outEdge[v]);
    }
    loops.push_back(std::move(d));
  }
  return loops;
}

/// Three vertices of the outer loop at (nearly) equal arc length: the gauge (stage A pins the first only).
std::vector<int> gaugeVertices(const LoopData& outer, const Eigen::VectorXd& lengths) {
  double total = 0;
  for (int e : outer.edges) total += lengths[e];
  std::vector<int> pins;
  double acc = 0;
  for (int k = 0; k < static_cast<int>(outer.vertices.size()) && pins.size() < 3; ++k) {
    if (acc >= static_cast<double>(pins.size()) * total / 3) pins.push_back(outer.vertices[k]);
    acc += lengths[outer.edges[k]];
  }
  return pins;
}

/// Solves Σ_e 2 asin(l_e / 2R) = 2π for R (the polygon with these sides inscribed in a circle around its
/// centre). Returns false when no such R exists (an edge longer than the rest can close around a centre).
bool inscribedRadius(const std::vector<double>& l, double& R) {
  double sum = 0, lmax = 0;
  for (double x : l) {
    sum += x;
    lmax = std::max(lmax, x);
  }
  auto g = [&](double r) {
    double s = 0;
    for (double x : l) s += 2 * std::asin(std::min(1.0, x / (2 * r)));
    return s - 2 * std::numbers::pi;
  };
  // g decreases in R; 2x <= 2 asin x <= πx gives g(sum/2π) >= 0 >= g(sum/4).
  double lo = std::max(0.5 * lmax, sum / (2 * std::numbers::pi)), hi = std::max(lo, sum / 4);
  if (g(lo) < 0) return false;
  double r = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {  // safeguarded Newton: converges in a few steps, the bound is never reached
    const double gr = g(r);
    if (gr > 0) lo = r; else hi = r;
    double dg = 0;
    for (double x : l) {
      const double t = x / (2 * r);
      dg -= (2 * t / r) / std::sqrt(std::max(1e-300, 1 - t * t));
    }
    double next = r - gr / dg;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - r) <= 1e-15 * r || hi - lo <= 1e-15 * hi) {
      r = next;
      break;
    }
    r = next;
  }
  R = r;
  return true;
}

/// The problem one stage solves: stage A (convex) with fixed outer targets and one pinned vertex, or stage B
/// (exact) with the outer circle term and three pinned vertices.
struct Stage {
  bool convex = false;
  Eigen::VectorXd outerTarget;  ///< #V fixed turning targets k*_i on the outer loop (stage A), 0 elsewhere
  std::vector<int> freeIndex;   ///< #V: index among the free unknowns, −1 for a pinned vertex
  int nFree = 0;
};

struct LoopState {
  double R = 0;
  std::vector<double> phi2;  ///< per loop edge: φ''(y_e) = 2x/√(1−x²), x = l_e / 2R
};

/// Everything the Newton step needs at one u (on the Delaunay triangulation for that u).
struct Evaluation {
  bool feasible = false;
  Eigen::VectorXd lengths;   ///< #E
  Eigen::VectorXd weights;   ///< #E cotan weights (cot α + cot β)/2, 0 for degenerate triangles
  Eigen::VectorXd residual;  ///< #V K − K* = ∇Φ of the stage's problem
  std::vector<LoopState> loops;
  double maxError = 0;       ///< max |residual| over all vertices (of the current stage's problem)
  double exactError = 0;     ///< the same for the exact circle-domain problem
  double freeNorm2 = 0;      ///< |residual|² over free vertices
  double gaussBonnetError = 0;
  double energy = std::numeric_limits<double>::quiet_NaN();  ///< Φ_A (stage A only)
  double energyScale = 0;    ///< Σ |terms| of `energy`: its rounding error is a few ulps of this
};

/// The stage A energy Φ_A = E − Σ k*_i u_i + Σ_inner F_ℓ (see yamabe_flow.h) is accumulated term by term.
struct EnergySum {
  double value = 0, scale = 0;
  void add(double term) {
    value += term;
    scale += std::abs(term);
  }
};

/// Evaluates curvature residuals, cotan weights, loop circle terms and (stage A) the energy at a metric u, after
/// the Ptolemy flips that make the triangulation Delaunay for u.
class FlowEvaluator {
 public:
  FlowEvaluator(IntrinsicTriangulation& tri, const std::vector<LoopData>& loops, int outerLoop, bool keepDelaunay)
      : tri_(tri), loops_(loops), outerLoop_(outerLoop), keepDelaunay_(keepDelaunay) {
    isBoundary_.assign(tri.nVertices(), 0);
    for (const auto& lp : loops_)
      for (int v : lp.vertices) isBoundary_[v] = 1;
    chi_ = tri.nVertices() - tri.nEdges() + tri.nFaces();
  }

  /// `flips` is incremented by the Ptolemy flips done; `maxFlips` (>= 0) bounds them (NumericalError beyond).
  Evaluation evaluate(const Eigen::VectorXd& u, const Stage& stage, int& flips, long long maxFlips = -1) {
    Evaluation ev;
    if (keepDelaunay_) flips += tri_.makeDelaunay(u, maxFlips);
    ev.lengths = tri_.lengths(u);
    if (!ev.lengths.allFinite()) return ev;
    EnergySum energy;
    const Eigen::VectorXd theta = anglesAndWeights(ev, stage.convex ? &energy : nullptr);
    curvatureResidual(ev, theta, u, stage, energy);
    if (!loopTerms(ev, stage, energy)) return ev;
    if (!ev.residual.allFinite()) return ev;
    ev.maxError = ev.residual.cwiseAbs().maxCoeff();
    ev.exactError = std::max(ev.exactError, ev.maxError);  // loopTerms measured the outer loop's exact error
    ev.freeNorm2 = 0;
    for (int v = 0; v < tri_.nVertices(); ++v)
      if (stage.freeIndex[v] >= 0) ev.freeNorm2 += ev.residual[v] * ev.residual[v];
    if (stage.convex) {
      ev.energy = energy.value;
      ev.energyScale = energy.scale;
    }
    ev.feasible = true;
    return ev;
  }

 private:
  /// Angle sums Θ (#V) and the cotan weights; with `energy`, the face terms of E.
  Eigen::VectorXd anglesAndWeights(Evaluation& ev, EnergySum* energy) const {
    const int nV = tri_.nVertices();
    ev.weights = Eigen::VectorXd::Zero(tri_.nEdges());
    Eigen::VectorXd logLength;
    if (energy) logLength = ev.lengths.array().log();
    Eigen::VectorXd theta = Eigen::VectorXd::Zero(nV);
    for (int f = 0; f < tri_.nFaces(); ++f) {
      double l[3];
      for (int k = 0; k < 3; ++k) l[k] = ev.lengths[tri_.edge(3 * f + k)];
      // Zero area when the triangle inequality fails: angles 0, 0, π and no weights (convex extension, BPS 2015).
      const double area = triangleArea(l[0], l[1], l[2]);
      for (int k = 0; k < 3; ++k) {
        // Corner at tail(3f+k): adjacent edges 3f+k and prev; opposite edge next.
        const double a = l[k], b = l[(k + 2) % 3], o = l[(k + 1) % 3];
        const double alpha = cornerAngle(a, b, o);
        theta[tri_.tailVertex(3 * f + k)] += alpha;
        if (area > 0) ev.weights[tri_.edge(3 * f + (k + 1) % 3)] += 0.5 * cornerCotan(a, b, o, area);
        if (energy) {
          // (2α − π) log l_opposite + 2 Л(α): with λ = 2 log l this is SSP 2008's 2 f_T − (π/2) Σ λ.
          energy->add((2 * alpha - std::numbers::pi) * logLength[tri_.edge(3 * f + (k + 1) % 3)]);
          energy->add(2 * lobachevsky(alpha));
        }
      }
    }
    return theta;
  }

  /// residual = K − (fixed outer target in stage A); Gauss–Bonnet error; the linear terms of Φ_A.
  void curvatureResidual(Evaluation& ev, const Eigen::VectorXd& theta, const Eigen::VectorXd& u, const Stage& stage,
                         EnergySum& energy) const {
    const int nV = tri_.nVertices();
    ev.residual.resize(nV);
    double sumK = 0;
    for (int v = 0; v < nV; ++v) {
      const double targetAngle = isBoundary_[v] ? std::numbers::pi : 2 * std::numbers::pi;
      ev.residual[v] = targetAngle - theta[v];
      sumK += ev.residual[v];
      if (stage.convex) energy.add((targetAngle - stage.outerTarget[v]) * u[v]);
    }
    ev.gaussBonnetError = std::abs(sumK - 2 * std::numbers::pi * chi_);
  }

  /// Loop circle terms: inner loops (and the outer loop in stage B) subtract the inscribed-polygon turning
  /// ±(θ_prev + θ_next)/2 and record φ''; in stage A the outer loop subtracts its fixed targets and the exact error
  /// is measured against the inscribed targets. Returns false if a loop with a circle term cannot be inscribed.
  bool loopTerms(Evaluation& ev, const Stage& stage, EnergySum& energy) const {
    ev.loops.resize(loops_.size());
    ev.exactError = 0;
    for (std::size_t li = 0; li < loops_.size(); ++li) {
      const LoopData& lp = loops_[li];
      const int m = static_cast<int>(lp.edges.size());
      std::vector<double> l(m);
      for (int k = 0; k < m; ++k) l[k] = ev.lengths[lp.edges[k]];
      LoopState& st = ev.loops[li];
      const bool fixedTargets = stage.convex && static_cast<int>(li) == outerLoop_;
      const bool inscribed = inscribedRadius(l, st.R);
      if (fixedTargets) {
        for (int v : lp.vertices) ev.residual[v] -= stage.outerTarget[v];
        if (!inscribed) {
          st.R = 0;  // the exact error is then unknown: report it as large
          ev.exactError = std::numeric_limits<double>::infinity();
          continue;
        }
        // The exact problem differs only on this loop: residual + fixed target − inscribed target.
        std::vector<double> exactTarget(m, 0.0);
        for (int k = 0; k < m; ++k) {
          const double halfTheta = std::asin(std::min(1.0, l[k] / (2 * st.R)));
          exactTarget[k] += halfTheta;
          exactTarget[(k + 1) % m] += halfTheta;
        }
        for (int k = 0; k < m; ++k) {
          const int v = lp.vertices[k];
          ev.exactError = std::max(ev.exactError, std::abs(ev.residual[v] + stage.outerTarget[v] - exactTarget[k]));
        }
        continue;
      }
      if (!inscribed) return false;
      st.phi2.resize(m);
      for (int k = 0; k < m; ++k) {
        const double x = std::min(1.0, l[k] / (2 * st.R));
        const double halfTheta = std::asin(x);
        st.phi2[k] = 2 * x / std::sqrt(std::max(1e-300, 1 - x * x));
        // Target turning ±(θ_prev + θ_next)/2 shared by the edge's two end vertices.
        ev.residual[lp.vertices[k]] -= lp.sign * halfTheta;
        ev.residual[lp.vertices[(k + 1) % m]] -= lp.sign * halfTheta;
        // F_ℓ = Σ_e 2 Ai(x_e) + 2π log R, Ai(x) = θ log(2x) + Л(θ) (stage A has inner loops only here).
        if (stage.convex) energy.add(2 * (halfTheta * std::log(2 * x) + lobachevsky(halfTheta)));
      }
      if (stage.convex) energy.add(2 * std::numbers::pi * std::log(st.R));
    }
    return true;
  }

  IntrinsicTriangulation& tri_;
  const std::vector<LoopData>& loops_;
  int outerLoop_;
  bool keepDelaunay_;
  std::vector<char> isBoundary_;
  int chi_ = 0;
};

/// The Newton system ∇²Φ d = −∇Φ on the free vertices: the sparse part (cotan Laplacian + loop terms B) is factored
/// by solve/ (Cholesky in stage A, the checked L D Lᵀ in stage B), the loops' rank-one terms by Woodbury.
///
/// The sparsity pattern depends only on the intrinsic connectivity and on the stage's pinned vertices (one in every
/// stage-A round, three in stage B), so pattern, value slots and symbolic analyses are kept per (connectivity, stage
/// kind) and each Newton step only rewrites the values, adding the same terms in the same order as a fresh assembly.
class NewtonSystem {
 public:
  NewtonSystem(const IntrinsicTriangulation& tri, const std::vector<LoopData>& loops, int outerLoop,
               const FlowOptions& options)
      : tri_(tri), loops_(loops), outerLoop_(outerLoop), indefiniteOptions_{options.backwardErrorTolerance},
        indefinite_(indefiniteOptions_) {}

  Eigen::VectorXd direction(const Evaluation& ev, const Stage& stage) {
    const int nL = static_cast<int>(loops_.size());
    Eigen::MatrixXd rhs(stage.nFree, nL + 1);
    for (int v = 0; v < tri_.nVertices(); ++v)
      if (stage.freeIndex[v] >= 0) rhs(stage.freeIndex[v], 0) = ev.residual[v];
    Eigen::MatrixXd U;
    Eigen::VectorXd capacitanceDiag;  // D^{-1}
    std::optional<Eigen::MatrixXd> Y;
    while (!Y) {
      const ExactFactor factor = stage.convex ? ExactFactor::Cholesky : exactFactor_;
      const PatternKey key{tri_.connectivityVersion(), stage.convex, factor == ExactFactor::CholeskyWithOuterClique};
      if (!(key == pattern_.key)) {
        buildPattern(stage, key);
        ++analyses_;
      }
      assembleValues(ev, stage, key.outerClique, U, capacitanceDiag);
      rhs.rightCols(nL) = U;
      if (factor == ExactFactor::Indefinite) Y = indefiniteSolve(rhs, key);
      else Y = choleskySolve(rhs, key);
      if (Y) break;
      // Not positive definite: rounding in stage A (this step by L D Lᵀ), the outer-loop term in stage B.
      if (stage.convex) Y = indefiniteSolve(rhs, key);
      else exactFactor_ = ExactFactor::Indefinite;
    }
    Eigen::MatrixXd C = U.transpose() * Y->rightCols(nL);
    C.diagonal() += capacitanceDiag;
    const Eigen::VectorXd corr = C.fullPivLu().solve(U.transpose() * Y->col(0));
    const Eigen::VectorXd x = Y->col(0) - Y->rightCols(nL) * corr;
    Eigen::VectorXd d = Eigen::VectorXd::Zero(tri_.nVertices());
    for (int v = 0; v < tri_.nVertices(); ++v)
      if (stage.freeIndex[v] >= 0) d[v] = -x[stage.freeIndex[v]];
    if (!d.allFinite()) throw NumericalError("circle-domain flow: Newton step is not finite");
    return d;
  }

  /// Distinct sparsity patterns met (each analysed once per solver that needs it).
  int symbolicAnalyses() const { return analyses_; }
  int pivotingFallbacks() const { return indefinite_.pivotingFallbacks(); }
  int factorizations() const { return factorizations_; }

 private:
  struct PatternKey {
    long long version = -1;
    bool convex = false;
    bool outerClique = false;  ///< the outer loop's clique of ExactFactor::CholeskyWithOuterClique
    bool operator==(const PatternKey& o) const {
      return version == o.version && convex == o.convex && outerClique == o.outerClique;
    }
  };

  /// How stage B factors its sparse part S. It is symmetric but may be indefinite: the concave outer-loop term −B_o
  /// acts on the near-constant mode that the pinned gauge leaves soft. S is positive definite on four of the five
  /// sample scans (not the lion's, nor the bunny's subdivision). Moving τ b_o b_oᵀ, a part of the outer loop's
  /// rank-one term, from the Woodbury correction into the sparse part (S + τ b_o b_oᵀ, a clique on the outer loop's
  /// vertices; the Newton matrix is the same) makes it positive definite on those two as well, and a completed
  /// Cholesky factorization is backward stable: stage B factors S + τ b_o b_oᵀ by Cholesky while the outer loop is
  /// small enough for the clique (kOuterCliqueMaxVertices), else S. After a failure it keeps to the checked
  /// simplicial L D Lᵀ of S (whose steps take ~2× as long at 10⁵ unknowns).
  enum class ExactFactor { Cholesky, CholeskyWithOuterClique, Indefinite };

  ExactFactor firstExactFactor() const {
    return static_cast<int>(loops_[outerLoop_].vertices.size()) <= kOuterCliqueMaxVertices
               ? ExactFactor::CholeskyWithOuterClique
               : ExactFactor::Cholesky;
  }

  /// Calls add(i, j, value) for every term of the sparse part on the free vertices, in a fixed order (the order of
  /// the sums in every entry): the diagonal, the cotan Laplacian by edge, the loop terms B by loop edge; and
  /// loopColumn(loop, D⁻¹) for every loop's rank-one term. Without `ev` the values are 0 (the pattern only).
  /// With `outerClique` (stage B), τ b_o b_oᵀ is added as a clique after the outer loop's terms and its capacitance
  /// is that of the rest, b_o b_oᵀ (1/c − τ).
  template <class Add, class LoopColumn>
  void forEachTerm(const Evaluation* ev, const Stage& stage, bool outerClique, Add add, LoopColumn loopColumn) const {
    const std::vector<int>& freeIndex = stage.freeIndex;
    for (int i = 0; i < stage.nFree; ++i) add(i, i, 0.0);
    for (int e = 0; e < tri_.nEdges(); ++e) {
      // Laplacian entries of w (u_i − u_j)²/2: +w on diagonals, −w off-diagonal.
      const int h = tri_.edgeHalfedge(e);
      const int i = freeIndex[tri_.tailVertex(h)], j = freeIndex[tri_.tipVertex(h)];
      const double w = ev ? ev->weights[e] : 0.0;
      if (i >= 0) add(i, i, w);
      if (j >= 0) add(j, j, w);
      if (i >= 0 && j >= 0) {
        add(i, j, -w);
        add(j, i, -w);
      }
    }
    for (int li = 0; li < static_cast<int>(loops_.size()); ++li) {
      const LoopData& lp = loops_[li];
      const int m = static_cast<int>(lp.edges.size());
      if (stage.convex && li == outerLoop_) {
        loopColumn(li, 1.0);  // fixed targets: no curvature term, U column stays zero
        continue;
      }
      double c = 0;
      for (int k = 0; k < m; ++k) {
        const double phi2 = ev ? ev->loops[li].phi2[k] : 0.0;
        const double q = 0.25 * phi2 * (-lp.sign);  // −s·B: B has +φ''/4 in all four entries
        const int i = freeIndex[lp.vertices[k]], j = freeIndex[lp.vertices[(k + 1) % m]];
        if (i >= 0) add(i, i, q);
        if (j >= 0) add(j, j, q);
        if (i >= 0 && j >= 0) {
          add(i, j, q);
          add(j, i, q);
        }
        c += phi2;
      }
      if (outerClique && li == outerLoop_) {
        addOuterClique(ev, stage, kOuterCliqueWeight / c, add);
        loopColumn(li, c / (1 - kOuterCliqueWeight));  // D_o = 1/c − τ (the outer loop has s = +1)
        continue;
      }
      // Hessian term + s · b bᵀ / c  ⇒  D_ℓ = s / c, D^{-1} = s · c.
      loopColumn(li, lp.sign * c);
    }
  }

  /// τ b_o b_oᵀ on the outer loop's free vertices (b_o = the outer loop's column of U, see assembleValues).
  template <class Add>
  void addOuterClique(const Evaluation* ev, const Stage& stage, double tau, Add add) const {
    const LoopData& lp = loops_[outerLoop_];
    const int m = static_cast<int>(lp.vertices.size());
    std::vector<double> b(m, 0.0);
    for (int k = 0; k < m && ev; ++k) {
      const double phi2 = ev->loops[outerLoop_].phi2[k];
      b[k] += -0.5 * phi2;
      b[(k + 1) % m] += -0.5 * phi2;
    }
    for (int k = 0; k < m; ++k) {
      const int i = stage.freeIndex[lp.vertices[k]];
      if (i < 0) continue;
      for (int l = 0; l < m; ++l) {
        const int j = stage.freeIndex[lp.vertices[l]];
        if (j >= 0) add(i, j, ev ? tau * b[k] * b[l] : 0.0);
      }
    }
  }

  /// The pattern of the sparse part for this connectivity and stage kind, and the value slot of every term.
  void buildPattern(const Stage& stage, const PatternKey& key) {
    // The terms' (row, column) in forEachTerm's order, bucketed by column (counting sort), then each column's rows
    // sorted and merged: the compressed pattern and every term's value slot without a global sort.
    std::vector<int> row, col;
    row.reserve(4 * static_cast<std::size_t>(tri_.nEdges()) + stage.nFree);
    col.reserve(row.capacity());
    auto add = [&](int i, int j, double) {
      row.push_back(i);
      col.push_back(j);
    };
    forEachTerm(nullptr, stage, key.outerClique, add, [](int, double) {});
    const int n = stage.nFree;
    std::vector<int> start(n + 1, 0);
    for (int j : col) ++start[j + 1];
    for (int j = 0; j < n; ++j) start[j + 1] += start[j];
    std::vector<int> byColumn(row.size()), fill(start.begin(), start.end() - 1);
    for (std::size_t k = 0; k < row.size(); ++k) byColumn[fill[col[k]]++] = static_cast<int>(k);
    std::vector<int> outer(n + 1, 0), inner;
    inner.reserve(row.size());
    pattern_.slots.assign(row.size(), -1);
    for (int j = 0; j < n; ++j) {
      const auto first = byColumn.begin() + start[j], last = byColumn.begin() + start[j + 1];
      std::sort(first, last, [&](int a, int b) { return row[a] < row[b] || (row[a] == row[b] && a < b); });
      for (auto it = first; it != last; ++it) {
        if (it == first || row[*it] != row[*(it - 1)]) inner.push_back(row[*it]);
        pattern_.slots[*it] = static_cast<int>(inner.size()) - 1;
      }
      outer[j + 1] = static_cast<int>(inner.size());
    }
    const std::vector<double> zeros(inner.size(), 0.0);
    const auto nnz = static_cast<Eigen::Index>(inner.size());
    pattern_.S = Eigen::Map<const Eigen::SparseMatrix<double>>(n, n, nnz, outer.data(), inner.data(), zeros.data());
    pattern_.key = key;
  }

  /// Values of the sparse part on the current pattern; U (#free by #loops) and capacitanceDiag (#loops) carry the
  /// rank-one terms.
  void assembleValues(const Evaluation& ev, const Stage& stage, bool outerClique, Eigen::MatrixXd& U,
                      Eigen::VectorXd& capacitanceDiag) {
    const int nL = static_cast<int>(loops_.size());
    double* value = pattern_.S.valuePtr();
    std::fill(value, value + pattern_.S.nonZeros(), 0.0);
    capacitanceDiag.resize(nL);
    std::size_t next = 0;
    forEachTerm(&ev, stage, outerClique, [&](int, int, double x) { value[pattern_.slots[next++]] += x; },
                [&](int li, double d) { capacitanceDiag[li] = d; });
    U = Eigen::MatrixXd::Zero(stage.nFree, nL);
    for (int li = 0; li < nL; ++li) {
      if (stage.convex && li == outerLoop_) continue;
      const LoopData& lp = loops_[li];
      const int m = static_cast<int>(lp.edges.size());
      for (int k = 0; k < m; ++k) {
        const double phi2 = ev.loops[li].phi2[k];
        const int i = stage.freeIndex[lp.vertices[k]], j = stage.freeIndex[lp.vertices[(k + 1) % m]];
        if (i >= 0) U(i, li) += -0.5 * phi2;
        if (j >= 0) U(j, li) += -0.5 * phi2;
      }
    }
  }

  /// S⁻¹ rhs by the supernodal Cholesky of the assembled sparse part S (analysed once per pattern), or nothing if S
  /// is not positive definite. Stage A's S = L + Σ_inner B_ℓ with one pinned vertex is, up to rounding.
  std::optional<Eigen::MatrixXd> choleskySolve(const Eigen::MatrixXd& rhs, const PatternKey& key) {
    try {
      if (!(choleskyKey_ == key) || !cholesky_.analyzed()) {
        cholesky_.analyzePattern(pattern_.S);
        choleskyKey_ = key;
      }
      ++factorizations_;
      cholesky_.factorize(pattern_.S);
    } catch (const NumericalError&) {
      return std::nullopt;
    }
    return cholesky_.solve(rhs);
  }

  /// S⁻¹ rhs by the checked simplicial L D Lᵀ (solve/symmetric_indefinite.h), analysed once per pattern.
  Eigen::MatrixXd indefiniteSolve(const Eigen::MatrixXd& rhs, const PatternKey& key) {
    if (!(indefiniteKey_ == key) || !indefinite_.analyzed()) {
      indefinite_.analyzePattern(pattern_.S);
      indefiniteKey_ = key;
    }
    ++factorizations_;
    indefinite_.factorize(pattern_.S);
    return indefinite_.solve(rhs);
  }

  struct Pattern {
    PatternKey key;
    Eigen::SparseMatrix<double> S;  ///< the sparse part (values of the last assembly)
    std::vector<int> slots;         ///< value position of each term of forEachTerm, in its order
  };

  const IntrinsicTriangulation& tri_;
  const std::vector<LoopData>& loops_;
  int outerLoop_;
  IndefiniteSolverOptions indefiniteOptions_;
  SparseCholesky cholesky_;
  SymmetricIndefiniteSolver indefinite_;
  Pattern pattern_;
  PatternKey choleskyKey_, indefiniteKey_;  ///< patterns the two factorizations were analysed for
  ExactFactor exactFactor_ = firstExactFactor();  ///< stage B's, after the failures of this solve
  int analyses_ = 0;
  int factorizations_ = 0;
};

/// The two-stage Newton solve of yamabe_flow.h: stage control, Newton iterations and their line search.
class CircleFlowSolver {
 public:
  CircleFlowSolver(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int outerLoop, const FlowOptions& options)
      : nV_(mesh.nVertices()), tri_(mesh, lengths), options_(options), loops_(circleLoops(mesh, outerLoop)),
        outerLoop_(outerLoop), pins_(gaugeVertices(loops_[outerLoop], lengths)),
        evaluator_(tri_, loops_, outerLoop, options.keepDelaunay), system_(tri_, loops_, outerLoop, options) {
    // Start from the intrinsic Delaunay triangulation of the input surface itself (isometric flips): the
    // discrete conformal class of a Delaunay triangulation is the one that approximates the smooth surface.
    if (options.keepDelaunay) initialFlips_ = tri_.makeDelaunayIsometric();
    stage_ = makeStage(false, Evaluation{});
  }

  CircleFlowResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    stats_ = FlowStats{};
    stats_.flips = initialFlips_;
    stats_.initialFlips = initialFlips_;
    configureSolverThreads();
    Eigen::VectorXd u = options_.initialU.size() == nV_ ? options_.initialU : Eigen::VectorXd::Zero(nV_);
    Evaluation ev = evaluate(u);
    if (!ev.feasible)
      throw NumericalError("circle-domain flow: a boundary loop cannot be inscribed in a circle at the start");
    stats_.curvatureErrors.push_back(ev.exactError);
    stats_.maxGaussBonnetError = ev.gaussBonnetError;
    int rounds = 0;
    for (int attempt = 0; attempt < options_.maxStageAttempts; ++attempt) {
      // Stage A (convex): fixed outer targets from the current lengths, refreshed each round (a fixed-point
      // iteration on the outer loop) until the exact problem's error is small enough for stage B.
      const double switchTol = options_.switchTolerance * std::pow(0.1, attempt);
      while (ev.exactError > std::max(switchTol, options_.curvatureTolerance) && rounds < options_.maxFixedPointRounds) {
        ++rounds;
        setStage(true, ev);
        ev = evaluate(u);
        newton(u, ev, std::max(options_.curvatureTolerance, options_.roundReduction * ev.exactError));
        if (options_.log)
          options_.log("fixed-point round " + std::to_string(rounds) + ": exact curvature error " + fmt(ev.exactError));
      }
      // Stage B: exact Newton on ∇Φ = 0 (three pinned outer vertices remove scale and disk automorphisms).
      setStage(false, ev);
      ev = evaluate(u);
      if (acceptEarly(ev) || newton(u, ev, options_.curvatureTolerance)) break;
      if (rounds >= options_.maxFixedPointRounds || stats_.newtonSteps >= options_.maxNewtonSteps) break;
    }
    if (ev.exactError > options_.curvatureTolerance && !stats_.stoppedEarly) {
      const std::string where = stage_.convex ? "convex stage, fixed-point round " + std::to_string(rounds)
                                              : std::string("exact Newton stage");
      const std::string reached = "; stopped in the " + where + " at curvature error " + fmt(ev.exactError) +
                                  " (tolerance " + fmt(options_.curvatureTolerance) + ")";
      if (stats_.newtonSteps >= options_.maxNewtonSteps)
        throw NumericalError("circle-domain flow did not converge in " + std::to_string(options_.maxNewtonSteps) +
                             " Newton steps" + reached);
      throw NumericalError("circle-domain flow stalled after " + std::to_string(stats_.newtonSteps) +
                           " Newton steps" + reached);
    }
    stats_.finalCurvatureError = ev.exactError;
    stats_.symbolicAnalyses = system_.symbolicAnalyses();
    stats_.pivotingFallbacks = system_.pivotingFallbacks();
    stats_.factorizations = system_.factorizations();
    stats_.seconds = secondsSince(t0);
    return CircleFlowResult{u, tri_, ev.lengths, stats_};
  }

 private:
  Evaluation evaluate(const Eigen::VectorXd& u) { return evaluator_.evaluate(u, stage_, stats_.flips); }

  /// A trial beyond FlowOptions::maxStep: its flips are bounded by a few per edge (a larger step is only worth
  /// trying while it changes the triangulation mildly), and an exceeded bound makes the trial infeasible. The
  /// triangulation is saved first: each Ptolemy flip rounds λ, so a rejected trial's flips are undone by restoring
  /// it rather than by flipping back. (The restored connectivity version is the saved one; no pattern was built
  /// at the versions the trial went through, so NewtonSystem's cache cannot confuse them.)
  Evaluation evaluateExtended(const Eigen::VectorXd& u, std::optional<IntrinsicTriangulation>& saved) {
    saved = tri_;
    try {
      return evaluator_.evaluate(u, stage_, stats_.flips, kExtendedStepFlipsPerEdge * tri_.nEdges());
    } catch (const NumericalError&) {
      return Evaluation{};
    }
  }

  /// FlowOptions::acceptEarly at a stage-B state (records the stop).
  bool acceptEarly(const Evaluation& ev) {
    if (!options_.acceptEarly || !ev.feasible || ev.exactError <= options_.curvatureTolerance) return false;
    stats_.stoppedEarly = options_.acceptEarly(tri_, ev.lengths, ev.exactError);
    return stats_.stoppedEarly;
  }

  /// Newton iterations on the current stage until ev.maxError <= tol. Returns false if the line search fails, the
  /// step budget runs out or stage B crawls (ev, u keep the last accepted state).
  bool newton(Eigen::VectorXd& u, Evaluation& ev, double tol) {
    int crawlSteps = 0;
    while (ev.maxError > tol) {
      if (stats_.newtonSteps >= options_.maxNewtonSteps) return false;
      const auto ts = std::chrono::steady_clock::now();
      const Eigen::VectorXd d = system_.direction(ev, stage_);
      double alpha = 0;
      if (!lineSearch(u, ev, d, alpha)) return false;
      ++stats_.newtonSteps;
      stats_.curvatureErrors.push_back(ev.exactError);
      stats_.maxGaussBonnetError = std::max(stats_.maxGaussBonnetError, ev.gaussBonnetError);
      stats_.stepSeconds.push_back(secondsSince(ts));
      if (options_.log)
        options_.log(std::string(stage_.convex ? "  convex" : "  exact") + " newton step " +
                     std::to_string(stats_.newtonSteps) + ": error " + fmt(ev.maxError) + " (exact " +
                     fmt(ev.exactError) + "), step " + fmt(alpha) + ", flips " + std::to_string(stats_.flips));
      if (!stage_.convex && acceptEarly(ev)) return true;
      // Exact Newton crawling: the start is outside its basin; let the caller return to stage A.
      crawlSteps = !stage_.convex && alpha < options_.crawlStep ? crawlSteps + 1 : 0;
      if (crawlSteps >= options_.maxCrawlSteps) return ev.maxError <= tol;
    }
    return true;
  }

  /// Backtracking along d from u until sufficient decrease: Armijo on Φ_A in stage A (below the energy's rounding
  /// error, and for a direction that is not a descent direction for it, on |∇Φ|²); on |∇Φ|² over the free vertices
  /// in stage B. On success u, ev and alpha are the accepted step.
  ///
  /// The first trial moves no u_i by more than the step bound, which starts at kInitialStepBound and doubles after
  /// every step that this bound shortened and that was accepted at once: far from the solution Newton's direction is
  /// much longer than maxStep (u spans ~15 on a scan with small holes) but usually right, so the bound grows until
  /// full steps are taken. A trial beyond maxStep must also not raise the stage's curvature error (the convex energy
  /// alone accepts wild intermediate metrics); if it fails, the search resumes at maxStep and the bound resets.
  bool lineSearch(Eigen::VectorXd& u, Evaluation& ev, const Eigen::VectorXd& d, double& alpha) {
    double slope = 0;  // ∇Φ · d over the free vertices (d is 0 at pinned ones)
    for (int v = 0; v < nV_; ++v) slope += ev.residual[v] * d[v];
    const double energyRounding = kEnergyRoundingUlps * std::numeric_limits<double>::epsilon() * ev.energyScale;
    const double dmax = d.cwiseAbs().maxCoeff();
    const double safeAlpha = std::min(1.0, options_.maxStep / dmax);
    alpha = std::min(1.0, stepBound_ / dmax);
    const bool bounded = alpha < 1;
    const double c = options_.armijoConstant;
    std::optional<IntrinsicTriangulation> saved;  // the triangulation before an extended trial
    if (bounded && clampedTrial(u, ev, d, saved)) {
      alpha = 1;
      return true;
    }
    for (int ls = 0; ls < options_.maxHalvings; ++ls) {
      const bool extended = alpha > safeAlpha;
      const Eigen::VectorXd uTrial = u + alpha * d;
      Evaluation trial = extended ? evaluateExtended(uTrial, saved) : evaluate(uTrial);
      if (trial.feasible) {
        const bool onEnergy = stage_.convex && slope < 0 && -alpha * slope > energyRounding;
        const bool decrease = onEnergy ? trial.energy <= ev.energy + c * alpha * slope
                                       : trial.freeNorm2 <= (1 - c * alpha) * ev.freeNorm2;
        if (decrease && (!extended || trial.maxError <= ev.maxError)) {
          stats_.energyArmijoSteps += onEnergy;
          if (ls == 0 && bounded) stepBound_ *= 2;
          u = uTrial;
          ev = std::move(trial);
          return true;
        }
      }
      if (extended) {
        tri_ = std::move(*saved);
        alpha = safeAlpha;
        stepBound_ = options_.maxStep;
      } else {
        alpha *= 0.5;
      }
      ++stats_.lineSearchHalvings;
    }
    return false;
  }

  /// A direction that exceeds the step bound at a few vertices only (a cone of the estimate's subdivision: Newton
  /// moves u by ~13 at one vertex of the bunny's and by < 1 at all but 6 of 139K) is first tried in full with those
  /// components clamped to the bound, instead of shortening the whole step for their sake. Accepted on the test of
  /// an extended trial (sufficient decrease along the clamped direction, curvature error not raised); otherwise the
  /// triangulation is restored and the search goes on as for the unclamped direction.
  bool clampedTrial(Eigen::VectorXd& u, Evaluation& ev, const Eigen::VectorXd& d,
                    std::optional<IntrinsicTriangulation>& saved) {
    int beyond = 0;
    for (int v = 0; v < nV_; ++v) beyond += std::abs(d[v]) > stepBound_;
    if (beyond == 0 || beyond > kClampedVerticesPerMille * nV_ / 1000) return false;
    const Eigen::VectorXd dc = d.cwiseMax(-stepBound_).cwiseMin(stepBound_);
    double slope = 0;
    for (int v = 0; v < nV_; ++v) slope += ev.residual[v] * dc[v];
    if (!(slope < 0)) return false;
    const Eigen::VectorXd uTrial = u + dc;
    Evaluation trial = evaluateExtended(uTrial, saved);
    const double energyRounding = kEnergyRoundingUlps * std::numeric_limits<double>::epsilon() * ev.energyScale;
    const double c = options_.armijoConstant;
    const bool onEnergy = stage_.convex && -slope > energyRounding;
    const bool accepted = trial.feasible && trial.maxError <= ev.maxError &&
                          (onEnergy ? trial.energy <= ev.energy + c * slope : trial.freeNorm2 <= (1 - c) * ev.freeNorm2);
    if (!accepted) {
      tri_ = std::move(*saved);
      ++stats_.lineSearchHalvings;
      return false;
    }
    stats_.energyArmijoSteps += onEnergy;
    stepBound_ *= 2;
    u = uTrial;
    ev = std::move(trial);
    return true;
  }

  /// Switches between stage A and stage B (see Stage), with the fixed outer targets of stage A taken from `ev`.
  void setStage(bool convex, const Evaluation& ev) {
    stage_ = makeStage(convex, ev);
  }

  Stage makeStage(bool convex, const Evaluation& ev) const {
    Stage s;
    s.convex = convex;
    s.outerTarget = Eigen::VectorXd::Zero(nV_);
    if (convex) {
      const LoopData& lp = loops_[outerLoop_];
      const int m = static_cast<int>(lp.edges.size());
      const LoopState& st = ev.loops[outerLoop_];
      double total = 0;
      for (int e : lp.edges) total += ev.lengths[e];
      for (int k = 0; k < m; ++k) {
        // Half central angle of edge k (or, if the outer polygon cannot be inscribed, its share of 2π).
        const double half = st.R > 0 ? std::asin(std::min(1.0, ev.lengths[lp.edges[k]] / (2 * st.R)))
                                     : std::numbers::pi * ev.lengths[lp.edges[k]] / total;
        s.outerTarget[lp.vertices[k]] += half;
        s.outerTarget[lp.vertices[(k + 1) % m]] += half;
      }
    }
    s.freeIndex.assign(nV_, 0);
    const int nPins = convex ? 1 : 3;
    for (int k = 0; k < nPins; ++k) s.freeIndex[pins_[k]] = -1;
    for (int v = 0; v < nV_; ++v) s.freeIndex[v] = s.freeIndex[v] == 0 ? s.nFree++ : -1;
    return s;
  }

  int nV_;
  IntrinsicTriangulation tri_;
  FlowOptions options_;
  std::vector<LoopData> loops_;
  int outerLoop_;
  std::vector<int> pins_;
  FlowEvaluator evaluator_;
  NewtonSystem system_;
  Stage stage_;
  FlowStats stats_;
  int initialFlips_ = 0;
  double stepBound_ = kInitialStepBound * options_.maxStep;  ///< the line search's first trial moves no u_i further
};

}  // namespace

CircleFlowResult circleDomainFlow(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int outerLoop,
                                  const FlowOptions& options) {
  if (mesh.boundaryLoops().size() < 2)
    throw TopologyError("circle-domain flow needs >= 2 boundary loops; this mesh has " +
                        std::to_string(mesh.boundaryLoops().size()));
  if (outerLoop < 0 || outerLoop >= static_cast<int>(mesh.boundaryLoops().size()))
    throw InvalidRequestError("circle-domain flow: outer loop index out of range");
  if (lengths.size() != mesh.nEdges() || !lengths.allFinite() || lengths.minCoeff() <= 0)
    throw InvalidInputError("circle-domain flow: need one positive finite length per edge");
  CircleFlowSolver solver(mesh, lengths, outerLoop, options);
  return solver.run();
}

Eigen::MatrixX2d layoutFlatMetric(const IntrinsicTriangulation& tri, const Eigen::VectorXd& l) {
  const int nV = tri.nVertices(), nF = tri.nFaces();
  Eigen::MatrixX2d P = Eigen::MatrixX2d::Zero(nV, 2);
  std::vector<char> placed(nV, 0), faceDone(nF, 0);
  // Face-local corner positions (a face is laid out from its own parent edge, never from stale vertices).
  std::vector<Eigen::Vector2d> corner(3 * static_cast<std::size_t>(nF));
  auto place = [&](int h, const Eigen::Vector2d& pa, const Eigen::Vector2d& pb) {
    // h runs a→b in its face; the third corner is on the left of a→b.
    const double lab = l[tri.edge(h)], lbc = l[tri.edge(IntrinsicTriangulation::next(h))],
                 lca = l[tri.edge(IntrinsicTriangulation::prev(h))];
    const Eigen::Vector2d e = (pb - pa) / (pb - pa).norm();
    const Eigen::Vector2d n(-e.y(), e.x());
    const Eigen::Vector2d c = layoutThirdCorner(lab, lbc, lca);
    const int f = h / 3;
    corner[h] = pa;
    corner[IntrinsicTriangulation::next(h)] = pb;
    corner[IntrinsicTriangulation::prev(h)] = pa + c.x() * e + c.y() * n;
    faceDone[f] = 1;
    for (int k = 0; k < 3; ++k) {
      const int v = tri.tailVertex(3 * f + k);
      if (!placed[v]) {
        P.row(v) = corner[3 * f + k].transpose();
        placed[v] = 1;
      }
    }
  };
  std::deque<int> queue;
  for (int f0 = 0; f0 < nF; ++f0) {
    if (faceDone[f0]) continue;
    place(3 * f0, Eigen::Vector2d(0, 0), Eigen::Vector2d(l[tri.edge(3 * f0)], 0));
    queue.push_back(f0);
    while (!queue.empty()) {
      const int f = queue.front();
      queue.pop_front();
      for (int k = 0; k < 3; ++k) {
        const int h = 3 * f + k, t = tri.twin(h);
        if (t < 0 || faceDone[t / 3]) continue;
        // t runs b→a where h runs a→b.
        place(t, corner[IntrinsicTriangulation::next(h)], corner[h]);
        queue.push_back(t / 3);
      }
    }
  }
  return P;
}

}  // namespace conformod
