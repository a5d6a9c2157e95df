#pragma once
/// \file yamabe_flow.h
/// Discrete Yamabe (vertex-scaling) flow to a circle-domain metric: flat interior, every boundary loop a
/// circle. Solved by Newton's method with a line search, on an intrinsic Delaunay triangulation kept by
/// Ptolemy flips (Gillespie, Springborn, Crane 2021), so that no triangle degenerates.
///
/// ## The route (direct, one flow)
/// Unknowns: u (#V), l_ij = exp((u_i+u_j)/2) λ_ij. Curvature K_i = 2π − Θ_i inside, k_i = π − Θ_i on the
/// boundary (Θ_i = angle sum). The discrete convex energy E(u) has ∇E = K and ∇²E = the cotan Laplacian L
/// (w_ij = (cot α + cot β)/2) of the current Delaunay triangulation.
///
/// Boundary target ("discrete circle"): on a loop with edges e of current length l_e, let R be the radius with
/// Σ_e 2 asin(l_e / 2R) = 2π and θ_e = 2 asin(l_e / 2R) the central angle of e. The target turning angle at a
/// loop vertex is k*_i = ±(θ_prev + θ_next)/2: + on the outer loop, − on inner loops (totals +2π and −2π).
/// To first order k*_i = ±(l_prev + l_next)/(2R) — geodesic curvature proportional to local boundary length —
/// and it is exactly the turning of a polygon inscribed in a circle, so the laid-out boundary vertices are
/// concyclic to rounding error. The target depends on u, but it is a gradient:
///   k*_i = ±∂F_ℓ/∂u_i,  F_ℓ(u) = min_ρ Σ_e 2 Ai(l_e e^{−ρ}/2) + 2πρ,  Ai(x) = ∫₀ˣ asin(t)/t dt,
/// so the whole system is ∇Φ = 0 with Φ = E − F_outer + Σ_inner F_ℓ, a symmetric problem. Its Hessian is
///   ∇²Φ = L − B_outer + Σ B_inner + b_o b_oᵀ/c_o − Σ_inner b_ℓ b_ℓᵀ/c_ℓ,
/// with sparse loop terms B (from ∂²/∂u²) and one rank-one term per loop (eliminating ρ_ℓ); Newton solves it
/// with one sparse factorization of the sparse part (symbolic analysis reused while the connectivity does
/// not change) and a Woodbury correction for the n rank-one terms.
///
/// Φ is not convex (−F_outer is concave), so the solve runs in two stages:
///  - Stage A (convex): the outer loop gets *fixed* turning targets, those of the inscribed polygon with the
///    current lengths; Φ_A = E − Σ k*_i u_i + Σ_inner F_ℓ is convex, one pinned vertex removes the scale, its
///    Hessian is positive definite (supernodal Cholesky, solve/sparse_cholesky.h). Newton's steps are damped by an
///    Armijo line search on Φ_A itself, Φ_A(u + αd) ≤ Φ_A(u) + c α ∇Φ_Aᵀd, so each round converges from any start;
///    E(u) = Σ_i Θ*_i u_i + Σ_T Σ_k [(2α_k − π) log l_k + 2Л(α_k)] (Springborn, Schröder, Pinkall 2008; α_k the
///    angle opposite side k, Л the Lobachevsky function) and F_ℓ = Σ_e 2 Ai(l_e / 2R_ℓ) + 2π log R_ℓ with
///    Ai(x) = θ log(2x) + Л(θ), θ = asin x. Once the predicted decrease is below the energy's rounding error the
///    test falls back to the decrease of |∇Φ_A|². The targets are refreshed from the new lengths (a fixed-point
///    iteration on the outer loop) until the exact error is below FlowOptions::switchTolerance.
///  - Stage B (exact Newton, quadratic): the full ∇Φ = 0; the sparse part may be indefinite (−B_outer). While the
///    outer loop is small (≤ 512 vertices) a part τ b_o b_oᵀ of its rank-one term is moved into the sparse part
///    (a clique on the outer loop; the Newton matrix is unchanged, Woodbury keeps the rest), which makes it positive
///    definite on every sample scan: supernodal Cholesky. If a Cholesky factorization fails, the solve keeps to
///    L D Lᵀ (solve/symmetric_indefinite.h: every solve is checked by its backward error and redone with a
///    pivoting LU when a pivot is near zero). Φ is not convex, so the line search asks for a decrease of |∇Φ|²
///    over the free vertices (the Newton direction is a descent direction for it). If Newton crawls, the solver
///    returns to stage A with a tighter hand-over.
///
/// Gauge in stage B: the solutions form an orbit of the disk automorphisms (vertex scaling by log|f'| is exactly
/// a Möbius transformation of the vertices) times global scale: 3 real dimensions, removed by pinning u at
/// three outer-loop vertices at equal arc length; their equations are then implied as long as no triangle is
/// degenerate (the residual is still checked at every vertex). Gauss–Bonnet, Σ K = 2πχ, holds at every
/// accepted step (recorded in FlowStats).
///
/// Triangulation: the input is first made intrinsic Delaunay by *isometric* flips (same surface), then kept
/// Delaunay during the flow by Ptolemy flips. Boundary edges never flip, so a triangle on the boundary can
/// degenerate; it then uses the convex extension (angles 0, 0, π, zero cotan weights). Known limitation: if
/// such a triangle is still degenerate at the solution the Möbius symmetry is broken slightly, the pinned
/// vertices keep a residual and the flow reports a NumericalError ("stalled") — seen only on synthetic
/// centroid-split sliver meshes with coarse boundary triangles, never on the real scans.
///
/// References: Luo 2004 (combinatorial Yamabe flow); Springborn, Schröder, Pinkall 2008 (conformal
/// equivalence of triangle meshes); Bobenko, Pinkall, Springborn 2015 (convex extension; degenerate triangles
/// get angles 0, 0, π and zero cotan weights, used here as a fallback); Gillespie, Springborn, Crane 2021.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "conformod/geometry/intrinsic_triangulation.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {

