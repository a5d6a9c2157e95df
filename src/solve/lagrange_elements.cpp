#include "conformod/solve/lagrange_elements.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/solve/solver_tuning.h"
#include "outward_interval.h"

namespace conformod {
namespace {

/// The per-face form of lagrange_elements.h: for halfedge k, q_k = (cSq·Σ_i δ_i² + cSum·(Σ_i δ_i)²) / den with
/// δ = D_k u_local (rows × local nodes); all coefficients are small integers, exact in floating point.
struct LocalForm {
  int nodes = 3, rows = 1;
  double cSq = 1, cSum = 0, den = 2;
  std::array<std::array<std::array<double, 6>, 3>, 3> D{};  // [k][row][node]
};

const LocalForm& localForm(int order) {
  static const LocalForm p1 = [] {
    LocalForm f;
    for (int k = 0; k < 3; ++k) f.D[k][0][k] = 1, f.D[k][0][(k + 1) % 3] = -1;
    return f;
  }();
  static const LocalForm p2 = [] {
    LocalForm f;
    f.nodes = 6, f.rows = 3, f.cSum = 1, f.den = 24;
    for (int k = 0; k < 3; ++k) {
      const int a = k, b = (k + 1) % 3;
      const int ab = 3 + k, bc = 3 + (k + 1) % 3, ca = 3 + (k + 2) % 3;
      auto& D = f.D[k];
      D[0][a] = 3, D[0][b] = 1, D[0][ab] = -4;             // δ_a
      D[1][a] = -1, D[1][b] = -3, D[1][ab] = 4;            // δ_b
      D[2][a] = -1, D[2][b] = 1, D[2][ca] = 4, D[2][bc] = -4;  // δ_c
    }
    return f;
  }();
  if (order == 1) return p1;
  if (order == 2) return p2;
  throw InvalidRequestError("finite-element order " + std::to_string(order) + " is not supported (1 or 2)");
}

/// M_k[p][q]: the matrix of q_k, so that K_T = Σ_k cot θ_k M_k.
using LocalMatrix = std::array<std::array<double, 6>, 6>;
std::array<LocalMatrix, 3> localMatrices(const LocalForm& form) {
  std::array<LocalMatrix, 3> M{};
  for (int k = 0; k < 3; ++k)
    for (int p = 0; p < form.nodes; ++p)
      for (int q = 0; q < form.nodes; ++q) {
        double sq = 0, sp = 0, sqq = 0;
        for (int i = 0; i < form.rows; ++i) {
          sq += form.D[k][i][p] * form.D[k][i][q];
          sp += form.D[k][i][p];
          sqq += form.D[k][i][q];
        }
        M[k][p][q] = (form.cSq * sq + form.cSum * sp * sqq) / form.den;
      }
  return M;
}

/// Local node values of face f (plus cut shifts).
void localValues(const SurfaceMesh& mesh, int order, int f, const Eigen::VectorXd& u, const CutShifts* shifts,
                 double* out) {
  int dofs[6];
  faceDofs(mesh, order, f, dofs);
  const int n = order == 1 ? 3 : 6;
  for (int i = 0; i < n; ++i) out[i] = u[dofs[i]];
  if (!shifts) return;
  const auto& s = shifts->corner;
  for (int k = 0; k < 3; ++k) {
    out[k] += s[3 * f + k];
    if (order == 2) out[3 + k] += s[3 * f + k] * s[3 * f + (k + 1) % 3];
  }
}

}  // namespace

int lagrangeDofCount(const SurfaceMesh& mesh, int order) {
  (void)localForm(order);
  return order == 1 ? mesh.nVertices() : mesh.nVertices() + mesh.nEdges();
}

void faceDofs(const SurfaceMesh& mesh, int order, int f, int* dofs) {
  for (int k = 0; k < 3; ++k) dofs[k] = mesh.faces()(f, k);
  if (order == 2)
    for (int k = 0; k < 3; ++k) dofs[3 + k] = mesh.nVertices() + mesh.edge(3 * f + k);
}

namespace {

/// The faces of each block dof (ascending), as compressed lists: begin[b]..begin[b + 1] in `faces`.
struct DofFaces {
  std::vector<int> begin, faces;
};

/// blockOf(d): the index of dof d in the block, or −1 outside it.
template <class BlockOf>
DofFaces dofFaces(const SurfaceMesh& mesh, int order, int n, const BlockOf& blockOf) {
  const int nodes = order == 1 ? 3 : 6;
  DofFaces d;
  d.begin.assign(n + 1, 0);
  int dofs[6];
  for (int f = 0; f < mesh.nFaces(); ++f) {
    faceDofs(mesh, order, f, dofs);
    for (int p = 0; p < nodes; ++p)
      if (blockOf(dofs[p]) >= 0) ++d.begin[blockOf(dofs[p]) + 1];
  }
  for (int i = 0; i < n; ++i) d.begin[i + 1] += d.begin[i];
  d.faces.resize(d.begin[n]);
  std::vector<int> fill(d.begin.begin(), d.begin.end() - 1);
  for (int f = 0; f < mesh.nFaces(); ++f) {
    faceDofs(mesh, order, f, dofs);
    for (int p = 0; p < nodes; ++p)
      if (blockOf(dofs[p]) >= 0) d.faces[fill[blockOf(dofs[p])]++] = f;
  }
  return d;
}

/// The principal block of K on the n dofs with blockOf(d) ≥ 0, written column by column into its compressed
/// storage (rows found from the faces of the column's dof, values summed in face order): the matrix is the only
/// mesh-sized allocation, where element triplets took 576 bytes a face, and its sums are those of summing the
/// triplets in face order. With `lowerOnly`, only the rows i ≥ j of column j.
template <class BlockOf>
Eigen::SparseMatrix<double> stiffnessBlock(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order, int n,
                                           const BlockOf& blockOf, bool lowerOnly = false) {
  const LocalForm& form = localForm(order);
  const auto M = localMatrices(form);
  const Eigen::VectorXd cot = cotanOpposite(mesh, lengths);
  const DofFaces incident = dofFaces(mesh, order, n, blockOf);
  Eigen::SparseMatrix<double> K(n, n);
  std::vector<int> stamp(n, -1);  // stamp[i] == j: row i already found in column j
  std::vector<int> rows, position(n);  // position[i]: row i's place in the column being filled
  int dofs[6];
  auto faceBlockDofs = [&](int f) {
    faceDofs(mesh, order, f, dofs);
    for (int p = 0; p < form.nodes; ++p) dofs[p] = blockOf(dofs[p]);
  };
  auto columnRows = [&](int j) {  // the rows of column j, in the order they are found
    rows.clear();
    for (int k = incident.begin[j]; k < incident.begin[j + 1]; ++k) {
      faceBlockDofs(incident.faces[k]);
      for (int q = 0; q < form.nodes; ++q)
        if (dofs[q] >= (lowerOnly ? j : 0) && stamp[dofs[q]] != j) stamp[dofs[q]] = j, rows.push_back(dofs[q]);
    }
  };
  int* outer = K.outerIndexPtr();
  outer[0] = 0;
  for (int j = 0; j < n; ++j) {
    columnRows(j);
    outer[j + 1] = outer[j] + static_cast<int>(rows.size());
  }
  K.resizeNonZeros(outer[n]);
  std::fill(stamp.begin(), stamp.end(), -1);
  for (int j = 0; j < n; ++j) {
    columnRows(j);
    if (rows.size() > static_cast<std::size_t>(n - j) / 16) {  // a hub's column: a scan of the stamps, in order
      const std::size_t count = rows.size();
      rows.clear();
      for (int i = lowerOnly ? j : 0; i < n && rows.size() < count; ++i)
        if (stamp[i] == j) rows.push_back(i);
    } else {
      std::sort(rows.begin(), rows.end());
    }
    int* columnRow = K.innerIndexPtr() + outer[j];
    double* column = K.valuePtr() + outer[j];
    for (std::size_t k = 0; k < rows.size(); ++k) columnRow[k] = rows[k], position[rows[k]] = static_cast<int>(k);
    std::fill(column, column + rows.size(), 0.0);
    for (int k = incident.begin[j]; k < incident.begin[j + 1]; ++k) {
      const int f = incident.faces[k];
      faceBlockDofs(f);
      int p = 0;
      while (dofs[p] != j) ++p;
      for (int q = 0; q < form.nodes; ++q) {
        if (dofs[q] < (lowerOnly ? j : 0)) continue;
        column[position[dofs[q]]] += cot[3 * f] * M[0][q][p] + cot[3 * f + 1] * M[1][q][p] + cot[3 * f + 2] * M[2][q][p];
      }
    }
  }
  return K;
}

}  // namespace

Eigen::SparseMatrix<double> lagrangeStiffness(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order) {
  if (order == 1) return cotanLaplacian(mesh, lengths);
  return stiffnessBlock(mesh, lengths, order, lagrangeDofCount(mesh, order), [](int d) { return d; });
}

double lagrangeLowerNonZeros(const SurfaceMesh& mesh, int order, const std::vector<char>& isFixed) {
  const int n = lagrangeDofCount(mesh, order), nodes = order == 1 ? 3 : 6;
  if (!isFixed.empty() && static_cast<int>(isFixed.size()) != n)
    throw InvalidRequestError("stiffness nonzeros: the fixed flags do not match the dofs");
  auto isFree = [&](int d) { return isFixed.empty() || !isFixed[d]; };
  double count = 0;
  for (int d = 0; d < n; ++d) count += isFree(d) ? 1 : 0;
  int dofs[6];
  for (int f = 0; f < mesh.nFaces(); ++f) {  // every pair of a face's dofs
    faceDofs(mesh, order, f, dofs);
    for (int p = 0; p < nodes; ++p)
      for (int q = p + 1; q < nodes; ++q) count += isFree(dofs[p]) && isFree(dofs[q]) ? 1 : 0;
  }
  for (int e = 0; e < mesh.nEdges(); ++e) {  // less the pairs an interior edge's two faces share: its nodes'
    if (mesh.isBoundaryEdge(e)) continue;
    const int h = mesh.edgeHalfedge(e);
    const int a = mesh.tailVertex(h), b = mesh.tipVertex(h), m = mesh.nVertices() + e;
    count -= isFree(a) && isFree(b) ? 1 : 0;
    if (order == 2) count -= (isFree(a) && isFree(m) ? 1 : 0) + (isFree(b) && isFree(m) ? 1 : 0);
  }
  return count;
}

double lagrangeStiffnessNonZeros(const SurfaceMesh& mesh, int order) {
  return 2 * lagrangeLowerNonZeros(mesh, order) - lagrangeDofCount(mesh, order);
}

Eigen::SparseMatrix<double> lagrangeStiffnessBlock(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                                                   const std::vector<int>& blockOf, int blockSize, bool lowerOnly) {
  if (static_cast<int>(blockOf.size()) != lagrangeDofCount(mesh, order))
    throw InvalidRequestError("stiffness block: the dof map has the wrong size");
  return stiffnessBlock(mesh, lengths, order, blockSize, [&](int d) { return blockOf[d]; }, lowerOnly);
}

std::vector<char> strongEdgeBubbles(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths,
                                    const std::vector<char>& isFixed, double theta) {
  const auto M = localMatrices(localForm(2));
  const int nV = mesh.nVertices();
  const Eigen::VectorXd diagonal = lagrangeStiffnessDiagonal(mesh, lengths, 2);
  std::vector<char> strong(mesh.nEdges(), 0);
  int dofs[6];
  double cot[3];
  for (int f = 0; f < mesh.nFaces(); ++f) {
    faceDofs(mesh, 2, f, dofs);
    faceCotangents(mesh, lengths, f, cot);
    for (int p = 3; p < 6; ++p)
      for (int q = p + 1; q < 6; ++q) {  // two edges share only this face: its entry is K's
        if (isFixed[dofs[p]] || isFixed[dofs[q]]) continue;
        const double k = cot[0] * M[0][p][q] + cot[1] * M[1][p][q] + cot[2] * M[2][p][q];
        if (std::abs(k) >= theta * std::sqrt(diagonal[dofs[p]] * diagonal[dofs[q]]))
          strong[dofs[p] - nV] = strong[dofs[q] - nV] = 1;
      }
  }
  return strong;
}

void applyLagrangeStiffness(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order, const Eigen::VectorXd& x,
                            Eigen::VectorXd& y) {
  const LocalForm& form = localForm(order);
  static const auto M1 = localMatrices(localForm(1)), M2 = localMatrices(localForm(2));
  const auto& M = order == 1 ? M1 : M2;
  y.setZero(lagrangeDofCount(mesh, order));
  int dofs[6];
  double xl[6];
  for (int f = 0; f < mesh.nFaces(); ++f) {
    faceDofs(mesh, order, f, dofs);
    for (int p = 0; p < form.nodes; ++p) xl[p] = x[dofs[p]];
    double cot[3];
    faceCotangents(mesh, lengths, f, cot);
    const double c0 = cot[0], c1 = cot[1], c2 = cot[2];
    for (int p = 0; p < form.nodes; ++p) {
      double sum = 0;
      for (int q = 0; q < form.nodes; ++q) sum += (c0 * M[0][p][q] + c1 * M[1][p][q] + c2 * M[2][p][q]) * xl[q];
      y[dofs[p]] += sum;
    }
  }
}

Eigen::VectorXd lagrangeStiffnessDiagonal(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order) {
  const LocalForm& form = localForm(order);
  const auto M = localMatrices(form);
  Eigen::VectorXd d = Eigen::VectorXd::Zero(lagrangeDofCount(mesh, order));
  int dofs[6];
  double cot[3];
  for (int f = 0; f < mesh.nFaces(); ++f) {
    faceDofs(mesh, order, f, dofs);
    faceCotangents(mesh, lengths, f, cot);
    for (int p = 0; p < form.nodes; ++p)
      d[dofs[p]] += cot[0] * M[0][p][p] + cot[1] * M[1][p][p] + cot[2] * M[2][p][p];
  }
  return d;
}

Eigen::VectorXd cutShiftLoad(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order, const CutShifts& shifts) {
  const LocalForm& form = localForm(order);
  const auto M = localMatrices(form);
  const Eigen::VectorXd cot = cotanOpposite(mesh, lengths);
  Eigen::VectorXd c = Eigen::VectorXd::Zero(lagrangeDofCount(mesh, order));
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(c.size());
  int dofs[6];
  double sigma[6];
  for (int f = 0; f < mesh.nFaces(); ++f) {
    if (!shifts.corner[3 * f] && !shifts.corner[3 * f + 1] && !shifts.corner[3 * f + 2]) continue;
    faceDofs(mesh, order, f, dofs);
    localValues(mesh, order, f, zero, &shifts, sigma);
    for (int p = 0; p < form.nodes; ++p)
      for (int q = 0; q < form.nodes; ++q)
        c[dofs[p]] += (cot[3 * f] * M[0][p][q] + cot[3 * f + 1] * M[1][p][q] + cot[3 * f + 2] * M[2][p][q]) * sigma[q];
  }
  return c;
}

namespace {

using outward::Iv;
using IvVec = std::array<Iv, 3>;

/// Enclosures of the cotangents of face f's angles opposite its halfedges, cot[k] at corner k+2 (docs in
/// lagrange_elements.h): false when the corners are exactly collinear (no area, no energy); cot = [−inf, inf] when
/// the area may vanish.
bool faceCotangentEnclosures(const SurfaceMesh& mesh, const Eigen::MatrixX3d& V, const ExactSurface* exact, int f,
                             std::array<Iv, 3>& cot) {
  // Edge vectors between the face's corners: with `exact`, from the input face's own edge vectors E_j = X_j − X_0
  // and the corners' barycentric differences (x_b − x_a = Σ_{j=1,2} (β_bj − β_aj) E_j), so that their rounding is
  // relative to the refined face's size, not to the coordinates'.
  std::array<IvVec, 3> corner{}, inputEdge{};
  const std::array<double, 9>* bary = nullptr;
  if (exact) {
    const int parent = exact->origin->face[f];
    bary = &exact->origin->bary[f];
    for (int j = 1; j < 3; ++j)
      for (int d = 0; d < 3; ++d)
        inputEdge[j][d] = outward::point((*exact->V)((*exact->F)(parent, j), d)) -
                          outward::point((*exact->V)((*exact->F)(parent, 0), d));
  } else {
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) corner[k][d] = outward::point(V(mesh.faces()(f, k), d));
  }
  auto edgeVector = [&](int from, int to) {
    IvVec e;
    if (!bary) {
      for (int d = 0; d < 3; ++d) e[d] = corner[to][d] - corner[from][d];
      return e;
    }
    const Iv c1 = outward::point((*bary)[3 * to + 1]) - outward::point((*bary)[3 * from + 1]);
    const Iv c2 = outward::point((*bary)[3 * to + 2]) - outward::point((*bary)[3 * from + 2]);
    for (int d = 0; d < 3; ++d) e[d] = c1 * inputEdge[1][d] + c2 * inputEdge[2][d];
    return e;
  };
  // side[i] = x_{i+1} − x_i; the edges from corner c = k+2 to k and to k+1 are side[c] and −side[k+1] (negating an
  // interval is exact, and fl(a − b) = −fl(b − a)).
  const std::array<IvVec, 3> side{edgeVector(0, 1), edgeVector(1, 2), edgeVector(2, 0)};
  for (int k = 0; k < 3; ++k) {
    // cot of the angle at corner c = k+2, between the edges to a = k and b = k+1: (p·q)/|p×q|.
    const IvVec& p = side[(k + 2) % 3];
    const IvVec& s = side[(k + 1) % 3];
    const IvVec q{Iv{-s[0].hi, -s[0].lo}, Iv{-s[1].hi, -s[1].lo}, Iv{-s[2].hi, -s[2].lo}};
    const Iv dot = p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
    const Iv crossSq = square(p[1] * q[2] - p[2] * q[1]) + square(p[2] * q[0] - p[0] * q[2]) +
                       square(p[0] * q[1] - p[1] * q[0]);
    if (crossSq.hi == 0) return false;  // exactly collinear corners
    if (!(crossSq.lo > 0)) {  // the area may vanish: the cotangent is unbounded
      cot.fill({-INFINITY, INFINITY});
      return true;
    }
    cot[k] = dot / outward::sqrt(crossSq);
  }
  return true;
}

/// Faces from which the enclosure's blocks are summed on several threads (each block the same sum as on one).
constexpr int kParallelEnclosureFaces = 1 << 16;

/// Enclosure of ∫_T |∇u|² = Σ_k cot θ_k q_k(u) from the face's cotangent enclosures and node values.
Iv faceEnergyEnclosure(const LocalForm& form, const std::array<Iv, 3>& cot, const double* values, bool refined) {
  if (!std::isfinite(cot[0].lo)) return {-INFINITY, INFINITY};
  // The forms see only differences of node values (each row of D sums to 0). On a refined surface they are taken
  // relative to corner 0's value, so that their rounding is relative to the differences, not to the values.
  Iv shifted[6];
  for (int j = 0; j < form.nodes; ++j)
    shifted[j] = refined ? outward::point(values[j]) - outward::point(values[0]) : outward::point(values[j]);
  Iv face{0, 0};
  for (int k = 0; k < 3; ++k) {
    Iv sumSq{0, 0}, sum{0, 0};
    for (int i = 0; i < form.rows; ++i) {
      Iv delta{0, 0};
      for (int j = 0; j < form.nodes; ++j)
        if (form.D[k][i][j] != 0) delta = delta + form.D[k][i][j] * shifted[j];
      sumSq = sumSq + square(delta);
      sum = sum + delta;
    }
    const Iv qk = (form.cSq * sumSq + form.cSum * square(sum)) / outward::point(form.den);
    face = face + cot[k] * qk;
  }
  return face;
}

}  // namespace

