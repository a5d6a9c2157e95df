#pragma once
/// \file torus_generators.h
/// Closed genus-1 surfaces with a known modulus τ (docs/math.md "Tori"), for tests, demos and `conformod generate torus`.

#include <Eigen/Core>
#include <complex>

#include "conformod/mesh/generators.h"

namespace conformod {

/// Torus of revolution: ring radius R about the z axis, tube radius r < R; nAround vertices along the ring,
/// nTube around the tube. Row j (angle 2πj/nTube around the tube) is shifted along the ring by twist·j/nTube
/// cells, so `twist` (an integer) twists the triangulation, not the surface. Faces are oriented with the outward
/// normal. exactModule = Im τ of the smooth torus, τ = i·max(s, 1/s), s = √(R² − r²)/r (exactTorusOfRevolution,
/// invariants/exact_moduli.h).
/// \throw InvalidRequestError unless 0 < r < R and nAround, nTube >= 3.
GeneratedSurface torusOfRevolutionMesh(double R, double r, int nAround, int nTube, int twist = 0);

/// An intrinsically flat torus: the parallelogram with corners 0, 1, τ₀, 1 + τ₀ (Im τ₀ > 0), opposite sides
/// identified, triangulated by an n by m grid of translated copies (each cell cut along its shorter diagonal).
/// There is no embedding: connectivity plus exact Euclidean edge lengths.
struct IntrinsicSurface {
  Eigen::MatrixX3i F;          ///< #F by 3, counter-clockwise in the plane of the parallelogram
  int nVertices = 0;
  Eigen::VectorXd lengths;     ///< #E edge lengths, indexed by the edges of SurfaceMesh(F, nVertices)
  Eigen::MatrixX2d developed;  ///< #V by 2 positions in the parallelogram (vertex i + j·n at i/n + j/m·τ₀)
};
/// \throw InvalidRequestError unless Im τ₀ > 0 and n, m >= 3.
IntrinsicSurface flatTorusMesh(std::complex<double> tau0, int n, int m);

}  // namespace conformod
