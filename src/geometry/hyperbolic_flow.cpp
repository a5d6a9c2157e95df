#include "conformod/geometry/hyperbolic_flow.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

#include <Eigen/Cholesky>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/solve/sparse_cholesky.h"
#include "../elapsed.h"
#include "format_number.h"

namespace conformod {
namespace {

/// Newton steps are scaled so that no u_i moves by more than this (hyperbolic lengths change by a bounded factor).
constexpr double kMaxStep = 2.0;

/// A local correction (LocalCorrection) aims at this fraction of the solve's angle tolerance at its vertices.
constexpr double kLocalTolerance = 1e-3;

/// The first Levenberg shift of an indefinite rounded Hessian, relative to its largest diagonal entry.
constexpr double kFirstRelativeShift = 1e-12;

/// Coefficients c_k = 2 ζ(2k) / ((2π)^{2k} · 2k (2k+1)) of Cl₂(θ) = θ − θ log|θ| + Σ_k c_k θ^{2k+1}, |θ| < 2π
/// (Abramowitz–Stegun 27.8.2 with |B_2k| = 2 (2k)! ζ(2k) / (2π)^{2k}).
constexpr int kClausenTerms = 30;
const std::array<double, kClausenTerms>& clausenCoefficients() {
  static const std::array<double, kClausenTerms> c = [] {
    std::array<double, kClausenTerms> out{};
    const double pi2 = std::numbers::pi * std::numbers::pi;
    // ζ(2k) exactly for k <= 5, then the direct sum (its tail beyond n = 200 is < 200^{-11}).
    const double exact[5] = {pi2 / 6, pi2 * pi2 / 90, pi2 * pi2 * pi2 / 945, pi2 * pi2 * pi2 * pi2 / 9450,
                             pi2 * pi2 * pi2 * pi2 * pi2 / 93555};
    for (int k = 1; k <= kClausenTerms; ++k) {
      double zeta = 0;
      if (k <= 5) {
        zeta = exact[k - 1];
      } else {
        for (int n = 200; n >= 1; --n) zeta += std::pow(static_cast<double>(n), -2.0 * k);
      }
      out[k - 1] = 2 * zeta / (std::pow(2 * std::numbers::pi, 2.0 * k) * (2.0 * k) * (2.0 * k + 1));
    }
    return out;
  }();
  return c;
}

using detail::secondsSince;

using detail::fmt;

/// Boundary flags of the vertices of a triangulation (an endpoint of a halfedge without twin).
std::vector<char> boundaryVertices(const IntrinsicTriangulation& tri) {
  std::vector<char> b(tri.nVertices(), 0);
  for (int h = 0; h < tri.nHalfedges(); ++h)
    if (tri.twin(h) < 0) b[tri.tailVertex(h)] = b[tri.tipVertex(h)] = 1;
  return b;
}

/// Hyperbolic lengths l̃ = 2 asinh(ℓ e^{(u_i+u_j)/2}) of all edges.
Eigen::VectorXd hyperbolicLengths(const IntrinsicTriangulation& tri, const Eigen::VectorXd& u) {
  return (2 * tri.lengths(u).array().asinh()).matrix();
}

}  // namespace

double clausen2(double theta) {
  if (!std::isfinite(theta)) return std::numeric_limits<double>::quiet_NaN();
  // Reduce to [−π, π]: Cl₂ is 2π-periodic and odd. The flows' arguments lie in [−3π, 3π], where one subtraction of
  // 2π is exact (Sterbenz) and equals IEEE remainder's result; std::remainder (slow) only beyond.
  double t = theta;
  if (std::abs(t) >= 3 * std::numbers::pi) t = std::remainder(theta, 2 * std::numbers::pi);
  else if (t > std::numbers::pi) t -= 2 * std::numbers::pi;
  else if (t < -std::numbers::pi) t += 2 * std::numbers::pi;
  if (t == 0) return 0;
  const double x = std::abs(t);
  const double x2 = x * x;
  const auto& c = clausenCoefficients();
  // Σ c_k x^{2k}: two interleaved Horner chains in x⁴ (even and odd k), from the small end; half the dependent
  // multiply-adds of one chain in x².
  static_assert(kClausenTerms % 2 == 0);
  const double x4 = x2 * x2;
  double even = 0, odd = 0;
  for (int k = kClausenTerms - 2; k >= 0; k -= 2) {
    even = even * x4 + c[k];
    odd = odd * x4 + c[k + 1];
  }
  const double series = even + x2 * odd;
  const double value = x - x * std::log(x) + series * x2 * x;
  return t < 0 ? -value : value;
}

double lobachevsky(double x) { return 0.5 * clausen2(2 * x); }

Eigen::Vector3d hyperbolicTriangleAngles(double a, double b, double c, bool* degenerate) {
  const double p = 0.5 * (a + b + c);
  const double xa = p - a, xb = p - b, xc = p - c;
  if (!(xa > 0 && xb > 0 && xc > 0)) {
    // Convex extension (BPS 2015): π opposite the longest side, 0 elsewhere.
    if (degenerate) *degenerate = true;
    if (a >= b && a >= c) return {std::numbers::pi, 0, 0};
    if (b >= c) return {0, std::numbers::pi, 0};
    return {0, 0, std::numbers::pi};
  }
  if (degenerate) *degenerate = false;
  const double sp = std::sinh(p), sa = std::sinh(xa), sb = std::sinh(xb), sc = std::sinh(xc);
  return {2 * std::atan(std::sqrt(sb * sc / (sp * sa))), 2 * std::atan(std::sqrt(sa * sc / (sp * sb))),
          2 * std::atan(std::sqrt(sa * sb / (sp * sc)))};
}

double annulusCoreGeodesicLength(double r) {
  if (!(r > 0 && r < 1)) throw InvalidRequestError("annulus core geodesic: the module r must lie in (0, 1)");
  // mutant annulus-geodesic-length-halved [^HyperbolicFlow\.]: "2 * std::numbers::pi * std::numbers::pi" -> "std::numbers::pi * std::numbers::pi"
  return 2 * std::numbers::pi * std::numbers::pi / -std::log(r);
}

namespace {

/// One pass over the faces at u: angles, gradient and area. The Hessian's edge weights (weights(), at accepted
/// points only) and the energy (energyAt(), the seven Lobachevsky terms per face: the costly part, needed only when
/// the gradient test of the line search fails) come from the stored angles, so neither recomputes them.
struct FaceTerms {
  double energy = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd gradient, ell;   ///< #V: Θ_i − angle sum_i; #E: sinh(l̃/2)
  Eigen::Matrix4Xd angles;         ///< per face: α of corners 0, 1, 2 (corner k at tail(3f+k)) and their sum
  std::vector<char> degenerate;    ///< per face: in the convex extension
  double area = 0;
  int degenerateTriangles = 0;
};

/// What faceTerms needs of the triangulation beyond u, computed once per solve: the boundary flags and 2 log ℓ⁰ of
/// every edge (the energy's λ⁰).
struct FlowMesh {
  const IntrinsicTriangulation& tri;
  std::vector<char> isBoundary;
  Eigen::VectorXd lambda0;  ///< #E: 2 log ℓ⁰
};

FlowMesh flowMesh(const IntrinsicTriangulation& tri) {
  return {tri, boundaryVertices(tri), (2 * tri.referenceLengths().array().log()).matrix()};
}

/// Edge of the side opposite corner k of face f.
int oppositeEdge(const IntrinsicTriangulation& tri, int f, int k) { return tri.edge(3 * f + (k + 1) % 3); }

/// Angles of face f from the hyperbolic lengths l̃ (#E) and their sum.
Eigen::Vector4d faceAngles(const IntrinsicTriangulation& tri, const Eigen::VectorXd& lt, int f, bool& degenerate) {
  const Eigen::Vector3d alpha = hyperbolicTriangleAngles(lt[oppositeEdge(tri, f, 0)], lt[oppositeEdge(tri, f, 1)],
                                                         lt[oppositeEdge(tri, f, 2)], &degenerate);
  return {alpha[0], alpha[1], alpha[2], alpha.sum()};
}

/// ½ cot β_k, β_k = (π + α_k − α_i − α_j)/2 the angle of the edge opposite corner k (its Hessian weight from this face).
double halfCotangentOpposite(const Eigen::Vector4d& angles, int k) {
  return 0.5 / std::tan(0.5 * (std::numbers::pi + 2 * angles[k] - angles[3]));
}

/// f_T = −Σ α u + Σ β λ⁰ + Σ Л(α) + Σ Л(β) + Л((π − Σα)/2) of face f (docs/math.md "Hyperbolic lengths").
double faceEnergy(const FlowMesh& m, const Eigen::Vector4d& angles, int f, const Eigen::VectorXd& u) {
  double energy = lobachevsky(0.5 * (std::numbers::pi - angles[3]));
  for (int k = 0; k < 3; ++k) {
    const double alpha = angles[k], beta = 0.5 * (std::numbers::pi + 2 * alpha - angles[3]);
    energy += -alpha * u[m.tri.tailVertex(3 * f + k)] + beta * m.lambda0[oppositeEdge(m.tri, f, k)] +
              lobachevsky(alpha) + lobachevsky(beta);
  }
  return energy;
}

double targetAngle(const FlowMesh& m, int v) { return m.isBoundary[v] ? std::numbers::pi : 2 * std::numbers::pi; }

FaceTerms faceTerms(const FlowMesh& m, const Eigen::VectorXd& u) {
  const IntrinsicTriangulation& tri = m.tri;
  const int nV = tri.nVertices(), nF = tri.nFaces();
  FaceTerms out;
  out.ell = tri.lengths(u);
  const Eigen::VectorXd lt = (2 * out.ell.array().asinh()).matrix();  // l̃ per edge (each is shared by two faces)
  out.gradient.resize(nV);
  out.angles.resize(4, nF);
  out.degenerate.assign(nF, 0);
  for (int v = 0; v < nV; ++v) out.gradient[v] = targetAngle(m, v);
  for (int f = 0; f < nF; ++f) {
    bool degenerate = false;
    out.angles.col(f) = faceAngles(tri, lt, f, degenerate);
    out.area += std::numbers::pi - out.angles(3, f);
    out.degenerate[f] = degenerate;
    if (degenerate) ++out.degenerateTriangles;
    for (int k = 0; k < 3; ++k) out.gradient[tri.tailVertex(3 * f + k)] -= out.angles(k, f);
  }
  return out;
}

/// #E: w_e = ½ Σ cot β over the edge's non-degenerate faces, β_k = (π + α_k − α_i − α_j)/2 opposite the edge.
Eigen::VectorXd weights(const FlowMesh& m, const FaceTerms& terms) {
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m.tri.nEdges());
  for (int f = 0; f < m.tri.nFaces(); ++f) {
    if (terms.degenerate[f]) continue;
    for (int k = 0; k < 3; ++k) w[oppositeEdge(m.tri, f, k)] += halfCotangentOpposite(terms.angles.col(f), k);
  }
  return w;
}

/// E(u) = Σ_i Θ_i u_i + Σ_T f_T (docs/math.md "Hyperbolic lengths").
double energyAt(const FlowMesh& m, const FaceTerms& terms, const Eigen::VectorXd& u) {
  double energy = 0;
  for (int v = 0; v < m.tri.nVertices(); ++v) energy += targetAngle(m, v) * u[v];
  for (int f = 0; f < m.tri.nFaces(); ++f) energy += faceEnergy(m, terms.angles.col(f), f, u);
  return energy;
}

/// duᵀ H du = Σ_e w_e [(du_i − du_j)² + tanh²(l̃_e/2)(du_i + du_j)²]. The triangulation is fixed, so the sparsity
/// pattern is built once and each Newton step only rewrites the values (slot: the 4 value positions of each edge).
class HessianAssembler {
 public:
  explicit HessianAssembler(const IntrinsicTriangulation& tri) : tri_(tri) {
    const int nV = tri.nVertices(), nE = tri.nEdges();
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(4 * static_cast<std::size_t>(nE) + nV);
    for (int v = 0; v < nV; ++v) t.emplace_back(v, v, 0.0);
    for (int e = 0; e < nE; ++e) {
      const int h = tri.edgeHalfedge(e);
      const int i = tri.tailVertex(h), j = tri.tipVertex(h);
      t.emplace_back(i, j, 0.0);
      t.emplace_back(j, i, 0.0);
    }
    H_.resize(nV, nV);
    H_.setFromTriplets(t.begin(), t.end());
    slot_.resize(4 * static_cast<std::size_t>(nE));
    const double* base = H_.valuePtr();
    for (int e = 0; e < nE; ++e) {
      const int h = tri.edgeHalfedge(e);
      const int i = tri.tailVertex(h), j = tri.tipVertex(h);
      slot_[4 * e] = static_cast<int>(&H_.coeffRef(i, i) - base);
      slot_[4 * e + 1] = static_cast<int>(&H_.coeffRef(j, j) - base);
      slot_[4 * e + 2] = static_cast<int>(&H_.coeffRef(i, j) - base);
      slot_[4 * e + 3] = static_cast<int>(&H_.coeffRef(j, i) - base);
    }
  }
  const Eigen::SparseMatrix<double>& operator()(const FaceTerms& terms, const Eigen::VectorXd& weight) {
    double* value = H_.valuePtr();
    std::fill(value, value + H_.nonZeros(), 0.0);
    for (int e = 0; e < tri_.nEdges(); ++e) {
      const double s = terms.ell[e], tanh2 = s * s / (1 + s * s), w = weight[e];
      value[slot_[4 * e]] += w * (1 + tanh2);
      value[slot_[4 * e + 1]] += w * (1 + tanh2);
      value[slot_[4 * e + 2]] += w * (tanh2 - 1);
      value[slot_[4 * e + 3]] += w * (tanh2 - 1);
    }
    return H_;
  }

