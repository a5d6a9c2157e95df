#pragma once
/// \file scene_builders.h
/// Scenes for the renderers from the results of the conformal-module computations.

#include <string>
#include <vector>

#include "conformod/invariants/annulus.h"
#include "conformod/invariants/module.h"
#include "conformod/invariants/planar_map.h"
#include "conformod/invariants/quadrilateral.h"
#include "conformod/invariants/torus.h"
#include "conformod/render/scene.h"

namespace conformod {

struct CircleDomainResult;  // invariants/circle_domain.h

/// Boundary loops of a triangle mesh (#F by 3 ids into nVertices vertices) as vertex cycles, surface on the
/// left, each starting at its smallest vertex id, sorted by that id. \throw InvalidInputError if F is non-manifold.
std::vector<std::vector<int>> boundaryLoopsOfFaces(const Eigen::MatrixX3i& F, int nVertices);

/// Rectangle image [0,1] x [0,h]: the four sides as curves (γ1 = p1→p2 and γ3 = p3→p4, where f1 is fixed,
/// role "side"; γ2 and γ4, where f1 is free, role "free"), the corners p1..p4 marked, and a caption
/// "<title>\nquadrilateral  h = ..  bracket [lo, hi]\n#V vertices, #F faces".
/// \throw InvalidInputError if the map is empty or the corners are not on one boundary loop of map.F.
PlanarScene quadrilateralPlanarScene(const QuadrilateralResult& result, const std::string& title = "");

/// Annulus image {r <= |z| <= 1}: outer loop (role "outer"), inner loop ("inner"), the cut where g jumps ("cut", open, dashed),
/// the exact circles |z| = 1 and |z| = r, and a caption with r and its bracket.
/// \throw InvalidInputError if the map does not have two boundary loops.
PlanarScene annulusPlanarScene(const AnnulusResult& result, const std::string& title = "");

/// Circle-domain image: every boundary loop of map.F takes the role of the circle it lies closest to
/// (mean distance of its vertices to the circle; "inner" if there are no circles), the circles drawn too.
/// \throw InvalidInputError if the map is empty.
PlanarScene circleDomainPlanarScene(const PlanarMap& map, const std::vector<PlanarCircle>& circles,
                                    const std::string& caption);

/// Circle-domain image from computeCircleDomain: each loop with its circle's role ("outer", "concentric",
/// "axis", "free"), the fitted circles, and a caption with r1, the number of circles and the worst roundness.
/// \throw InvalidInputError if the map is empty.
PlanarScene circleDomainPlanarScene(const CircleDomainResult& result, const std::string& title = "");

/// The surface of a quadrilateral textured with the checkerboard of its rectangle map (squares of side 1/16
/// of the width), with iso-lines of f1 and f2 when isoLines > 0.
SurfaceScene quadrilateralSurfaceScene(const QuadrilateralResult& result, int isoLines = 0, const std::string& title = "");

/// The surface of an annulus with the polar checkerboard of its map onto {r < |z| < 1}, with iso-lines of
/// f and of the conjugate g (period 1) when isoLines > 0.
SurfaceScene annulusSurfaceScene(const AnnulusResult& result, int isoLines = 0, const std::string& title = "");

/// Caption numbers: value with 6 significant digits ("1.15636"), bracket "[1.15, 1.16]".
std::string formatNumber(double x, int significantDigits = 6);

/// The surface of a circle domain textured with the polar checkerboard of its map (conformal squares around the
/// concentric circle's centre, the origin), with iso-lines of log|z| and of arg z when isoLines > 0.
SurfaceScene circleDomainSurfaceScene(const CircleDomainResult& result, int isoLines = 0, const std::string& title = "");

/// Torus image: the fundamental parallelogram 0, 1, 1 + τ, τ of the lattice Z + τZ (τ = tauOriented, role "side")
/// tiled by the image of every face, each translated by the lattice vector that brings its centroid into the
/// parallelogram (faces are unwelded), and a caption with τ, its box and the lattice.
/// \throw InvalidInputError if the map is empty.
PlanarScene torusPlanarScene(const TorusResult& result, const std::string& title = "");

/// The surface of a torus textured with the Cartesian checkerboard of its flat coordinates (8 squares per lattice
/// unit; seamless across the cut along b only when Im τ·8 is an integer), with iso-lines of Re z and Im z when
/// isoLines > 0. Requires an embedded result (map.V the cut-open surface).
SurfaceScene torusSurfaceScene(const TorusResult& result, int isoLines = 0, const std::string& title = "");

/// A closed surface of genus g >= 2 (plain grey, V and F the mesh its period matrix was computed on) with the
/// canonical homology basis drawn on it: cycle a_i (blue, green, ...) and b_i (red, orange, ...) each as its integer
/// 1-chain on the mesh edges, Σ_k c_k γ_k over the tree–cotree loops (PeriodMatrixResult::cycles, loops), the edges
/// traversed both ways cancelled. Caption: the class, the smallest energy with its bracket, the reduced Ω's diagonal.
/// A Schottky double's basis lives on the double, not on the input: result.loops is empty and nothing is drawn.
/// \throw InvalidInputError if a loop's vertex is not a vertex of V.
SurfaceScene periodMatrixSurfaceScene(const PeriodMatrixModule& result, const Eigen::MatrixX3d& V,
                                      const Eigen::MatrixX3i& F, const std::string& title = "");

}  // namespace conformod
