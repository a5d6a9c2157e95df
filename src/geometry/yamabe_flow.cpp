#include "conformod/geometry/yamabe_flow.h"

#include <Eigen/LU>
#include <Eigen/SparseCore>
#include <Eigen/CholmodSupport>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <numbers>
#include <string>

#include "conformod/errors.h"
#include "conformod/solve/sparse_cholesky.h"

namespace conformod {
namespace {

constexpr double kPi = std::numbers::pi;
/// Newton steps are scaled so that no u_i moves by more than this (metrics change by at most e^1 per step).
constexpr double kMaxStep = 1.0;
/// Stage A (convex, fixed outer targets) hands over to exact Newton below this exact curvature error.
constexpr double kSwitchTolerance = 1e-2;
constexpr int kMaxFixedPointRounds = 60;

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// One boundary loop: vertices in order (surface on the left) and edge e_k from v_k to v_{k+1}.
struct LoopData {
  std::vector<int> vertices;
  std::vector<int> edges;
  double sign = -1;  ///< +1 outer (turning +2π), −1 inner (−2π)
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
  Eigen::VectorXd residual;  ///< #V K − K*
  std::vector<LoopState> loops;
  double maxError = 0;       ///< max |residual| over all vertices (of the current stage's problem)
  double exactError = 0;     ///< the same for the exact circle-domain problem
  double freeNorm2 = 0;      ///< |residual|² over free vertices
  double gaussBonnetError = 0;
};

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
    return s - 2 * kPi;
  };
  // g decreases in R; 2x <= 2 asin x <= πx gives g(sum/2π) >= 0 >= g(sum/4).
  double lo = std::max(0.5 * lmax, sum / (2 * kPi)), hi = std::max(lo, sum / 4);
  if (g(lo) < 0) return false;
  double r = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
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

using LdltSolver = Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower>;

class CircleFlowSolver {
 public:
  CircleFlowSolver(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int outerLoop, const FlowOptions& options)
      : mesh_(mesh), tri_(mesh, lengths), options_(options) {
    // Start from the intrinsic Delaunay triangulation of the input surface itself (isometric flips): the
    // discrete conformal class of a Delaunay triangulation is the one that approximates the smooth surface.
    if (options.keepDelaunay) initialFlips_ = tri_.makeDelaunayIsometric();
    solver_.cholmod().print = 0;  // library code stays silent; failures surface as exceptions
    const int nV = mesh.nVertices();
    // Boundary edge of each boundary vertex in loop direction: interior halfedge twin of a boundary halfedge.
    std::vector<int> outEdge(nV, -1), outTip(nV, -1);
    for (int bh = mesh.nInteriorHalfedges(); bh < mesh.nHalfedges(); ++bh) {
      const int ih = mesh.twin(bh);
      outEdge[mesh.tailVertex(ih)] = mesh.edge(ih);
      outTip[mesh.tailVertex(ih)] = mesh.tipVertex(ih);
    }
    const auto& loops = mesh.boundaryLoops();
    for (int li = 0; li < static_cast<int>(loops.size()); ++li) {
      LoopData d;
      d.vertices = loops[li];
      d.sign = li == outerLoop ? 1.0 : -1.0;
      const int m = static_cast<int>(d.vertices.size());
      for (int k = 0; k < m; ++k) {
        const int v = d.vertices[k];
        if (outTip[v] != d.vertices[(k + 1) % m])
          throw NumericalError("circle-domain flow: boundary loop " + std::to_string(li) + " is not a simple cycle");
        d.edges.push_back(outEdge[v]);
      }
      loops_.push_back(std::move(d));
    }
    chi_ = mesh.nVertices() - mesh.nEdges() + mesh.nFaces();
    isBoundary_.assign(nV, 0);
    for (const auto& lp : loops_)
      for (int v : lp.vertices) isBoundary_[v] = 1;

    // Gauge candidates: three outer-loop vertices at (nearly) equal arc length.
    outerLoop_ = outerLoop;
    const LoopData& outer = loops_[outerLoop];
    double total = 0;
    for (int e : outer.edges) total += lengths[e];
    double acc = 0;
    int next = 0;
    for (int k = 0; k < static_cast<int>(outer.vertices.size()) && next < 3; ++k) {
      if (acc >= next * total / 3) {
        pinCandidates_.push_back(outer.vertices[k]);
        ++next;
      }
      acc += lengths[outer.edges[k]];
    }
    outerTarget_ = Eigen::VectorXd::Zero(nV);
    setStage(false, Evaluation{});
  }