std::vector<Interval> dirichletEnergyEnclosures(const SurfaceMesh& mesh, const Eigen::MatrixX3d& V, int order,
                                                const std::vector<const Eigen::VectorXd*>& functions,
                                                const CutShifts* shifts, const ExactSurface* exact) {
  const LocalForm& form = localForm(order);
  for (const Eigen::VectorXd* u : functions)
    if (u->size() != lagrangeDofCount(mesh, order))
      throw InvalidRequestError("energy enclosure: the function has the wrong number of dofs");
  if (exact && exact->origin->face.empty()) exact = nullptr;  // the identity: the mesh is the exact surface
  // Sum in blocks, then the block sums (below): the outward widening grows with the block size plus the block count
  // (or its logarithm) instead of with #F. The last block holds the remaining faces (possibly none).
  constexpr int kBlock = 1024;
  const std::size_t n = functions.size();
  const int nF = mesh.nFaces(), nBlocks = nF / kBlock + 1;
  std::vector<Iv> blocks(static_cast<std::size_t>(nBlocks) * n, Iv{0, 0});
  auto sumBlocks = [&](int first, int last) {
    double values[6];
    std::array<Iv, 3> cot;
    for (int b = first; b < last; ++b)
      for (int f = b * kBlock; f < std::min(nF, (b + 1) * kBlock); ++f) {
        if (!faceCotangentEnclosures(mesh, V, exact, f, cot)) continue;  // no area, no energy
        for (std::size_t m = 0; m < n; ++m) {
          localValues(mesh, order, f, *functions[m], shifts, values);
          Iv& block = blocks[static_cast<std::size_t>(b) * n + m];
          block = block + faceEnergyEnclosure(form, cot, values, exact != nullptr);
        }
      }
  };
  // Blocks on several threads only under the process-wide solver tuning (solver_tuning.h: on in the CLI, off in
  // the library unless a program turns it on); the sums are the same either way.
  const int threads = nF < kParallelEnclosureFaces ? 1 : solverTuningThreads(4);
  std::vector<std::thread> helpers;
  for (int t = 1; t < threads; ++t) helpers.emplace_back(sumBlocks, nBlocks * t / threads, nBlocks * (t + 1) / threads);
  sumBlocks(0, nBlocks / threads);
  for (std::thread& h : helpers) h.join();
  // The block sums: in order on the input surface; on a refined one pairwise, so that the widening grows with the
  // logarithm of the block count, not with the count (the rounding floor of a refine-to bracket then stays that of
  // its first mesh: 2.9e-13 on SC 7+5i, where in order it grew to 1.4e-12 at 10M unknowns).
  std::vector<Interval> result;
  std::vector<Iv> level(nBlocks);
  for (std::size_t m = 0; m < n; ++m) {
    for (int b = 0; b < nBlocks; ++b) level[b] = blocks[static_cast<std::size_t>(b) * n + m];
    Iv total{0, 0};
    if (!exact) {
      for (const Iv& block : level) total = total + block;
    } else {
      for (std::size_t size = level.size(); size > 1; size = (size + 1) / 2)
        for (std::size_t i = 0; i < size / 2 + size % 2; ++i)
          level[i] = 2 * i + 1 < size ? level[2 * i] + level[2 * i + 1] : level[2 * i];
      total = level[0];
    }
    result.push_back({total.lo, total.hi});
  }
  return result;
}

