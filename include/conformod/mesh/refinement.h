#pragma once
/// \file refinement.h
/// Refinement that leaves the piecewise-linear surface unchanged: new vertices are edge midpoints, old
/// vertices keep their ids (new ones are appended), faces keep their orientation.

#include <Eigen/Core>
#include <array>
#include <vector>

namespace conformod {

/// Where each face of a refined mesh lies on the mesh refinement started from: that mesh's face and the barycentric
/// coordinates there of the face's three corners. Midpoints of dyadic barycentrics are dyadic, so these are exact
/// in double (for fewer than ~1000 bisections), while the refined vertex positions ½(a + b) are rounded.
struct FaceOrigin {
  std::vector<int> face;                    ///< #F' face of the original mesh
  std::vector<std::array<double, 9>> bary;  ///< #F' corner k's barycentric coordinates at [3k, 3k+3)
  /// The unrefined mesh: face f in itself, corners at the unit vectors.
  static FaceOrigin identity(int nFaces);
};

/// Red–green refinement: every marked face is split 1-to-4 at its edge midpoints; the closure splits further
/// faces 1-to-4 (two or more split edges) or 1-to-2 (one split edge) so the mesh stays conforming.
/// \param marked #F flags. \param origin if given (#F entries), updated to the new faces. Returns the number of
/// vertices added.
int refineRedGreen(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F, const std::vector<char>& marked,
                   FaceOrigin* origin = nullptr);

/// Dörfler (bulk) marking: the smallest set of faces, taken in decreasing order of indicator, whose indicators
/// sum to at least theta · the total. \param indicator #F non-negative values; theta in (0, 1]. Returns #F flags.
std::vector<char> dorflerMarking(const Eigen::VectorXd& indicator, double theta);

/// Graded refinement around focus vertices (quadrilateral corners, where harmonic functions have
/// square-root singularities). Each round halves the mesh size within a few rings of every focus vertex;
/// every third round refines the whole mesh once, so the smooth part of the error shrinks too.
class CornerRefiner {
 public:
  CornerRefiner(Eigen::MatrixX3d V, Eigen::MatrixX3i F, std::vector<int> focus);
  /// One round. Returns false (and leaves the mesh unchanged) if the round would exceed maxVertices.
  bool refine(int maxVertices);
  const Eigen::MatrixX3d& V() const { return V_; }
  const Eigen::MatrixX3i& F() const { return F_; }
  int rounds() const { return rounds_; }

 private:
  Eigen::MatrixX3d V_;
  Eigen::MatrixX3i F_;
  std::vector<int> focus_;
  int rounds_ = 0;
};

/// Midpoint (1-to-4) subdivision: the piecewise-linear surface is unchanged, old vertices keep their ids
/// (new ones are appended). Face f = (a, b, c) becomes faces 4f..4f+3 = (a, ab, ca), (ab, b, bc), (ca, bc, c),
/// (ab, bc, ca), where ab is the midpoint of edge a–b.
void subdivideMidpoint(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F);

}  // namespace conformod