  CircleFlowResult run() {
    const auto t0 = std::chrono::steady_clock::now();
    FlowStats stats;
    stats.flips = initialFlips_;
    stats.initialFlips = initialFlips_;
    configureSolverThreads();
    Eigen::VectorXd u = options_.initialU.size() == mesh_.nVertices() ? options_.initialU
                                                                      : Eigen::VectorXd::Zero(mesh_.nVertices());
    // Stage A (convex): the outer loop gets *fixed* turning targets, those of the inscribed polygon with the
    // current edge lengths; inner loops keep their exact circle terms. Φ_A = E − Σ k*_i u_i + Σ_inner F_ℓ is
    // convex (one pinned vertex removes the scale), so Newton with a line search is globally convergent.
    // The targets are refreshed from the new lengths (a fixed-point iteration on the outer loop) until the
    // exact problem's error is small enough for stage B.
    Evaluation ev = evaluate(u, stats);
    if (!ev.feasible)
      throw NumericalError("circle-domain flow: a boundary loop cannot be inscribed in a circle at the start");
    stats.curvatureErrors.push_back(ev.exactError);
    stats.maxGaussBonnetError = ev.gaussBonnetError;
    int rounds = 0;
    for (int attempt = 0; attempt < 4; ++attempt) {
      const double switchTol = attempt == 0 ? kSwitchTolerance : kSwitchTolerance * std::pow(0.1, attempt);
      while (ev.exactError > std::max(switchTol, options_.curvatureTolerance) && rounds < kMaxFixedPointRounds) {
        ++rounds;
        setStage(true, ev);
        ev = evaluate(u, stats);
        const double target = std::max(options_.curvatureTolerance, 0.05 * ev.exactError);
        newton(u, ev, target, stats);
        if (options_.log)
          options_.log("fixed-point round " + std::to_string(rounds) + ": exact curvature error " + fmt(ev.exactError));
      }
      // Stage B: exact Newton on ∇Φ = 0 (three pinned outer vertices remove scale and disk automorphisms).
      setStage(false, ev);
      ev = evaluate(u, stats);
      if (newton(u, ev, options_.curvatureTolerance, stats)) break;
      if (rounds >= kMaxFixedPointRounds || stats.newtonSteps >= options_.maxNewtonSteps) break;
    }
    if (ev.exactError > options_.curvatureTolerance) {
      if (stats.newtonSteps >= options_.maxNewtonSteps)
        throw NumericalError("circle-domain flow did not converge in " + std::to_string(options_.maxNewtonSteps) +
                             " Newton steps (curvature error " + fmt(ev.exactError) + ")");
      throw NumericalError("circle-domain flow stalled after " + std::to_string(stats.newtonSteps) +
                           " Newton steps (curvature error " + fmt(ev.exactError) + ")");
    }
    stats.finalCurvatureError = ev.exactError;
    stats.symbolicAnalyses = analyses_;
    stats.seconds = secondsSince(t0);
    CircleFlowResult result{u, tri_, ev.lengths, stats};
    return result;
  }