struct FlowOptions {
  double curvatureTolerance = 1e-10;  ///< stop when max_i |K_i − K*_i| (all vertices) is below this
  int maxNewtonSteps = 200;           ///< over both stages; NumericalError when exceeded
  bool keepDelaunay = true;           ///< intrinsic Ptolemy flips keep cotan weights >= 0
  /// The line search's safe step: a trial moving some u_i by more than this (lengths by more than e^maxStep) is
  /// accepted only if it also lowers the curvature error; otherwise the search restarts from this bound. The first
  /// trial's bound starts at 4 maxStep and doubles after each bounded step accepted at once.
  double maxStep = 1.0;
  /// Stage A hands over to exact Newton once the exact problem's curvature error is below this.
  double switchTolerance = 3e-2;
  /// Hand-overs from stage A to stage B; each retry (after stage B crawled) divides switchTolerance by 10.
  int maxStageAttempts = 4;
  /// Refreshes of the outer targets in stage A, over all attempts.
  int maxFixedPointRounds = 60;
  /// Each stage-A round solves its own problem down to this fraction of the exact error it started from.
  double roundReduction = 0.05;
  /// Sufficient-decrease constant c of the line search (Armijo on Φ_A in stage A, on |∇Φ|² in stage B).
  double armijoConstant = 1e-4;
  /// Step halvings before the line search gives up (the flow then reports a stall).
  int maxHalvings = 40;
  /// Stage B steps shorter than this count as crawling (the start is outside Newton's basin)...
  double crawlStep = 1e-3;
  /// ...and this many crawling steps in a row hand the solve back to stage A.
  int maxCrawlSteps = 3;
  /// Stage-B L D Lᵀ solves with a larger normwise backward error are redone with a pivoting LU.
  double backwardErrorTolerance = 1e-10;
  /// Optional start (#V log scale factors, e.g. a coarser solution interpolated); empty: u = 0.
  Eigen::VectorXd initialU;
  /// Optional early stop for solves whose result only needs to be far more accurate than a known error (the error
  /// estimate's fine solve, circle_domain_estimate.h): called at the hand-over to stage B and after every accepted
  /// stage-B step with the current triangulation, its edge lengths and the exact curvature error; returning true
  /// ends the flow there as converged (FlowStats::stoppedEarly; finalCurvatureError is then above the tolerance).
  std::function<bool(const IntrinsicTriangulation& tri, const Eigen::VectorXd& lengths, double curvatureError)>
      acceptEarly;
  /// Optional progress log (one line per Newton step); library code never prints.
  std::function<void(const std::string&)> log;
};

/// Diagnostics of one flow.
struct FlowStats {
  int newtonSteps = 0;
  int flips = 0;                       ///< all flips: initialFlips + Ptolemy flips of every evaluation
  int initialFlips = 0;                ///< isometric flips making the input intrinsic Delaunay
  double finalCurvatureError = 0;      ///< max_i |K_i − K*_i| at the returned metric
  double maxGaussBonnetError = 0;      ///< max over accepted steps of |Σ K − 2πχ|
  double seconds = 0;                  ///< flow time (excludes layout)
  std::vector<double> stepSeconds;     ///< per Newton step (assembly + factorization + line search)
  std::vector<double> curvatureErrors; ///< max |K − K*| after each accepted step (first entry: at u = 0)
  int lineSearchHalvings = 0;
  int symbolicAnalyses = 0;
  int factorizations = 0;              ///< numeric factorizations of the Newton systems (Cholesky and L D Lᵀ)
  int pivotingFallbacks = 0;           ///< stage-B factorizations redone with pivoting (near-zero L D Lᵀ pivot)
  /// Steps accepted by the Armijo test on the stage-A energy (the others, below its rounding error or in stage B,
  /// by the decrease of |∇Φ|²).
  int energyArmijoSteps = 0;
  bool stoppedEarly = false;           ///< FlowOptions::acceptEarly ended the flow before curvatureTolerance
};

/// Result: u and the final intrinsic triangulation (same vertex set as the input mesh).
struct CircleFlowResult {
  Eigen::VectorXd u;                   ///< #V log scale factors
  IntrinsicTriangulation triangulation;
  Eigen::VectorXd lengths;             ///< #E' final edge lengths of `triangulation`
  FlowStats stats;
};

/// Flows the metric `lengths` (#E, indexed like `mesh` edges) to a circle-domain metric, loop `outerLoop`
/// (index into mesh.boundaryLoops()) becoming the outer circle and every other loop an inner circle.
/// \pre mesh is connected, genus 0, with >= 2 boundary loops.
/// \throw NumericalError if Newton cannot converge within maxNewtonSteps or the line search stalls
///        (message carries the reached curvature error).
CircleFlowResult circleDomainFlow(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int outerLoop,
                                  const FlowOptions& options = {});

/// Lays a flat metric out in the plane (breadth-first unfolding of the faces across their edges),
/// counter-clockwise triangles. Returns #V by 2 positions. Requires trivial holonomy (true for the
/// circle-domain metric: flat inside, every loop a closed inscribed polygon); otherwise each vertex keeps its
/// first placement.
Eigen::MatrixX2d layoutFlatMetric(const IntrinsicTriangulation& tri, const Eigen::VectorXd& lengths);

}  // namespace conformod