 private:
  const IntrinsicTriangulation& tri_;
  Eigen::SparseMatrix<double> H_;
  std::vector<int> slot_;
};

}  // namespace

HyperbolicEnergy hyperbolicEnergy(const IntrinsicTriangulation& tri, const Eigen::VectorXd& u) {
  const FlowMesh m = flowMesh(tri);
  FaceTerms terms = faceTerms(m, u);
  HyperbolicEnergy out;
  out.energy = energyAt(m, terms, u);
  out.hessian = HessianAssembler(tri)(terms, weights(m, terms));
  out.gradient = std::move(terms.gradient);
  out.area = terms.area;
  out.degenerateTriangles = terms.degenerateTriangles;
  return out;
}

std::vector<double> hyperbolicLoopLengths(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths,
                                          const Eigen::VectorXd& u) {
  // The boundary edges of the flow's triangulation are the mesh's (they never flip); the same operations as
  // IntrinsicTriangulation::lengths and hyperbolicLengths, so the values equal HyperbolicMetricResult::lengths.
  const Eigen::VectorXd scale = (0.5 * u.array()).exp();
  const int nB = mesh.nHalfedges() - mesh.nInteriorHalfedges();
  Eigen::VectorXd ell(nB);
  for (int k = 0; k < nB; ++k) {
    const int ih = mesh.twin(mesh.nInteriorHalfedges() + k);
    ell[k] = scale[mesh.tailVertex(ih)] * scale[mesh.tipVertex(ih)] * lengths[mesh.edge(ih)];
  }
  const Eigen::VectorXd lt = (2 * ell.array().asinh()).matrix();
  std::vector<double> loopLengths(mesh.boundaryLoops().size(), 0.0);
  for (int k = 0; k < nB; ++k)
    loopLengths[mesh.boundaryLoopOf(mesh.tailVertex(mesh.twin(mesh.nInteriorHalfedges() + k)))] += lt[k];
  return loopLengths;
}