 private:
  /// Newton iterations on the current stage until ev.maxError <= tol. Returns false if the line search stalls
  /// or the step budget runs out (ev, u keep the last accepted state).
  bool newton(Eigen::VectorXd& u, Evaluation& ev, double tol, FlowStats& stats) {
    while (ev.maxError > tol) {
      if (stats.newtonSteps >= options_.maxNewtonSteps) return false;
      const auto ts = std::chrono::steady_clock::now();
      const Eigen::VectorXd d = newtonDirection(ev);
      // Backtracking on |∇Φ|² over the free vertices (the Newton direction is a descent direction for it).
      double alpha = 1;
      const double dmax = d.cwiseAbs().maxCoeff();
      if (dmax * alpha > kMaxStep) alpha = kMaxStep / dmax;  // trial metrics within e^kMaxStep of the current one
      Evaluation trial;
      bool accepted = false;
      Eigen::VectorXd uTrial;
      for (int ls = 0; ls < 40; ++ls) {
        uTrial = u + alpha * d;
        trial = evaluate(uTrial, stats);
        if (trial.feasible && trial.freeNorm2 <= (1 - 1e-4 * alpha) * ev.freeNorm2) {
          accepted = true;
          break;
        }
        alpha *= 0.5;
        ++stats.lineSearchHalvings;
      }
      if (!accepted) {
        // At the rounding floor just above a tight tolerance the line search cannot improve: accept it.
        return ev.maxError <= 1e3 * tol && tol <= 1e-9;
      }
      u = uTrial;
      ev = std::move(trial);
      ++stats.newtonSteps;
      stats.curvatureErrors.push_back(ev.exactError);
      stats.maxGaussBonnetError = std::max(stats.maxGaussBonnetError, ev.gaussBonnetError);
      stats.stepSeconds.push_back(secondsSince(ts));
      if (options_.log)
        options_.log(std::string(fixedOuter_ ? "  convex" : "  exact") + " newton step " +
                     std::to_string(stats.newtonSteps) + ": error " + fmt(ev.maxError) + " (exact " +
                     fmt(ev.exactError) + "), step " + fmt(alpha) + ", flips " + std::to_string(stats.flips));
      if (!fixedOuter_ && alpha < 1e-3 && stats.newtonSteps > 0) {
        // Exact Newton crawling: the start is outside its basin; let the caller return to stage A.
        if (++slowSteps_ >= 3) {
          slowSteps_ = 0;
          return ev.maxError <= tol;
        }
      } else {
        slowSteps_ = 0;
      }
    }
    return true;
  }

  /// Switches between stage A (fixed outer targets from the current lengths, one pinned vertex) and stage B
  /// (exact outer circle terms, three pinned outer vertices).
  void setStage(bool fixedOuter, const Evaluation& ev) {
    fixedOuter_ = fixedOuter;
    if (fixedOuter) {
      const LoopData& lp = loops_[outerLoop_];
      const int m = static_cast<int>(lp.edges.size());
      outerTarget_.setZero();
      const LoopState& st = ev.loops[outerLoop_];
      double total = 0;
      for (int e : lp.edges) total += ev.lengths[e];
      for (int k = 0; k < m; ++k) {
        // Half central angle of edge k (or, if the outer polygon cannot be inscribed, its share of 2π).
        const double half = st.R > 0 ? std::asin(std::min(1.0, ev.lengths[lp.edges[k]] / (2 * st.R)))
                                     : kPi * ev.lengths[lp.edges[k]] / total;
        outerTarget_[lp.vertices[k]] += half;
        outerTarget_[lp.vertices[(k + 1) % m]] += half;
      }
    }
    const int nV = mesh_.nVertices();
    freeIndex_.assign(nV, 0);
    const int nPins = fixedOuter ? 1 : 3;
    for (int k = 0; k < nPins; ++k) freeIndex_[pinCandidates_[k]] = -1;
    nFree_ = 0;
    for (int v = 0; v < nV; ++v) freeIndex_[v] = freeIndex_[v] == 0 ? nFree_++ : -1;
    analyzedVersion_ = -1;  // new pattern
    ldltAnalyzed_ = -2;
    cholesky_ = SparseCholesky();
  }

