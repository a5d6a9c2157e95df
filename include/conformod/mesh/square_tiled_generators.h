#pragma once
/// \file square_tiled_generators.h
/// Square-tiled surfaces: unit squares glued side to side by isometries, each square an m by m grid of cells cut
/// along one diagonal. Intrinsically flat with cone points at the square corners; no embedding (connectivity plus
/// per-corner flat coordinates, whence exact edge lengths). Silhol's genus-2 examples have known period matrices
/// (docs/math.md "Period matrices"; exactSilholPeriodMatrix in invariants/exact_moduli.h).

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "conformod/mesh/torus_generators.h"

namespace conformod {

/// Side k of square `square`: 0 bottom, 1 right, 2 top, 3 left, each traversed counter-clockwise.
struct SquareSide {
  int square = 0;
  int side = 0;
};
/// gluing[s][k]: the side glued to side k of square s (the counter-clockwise traversals run opposite ways).
using SquareGluing = std::vector<std::array<SquareSide, 4>>;

/// Origami: the right side of s glued to the left side of right[s], its top to the bottom of up[s].
SquareGluing origamiGluing(const std::vector<int>& right, const std::vector<int>& up);

/// "L3" (three squares, 1 right of 0, 2 above 0), "S4" (four squares, half-turn gluings) and "S6" (six squares):
/// the genus-2 surfaces of Silhol's examples (sechel/f1-software). \throw InvalidRequestError for another name.
SquareGluing silholSurface(const std::string& name);

/// The square-tiled surface with each square cut into m by m cells; `developed` is unused (empty) and
/// `cornerUv` (3·#F by 2, row 3f + k for corner k of face f) holds each face's flat coordinates within its square.
/// \throw InvalidRequestError for m < 1 or an inconsistent gluing.
struct SquareTiledSurface : IntrinsicSurface {
  Eigen::MatrixX2d cornerUv;
};
SquareTiledSurface squareTiledSurfaceMesh(const SquareGluing& gluing, int m);

}  // namespace conformod