Interval dirichletEnergyEnclosure(const SurfaceMesh& mesh, const Eigen::MatrixX3d& V, int order,
                                  const Eigen::VectorXd& u, const CutShifts* shifts, const ExactSurface* exact) {
  return dirichletEnergyEnclosures(mesh, V, order, {&u}, shifts, exact)[0];
}

void extendDirichletData(const SurfaceMesh& mesh, int order, std::vector<char>& isFixed, Eigen::VectorXd& values) {
  const int nV = mesh.nVertices();
  const int n = lagrangeDofCount(mesh, order);
  if (n == nV) return;
  isFixed.resize(n, 0);
  values.conservativeResize(n);
  values.tail(n - nV).setZero();
  for (int e = 0; e < mesh.nEdges(); ++e) {
    if (!mesh.isBoundaryEdge(e)) continue;
    const int h = mesh.edgeHalfedge(e);
    const int a = mesh.tailVertex(h), b = mesh.tipVertex(h);
    if (isFixed[a] && isFixed[b] && values[a] == values[b]) isFixed[nV + e] = 1, values[nV + e] = values[a];
  }
}

FacePairIntegrals facePairIntegrals(const SurfaceMesh& mesh, const Eigen::VectorXd& l, int order,
                                    const Eigen::VectorXd& a, const Eigen::VectorXd& b, const CutShifts* shiftsA) {
  const int nF = mesh.nFaces();
  FacePairIntegrals r{Eigen::VectorXd::Zero(nF), Eigen::VectorXd::Zero(nF), Eigen::VectorXd::Zero(nF)};
  double ua[6], ub[6];
  for (int f = 0; f < nF; ++f) {
    // Local coordinates: corner 0 at the origin, corner 1 on the x axis, corner 2 above it (counter-clockwise).
    const double l0 = l[mesh.edge(3 * f)], l1 = l[mesh.edge(3 * f + 1)], l2 = l[mesh.edge(3 * f + 2)];
    const double area = triangleArea(l0, l1, l2);
    if (area <= 0) continue;
    const double x2 = (l0 * l0 + l2 * l2 - l1 * l1) / (2 * l0), y2 = 2 * area / l0;
    const Eigen::Vector2d xs[3] = {{0, 0}, {l0, 0}, {x2, y2}};
    Eigen::Vector2d gradLambda[3];
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector2d e = xs[(c + 2) % 3] - xs[(c + 1) % 3];
      gradLambda[c] = Eigen::Vector2d(-e.y(), e.x()) / (2 * area);
    }
    localValues(mesh, order, f, a, shiftsA, ua);
    localValues(mesh, order, f, b, nullptr, ub);
    auto gradient = [&](const double* u, const double* lambda) {
      Eigen::Vector2d g = Eigen::Vector2d::Zero();
      for (int c = 0; c < 3; ++c) {
        double coefficient = u[c];  // ∂u/∂λ_c
        if (order == 2) {
          coefficient = u[c] * (4 * lambda[c] - 1) + 4 * u[3 + c] * lambda[(c + 1) % 3] +
                        4 * u[3 + (c + 2) % 3] * lambda[(c + 2) % 3];
        }
        g += coefficient * gradLambda[c];
      }
      return g;
    };
    for (int k = 0; k < 3; ++k) {  // edge-midpoint rule, exact for the quadratic integrands
      double lambda[3] = {0, 0, 0};
      lambda[k] = lambda[(k + 1) % 3] = 0.5;
      const Eigen::Vector2d ga = gradient(ua, lambda), gb = gradient(ub, lambda);
      r.aa[f] += ga.squaredNorm() * area / 3;
      r.bb[f] += gb.squaredNorm() * area / 3;
      r.ab[f] += ga.dot(Eigen::Vector2d(-gb.y(), gb.x())) * area / 3;
    }
  }
  return r;
}

}  // namespace conformod