 private:
  static std::string fmt(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return buf;
  }

  Evaluation evaluate(const Eigen::VectorXd& u, FlowStats& stats) {
    Evaluation ev;
    if (options_.keepDelaunay) stats.flips += tri_.makeDelaunay(u);
    const int nE = tri_.nEdges(), nV = tri_.nVertices();
    ev.lengths = tri_.lengths(u);
    if (!ev.lengths.allFinite()) return ev;
    ev.weights = Eigen::VectorXd::Zero(nE);
    Eigen::VectorXd theta = Eigen::VectorXd::Zero(nV);
    for (int f = 0; f < tri_.nFaces(); ++f) {
      double l[3];
      for (int k = 0; k < 3; ++k) l[k] = ev.lengths[tri_.edge(3 * f + k)];
      // Kahan-stable area; zero when the triangle inequality fails (convex extension, BPS 2015).
      double s[3] = {l[0], l[1], l[2]};
      std::sort(s, s + 3);
      const double p = (s[2] + (s[1] + s[0])) * (s[0] - (s[2] - s[1])) * (s[0] + (s[2] - s[1])) *
                       (s[2] + (s[1] - s[0]));
      const double area = p > 0 ? 0.25 * std::sqrt(p) : 0.0;
      for (int k = 0; k < 3; ++k) {
        // Corner at tail(3f+k): adjacent edges 3f+k and prev; opposite edge next.
        const double a = l[k], b = l[(k + 2) % 3], o = l[(k + 1) % 3];
        const double num = a * a + b * b - o * o;
        theta[tri_.tailVertex(3 * f + k)] += std::acos(std::clamp(num / (2 * a * b), -1.0, 1.0));
        if (area > 0) ev.weights[tri_.edge(3 * f + (k + 1) % 3)] += num / (8 * area);
      }
    }
    ev.residual.resize(nV);
    double sumK = 0;
    for (int v = 0; v < nV; ++v) {
      ev.residual[v] = (isBoundary_[v] ? kPi : 2 * kPi) - theta[v];
      sumK += ev.residual[v];
    }
    ev.gaussBonnetError = std::abs(sumK - 2 * kPi * chi_);
    ev.loops.resize(loops_.size());
    bool exactInfeasible = false;
    std::vector<double> exactOuter;
    if (fixedOuter_) exactOuter.assign(nV, 0.0);
    for (std::size_t li = 0; li < loops_.size(); ++li) {
      const LoopData& lp = loops_[li];
      const int m = static_cast<int>(lp.edges.size());
      std::vector<double> l(m);
      for (int k = 0; k < m; ++k) l[k] = ev.lengths[lp.edges[k]];
      LoopState& st = ev.loops[li];
      const bool fixedTargets = fixedOuter_ && static_cast<int>(li) == outerLoop_;
      if (!inscribedRadius(l, st.R)) {
        if (!fixedTargets) return ev;
        st.R = 0;  // the exact error is then unknown: report it as large
        exactInfeasible = true;
        for (int v : lp.vertices) ev.residual[v] -= outerTarget_[v];
        continue;
      }
      if (fixedTargets) {
        for (int k = 0; k < m; ++k) {
          const double halfTheta = std::asin(std::min(1.0, l[k] / (2 * st.R)));
          exactOuter[lp.vertices[k]] += halfTheta;
          exactOuter[lp.vertices[(k + 1) % m]] += halfTheta;
        }
        for (int v : lp.vertices) ev.residual[v] -= outerTarget_[v];
        continue;
      }
      st.phi2.resize(m);
      for (int k = 0; k < m; ++k) {
        const double x = std::min(1.0, l[k] / (2 * st.R));
        const double halfTheta = std::asin(x);
        st.phi2[k] = 2 * x / std::sqrt(std::max(1e-300, 1 - x * x));
        // Target turning ±(θ_prev + θ_next)/2 shared by the edge's two end vertices.
        ev.residual[lp.vertices[k]] -= lp.sign * halfTheta;
        ev.residual[lp.vertices[(k + 1) % m]] -= lp.sign * halfTheta;
      }
    }
    if (!ev.residual.allFinite()) return ev;
    ev.maxError = ev.residual.cwiseAbs().maxCoeff();
    ev.exactError = ev.maxError;
    if (fixedOuter_) {
      // The exact problem differs only on the outer loop: residual + fixed target − inscribed target.
      double outerErr = 0;
      for (int v : loops_[outerLoop_].vertices)
        outerErr = std::max(outerErr, std::abs(ev.residual[v] + outerTarget_[v] - exactOuter[v]));
      ev.exactError = exactInfeasible ? std::numeric_limits<double>::infinity() : std::max(ev.maxError, outerErr);
    }
    ev.freeNorm2 = 0;
    for (int v = 0; v < nV; ++v)
      if (freeIndex_[v] >= 0) ev.freeNorm2 += ev.residual[v] * ev.residual[v];
    ev.feasible = true;
    return ev;
  }

