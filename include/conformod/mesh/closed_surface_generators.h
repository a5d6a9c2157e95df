#pragma once
/// \file closed_surface_generators.h
/// Embedded closed surfaces of any genus, for tests and benchmarks of period matrices: the Schottky double of a
/// planar domain with `genus` round holes, lifted to a closed "pretzel" plate (top copy at z = +φ, mirror copy at
/// z = −φ, φ = thickness·√(distance to the boundary)). Its period matrix has no closed form; the double's
/// symmetry makes it purely imaginary in a reflection-adapted basis.

#include "conformod/mesh/generators.h"

namespace conformod {

/// \throw InvalidRequestError unless genus >= 1 and maxEdge > 0.
GeneratedSurface pretzelMesh(int genus, double maxEdge, double thickness = 0.35);

}  // namespace conformod
