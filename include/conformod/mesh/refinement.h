#pragma once
/// \file refinement.h
/// Refinement that leaves the piecewise-linear surface unchanged: new vertices are edge midpoints, old
/// vertices keep their ids (new ones are appended), faces keep their orientation.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <utility>
#include <vector>

#include "conformod/mesh/surface_mesh.h"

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
/// \param marked #F flags. \param origin, step if given (#F entries each), updated to the new faces. Returns the
/// number of vertices added.
int refineRedGreen(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F, const std::vector<char>& marked,
                   FaceOrigin* origin = nullptr, FaceOrigin* step = nullptr);

/// Dörfler (bulk) marking: the smallest set of faces, taken in decreasing order of indicator, whose indicators
/// sum to at least theta · the total. \param indicator #F non-negative values; theta in (0, 1]. Returns #F flags.
std::vector<char> dorflerMarking(const Eigen::VectorXd& indicator, double theta);

/// Midpoint (1-to-4) subdivision: refineRedGreen with every face marked. Old vertices keep their ids, new ones are
/// appended; face f = (a, b, c) becomes faces 4f..4f+3 = (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca), where
/// ab is the midpoint of edge a–b, numbered in the order the faces first meet their edges.
void subdivideMidpoint(Eigen::MatrixX3d& V, Eigen::MatrixX3i& F);

/// A vertex around which the mesh size should shrink geometrically (a corner singularity) and by how many halvings.
struct GradedVertex {
  int vertex = -1;
  int levels = 0;
};

/// A mesh under adaptive refinement: positions, faces, each face's origin on the input mesh, and the connectivity.
/// The input's vertices keep their ids, so vertex ids of the input (corners, loops) stay valid.
class AdaptiveMesh {
 public:
  /// V, F and input must outlive the AdaptiveMesh: until the first refinement it refers to them (no copy: at a
  /// million vertices the copies and an identity FaceOrigin were ~0.2 GB).
  AdaptiveMesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const SurfaceMesh& input);

  /// One round: red–green refinement of the marked faces (#F flags, may be empty), then `levels` halvings around each
  /// graded vertex, each refining the faces that have a vertex within kGradingRadius times the longest edge at that
  /// vertex. Returns false, leaving the mesh unchanged, when the result would exceed maxVertices.
  bool refine(const std::vector<char>& marked, const std::vector<GradedVertex>& graded, int maxVertices);

  static constexpr double kGradingRadius = 2.0;

  const SurfaceMesh& conn() const { return refined_ ? *refined_ : *input_; }
  const Eigen::MatrixX3d& V() const { return refined_ ? V_ : *inputV_; }
  const Eigen::MatrixX3i& F() const { return refined_ ? F_ : *inputF_; }
  /// Where each current face lies on the input mesh (stable address: refinement updates it in place); empty before
  /// the first refinement, meaning the identity (each face is itself).
  const FaceOrigin& origin() const { return origin_; }
  /// Where each current face lies on the mesh before the last refine() (for carrying functions over); empty before
  /// the first refinement.
  const FaceOrigin& step() const { return step_; }
  int rounds() const { return rounds_; }

 private:
  const Eigen::MatrixX3d* inputV_;
  const Eigen::MatrixX3i* inputF_;
  Eigen::MatrixX3d V_;  // after the first refinement
  Eigen::MatrixX3i F_;
  FaceOrigin origin_;
  FaceOrigin step_;
  const SurfaceMesh* input_;
  std::unique_ptr<SurfaceMesh> refined_;
  int rounds_ = 0;
};


/// Midpoint subdivision of connectivity and intrinsic lengths: every triangle splits into four similar ones of
/// half the size in its own flat metric (the numbering of subdivideMidpoint; old vertices keep their ids).
/// Returns the fine faces and #E lengths indexed by `fine`'s edges, which it sets.
std::pair<Eigen::MatrixX3i, Eigen::VectorXd> subdivideIntrinsic(const SurfaceMesh& conn, const Eigen::VectorXd& l,
                                                                 std::unique_ptr<SurfaceMesh>& fine);

}  // namespace conformod