  /// Solves ∇²Φ d = −∇Φ on the free vertices (sparse part by CHOLMOD, rank-one loop terms by Woodbury).
  Eigen::VectorXd newtonDirection(const Evaluation& ev) {
    LdltSolver& solver = solver_;
    long long& analyzedVersion = analyzedVersion_;
    const int nL = static_cast<int>(loops_.size());
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(4 * static_cast<std::size_t>(tri_.nEdges()) + nFree_);
    for (int i = 0; i < nFree_; ++i) t.emplace_back(i, i, 0.0);
    auto add = [&](int vi, int vj, double wij) {
      // Adds wij (u_i − u_j)² / 2-type Laplacian entries: +w on diagonals, −w off-diagonal.
      const int i = freeIndex_[vi], j = freeIndex_[vj];
      if (i >= 0) t.emplace_back(i, i, wij);
      if (j >= 0) t.emplace_back(j, j, wij);
      if (i >= 0 && j >= 0) {
        t.emplace_back(i, j, -wij);
        t.emplace_back(j, i, -wij);
      }
    };
    for (int e = 0; e < tri_.nEdges(); ++e) {
      const int h = tri_.edgeHalfedge(e);
      add(tri_.tailVertex(h), tri_.tipVertex(h), ev.weights[e]);
    }
    Eigen::MatrixXd U = Eigen::MatrixXd::Zero(nFree_, nL);
    Eigen::VectorXd capacitanceDiag(nL);  // D^{-1}
    for (int li = 0; li < nL; ++li) {
      const LoopData& lp = loops_[li];
      const LoopState& st = ev.loops[li];
      const int m = static_cast<int>(lp.edges.size());
      if (fixedOuter_ && li == outerLoop_) {
        capacitanceDiag[li] = 1;  // fixed targets: no curvature term, U column stays zero
        continue;
      }
      double c = 0;
      for (int k = 0; k < m; ++k) {
        const int vi = lp.vertices[k], vj = lp.vertices[(k + 1) % m];
        const double q = 0.25 * st.phi2[k] * (-lp.sign);  // −s·B: B has +φ''/4 in all four entries
        const int i = freeIndex_[vi], j = freeIndex_[vj];
        if (i >= 0) t.emplace_back(i, i, q);
        if (j >= 0) t.emplace_back(j, j, q);
        if (i >= 0 && j >= 0) {
          t.emplace_back(i, j, q);
          t.emplace_back(j, i, q);
        }
        if (i >= 0) U(i, li) += -0.5 * st.phi2[k];
        if (j >= 0) U(j, li) += -0.5 * st.phi2[k];
        c += st.phi2[k];
      }
      // Hessian term + s · b bᵀ / c  ⇒  D_ℓ = s / c, D^{-1} = s · c.
      capacitanceDiag[li] = lp.sign * c;
    }
    Eigen::SparseMatrix<double> S(nFree_, nFree_);
    S.setFromTriplets(t.begin(), t.end());
    // Stage A: L + Σ_inner B_ℓ with one pinned vertex is positive definite: supernodal Cholesky.
    // Stage B: the sparse part is symmetric but indefinite (the concave outer-loop term acts on the near-constant
    // mode that the pinned gauge leaves soft), so it is factored as L D Lᵀ.
    // Both reuse the symbolic analysis while the intrinsic connectivity (and the stage) does not change.
    const bool changed = analyzedVersion != tri_.connectivityVersion();
    if (changed) {
      analyzedVersion = tri_.connectivityVersion();
      ++analyses_;
    }
    Eigen::MatrixXd rhs(nFree_, nL + 1);
    for (int v = 0; v < tri_.nVertices(); ++v)
      if (freeIndex_[v] >= 0) rhs(freeIndex_[v], 0) = ev.residual[v];
    rhs.rightCols(nL) = U;
    Eigen::MatrixXd Y;
    bool useCholesky = fixedOuter_;
    if (useCholesky) {
      try {
        if (changed || !cholesky_.analyzed()) cholesky_.analyzePattern(S);
        cholesky_.factorize(S);
        Y = cholesky_.solve(rhs);
      } catch (const NumericalError&) {
        useCholesky = false;  // rounding made it indefinite: L D Lᵀ below
        ldltAnalyzed_ = -1;
      }
    }
    if (!useCholesky) {
      if (ldltAnalyzed_ != analyzedVersion) {
        solver.analyzePattern(S);
        ldltAnalyzed_ = analyzedVersion;
      }
      solver.factorize(S);
      if (solver.info() != Eigen::Success)
        throw NumericalError("circle-domain flow: the Newton system is singular (zero pivot in L D Lᵀ)");
      Y = solver.solve(rhs);
    }

    Eigen::MatrixXd C = U.transpose() * Y.rightCols(nL);
    C.diagonal() += capacitanceDiag;
    const Eigen::VectorXd corr = C.fullPivLu().solve(U.transpose() * Y.col(0));
    const Eigen::VectorXd x = Y.col(0) - Y.rightCols(nL) * corr;
    Eigen::VectorXd d = Eigen::VectorXd::Zero(tri_.nVertices());
    for (int v = 0; v < tri_.nVertices(); ++v)
      if (freeIndex_[v] >= 0) d[v] = -x[freeIndex_[v]];
    if (!d.allFinite()) throw NumericalError("circle-domain flow: Newton step is not finite");
    return d;
  }

  const SurfaceMesh& mesh_;
  IntrinsicTriangulation tri_;
  FlowOptions options_;
  std::vector<LoopData> loops_;
  std::vector<char> isBoundary_;
  std::vector<int> freeIndex_;
  int nFree_ = 0;
  int analyses_ = 0;
  int initialFlips_ = 0;
  int outerLoop_ = -1;
  bool fixedOuter_ = false;
  int slowSteps_ = 0;
  long long analyzedVersion_ = -1;
  LdltSolver solver_;
  SparseCholesky cholesky_;
  long long ldltAnalyzed_ = -2;
  std::vector<int> pinCandidates_;
  Eigen::VectorXd outerTarget_;
  int chi_ = 0;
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
    const double x = (lca * lca - lbc * lbc + lab * lab) / (2 * lab);
    const double y = std::sqrt(std::max(0.0, lca * lca - x * x));
    const int f = h / 3;
    corner[h] = pa;
    corner[IntrinsicTriangulation::next(h)] = pb;
    corner[IntrinsicTriangulation::prev(h)] = pa + x * e + y * n;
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