namespace {

/// \throw TopologyError / InvalidInputError as documented at hyperbolicMetric.
void checkHyperbolicInput(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths) {
  const int nLoops = static_cast<int>(mesh.boundaryLoops().size());
  const int chi = mesh.eulerCharacteristic();
  if (mesh.nComponents() != 1 || nLoops == 0 || chi >= 0 || (2 - chi - nLoops) % 2 != 0)
    throw TopologyError("hyperbolic boundary lengths need one connected bordered surface with Euler characteristic < 0; "
                        "this one has " + std::to_string(nLoops) + " boundary loops and chi " + std::to_string(chi) +
                        (nLoops == 2 && chi == 0 ? " (an annulus: use its module r, L = 2π²/ln(1/r))" : ""));
  if (lengths.size() != mesh.nEdges() || !lengths.allFinite() || lengths.minCoeff() <= 0)
    throw InvalidInputError("hyperbolic flow: need one positive finite length per edge");
}

/// The start: options.initialU if it fits, else the scale-free constant. Small hyperbolic triangles have
/// l̃ ≈ 2ℓe^u, so a constant u0 with 4 e^{2u0} · Euclidean area = −2πχ (Gauss–Bonnet) starts near the right size;
/// rescaling the input only shifts u0.
Eigen::VectorXd startMetric(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, const HyperbolicFlowOptions& options) {
  if (options.initialU.size() == mesh.nVertices() && options.initialU.allFinite()) return options.initialU;
  const int chi = mesh.eulerCharacteristic();
  double euclideanArea = 0;
  for (int f = 0; f < mesh.nFaces(); ++f)
    euclideanArea += triangleArea(lengths[mesh.edge(3 * f)], lengths[mesh.edge(3 * f + 1)], lengths[mesh.edge(3 * f + 2)]);
  return Eigen::VectorXd::Constant(
      mesh.nVertices(), 0.5 * std::log(-2 * std::numbers::pi * chi / (4 * std::max(euclideanArea, 1e-300))));
}

double maxAngleError(const FaceTerms& ev, const Eigen::VectorXd& x) {
  return ev.gradient.allFinite() && x.allFinite() ? ev.gradient.cwiseAbs().maxCoeff()
                                                  : std::numeric_limits<double>::infinity();
}

/// Factors the Hessian. Its convex energy makes it positive definite, but near-degenerate triangles (cot β → ±∞ in
/// cancelling pairs) can make the rounded matrix indefinite: then a growing diagonal shift (Levenberg) is added,
/// which keeps a descent direction for the Armijo search. `relativeShift` (shift / max |diagonal|) is where the
/// ladder starts and returns the shift that factored: the indefinite triangles stay for the rest of the solve (on
/// the bunny every step after the fifth fails unshifted and factors at the first shift), so later steps start there
/// instead of repeating the failing factorization.
void factorizeHessian(SparseCholesky& cholesky, const Eigen::SparseMatrix<double>& hessian, double& relativeShift,
                      HyperbolicFlowStats& stats) {
  if (!cholesky.analyzed()) cholesky.analyzePattern(hessian);  // fixed triangulation: one pattern
  const double diagScale = std::max(hessian.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  double shift = relativeShift * diagScale;
  for (;;) {
    try {
      ++stats.factorizations;
      if (shift == 0) {
        cholesky.factorize(hessian);
      } else {
        Eigen::SparseMatrix<double> shifted = hessian;
        for (int v = 0; v < shifted.rows(); ++v) shifted.coeffRef(v, v) += shift;
        cholesky.factorize(shifted);
      }
      relativeShift = shift / diagScale;
      return;
    } catch (const NumericalError&) {
      shift = shift == 0 ? kFirstRelativeShift * diagScale : 10 * shift;
      ++stats.hessianShifts;
      if (shift > diagScale) throw NumericalError("hyperbolic flow: the Newton system stays indefinite");
    }
  }
}

/// Newton on E restricted to a few vertices, the others fixed (nonlinear elimination). After a few global steps the
/// angle error of a scan often sits at the corners of one or two near-degenerate triangles: their Hessian weights
/// jump between ~1/√ε and 0 as they enter and leave the convex extension, so global Newton steps (a factorization
/// each) cycle around that kink for 4–7 steps while every other vertex has converged. This solves that small
/// convex problem directly, from the faces around those vertices only.
class LocalCorrection {
 public:
  explicit LocalCorrection(const FlowMesh& m) : m_(m), local_(m.tri.nVertices(), -1) {
    const IntrinsicTriangulation& tri = m.tri;
    facesStart_.assign(tri.nVertices() + 1, 0);
    for (int h = 0; h < tri.nHalfedges(); ++h) ++facesStart_[tri.tailVertex(h) + 1];
    for (int v = 0; v < tri.nVertices(); ++v) facesStart_[v + 1] += facesStart_[v];
    faces_.resize(tri.nHalfedges());
    std::vector<int> next(facesStart_.begin(), facesStart_.end() - 1);
    for (int h = 0; h < tri.nHalfedges(); ++h) faces_[next[tri.tailVertex(h)]++] = h / 3;
  }

  /// Newton with Armijo backtracking on E(u) over `vertices` until their largest angle error is at most `tolerance`
  /// (or 30 steps); u changes at those vertices only. Returns whether it reached the tolerance.
  bool solve(const std::vector<int>& vertices, Eigen::VectorXd& u, double tolerance) {
    const int n = static_cast<int>(vertices.size());
    for (int i = 0; i < n; ++i) local_[vertices[i]] = i;
    std::vector<int> faces;
    for (int v : vertices) faces.insert(faces.end(), faces_.begin() + facesStart_[v], faces_.begin() + facesStart_[v + 1]);
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    bool reached = false;
    Local at = evaluate(vertices, faces, u);
    for (int step = 0; step < 30 && !reached; ++step) {
      if (at.gradient.cwiseAbs().maxCoeff() <= tolerance) { reached = true; break; }
      Eigen::VectorXd d = -at.hessian.ldlt().solve(at.gradient);
      if (!d.allFinite() || at.gradient.dot(d) >= 0) d = -at.gradient;  // singular (all faces degenerate): descent
      double alpha = std::min(1.0, kMaxStep / std::max(d.cwiseAbs().maxCoeff(), 1e-300));
      bool accepted = false;
      for (int ls = 0; ls < 40 && !accepted; ++ls, alpha *= 0.5) {
        Eigen::VectorXd trial = u;
        for (int i = 0; i < n; ++i) trial[vertices[i]] += alpha * d[i];
        Local next = evaluate(vertices, faces, trial);
        if (next.energy <= at.energy + 1e-4 * alpha * at.gradient.dot(d) ||
            next.gradient.squaredNorm() <= (1 - 1e-4 * alpha) * at.gradient.squaredNorm()) {
          u = std::move(trial);
          at = std::move(next);
          accepted = true;
        }
      }
      if (!accepted) break;
    }
    for (int v : vertices) local_[v] = -1;
    return reached;
  }

 private:
  struct Local {
    double energy = 0;
    Eigen::VectorXd gradient;
    Eigen::MatrixXd hessian;
  };

  /// E up to terms independent of the vertices, its gradient and Hessian in them.
  Local evaluate(const std::vector<int>& vertices, const std::vector<int>& faces, const Eigen::VectorXd& u) const {
    const IntrinsicTriangulation& tri = m_.tri;
    const int n = static_cast<int>(vertices.size());
    Local out{0, Eigen::VectorXd(n), Eigen::MatrixXd::Zero(n, n)};
    for (int i = 0; i < n; ++i) {
      out.gradient[i] = targetAngle(m_, vertices[i]);
      out.energy += out.gradient[i] * u[vertices[i]];
    }
    Eigen::VectorXd lt(tri.nEdges());  // only the entries of these faces' edges are set and read
    for (int f : faces)
      for (int k = 0; k < 3; ++k) {
        const int h = 3 * f + k;
        lt[tri.edge(h)] =
            2 * std::asinh(std::exp(0.5 * u[tri.tailVertex(h)]) * std::exp(0.5 * u[tri.tipVertex(h)]) * tri.referenceLength(tri.edge(h)));
      }
    for (int f : faces) {
      bool degenerate = false;
      const Eigen::Vector4d angles = faceAngles(tri, lt, f, degenerate);
      out.energy += faceEnergy(m_, angles, f, u);
      for (int k = 0; k < 3; ++k) {
        const int i = local_[tri.tailVertex(3 * f + k)];
        if (i >= 0) out.gradient[i] -= angles[k];
        if (degenerate) continue;
        // The edge opposite corner k, from tip(3f+k) to tail(3f+(k+2)%3): its term of duᵀ H du (HessianAssembler).
        const int a = local_[tri.tipVertex(3 * f + k)], b = local_[tri.tailVertex(3 * f + (k + 2) % 3)];
        const double s = std::sinh(0.5 * lt[oppositeEdge(tri, f, k)]), tanh2 = s * s / (1 + s * s);
        const double w = halfCotangentOpposite(angles, k);
        if (a >= 0) out.hessian(a, a) += w * (1 + tanh2);
        if (b >= 0) out.hessian(b, b) += w * (1 + tanh2);
        if (a >= 0 && b >= 0) {
          out.hessian(a, b) += w * (tanh2 - 1);
          out.hessian(b, a) += w * (tanh2 - 1);
        }
      }
    }
    return out;
  }

  const FlowMesh& m_;
  std::vector<int> facesStart_, faces_;  ///< faces around each vertex (one per corner)
  std::vector<int> local_;               ///< vertex → its index in the current solve, or −1
};

/// A boundary vertex with a single face (an ear): its two edges are boundary edges, the third is opposite it.
struct Ear {
  int vertex, first, second;  ///< the ear and the other two corners of its face
  int firstEdge, secondEdge, oppositeEdge;
};

std::vector<Ear> earsOf(const IntrinsicTriangulation& tri) {
  std::vector<int> corners(tri.nVertices(), 0);
  for (int h = 0; h < tri.nHalfedges(); ++h) ++corners[tri.tailVertex(h)];
  std::vector<Ear> ears;
  for (int h = 0; h < tri.nHalfedges(); ++h) {
    const int i = tri.tailVertex(h);
    if (corners[i] != 1 || tri.twin(h) >= 0) continue;
    const int f = h / 3, k = h % 3;
    const int toFirst = h, opposite = 3 * f + (k + 1) % 3, fromSecond = 3 * f + (k + 2) % 3;
    if (tri.twin(fromSecond) >= 0) continue;
    ears.push_back({i, tri.tipVertex(toFirst), tri.tailVertex(fromSecond), tri.edge(toFirst), tri.edge(fromSecond),
                    tri.edge(opposite)});
  }
  return ears;
}

/// Puts every flat ear on the edge of its flat region. While an ear's face has l̃_jk ≥ l̃_ij + l̃_ik (the convex
/// extension, angle π at the ear i), E does not depend on u_i below the value where equality holds: each such u_i is a
/// minimiser, and where Newton leaves it decides l̃_ij + l̃_ik, part of the loop's length. At equality the face is a
/// hyperbolic triangle collapsed onto its side jk (the ear on that geodesic), the one of these metrics that is a
/// metric, and the loop counts l̃_jk: lengths that depend on the unique minimiser of the other u only. With
/// t = e^{u_i/2}, 2 asinh(A t) + 2 asinh(B t) − l̃_jk is increasing and concave in t, so Newton from the flat side
/// approaches the equality monotonically from below; u_i stays on the flat side (to rounding, the face would have
/// angles O(√ε) at j and k).
void settleFlatEars(const IntrinsicTriangulation& tri, const std::vector<Ear>& ears, Eigen::VectorXd& u) {
  for (const Ear& ear : ears) {
    const double opposite = 2 * std::asinh(tri.length(ear.oppositeEdge, u));
    const double A = tri.referenceLength(ear.firstEdge) * std::exp(0.5 * u[ear.first]);
    const double B = tri.referenceLength(ear.secondEdge) * std::exp(0.5 * u[ear.second]);
    double t = std::exp(0.5 * u[ear.vertex]);
    auto excess = [&](double x) { return 2 * std::asinh(A * x) + 2 * std::asinh(B * x) - opposite; };
    if (!(excess(t) <= 0)) continue;  // a hyperbolic triangle: u_i is determined
    double above = std::numeric_limits<double>::infinity();  // a t with excess > 0, once one is known
    for (int iteration = 0; iteration < 100 && t < above; ++iteration) {
      const double slope = 2 * A / std::sqrt(1 + A * A * t * t) + 2 * B / std::sqrt(1 + B * B * t * t);
      double next = std::isfinite(above) ? 0.5 * (t + above) : t - excess(t) / slope;
      if (!(next > t && next < above)) break;  // t and above adjacent doubles: equality to rounding
      (excess(next) <= 0 ? t : above) = next;  // Newton overshoots only by rounding; then bisection
    }
    u[ear.vertex] = 2 * std::log(t);
  }
}

/// The Newton iterate: u, its face terms and angle error.
struct HyperbolicIterate {
  Eigen::VectorXd u;
  FaceTerms terms;
  double error = 0;
};

/// Vertices whose angle error exceeds kLocalFraction of the largest, if there are at most kLocalVertices of them
/// (else none): where a local correction (LocalCorrection) is worth trying.
constexpr double kLocalFraction = 0.1;
constexpr std::size_t kLocalVertices = 64;
std::vector<int> fewWorstVertices(const FaceTerms& terms, double error) {
  std::vector<int> worst;
  for (int v = 0; v < terms.gradient.size() && worst.size() <= kLocalVertices; ++v)
    if (std::abs(terms.gradient[v]) > kLocalFraction * error) worst.push_back(v);
  if (worst.size() > kLocalVertices) worst.clear();
  return worst;
}

/// After an accepted Newton step: if the angle error sits at a few vertices, solve for them with the others fixed.
void correctFewVertices(const FlowMesh& flow, LocalCorrection& local, HyperbolicIterate& it, double angleTolerance,
                        HyperbolicFlowStats& stats) {
  if (it.error <= angleTolerance) return;
  const std::vector<int> worst = fewWorstVertices(it.terms, it.error);
  if (worst.empty()) return;
  local.solve(worst, it.u, kLocalTolerance * angleTolerance);
  ++stats.localCorrections;
  it.terms = faceTerms(flow, it.u);
  it.error = maxAngleError(it.terms, it.u);
}

/// Backtracking along d from `it` (step bounded by kMaxStep); on success `it` and `alpha` are the accepted step.
/// The energy is evaluated only where the test needs it (energyAt).
bool lineSearch(const FlowMesh& flow, HyperbolicIterate& it, const Eigen::VectorXd& d, double& alpha,
                HyperbolicFlowStats& stats, LocalCorrection& local, double tolerance) {
  auto energyOf = [&](FaceTerms& terms, const Eigen::VectorXd& x) {
    if (std::isnan(terms.energy)) terms.energy = energyAt(flow, terms, x);
    return terms.energy;
  };
  const double slope = it.terms.gradient.dot(d);  // < 0: a descent direction
  alpha = std::min(1.0, kMaxStep / std::max(d.cwiseAbs().maxCoeff(), 1e-300));
  for (int ls = 0; ls < 50; ++ls) {
    Eigen::VectorXd trial = it.u + alpha * d;
    FaceTerms evTrial = faceTerms(flow, trial);
    double trialError = maxAngleError(evTrial, trial);
    // Armijo on E. Near the solution the decrease of E falls below the rounding of E itself (a sum of ~#V
    // terms of size 2π|u|), so a step that lowers |∇E| by the same sufficient fraction is accepted as well
    // (tested first: it needs no energy).
    auto accepted = [&] {
      const bool finite = std::isfinite(trialError);
      const bool gradientDecrease =
          finite && evTrial.gradient.squaredNorm() <= (1 - 1e-4 * alpha) * it.terms.gradient.squaredNorm();
      return gradientDecrease || (finite && energyOf(evTrial, trial) <= energyOf(it.terms, it.u) + 1e-4 * alpha * slope);
    };
    bool ok = accepted();
    if (!ok && ls == 0 && alpha == 1 && std::isfinite(trialError)) {
      // The full Newton step, rejected: if that is the doing of a few vertices (a triangle crossing into or out of
      // the convex extension), correct them locally and judge the corrected point (nonlinear elimination).
      const std::vector<int> worst = fewWorstVertices(evTrial, trialError);
      if (!worst.empty()) {
        local.solve(worst, trial, tolerance);
        ++stats.localCorrections;
        evTrial = faceTerms(flow, trial);
        trialError = maxAngleError(evTrial, trial);
        ok = accepted();
      }
    }
    if (ok) {
      it.u = std::move(trial);
      it.terms = std::move(evTrial);
      it.error = trialError;
      return true;
    }
    alpha *= 0.5;
    ++stats.lineSearchHalvings;
  }
  return false;
}

}  // namespace

HyperbolicMetricResult hyperbolicMetric(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths,
                                        const HyperbolicFlowOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  checkHyperbolicInput(mesh, lengths);
  IntrinsicTriangulation tri(mesh, lengths);
  if (options.intrinsicDelaunayStart) tri.makeDelaunayIsometric();  // boundary edges never flip: loop ids stay valid
  HyperbolicFlowStats stats;
  configureSolverThreads();
  const FlowMesh flow = flowMesh(tri);
  const std::vector<Ear> ears = earsOf(tri);
  HyperbolicIterate it{startMetric(mesh, lengths, options), {}, 0};
  it.terms = faceTerms(flow, it.u);
  it.error = maxAngleError(it.terms, it.u);
  if (!std::isfinite(it.error)) throw NumericalError("hyperbolic flow: the start metric is not finite");
  HessianAssembler assembleHessian(tri);
  LocalCorrection local(flow);
  SparseCholesky cholesky;
  auto stalled = [&] {
    return NumericalError("hyperbolic flow stalled after " + std::to_string(stats.newtonSteps) +
                          " Newton steps (angle error " + fmt(it.error) + ")");
  };
  int tinySteps = 0;
  double relativeShift = options.initialRelativeShift;  // the shift that factored the last Hessian (factorizeHessian)
  while (it.error > options.angleTolerance) {
    if (stats.newtonSteps >= options.maxNewtonSteps)
      throw NumericalError("hyperbolic flow did not converge in " + std::to_string(options.maxNewtonSteps) +
                           " Newton steps (angle error " + fmt(it.error) + ")");
    factorizeHessian(cholesky, assembleHessian(it.terms, weights(flow, it.terms)), relativeShift, stats);
    const Eigen::VectorXd d = -cholesky.solve(it.terms.gradient);
    double alpha = 0;
    if (!lineSearch(flow, it, d, alpha, stats, local, kLocalTolerance * options.angleTolerance)) {
      if (it.error <= 1e3 * options.angleTolerance) break;  // rounding floor just above a tight tolerance
      throw stalled();
    }
    ++stats.newtonSteps;
    // Crawling (tiny accepted steps): near-degenerate triangles of the fixed triangulation; fail fast.
    tinySteps = alpha < 1e-6 ? tinySteps + 1 : 0;
    if (tinySteps >= 5) throw stalled();
    if (options.log)
      options.log("hyperbolic newton step " + std::to_string(stats.newtonSteps) + ": angle error " + fmt(it.error) +
                  ", step " + fmt(alpha));
    correctFewVertices(flow, local, it, options.angleTolerance, stats);
    if (options.acceptEarly && it.error > options.angleTolerance) {
      Eigen::VectorXd settled = it.u;
      settleFlatEars(tri, ears, settled);
      if (options.acceptEarly(settled, it.error)) {
        stats.stoppedEarly = true;
        break;
      }
    }
  }
  settleFlatEars(tri, ears, it.u);  // the face terms are unchanged: a flat ear's face stays in the convex extension

  HyperbolicMetricResult result{it.u, tri, hyperbolicLengths(tri, it.u), hyperbolicLoopLengths(mesh, lengths, it.u),
                                it.terms.area, 0, stats};
  for (int v = 0; v < tri.nVertices(); ++v)
    if (flow.isBoundary[v])
      result.maxGeodesicCurvature = std::max(result.maxGeodesicCurvature, std::abs(it.terms.gradient[v]));
  result.stats.degenerateTriangles = it.terms.degenerateTriangles;
  result.stats.finalAngleError = it.error;
  result.stats.relativeShift = relativeShift;
  result.stats.seconds = secondsSince(t0);
  return result;
}

}  // namespace conformod
